"""``FormationVectorEnv``: B copies of :class:`FormationEnv` stepped in one native call
(rayon, GIL released), the ``vector_entry_point`` of every registered id. Bit-identical
to a ``SyncVectorEnv`` of the same envs with the same seeds, infos included."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from formation_env._core import Batch, Scenario
from formation_env.envs import spec as S

_MODES = (AutoresetMode.SAME_STEP, AutoresetMode.DISABLED)


class FormationVectorEnv(S.JsonableSpec, VectorEnv):
    """Arguments as :class:`FormationEnv`, plus ``num_envs``, ``max_episode_steps``,
    ``autoreset_mode`` (``SAME_STEP``, the default, or ``DISABLED`` with
    ``reset(options={"reset_mask": mask})``) and ``copy`` (return fresh arrays; False
    returns the internal buffers, overwritten by the next step)."""

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 10, "autoreset_mode": AutoresetMode.SAME_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        scenario: str | os.PathLike[str] | Scenario = "shape",
        action_mode: str = "acceleration",
        *,
        max_episode_steps: int | None = None,
        autoreset_mode: str | AutoresetMode = AutoresetMode.SAME_STEP,
        copy: bool = True,
        render_mode: str | None = None,
        render_size: tuple[int, int] = (512, 512),
        trail_length: int = 300,
        **options: Any,
    ) -> None:
        mode = AutoresetMode(autoreset_mode) if isinstance(autoreset_mode, str) else autoreset_mode
        if mode not in _MODES:
            raise ValueError(f"autoreset_mode = {autoreset_mode!r}: must be AutoresetMode.SAME_STEP or AutoresetMode.DISABLED")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode = {render_mode!r}: must be None or 'rgb_array'")
        S.check_arguments(options, "FormationVectorEnv", ("num_envs", "scenario", "action_mode", "max_episode_steps", "autoreset_mode",
                                                          "copy", "render_mode", "render_size", "trail_length"), ("max_steps", "trail_length"))
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise ValueError(f"num_envs = {num_envs!r}: must be an integer >= 1")
        self._kwargs = dict(num_envs=num_envs, scenario=scenario, action_mode=action_mode, max_episode_steps=max_episode_steps,
                            autoreset_mode=mode, copy=copy, render_mode=render_mode, render_size=render_size,
                            trail_length=trail_length, **options)
        spec = S.task_spec(scenario, action_mode, max_steps=max_episode_steps,
                           trail_length=trail_length if render_mode else 0, **options)
        self._batch = Batch(spec, int(num_envs))
        self._metrics = bool(options.get("episode_metrics", True))
        #: The analytic controller's profile: ``"dissertation"`` or ``"robust"``.
        self.profile: str = spec.profile
        self.num_envs = int(num_envs)
        self.autoreset_mode = mode
        self.copy = copy
        self.render_mode = render_mode
        self.render_size = (int(render_size[0]), int(render_size[1]))
        self.tunable_gains: list[str] = list(self._batch.tunable_gains)
        b, n, d = self.num_envs, self._batch.n_robots, self._batch.obs_dim
        self.n_robots = n
        self.obs_dim = d
        self.single_observation_space = S.observation_space(n * d)
        self.single_action_space = S.action_space(self._batch.action_shape)
        self.observation_space = batch_space(self.single_observation_space, b)
        self.action_space = batch_space(self.single_action_space, b)
        self.metadata = {**self.metadata, "autoreset_mode": mode, "render_fps": max(1, round(1.0 / self._batch.dt))}
        self._obs = np.zeros((b, n, d), np.float32)
        self._final_obs = np.zeros((b, n, d), np.float32)
        self._flat = self._obs.reshape(b, n * d)
        self._reward = np.zeros(b, np.float64)
        self._agent_reward = np.zeros((b, n), np.float32)
        self._alive = np.zeros((b, n), np.bool_)
        self._terms = np.zeros((b, len(S.TERMS)), np.float64)
        self._terminated = np.zeros(b, np.bool_)
        self._truncated = np.zeros(b, np.bool_)
        self._success = np.zeros(b, np.bool_)
        self._reset = np.zeros(b, np.bool_)
        self._seeded = np.zeros(b, np.bool_)

    @property
    def batch(self) -> Batch:
        """The native batch (analytic actions, global states, frames)."""
        return self._batch

    def _streams(self, seed: int | list[int | None] | None, mask: np.ndarray) -> list[int | None]:
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"seed: expected {self.num_envs} seeds (one per env), got {len(seeds)}")
        out: list[int | None] = []
        for i, s in enumerate(seeds):
            if mask[i] and (s is not None or not self._seeded[i]):
                out.append(S.stream_seed(seeding.np_random(s)[0]))
                self._seeded[i] = True
            else:
                out.append(None)
        return out

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        """Resets every env (or those of ``options["reset_mask"]``); returns observations (B, N·D)
        float32 and an empty info. An int ``seed`` gives env i ``seed + i``; a list, one per env."""
        S.check_reset_options(options, ("reset_mask",))
        mask = np.ones(self.num_envs, np.bool_)
        if options is not None and "reset_mask" in options:
            mask = _check_mask(options["reset_mask"], self.num_envs)
        if self.copy:
            # The last step's array was handed out: a partial reset must not write into it.
            self._obs = self._obs.copy()
            self._flat = self._obs.reshape(self.num_envs, -1)
        self._batch.reset(self._obs, self._streams(seed, mask), mask if not mask.all() else None)
        self._terminated[mask] = False
        self._truncated[mask] = False
        return (self._flat.copy() if self.copy else self._flat), {}

    def step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Steps all B envs with ``actions`` (B, *action shape); returns (obs (B, N·D), rewards (B,),
        terminated (B,), truncated (B,), infos laid out as ``SyncVectorEnv``'s)."""
        self._step_native(actions)
        infos = self._infos()
        if self.copy:
            return self._flat, self._reward.copy(), self._terminated.copy(), self._truncated.copy(), infos
        return self._flat, self._reward, self._terminated, self._truncated, infos

    def _step_native(self, actions: np.ndarray, sb3_infos: bool = False, info_terms: bool = False) -> list[dict[str, Any]] | None:
        """The native step into the env's buffers (infos not built; with `sb3_infos`, the
        stable-baselines3 info dicts, built natively in the same call)."""
        # With `copy`, each step's observations go into a fresh array, which is returned as
        # is (no second pass over it); nothing writes into an array once returned.
        obs = np.empty_like(self._obs) if self.copy else self._obs
        infos = self._batch.step(S.as_array(actions), self.autoreset_mode == AutoresetMode.SAME_STEP, obs, self._final_obs,
                                 self._reward, self._agent_reward, self._alive, self._terms, self._terminated, self._truncated,
                                 self._success, self._reset, sb3_infos=sb3_infos, info_terms=info_terms)
        self._obs, self._flat = obs, obs.reshape(self.num_envs, -1)
        return infos

    def _infos(self) -> dict[str, Any]:
        """Infos laid out exactly as ``SyncVectorEnv`` lays out the single envs' infos."""
        reset = self._reset
        n_reset = int(np.count_nonzero(reset))
        infos: dict[str, Any] = {}
        if n_reset < self.num_envs:
            infos = _columns(self._terms, self._success, ~reset)
            # Without autoreset an episode's last step is in the infos themselves.
            ended = (self._terminated | self._truncated) & ~reset
            if ended.any() and self._metrics:
                infos["episode_metrics"], infos["_episode_metrics"] = self._episode_columns(ended), ended.copy()
        if n_reset > 0:
            final = np.full(self.num_envs, None, dtype=object)
            for i in np.flatnonzero(reset):
                final[i] = self._final_obs[i].reshape(-1).copy()
            infos["final_obs"] = final
            infos["_final_obs"] = reset.copy()
            infos["final_info"] = _columns(self._terms, self._success, reset)
            if self._metrics:
                infos["final_info"]["episode_metrics"] = self._episode_columns(reset)
                infos["final_info"]["_episode_metrics"] = reset.copy()
            infos["_final_info"] = reset.copy()
        return infos

    def _episode_columns(self, mask: np.ndarray) -> dict[str, Any]:
        """The ended worlds' episode statistics stacked as gymnasium stacks a dict info:
        one array per key (typed by the value) with its `_key` mask."""
        out: dict[str, Any] = {}
        for i in np.flatnonzero(mask):
            for key, value in self._batch.episode_stats(int(i)).items():
                if key not in out:
                    out[key] = np.zeros(self.num_envs, dtype=type(value))
                    out["_" + key] = np.zeros(self.num_envs, np.bool_)
                out[key][i] = value
                out["_" + key][i] = True
        return out

    def render(self) -> tuple[np.ndarray, ...] | None:
        """One RGB frame (height, width, 3) uint8 per env in ``"rgb_array"`` mode, else None."""
        if self.render_mode is None:
            return None
        return tuple(self._batch.render(i, *self.render_size) for i in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        """Nothing to release: the native batch is freed with the env."""
        return None

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        del state["_flat"]
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        # The flat observation is a view of the native buffer, which pickling does not keep.
        self._flat = self._obs.reshape(self.num_envs, -1)


def _columns(terms: np.ndarray, success: np.ndarray, mask: np.ndarray) -> dict[str, Any]:
    # Two array operations for every key (rows of fresh arrays), not two per key: the
    # infos cost about as much as stepping 8 envs when built key by key.
    values = np.where(mask, terms.T, 0.0)
    flags = np.repeat(mask[None, :], len(S.TERM_KEYS) + 1, axis=0)
    out: dict[str, Any] = {}
    for k, key in enumerate(S.TERM_KEYS):
        out[key] = values[k]
        out["_" + key] = flags[k]
    out["is_success"] = success & mask
    out["_is_success"] = flags[-1]
    return out


def _check_mask(mask: Any, n: int) -> np.ndarray:
    """The same checks and messages as gymnasium's ``SyncVectorEnv``."""
    if not isinstance(mask, np.ndarray):
        raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
    if mask.shape != (n,):
        raise ValueError(f"`options['reset_mask']` must have shape `({n},)`, got {mask.shape}")
    if mask.dtype != np.bool_:
        raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got {mask.dtype}")
    if not np.any(mask):
        raise ValueError(f"`options['reset_mask']` must contain a boolean array with at least one True value, got reset_mask={mask}")
    return mask
