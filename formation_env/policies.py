"""The analytic AVF controller of the dissertation as a policy for every environment
and action mode, so evaluation code runs it exactly like a learned policy.

It reads the state of the environment it was made for (the analytic law needs the
full sensed state, which observations abstract): acceleration mode gets the
controller's ``u`` saturated to max_accel and divided by it; residual and gains modes
get zeros, which the environments turn into exactly the dissertation controller."""

from __future__ import annotations

from typing import Any

import numpy as np


class AVFPolicy:
    """``AVFPolicy(env)`` for a :class:`FormationEnv` (or a wrapper of it),
    :class:`FormationVectorEnv`, ``FormationSB3VecEnv``, :class:`FormationParallelEnv`
    or its AEC form. Call it with an observation, or use ``predict`` as in SB3.

    The policy runs the analytic controller of the environment itself, whose profile
    is set when the environment is made (``profile="dissertation"`` or ``"robust"``).
    ``profile=`` here states which one the evaluation means and is checked against the
    environment's, so that a comparison never runs against the other controller."""

    def __init__(self, env: Any, profile: str | None = None) -> None:
        from formation_env.envs.formation_env import FormationEnv
        from formation_env.envs.parallel_env import FormationParallelEnv
        from formation_env.envs.vector_env import FormationVectorEnv

        self.env = env
        base = _unwrap(env)
        self._kind: str
        if isinstance(base, FormationParallelEnv):
            self._kind, self._native = "agents", base.task
            self._agents = base
        elif isinstance(base, FormationVectorEnv):
            self._kind, self._native = "batch", base.batch
        elif hasattr(base, "_venv") and isinstance(base._venv, FormationVectorEnv):
            self._kind, self._native = "batch", base._venv.batch
            base = base._venv
        elif isinstance(base, FormationEnv):
            self._kind, self._native = "single", base.task
        else:
            raise TypeError(f"AVFPolicy: {type(env).__name__} is not a formation_env environment")
        self.action_mode: str = base.action_mode if hasattr(base, "action_mode") else base._kwargs["action_mode"]
        #: The profile of the controller this policy runs.
        self.profile: str = self._native.profile
        if profile is not None and profile != self.profile:
            if profile not in ("dissertation", "robust"):
                raise ValueError(f"profile = {profile!r}: must be 'dissertation' or 'robust'")
            raise ValueError(
                f"AVFPolicy(profile={profile!r}): this environment runs the {self.profile!r} controller; "
                f"make the environment with profile={profile!r} (e.g. gym.make(..., profile={profile!r}))"
            )
        shape = tuple(self._native.action_shape)
        self._zeros = np.zeros((shape[1],) if self._kind == "agents" else shape, np.float32)

    def _action(self) -> Any:
        if self._kind == "agents":
            if self.action_mode == "acceleration":
                u = self._native.avf_action()
                return {a: u[self._agents._index[a]] for a in self._agents.agents}
            return {a: self._zeros.copy() for a in self._agents.agents}
        if self._kind == "batch":
            if self.action_mode == "acceleration":
                return self._native.avf_actions()
            return np.zeros((self._native.num_envs, *self._zeros.shape), np.float32)
        if self.action_mode == "acceleration":
            return self._native.avf_action()
        return self._zeros.copy()

    def __call__(self, observation: Any = None) -> Any:
        return self._action()

    def act(self, agent: str) -> np.ndarray:
        """One agent's action (for the AEC loop)."""
        if self.action_mode == "acceleration":
            return self._native.avf_action()[self._agents._index[agent]]
        return self._zeros.copy()

    def predict(self, observation: Any = None, state: Any = None, episode_start: Any = None, deterministic: bool = True) -> tuple[Any, Any]:
        """SB3's ``predict`` signature: ``(action, state)``."""
        return self._action(), state


def _unwrap(env: Any) -> Any:
    """The formation env under gymnasium / PettingZoo wrappers."""
    seen = 0
    while seen < 32:
        seen += 1
        if type(env).__module__.startswith("formation_env."):
            return env
        inner = getattr(env, "env", None) or getattr(env, "aec_env", None) or getattr(env, "venv", None)
        if inner is None:
            inner = getattr(env, "unwrapped", None)
            if inner is None or inner is env:
                return env
        env = inner
    return env
