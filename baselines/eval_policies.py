"""The policies that evaluation compares, behind one interface: the analytic
controller (``AVFPolicy``) and policies trained by ``train_sb3`` / ``train_torchrl``.

Each knows which environment it acts in (the single-agent ``FormationEnv`` or the
PettingZoo ``FormationParallelEnv``, with its training kwargs but the eval split) and
holds its action for its training ``action_repeat``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

import formation_env as fe
from baselines.run_config import read_config


class EvalPolicy:
    """Base: ``make_env()`` once, then per episode ``begin(env)`` and ``act(env, obs)``."""

    name: str
    kind: str  # "single" (FormationEnv) or "parallel" (FormationParallelEnv)
    env_kwargs: dict[str, Any]
    action_repeat: int = 1
    #: The held-out episodes it is evaluated on: ``"eval"`` or ``"hard"``.
    split: str = "eval"

    def make_env(self) -> Any:
        kw = {**self.env_kwargs, "split": self.split}
        if self.kind == "parallel":
            return fe.FormationParallelEnv(**kw)
        return fe.FormationEnv(**kw)

    def begin(self, env: Any) -> None:
        self._held: Any = None
        self._t = 0

    def act(self, env: Any, obs: Any) -> Any:
        if self._t % self.action_repeat == 0:
            self._held = self.decide(env, obs)
        self._t += 1
        return self._held

    def decide(self, env: Any, obs: Any) -> Any:
        raise NotImplementedError


class AnalyticPolicy(EvalPolicy):
    """The dissertation controller: ``AVFPolicy`` (zeros in residual/gains mode)."""

    def __init__(self, scenario: str, action_mode: str = "residual", name: str = "analytic (AVF)", **options: Any) -> None:
        self.name, self.kind = name, "single"
        self.env_kwargs = {"scenario": scenario, "action_mode": action_mode, **options}
        self._policies: dict[int, fe.AVFPolicy] = {}

    def decide(self, env: Any, obs: Any) -> Any:
        pol = self._policies.get(id(env))
        if pol is None:
            pol = self._policies[id(env)] = fe.AVFPolicy(env, profile=self.env_kwargs.get("profile", "dissertation"))
        return pol(obs)


class ZeroPolicy(EvalPolicy):
    """No acceleration at all (``acceleration`` mode, zeros): the score's zero point."""

    def __init__(self, scenario: str, name: str = "zero action", **options: Any) -> None:
        self.name, self.kind = name, "single"
        self.env_kwargs = {"scenario": scenario, "action_mode": "acceleration", **options}

    def decide(self, env: Any, obs: Any) -> Any:
        return np.zeros(env.action_space.shape, np.float32)


class SB3Policy(EvalPolicy):
    """A ``train_sb3`` run: its ``policy.pt`` acting deterministically."""

    def __init__(self, model_dir: str | Path, name: str | None = None, robots: int | None = None) -> None:
        from stable_baselines3.common.policies import ActorCriticPolicy
        from stable_baselines3.sac.policies import SACPolicy

        cfg = read_config(model_dir)
        cls = SACPolicy if cfg["algo"] == "sac" else ActorCriticPolicy
        self.policy = cls.load(str(Path(model_dir) / "policy.pt"), device="cpu")
        self.name = name or f"{cfg['algo'].upper()} {cfg['env']['action_mode']} ({Path(model_dir).name})"
        self.kind = "single"
        self.env_kwargs = {k: v for k, v in cfg["env"].items() if k != "split"}
        if robots is not None:
            from formation_env._core import family_info

            trained = self.env_kwargs.get("robots") or family_info(self.env_kwargs["scenario"])[1]
            if robots != trained:
                raise ValueError(f"{model_dir}: one policy for the swarm acts on its {trained} training robots only, not {robots}")
        self.action_repeat = int(cfg["action_repeat"])

    def decide(self, env: Any, obs: Any) -> Any:
        action, _ = self.policy.predict(obs, deterministic=True)
        return action


class TorchRLPolicy(EvalPolicy):
    """A ``train_torchrl`` run: the shared per-robot actor's deterministic action.
    ``robots`` runs it on another swarm size than in training (the actor is shared, so
    the same weights act for any number of robots)."""

    def __init__(self, model_dir: str | Path, name: str | None = None, robots: int | None = None) -> None:
        from baselines.torchrl_model import load_actor

        cfg = read_config(model_dir)
        if robots is not None:
            cfg = {**cfg, "net": {**cfg["net"], "n_agents": int(robots)}}
        self.actor = load_actor(Path(model_dir), cfg)
        self.name = name or f"{cfg['algo'].upper()} {cfg['env']['action_mode']} ({Path(model_dir).name})"
        self.kind = "parallel"
        self.env_kwargs = {k: v for k, v in cfg["env"].items() if k != "split"}
        if robots is not None:
            self.env_kwargs["robots"] = int(robots)
        self.action_repeat = int(cfg.get("action_repeat", 1))

    def decide(self, env: Any, obs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        from baselines.torchrl_model import act_deterministic

        index = {a: i for i, a in enumerate(env.possible_agents)}
        # Robots that have left keep a zero row, as broken robots do in the native observation.
        rows = np.zeros((len(index), env.observation_space(env.possible_agents[0]).shape[0]), np.float32)
        for a, o in obs.items():
            rows[index[a]] = o
        u = act_deterministic(self.actor, rows)
        return {a: u[index[a]] for a in env.agents}


def load_policy(model_dir: str | Path, name: str | None = None, robots: int | None = None) -> EvalPolicy:
    """The policy of a training run folder, by its ``config.json``."""
    trainer = read_config(model_dir)["trainer"]
    if trainer == "sb3":
        return SB3Policy(model_dir, name, robots)
    if trainer == "torchrl":
        return TorchRLPolicy(model_dir, name, robots)
    raise ValueError(f"{model_dir}: unknown trainer {trainer!r} in config.json")
