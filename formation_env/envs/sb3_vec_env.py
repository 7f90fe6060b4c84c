"""``FormationSB3VecEnv``: a stable-baselines3 ``VecEnv`` over the native batch, so
``PPO("MlpPolicy", FormationSB3VecEnv(...))`` trains at batch speed. It behaves like a
``DummyVecEnv`` of :class:`FormationEnv` (same seeds → same observations, rewards and
dones; infos with ``is_success``, ``TimeLimit.truncated`` and, where an episode ends,
``terminal_observation`` and ``episode_metrics``). The per-step reward terms are in
``reward_terms`` (B, 5), and in the infos too with ``info_reward_terms=True`` (then the
infos equal the ``DummyVecEnv``'s)."""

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


class FormationSB3VecEnv(VecEnv):
    """Arguments as :class:`FormationVectorEnv` (``max_episode_steps`` is the time
    limit; ``autoreset_mode`` is always SB3's: reset in the same step), plus
    ``info_reward_terms`` (the five ``reward_<term>`` in every step's infos)."""

    def __init__(
        self,
        num_envs: int = 8,
        scenario: str | os.PathLike[str] | Scenario = "shape",
        action_mode: str = "acceleration",
        *,
        info_reward_terms: bool = False,
        **kwargs: Any,
    ) -> None:
        if not isinstance(info_reward_terms, bool):
            raise TypeError(f"info_reward_terms = {info_reward_terms!r}: must be True or False")
        self._info_terms = info_reward_terms
        # copy=True: every step writes a fresh observation array, returned as it is.
        self._venv = FormationVectorEnv(num_envs, scenario, action_mode, copy=True, **kwargs)
        self._actions: np.ndarray | None = None
        self._seeds: list[int | None] = [None] * num_envs
        super().__init__(num_envs, self._venv.single_observation_space, self._venv.single_action_space)
        self.render_mode = self._venv.render_mode

    @property
    def batch(self) -> Any:
        """The native batch (analytic actions, global states, frames)."""
        return self._venv.batch

    @property
    def reward_terms(self) -> np.ndarray:
        """The last step's reward terms (B, 5) float64, columns as ``formation_env.envs.spec.TERMS``
        (read-only view, overwritten by the next step)."""
        view = self._venv._terms.view()
        view.flags.writeable = False
        return view

    def reset(self) -> np.ndarray:
        """Resets every env (with the seeds of ``seed()``, if set); returns observations (B, N·D) float32."""
        obs, _ = self._venv.reset(seed=self._seeds)
        self._seeds = [None] * self.num_envs
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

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
        # One native call: the step, and the info dicts built natively.
        infos = v._step_native(np.asarray(self._actions, dtype=np.float32), sb3_infos=True, info_terms=self._info_terms)
        # `reset_infos` stay the empty dicts of `reset()`: an autoreset has no info of its own.
        return v._flat, v._reward.astype(np.float32), v._terminated | v._truncated, infos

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
