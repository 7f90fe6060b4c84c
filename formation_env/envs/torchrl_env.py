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
_CPU = torch.device("cpu")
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
        self._robot_batch = torch.Size((b, n))
        self.obs_dim, self.state_dim = d, self._batch.state_dim
        # The step's outputs the tensordicts do not carry, overwritten every step: the
        # final observations and states of restarted worlds, rewards, terms, success, reset.
        self._scratch = (np.zeros((b, n, d), np.float32), np.zeros((b, self._batch.state_dim), np.float32), np.zeros(b, np.float64),
                         np.zeros((b, len(S.TERMS)), np.float64), np.zeros(b, np.bool_), np.zeros(b, np.bool_))
        self._streams: list[int | None] = [None] * b
        self._seeded = self._seed_pending = False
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
        self._seeded = self._seed_pending = True

    def _td(self, obs: torch.Tensor, alive: torch.Tensor, state: torch.Tensor, flags: tuple[torch.Tensor, ...] | None,
            episodes: torch.Tensor | None) -> TensorDict:
        """One step's (or reset's) output from tensors the native call wrote (no copies).
        ``flags``: the robots' terminated, truncated, done (B, N) and the worlds'
        terminated, truncated, done (B,); None after a reset (all False)."""
        b, n = self.batch_size[0], self.n_robots
        if flags is None:
            no, robot_no = torch.zeros((b, 1), dtype=torch.bool), torch.zeros((b, n, 1), dtype=torch.bool)
            flags = (robot_no, robot_no.clone(), robot_no.clone(), no, no.clone(), no.clone())
        r_term, r_trunc, r_done, term, trunc, done = (f.view(b, -1, 1) if i < 3 else f.view(b, 1) for i, f in enumerate(flags))
        # Built unchecked, as TorchRL's own GymLikeEnv does: every tensor here has the
        # spec's shape and lives on the CPU (the checks were most of the step's Python).
        # On another device the tensordict is built on the CPU and moved.
        on_cpu = self.device is None or self.device.type == "cpu"
        dev, new = self.device if on_cpu else _CPU, TensorDict._new_unsafe
        out = {
            GROUP: new({"observation": obs, "mask": alive, "terminated": r_term, "truncated": r_trunc, "done": r_done}, batch_size=self._robot_batch, device=dev),
            "state": state,
            "terminated": term,
            "truncated": trunc,
            "done": done,
        }
        if episodes is not None:
            out["episode_metrics"] = new(dict(zip(EPISODE_KEYS, episodes.unbind(1))), batch_size=self.batch_size, device=dev)
        td = new(out, batch_size=self.batch_size, device=dev)
        return td if on_cpu else td.to(self.device)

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
        self._streams, self._seed_pending = [None] * b, False
        # A partial reset writes only its worlds' rows; TorchRL takes the others from
        # the input, so they are zeros here (never the arrays a step handed out).
        obs = torch.empty((b, n, self.obs_dim)) if mask is None else torch.zeros((b, n, self.obs_dim))
        self._batch.reset(obs.numpy(), streams, mask)
        state = torch.empty((b, self.state_dim))
        self._batch.states_into(state.numpy())
        episodes = torch.full((b, len(EPISODE_KEYS)), float("nan")) if self._metrics else None
        return self._td(obs, torch.from_numpy(self._batch.alive()), state, None, episodes)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._native_step(tensordict, restart=False)[0]

    def _native_step(self, tensordict: TensorDictBase, restart: bool) -> tuple[TensorDict, tuple[torch.Tensor, TensorDict] | None]:
        """The step's output ("next"); with ``restart`` the finished worlds also restart
        in the same native call, and their first values come back as TorchRL's reset
        output with its ``"_reset"`` mask (None when no world restarted)."""
        action = np.ascontiguousarray(tensordict.get((GROUP, "action")).detach().cpu().numpy(), dtype=np.float32)
        b, n = self.batch_size[0], self.n_robots
        # Fresh tensors written by the one native call and handed out as they are.
        obs, reward, alive = torch.empty((b, n, self.obs_dim)), torch.empty((b, n)), torch.empty((b, n), dtype=torch.bool)
        flags = tuple(torch.empty((b, n), dtype=torch.bool) for _ in range(3)) + tuple(torch.empty(b, dtype=torch.bool) for _ in range(3))
        state = torch.empty((b, self.state_dim))
        episodes = torch.empty((b, len(EPISODE_KEYS))) if self._metrics else None
        final_obs, final_state, rew, terms, success, reset = self._scratch
        r_term, r_trunc, r_done, term, trunc, done = (f.numpy() for f in flags)
        self._batch.step(action, restart, obs.numpy(), final_obs, rew, reward.numpy(), alive.numpy(), terms, term, trunc, success, reset,
                         state=state.numpy(), final_state=final_state if restart else None,
                         episodes=None if episodes is None else episodes.numpy(), agent_done=(r_term, r_trunc, r_done, done))
        first = None
        if restart and reset.any():
            # The native call left the restarted worlds' first values in obs and state and
            # their last in final_obs/final_state: swap those rows between the two outputs.
            rows = torch.from_numpy(np.flatnonzero(reset))
            first_obs, first_state = torch.empty_like(obs), torch.empty_like(state)
            first_obs[rows], first_state[rows] = obs[rows], state[rows]
            obs[rows], state[rows] = torch.from_numpy(final_obs)[rows], torch.from_numpy(final_state)[rows]
            nan = torch.full((b, len(EPISODE_KEYS)), float("nan")) if self._metrics else None
            first = (torch.from_numpy(reset.copy()).view(b, 1), self._td(first_obs, torch.ones((b, n), dtype=torch.bool), first_state, None, nan))
        out = self._td(obs, alive, state, flags, episodes)
        out.set((GROUP, "reward"), reward.unsqueeze(-1))
        return out, first

    def _step_and_maybe_reset(self, tensordict: TensorDictBase) -> tuple[TensorDictBase, TensorDictBase]:
        """TorchRL's ``step`` then ``maybe_reset`` (what its collectors and
        ``rollout(break_when_any_done=False)`` call every step), with the finished worlds
        restarted in the step's own native call instead of a second call and a reset: the
        same two tensordicts as TorchRL's generic path, value for value."""
        if not self._restarts_in_step(tensordict):
            return super()._step_and_maybe_reset(tensordict)
        self._assert_tensordict_shape(tensordict)
        nxt, first = self._native_step(tensordict, restart=True)
        tensordict.set("next", nxt)
        tensordict_ = self._step_mdp(tensordict)
        if first is not None:
            mask, reset_td = first
            tensordict_.set("_reset", mask)
            tensordict_ = self._reset_proc_data(tensordict_, reset_td)
        return tensordict, tensordict_

    def _restarts_in_step(self, tensordict: TensorDictBase) -> bool:
        """Whether the step may restart worlds itself: not when a seed waits for the next
        reset, a subclass or hook changes the step, TorchRL checks types or steps only
        some worlds (``"_step"``), or the input carries its own ``"next"``."""
        cls = type(self)
        return (
            not self._seed_pending
            and cls._step is FormationTorchRLEnv._step
            and cls._reset is FormationTorchRLEnv._reset
            and getattr(self, "_post_step_mdp_hooks", None) is None
            and not self.__dict__.get("_torchrl_native_autoreset", False)
            and not self.run_type_checks
            and tensordict.device == self.device
            and "_step" not in tensordict.keys()
            and "next" not in tensordict.keys()
        )
