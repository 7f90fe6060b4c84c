"""``FormationSB3VecEnv``: a stable-baselines3 ``VecEnv`` over the native batch, so
``PPO("MlpPolicy", FormationSB3VecEnv(...))`` trains at batch speed. It behaves like a
``DummyVecEnv`` of :class:`FormationEnv` (same seeds → same observations, rewards,
dones and infos, with ``terminal_observation`` and ``TimeLimit.truncated``)."""

from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np

try:
    from stable_baselines3.common.vec_env.base_vec_env import VecEnv
except ImportError as e:  # pragma: no cover - exercised without the extra
    raise ImportError(f"FormationSB3VecEnv needs stable-baselines3 ({e.name} is missing): pip install 'formation-env[train]'") from e

from formation_env._core import Scenario
from formation_env.envs import spec as S
from formation_env.envs.vector_env import FormationVectorEnv


# One step's info keys, in the order `step_wait` zips the values.
_INFO_KEYS = (*S.TERM_KEYS, "is_success", "TimeLimit.truncated")


class FormationSB3VecEnv(VecEnv):
    """Arguments as :class:`FormationVectorEnv` (``max_episode_steps`` is the time
    limit; ``autoreset_mode`` is always SB3's: reset in the same step)."""

    def __init__(
        self,
        num_envs: int = 8,
        scenario: str | os.PathLike[str] | Scenario = "shape",
        action_mode: str = "acceleration",
        **kwargs: Any,
    ) -> None:
        self._venv = FormationVectorEnv(num_envs, scenario, action_mode, copy=False, **kwargs)
        self._actions: np.ndarray | None = None
        self._seeds: list[int | None] = [None] * num_envs
        super().__init__(num_envs, self._venv.single_observation_space, self._venv.single_action_space)
        self.render_mode = self._venv.render_mode

    @property
    def batch(self) -> Any:
        """The native batch (analytic actions, global states, frames)."""
        return self._venv.batch

    def reset(self) -> np.ndarray:
        """Resets every env (with the seeds of ``seed()``, if set); returns observations (B, N·D) float32."""
        obs, _ = self._venv.reset(seed=self._seeds)
        self._seeds = [None] * self.num_envs
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs.copy()

    def seed(self, seed: int | None = None) -> Sequence[None | int]:
        """Seeds used by the next ``reset`` (env i gets ``seed + i``), as SB3's envs do."""
        if seed is None:
            seed = int(np.random.randint(0, 2**32 - 1))
        self._seeds = [seed + i for i in range(self.num_envs)]
        return list(self._seeds)

    def step_async(self, actions: np.ndarray) -> None:
        """Keeps ``actions`` (B, *action shape) for the next ``step_wait``."""
        self._actions = actions

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """Steps all envs; returns (obs (B, N·D), rewards (B,) float32, dones (B,), infos), finished
        envs reset in the same step (``terminal_observation`` in their info)."""
        v = self._venv
        assert self._actions is not None, "step_async() must come before step_wait()"
        v._step_native(np.asarray(self._actions, dtype=np.float32))
        obs, reward, terminated, truncated = v._flat, v._reward, v._terminated, v._truncated
        dones = terminated | truncated
        cols = v._terms.T.tolist()
        timeout = (truncated & ~terminated).tolist()
        infos: list[dict[str, Any]] = [dict(zip(_INFO_KEYS, row)) for row in zip(*cols, v._success.tolist(), timeout)]
        for i in np.flatnonzero(dones):
            infos[i]["terminal_observation"] = v._final_obs[i].reshape(-1).copy()
            if v._metrics:
                infos[i]["episode_metrics"] = v._batch.episode_stats(int(i))
            self.reset_infos[i] = {}
        return obs.copy(), reward.astype(np.float32), dones, infos

    def close(self) -> None:
        """Closes the underlying vector env."""
        self._venv.close()

    def render(self, mode: str | None = None) -> np.ndarray | None:
        """Env 0's RGB frame (height, width, 3) uint8, or None without ``render_mode``."""
        frames = self._venv.render()
        return None if frames is None else frames[0]

    def get_images(self) -> Sequence[np.ndarray | None]:
        """One RGB frame (height, width, 3) uint8 per env (None each without ``render_mode``)."""
        frames = self._venv.render()
        return [None] * self.num_envs if frames is None else list(frames)

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        if isinstance(indices, int):
            return [indices]
        return list(indices)

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        """The vector env's attribute ``attr_name``, once per selected env (all envs share it)."""
        return [getattr(self._venv, attr_name) for _ in self._indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        """Not supported: always raises AttributeError (the native batch has no per-env attributes)."""
        raise AttributeError(f"set_attr({attr_name!r}): the native batch has no per-env Python attributes to set")

    def env_method(self, method_name: str, *method_args: Any, indices: Any = None, **method_kwargs: Any) -> list[Any]:
        """Not supported: always raises AttributeError (there are no per-env Python envs)."""
        raise AttributeError(f"env_method({method_name!r}): the native batch has no per-env Python envs")

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        """False for every selected env: the native envs carry no gymnasium wrappers."""
        return [False for _ in self._indices(indices)]
