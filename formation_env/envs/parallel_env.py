"""The PettingZoo environment: one agent per robot, on the same native task as
:class:`FormationEnv` with per-robot gains."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from gymnasium.error import ResetNeeded
from gymnasium import spaces
from gymnasium.utils import seeding
from pettingzoo import ParallelEnv
from pettingzoo.utils.conversions import parallel_to_aec

from formation_env._core import ActionError, Scenario, Task
from formation_env.envs import spec as S


class FormationParallelEnv(ParallelEnv):
    """
    ## Description

    The tasks of :class:`formation_env.envs.FormationEnv` with one agent per robot,
    ``robot_0 … robot_{N-1}``, for MAPPO/IPPO. Each robot sees only what its sensors
    reach; a global ``state()`` serves centralized critics.

    ## Action Space

    The same ``Box(-1, 1, float32)`` for every agent: ``(2,)`` acceleration or residual
    (as in the single-agent env), or ``(G,)`` gain multipliers of this robot's own gains
    in ``"gains"`` mode. Actions for agents no longer alive are ignored.

    ## Observation Space

    ``Box(-1000, 1000, (D,), float32)``: the robot's egocentric row of the single-agent
    observation table (neighbours within ``sensing_radius``, obstacle points within
    ``obstacle_radius``, its target, its node or leader, role flags, group id).

    ## State Space

    ``Box(-1000, 1000, (8N + 5T + 1,), float32)``: true positions relative to the swarm's
    centroid and velocities of every robot with alive, leader, active and group; every
    target's position, velocity and presence; the elapsed time fraction.

    ## Rewards

    Robot i gets the team terms (tracking, formation) plus its own collision, clearance
    and effort terms (the single-agent reward averages the latter). Each term is in
    ``infos[agent]`` as ``reward_<term>``.

    ## Episode End

    A robot that breaks (a scenario event) is terminated that step and leaves
    ``agents``. Everyone terminates on success or when no robot is left; everyone is
    truncated after ``max_cycles`` steps (default: the scenario duration).

    ## Arguments

    As :class:`FormationEnv`, plus ``max_cycles``.

    ## Version History

    - v0: initial release.
    """

    metadata: dict[str, Any] = {
        "name": "formation_v0",
        "render_modes": S.render_modes(),
        "render_fps": 10,
        "is_parallelizable": True,
    }

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario = "shape",
        action_mode: str = "acceleration",
        *,
        max_cycles: int | None = None,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (512, 512),
        trail_length: int = 300,
        **options: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: must be None or one of {self.metadata['render_modes']}")
        S.check_arguments(options, "FormationParallelEnv", ("scenario", "action_mode", "max_cycles", "render_mode", "render_size", "trail_length"),
                          ("max_steps", "per_robot_gains", "trail_length"))
        if max_cycles is not None and (not isinstance(max_cycles, (int, np.integer)) or isinstance(max_cycles, bool) or max_cycles < 1):
            raise ValueError(f"max_cycles = {max_cycles!r}: must be an integer >= 1 or None (the scenario's duration)")
        spec = S.task_spec(scenario, action_mode, max_steps=max_cycles, per_robot_gains=True,
                           trail_length=trail_length if render_mode else 0, **options)
        self._task = Task(spec)
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.action_mode = action_mode
        self.max_cycles = self._task.max_steps
        self.tunable_gains: list[str] = list(self._task.tunable_gains)
        n = self._task.n_robots
        self.possible_agents = [f"robot_{i}" for i in range(n)]
        self.agents: list[str] = []
        self._set_agents([])
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self._obs_space = S.observation_space(self._task.obs_dim)
        self._act_dim = self._task.action_shape[1]
        self._act_space = spaces.Box(-1.0, 1.0, shape=(self._act_dim,), dtype=np.float32)
        self.observation_spaces = {a: self._obs_space for a in self.possible_agents}
        self.action_spaces = {a: self._act_space for a in self.possible_agents}
        self.state_space = S.observation_space(self._task.state_dim)
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / self._task.dt))}
        self._np_random: np.random.Generator | None = None
        self._live = np.zeros(n, np.bool_)
        self._window: Any = None

    @property
    def task(self) -> Task:
        """The native task (state, global state, analytic action)."""
        return self._task

    def observation_space(self, agent: str) -> spaces.Box:
        """The observation space of ``agent``: ``Box(-1000, 1000, (D,), float32)``."""
        return self.observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Box:
        """The action space of ``agent``: ``Box(-1, 1, (2,) or (G,), float32)``."""
        return self.action_spaces[agent]

    def state(self) -> np.ndarray:
        """The global state (8N + 5T + 1,) float32, for centralized critics."""
        return self._task.state()

    def reset(self, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[dict[str, np.ndarray], dict[str, dict]]:
        """Starts an episode; returns (observations, infos) keyed by the alive agents: each
        observation (D,) float32, each info empty.
        A ``seed`` restarts the env's stream of episode seeds."""
        S.check_reset_options(options, strict=False)
        if seed is not None or self._np_random is None:
            self._np_random, _ = seeding.np_random(seed)
            self._task.seed(S.stream_seed(self._np_random))
        obs = self._task.reset()
        self._live = self._task.alive.copy()
        self._set_agents([a for a, live in zip(self.possible_agents, self._live) if live])
        if self.render_mode == "human":
            self.render()
        return dict(zip(self.agents, obs[self._idx])), {a: {} for a in self.agents}

    def _check_names(self, actions: dict[str, Any]) -> None:
        unknown = [a for a in actions if a not in self._index]
        if unknown:
            raise ActionError(f"actions: unknown agent(s) {unknown}; agents are robot_0 … robot_{len(self.possible_agents) - 1}")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise ActionError(f"actions: missing for alive agent(s) {missing}")

    def _set_agents(self, agents: list[str]) -> None:
        self.agents = agents
        self._agent_set = frozenset(agents)
        self._idx = np.array([self._index[a] for a in agents], np.intp)
        self._rows = self._idx.tolist()

    def step(self, actions: dict[str, Any]) -> tuple[dict, dict, dict, dict, dict]:
        """One step of ``dt`` s with one action per alive agent; returns (observations, rewards,
        terminations, truncations, infos) keyed by agent, ``episode_metrics`` in the infos at the end."""
        if not self.agents:
            raise ResetNeeded("step() before reset() or after the episode ended: call reset() first")
        if actions.keys() != self._agent_set:
            self._check_names(actions)
        # One native call: reads each agent's row (errors name the agent), steps, and
        # builds the five per-agent dicts.
        observations, rewards, terms, truncs, infos, remaining = self._task.step_parallel(
            actions if type(actions) is dict else dict(actions), self.agents, self._rows)
        if remaining is not None:
            self._set_agents(remaining)
        stats = None if self.agents else self._task.episode_stats()
        if stats is not None:  # the episode ended: its statistics in every agent's info
            # Undefined values are None here (NaN elsewhere): PettingZoo compares infos with ==.
            stats = {k: (None if isinstance(v, float) and v != v else v) for k, v in stats.items()}
            for info in infos.values():
                info["episode_metrics"] = dict(stats)
        if self.render_mode == "human":
            self.render()
        return observations, rewards, terms, truncs, infos

    def render(self) -> np.ndarray | None:
        """An RGB frame (height, width, 3) uint8 in ``"rgb_array"`` mode; shows it in a window
        (and returns None) in ``"human"`` mode; None without a render mode."""
        if self.render_mode is None:
            return None
        frame = self._task.render(*self.render_size)
        if self.render_mode == "rgb_array":
            return frame
        from formation_env.envs.human import Window

        if self._window is None:
            self._window = Window(self.metadata["render_fps"])
        self._window.show(frame)
        return None

    def close(self) -> None:
        """Closes the ``"human"`` window, if one is open."""
        if self._window is not None:
            self._window.close()
            self._window = None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["_window"] = None
        return state


def parallel_env(**kwargs: Any) -> FormationParallelEnv:
    """The native parallel environment (``FormationParallelEnv(**kwargs)``)."""
    return FormationParallelEnv(**kwargs)


def env(**kwargs: Any) -> Any:
    """The AEC form, through ``pettingzoo.utils.parallel_to_aec``."""
    return parallel_to_aec(parallel_env(**kwargs))

