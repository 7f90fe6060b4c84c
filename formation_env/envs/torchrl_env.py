"""``FormationTorchRLEnv``: the multi-agent task as a batched TorchRL ``EnvBase`` over
the native batch — B worlds × N robots stepped in one call with the GIL released, for
MAPPO/IPPO. Its keys follow ``PettingZooWrapper(..., use_mask=True,
done_on_any=False)`` (group ``"robot"``: observation, action, reward, done, terminated,
truncated, mask) plus the global ``"state"``, so the same policy code runs on either."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
from gymnasium.utils import seeding

try:
    import torch
    from tensordict import TensorDict, TensorDictBase
    from torchrl.data import Bounded, Categorical, Composite, Unbounded
    from torchrl.envs import EnvBase
except ImportError as e:  # pragma: no cover - exercised without the extra
    raise ImportError(f"FormationTorchRLEnv needs torchrl and tensordict ({e.name} is missing): pip install 'formation-env[train]'") from e

from formation_env._core import OBS_LIMIT, Batch, Scenario, episode_keys
from formation_env.envs import spec as S

GROUP = "robot"
#: The episode statistics of `info["episode_metrics"]`, as float32 entries (flags 0/1) of
#: the output's "episode_metrics": a world's values on the step that ends its episode,
#: NaN on every other step.
EPISODE_KEYS = tuple(episode_keys())


class FormationTorchRLEnv(EnvBase):
    """Arguments as :class:`FormationParallelEnv` plus ``num_envs`` and ``device``.
    Per-robot gains in ``"gains"`` mode. A robot that breaks is done (mask False) for
    the rest of its episode; partial resets follow TorchRL's ``"_reset"`` key."""

    def __init__(
        self,
        num_envs: int = 64,
        scenario: str | os.PathLike[str] | Scenario = "shape",
        action_mode: str = "acceleration",
        *,
        max_cycles: int | None = None,
        device: str | torch.device = "cpu",
        **options: Any,
    ) -> None:
        super().__init__(device=device, batch_size=torch.Size([num_envs]))
        spec = S.task_spec(scenario, action_mode, max_steps=max_cycles, per_robot_gains=True, **options)
        self._batch = Batch(spec, num_envs)
        b, n, d = num_envs, self._batch.n_robots, self._batch.obs_dim
        a = self._batch.action_shape[-1]
        self.n_robots, self.action_mode = n, action_mode
        self.obs_dim, self.state_dim = d, self._batch.state_dim
        # The step's outputs the tensordicts do not carry, overwritten every step.
        self._scratch = (np.zeros((b, n, d), np.float32), np.zeros(b, np.float64), np.zeros((b, len(S.TERMS)), np.float64),
                         np.zeros(b, np.bool_), np.zeros(b, np.bool_))
        self._streams: list[int | None] = [None] * b
        self._seeded = False
        self._metrics = bool(options.get("episode_metrics", True))
        dev = self.device
        flag = lambda *shape: Categorical(2, shape=torch.Size(shape), dtype=torch.bool, device=dev)  # noqa: E731
        self.observation_spec = Composite(
            {
                GROUP: Composite(
                    observation=Bounded(-OBS_LIMIT, OBS_LIMIT, shape=(b, n, d), dtype=torch.float32, device=dev),
                    mask=flag(b, n),
                    shape=(b, n),
                ),
                "state": Bounded(-OBS_LIMIT, OBS_LIMIT, shape=(b, self._batch.state_dim), dtype=torch.float32, device=dev),
            },
            shape=(b,),
        )
        if self._metrics:
            self.observation_spec["episode_metrics"] = Composite(
                {k: Unbounded(shape=(b,), dtype=torch.float32, device=dev) for k in EPISODE_KEYS}, shape=(b,))
        self.action_spec = Composite(
            {GROUP: Composite(action=Bounded(-1.0, 1.0, shape=(b, n, a), dtype=torch.float32, device=dev), shape=(b, n))}, shape=(b,)
        )
        self.reward_spec = Composite({GROUP: Composite(reward=Unbounded(shape=(b, n, 1), dtype=torch.float32, device=dev), shape=(b, n))}, shape=(b,))
        self.done_spec = Composite(
            {
                "done": flag(b, 1),
                "terminated": flag(b, 1),
                "truncated": flag(b, 1),
                GROUP: Composite(done=flag(b, n, 1), terminated=flag(b, n, 1), truncated=flag(b, n, 1), shape=(b, n)),
            },
            shape=(b,),
        )

    @property
    def batch(self) -> Batch:
        """The native batch (analytic actions, global states, frames)."""
        return self._batch

    def _set_seed(self, seed: int | None) -> None:
        self._streams = [S.stream_seed(seeding.np_random(None if seed is None else seed + i)[0]) for i in range(self.batch_size[0])]
        self._seeded = True

    def _td(self, obs: torch.Tensor, alive: torch.Tensor, state: torch.Tensor, term: torch.Tensor, trunc: torch.Tensor,
            episodes: torch.Tensor | None) -> TensorDict:
        """One step's (or reset's) output from tensors the native call wrote (no copies)."""
        b, n = self.batch_size[0], self.n_robots
        term, trunc = term.view(b, 1), trunc.view(b, 1)
        robot_term = (~alive).unsqueeze(-1) | term.view(b, 1, 1)
        robot_trunc = trunc.view(b, 1, 1).expand(b, n, 1) & ~robot_term
        out = {
            GROUP: TensorDict(
                {"observation": obs, "mask": alive, "terminated": robot_term, "truncated": robot_trunc, "done": robot_term | robot_trunc},
                batch_size=(b, n),
            ),
            "state": state,
            "terminated": term,
            "truncated": trunc,
            "done": term | trunc,
        }
        if episodes is not None:
            out["episode_metrics"] = TensorDict(dict(zip(EPISODE_KEYS, episodes.unbind(1))), batch_size=(b,))
        return TensorDict(out, batch_size=(b,), device=self.device)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        b, n = self.batch_size[0], self.n_robots
        mask = None
        if tensordict is not None:
            r = tensordict.get("_reset", None)
            if r is None:
                r = tensordict.get((GROUP, "_reset"), None)
            if r is not None:
                mask = r.reshape(b, -1).any(-1).cpu().numpy()
                mask = None if mask.all() else mask
        if not self._seeded:
            self._set_seed(None)
        streams = self._streams
        self._streams = [None] * b
        # A partial reset writes only its worlds' rows; TorchRL takes the others from
        # the input, so they are zeros here (never the arrays a step handed out).
        obs = torch.empty((b, n, self.obs_dim)) if mask is None else torch.zeros((b, n, self.obs_dim))
        self._batch.reset(obs.numpy(), streams, mask)
        state = torch.empty((b, self.state_dim))
        self._batch.states_into(state.numpy())
        term, trunc = torch.zeros(b, dtype=torch.bool), torch.zeros(b, dtype=torch.bool)
        episodes = torch.full((b, len(EPISODE_KEYS)), float("nan")) if self._metrics else None
        return self._td(obs, torch.from_numpy(self._batch.alive()), state, term, trunc, episodes)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = np.ascontiguousarray(tensordict.get((GROUP, "action")).detach().cpu().numpy(), dtype=np.float32)
        b, n = self.batch_size[0], self.n_robots
        # Fresh tensors written by the one native call and handed out as they are.
        obs, reward, alive = torch.empty((b, n, self.obs_dim)), torch.empty((b, n)), torch.empty((b, n), dtype=torch.bool)
        term, trunc, state = torch.empty(b, dtype=torch.bool), torch.empty(b, dtype=torch.bool), torch.empty((b, self.state_dim))
        episodes = torch.empty((b, len(EPISODE_KEYS))) if self._metrics else None
        final_obs, rew, terms, success, reset = self._scratch
        self._batch.step(action, False, obs.numpy(), final_obs, rew, reward.numpy(), alive.numpy(), terms, term.numpy(),
                         trunc.numpy(), success, reset, state=state.numpy(), episodes=None if episodes is None else episodes.numpy())
        out = self._td(obs, alive, state, term, trunc, episodes)
        out.set((GROUP, "reward"), reward.unsqueeze(-1))
        return out
