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

from formation_env._core import OBS_LIMIT, Batch, Scenario
from formation_env.envs import spec as S

GROUP = "robot"
#: The episode statistics of `info["episode_metrics"]`, as float32 entries (flags 0/1) of
#: the output's "episode_metrics": a world's values on the step that ends its episode,
#: NaN on every other step.
EPISODE_KEYS = ("success", "reached", "time_to_target", "length", "time", "collisions", "obstacle_contacts", "min_clearance",
                "min_robot_distance", "path_length", "control_effort", "final_tracking_error", "mean_formation_error")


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
        self._buf = {
            "obs": np.zeros((b, n, d), np.float32),
            "final_obs": np.zeros((b, n, d), np.float32),
            "reward": np.zeros(b, np.float64),
            "agent_reward": np.zeros((b, n), np.float32),
            "alive": np.zeros((b, n), np.bool_),
            "terms": np.zeros((b, len(S.TERMS)), np.float64),
            "terminated": np.zeros(b, np.bool_),
            "truncated": np.zeros(b, np.bool_),
            "success": np.zeros(b, np.bool_),
            "reset": np.zeros(b, np.bool_),
        }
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

    def _episode_td(self, ended: np.ndarray) -> TensorDict:
        """The ended worlds' episode statistics, NaN for the others."""
        b = self.batch_size[0]
        values = np.full((len(EPISODE_KEYS), b), np.nan, np.float32)
        for i in np.flatnonzero(ended):
            stats = self._batch.episode_stats(int(i))
            if stats is not None:
                values[:, i] = [float(stats[k]) for k in EPISODE_KEYS]
        return TensorDict({k: torch.from_numpy(values[j]) for j, k in enumerate(EPISODE_KEYS)}, batch_size=(b,))

    def _obs_td(self, terminated: np.ndarray, truncated: np.ndarray, ended: np.ndarray | None = None) -> TensorDict:
        b, n = self.batch_size[0], self.n_robots
        alive = torch.from_numpy(self._batch.alive())
        term = torch.from_numpy(terminated.copy()).view(b, 1)
        trunc = torch.from_numpy((truncated & ~terminated).copy()).view(b, 1)
        robot_term = (~alive).unsqueeze(-1) | term.view(b, 1, 1)
        robot_trunc = trunc.view(b, 1, 1).expand(b, n, 1) & ~robot_term
        extra = {"episode_metrics": self._episode_td(ended if ended is not None else np.zeros(b, np.bool_))} if self._metrics else {}
        return TensorDict(
            {
                **extra,
                GROUP: TensorDict(
                    {
                        "observation": torch.from_numpy(self._buf["obs"].copy()),
                        "mask": alive,
                        "terminated": robot_term,
                        "truncated": robot_trunc,
                        "done": robot_term | robot_trunc,
                    },
                    batch_size=(b, n),
                ),
                "state": torch.from_numpy(self._batch.states()),
                "terminated": term,
                "truncated": trunc,
                "done": term | trunc,
            },
            batch_size=(b,),
            device=self.device,
        )

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        b = self.batch_size[0]
        mask = None
        if tensordict is not None:
            r = tensordict.get("_reset", None)
            if r is None:
                r = tensordict.get((GROUP, "_reset"), None)
            if r is not None:
                mask = r.reshape(b, -1).any(-1).cpu().numpy()
        if not self._seeded:
            self._set_seed(None)
        streams = self._streams
        self._streams = [None] * b
        self._batch.reset(self._buf["obs"], streams, None if mask is None or mask.all() else mask)
        if mask is None:
            self._buf["terminated"][:] = False
            self._buf["truncated"][:] = False
        else:
            self._buf["terminated"][mask] = False
            self._buf["truncated"][mask] = False
        return self._obs_td(self._buf["terminated"], self._buf["truncated"])

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = np.ascontiguousarray(tensordict.get((GROUP, "action")).detach().cpu().numpy(), dtype=np.float32)
        f = self._buf
        self._batch.step(action, False, f["obs"], f["final_obs"], f["reward"], f["agent_reward"], f["alive"], f["terms"],
                         f["terminated"], f["truncated"], f["success"], f["reset"])
        out = self._obs_td(f["terminated"], f["truncated"], f["terminated"] | f["truncated"])
        out.set((GROUP, "reward"), torch.from_numpy(f["agent_reward"].copy()).unsqueeze(-1))
        return out
