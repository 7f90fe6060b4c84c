"""The single-agent Gymnasium environment: the whole swarm is one agent."""

from __future__ import annotations

import os
from typing import Any, Mapping

import gymnasium as gym
import numpy as np
from gymnasium.error import ResetNeeded

from formation_env._core import Scenario, StateError, Task
from formation_env.envs import spec as S


class FormationEnv(S.JsonableSpec, gym.Env[np.ndarray, np.ndarray]):
    """
    ## Description

    A swarm of N robots (double integrators with speed and acceleration limits) must
    reach and track a target through obstacles, in the formations of A. D. Dang's
    dissertation (2017): a V that turns into a circle around the target, a line with a
    held heading, linked swarms that shrink through passages, sensor networks that split
    between targets. The analytic artificial-vector-field (AVF) controller of the
    dissertation solves each task and is the baseline to beat
    (:class:`formation_env.policies.AVFPolicy`).

    ## Action Space

    ``Box(-1, 1, shape, float32)``; values outside [-1, 1] are clipped.

    | action_mode      | shape    | meaning                                                      |
    |------------------|----------|--------------------------------------------------------------|
    | `"acceleration"` | (N, 2)   | robot i's acceleration `u_i = a_i · max_accel`               |
    | `"residual"`     | (N, 2)   | `u_i = u_AVF,i + a_i · residual_scale · max_accel`; 0 = AVF  |
    | `"gains"`        | (G,)     | gain k = default_k · exp(a_k · ln gain_range); 0 = AVF       |

    The G tunable gains are named by ``env.unwrapped.tunable_gains``.

    ## Observation Space

    ``Box(-1000, 1000, (N·D,), float32)``: the flattened N × D matrix of egocentric
    rows, robot i at ``[i·D, (i+1)·D)``, built from the
    noisy estimates the controller senses, with D = 19 + 5k + 3m (+ 2 with
    ``include_avf``). Lengths are divided by ``position_scale``, speeds by max_speed;
    entries are clamped to ±1000.

    | index          | observation                                                  |
    |----------------|--------------------------------------------------------------|
    | 0, 1           | own velocity                                                 |
    | 2, 3           | own target − own position (the group's target for sensors)   |
    | 4, 5           | target velocity − own velocity                               |
    | 6              | target present                                               |
    | 7, 8 / 9       | assigned virtual node − own position / node mask             |
    | 10, 11 / 12    | leader (or group leader) − own position / leader mask        |
    | 13, 14, 15     | role: leader, active (at a node or group member), free       |
    | 16             | alive                                                        |
    | 17             | group id (target index; -1 when broken)                      |
    | 18             | elapsed time / scenario duration                             |
    | 19 + 5j …      | neighbour j (nearest first, within sensing_radius): relative position (2), relative velocity (2), mask |
    | 19 + 5k + 3l … | obstacle l (nearest first, within obstacle_radius): closest point − own position (2), mask |
    | last 2         | analytic `u` / max_accel (only with ``include_avf=True``)    |

    A broken robot's row is all zeros.

    ## Rewards

    The sum of five terms, each also in ``info`` as ``reward_<term>``:
    tracking ``−w · min(tracking_error / L, 10)``; formation ``−w · min(formation_error /
    L, 10)``; and the means over robots of collision ``−w · (robots closer than 2 ×
    radius)``, clearance ``−w · Σ_o clamp(1 − (clearance_o − radius) / safety_margin, 0,
    2)`` and effort ``−w · |u|² / max_accel²``. Default weights: tracking 1, formation
    0.5, collision 10, clearance 1, effort 0.01, safety_margin 5 m; L = position_scale.

    ## Starting State

    The scenario's start positions (random ones drawn from the episode seed); in a
    randomized family, a new course, start box and target trajectory every episode.

    ## Episode End

    Terminated when the controller's success criterion holds (families, and scenarios
    with ``options.stop_on_success``) or when no robot is left; truncated at the time
    limit (``max_episode_steps`` of the registry, and always at the scenario duration).
    ``info["is_success"]`` is the success criterion now.

    ## Arguments

    ``gym.make("formation_env/Formation-v0", scenario="shape", action_mode="acceleration")``

    - ``scenario``: a family (``"shape"``, ``"collinear"``, ``"u_trap"``,
      ``"cooperative"``, ``"adaptive"``, ``"sensor_network"``), a preset name, a TOML
      path, or a :class:`formation_env.Scenario`; ``overrides`` set preset fields.
    - ``profile``: the analytic controller the residual and gains modes build on,
      ``"dissertation"`` (the laws as printed, default) or ``"robust"`` (plus the
      engineered rules); ``rules`` switches single rules (``{"give_way": False}``).
    - ``robots`` (families), ``split``: ``"train"``, ``"eval"`` (disjoint episodes) or
      ``"hard"`` (held out and harder: two more circles, targets 1.3× faster, passages
      0.85× as wide).
    - ``neighbours`` k, ``obstacles`` m, ``sensing_radius``, ``obstacle_radius``,
      ``position_scale``, ``include_avf``: the observation.
    - ``reward_weights``: a dict overriding the weights above.
    - ``residual_scale``, ``gain_range``: the action modes.
    - ``render_mode``: ``"rgb_array"`` or ``"human"``; ``render_size`` (width, height).

    ## Version History

    - v0: initial release.
    """

    metadata: dict[str, Any] = {"render_modes": S.render_modes(), "render_fps": 10}

    def __init__(
        self,
        scenario: str | os.PathLike[str] | Scenario = "shape",
        action_mode: str = "acceleration",
        *,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (512, 512),
        trail_length: int = 300,
        **options: Any,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r}: must be None or one of {self.metadata['render_modes']}")
        S.check_arguments(options, "FormationEnv", ("scenario", "action_mode", "render_mode", "render_size", "trail_length"))
        self._kwargs = dict(scenario=scenario, action_mode=action_mode, render_mode=render_mode,
                            render_size=render_size, trail_length=trail_length, **options)
        spec = S.task_spec(scenario, action_mode, trail_length=trail_length if render_mode else 0, **options)
        self._task = Task(spec)
        #: The analytic controller's profile: ``"dissertation"`` or ``"robust"``.
        self.profile: str = spec.profile
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.action_mode = action_mode
        self.tunable_gains: list[str] = list(self._task.tunable_gains)
        self.n_robots: int = self._task.n_robots
        self.obs_dim: int = self._task.obs_dim
        self.observation_space = S.observation_space(self.n_robots * self.obs_dim)
        self.action_space = S.action_space(self._task.action_shape)
        self.metadata = {**self.metadata, "render_fps": max(1, round(1.0 / self._task.dt))}
        self._seeded = False
        self._window: Any = None

    @property
    def task(self) -> Task:
        """The native task (state, global state, analytic action)."""
        return self._task

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Starts an episode; returns the observation (N·D,) float32 and an empty info.
        A ``seed`` restarts the env's stream of episode seeds."""
        S.check_reset_options(options)
        super().reset(seed=seed)
        if seed is not None or not self._seeded:
            self._task.seed(S.stream_seed(self.np_random))
            self._seeded = True
        obs = self._task.reset()
        if self.render_mode == "human":
            self.render()
        return obs.reshape(-1), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """One step of ``dt`` s under ``action`` (``action_space.shape``); returns (obs (N·D,),
        reward, terminated, truncated, info with ``reward_<term>``, ``is_success``, and
        ``episode_metrics`` on an episode's last step)."""
        try:
            out = self._task.step_gym(S.as_array(action))
        except StateError as e:
            if self._task.needs_reset:
                raise ResetNeeded(str(e)) from None
            raise
        # The episode ends here, or where a TimeLimit wrapper of the spec's steps cuts it.
        limit = self.spec.max_episode_steps if self.spec is not None else None
        if out[2] or out[3] or (limit is not None and self._task.steps >= limit):
            stats = self._task.episode_stats(now=True)
            if stats is not None:
                out[4]["episode_metrics"] = stats
        if self.render_mode == "human":
            self.render()
        return out

    def render(self) -> np.ndarray | None:
        """An RGB frame (height, width, 3) uint8 in ``"rgb_array"`` mode; shows it in a window
        (and returns None) in ``"human"`` mode; None without a render mode."""
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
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
