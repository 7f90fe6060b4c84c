"""The fused ``rollout`` of :class:`FormationTorchRLEnv`: each step's native call writes
its observations and global states straight into one preallocated (B, T) trajectory
(the root's next step and ``"next"``), and the small outputs are copied in from reused
buffers, so no tensordict is built per step and nothing is stacked at the end. Its
output is TorchRL's ``rollout(..., break_when_any_done=False)``, value for value."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import torch
from tensordict import TensorDictBase

if TYPE_CHECKING:
    from formation_env.envs.torchrl_env import FormationTorchRLEnv

Policy = Callable[[TensorDictBase], TensorDictBase]


def _leaves(td: TensorDictBase) -> dict[Any, torch.Tensor]:
    return dict(td.items(include_nested=True, leaves_only=True))


class _Buffers:
    """The native step's small outputs, allocated once and reused by every fused step."""

    def __init__(self, b: int, n: int, d: int, k: int, metrics: bool) -> None:
        self.final_obs = np.empty((b, n, d), np.float32)  # unread: the last step restarts nothing
        self.agent_reward, self.alive = torch.empty((b, n)), torch.empty((b, n), dtype=torch.bool)
        self.robot_flags = tuple(torch.empty((b, n), dtype=torch.bool) for _ in range(3))  # terminated, truncated, done
        self.world_flags = tuple(torch.empty(b, dtype=torch.bool) for _ in range(3))
        self.episodes = torch.empty((b, k)) if metrics else None
        self.reward, self.terms = np.empty(b, np.float64), np.empty((b, 5), np.float64)
        self.success, self.reset = np.empty(b, np.bool_), np.empty(b, np.bool_)


def big_keys(group: str) -> tuple[Any, ...]:
    """The trajectory entries the native call writes in place (root and "next")."""
    return (group, "observation"), "state", ("next", group, "observation"), ("next", "state")


def fused_rollout(env: FormationTorchRLEnv, td: TensorDictBase, steps: int, policy: Policy, out: TensorDictBase | None) -> TensorDictBase:
    """Runs ``steps`` steps from the root ``td`` (reset as TorchRL's rollout does) and
    returns the (B, ``steps``) trajectory, written into ``out`` when given."""
    from formation_env.envs.torchrl_env import EPISODE_KEYS, GROUP

    b = env.batch_size[0]
    td.update(policy(td))
    if not env._restarts_in_step(td):
        return _generic(env, td, steps, policy, out)
    # Step 0 goes through the env's fused step (TorchRL's step and maybe_reset value for
    # value); its tensordicts give the trajectory's layout.
    if steps == 1:
        td, root_next = env.step(td), None
    else:
        td, root_next = env.step_and_maybe_reset(td)
    if out is None:
        out = td.apply(lambda x: torch.empty((b, steps, *x.shape[1:]), dtype=x.dtype), batch_size=(b, steps))
    else:
        _check_out(out, td, b, steps)
    out[:, 0] = td
    if steps == 1:
        return out.refine_names(..., "time")
    out_root = out.exclude("next")
    out_root[:, 1] = root_next
    if env._rollout_buffers is None:
        env._rollout_buffers = _Buffers(b, env.n_robots, env.obs_dim, len(EPISODE_KEYS), env._metrics)
    buf = env._rollout_buffers
    root_obs, root_state, next_obs, next_state = (out.get(k).numpy() for k in big_keys(GROUP))
    robot_flags = [(GROUP, k) for k in ("terminated", "truncated", "done")]
    world_flags = ["terminated", "truncated", "done"]
    episodes = [("episode_metrics", k) for k in EPISODE_KEYS] if env._metrics else []
    mask, action_key = (GROUP, "mask"), (GROUP, "action")
    root = _leaves(out_root)
    carried = [k for k in root if k not in {(GROUP, "observation"), "state", mask, *robot_flags, *world_flags, *episodes}]
    # The small entries of "next" and where they come from (views of the reused buffers).
    nxt = out.get("next")
    next_dst = [nxt.get(k) for k in (mask, (GROUP, "reward"), *robot_flags, *world_flags, *episodes)]
    episode_cols = [] if buf.episodes is None else list(buf.episodes.unbind(1))
    next_src = [buf.alive, buf.agent_reward.unsqueeze(-1), *(f.unsqueeze(-1) for f in buf.robot_flags),
                *(f.unsqueeze(-1) for f in buf.world_flags), *episode_cols]
    root_dst = [root[k] for k in (mask, *robot_flags, *world_flags, *episodes, *carried)]
    rt, rr, rd = (f.numpy() for f in buf.robot_flags)
    term, trunc, done = (f.numpy() for f in buf.world_flags)
    for t in range(1, steps):
        step_td = out_root[:, t]
        view = _leaves(step_td)  # views into the trajectory
        step_td.update(policy(step_td))
        for k, v in _leaves(step_td).items():
            if k not in view:
                raise RuntimeError(f"rollout: the policy wrote {k!r} at step {t} but not at step 0; every step must write the same keys")
            if v is not view[k]:
                view[k].copy_(v)
        action = np.ascontiguousarray(step_td.get(action_key).detach().numpy(), dtype=np.float32)
        restart = t < steps - 1
        # Restarting, the step's values go to the root at t + 1 (a restarted world's
        # first ones) and, before any restart, to "next" at t; the last step only to "next".
        into = (root_obs, next_obs, root_state, next_state, (steps, t + 1, t)) if restart else (next_obs, buf.final_obs, next_state, None, (steps, t, None))
        env.batch.step(action, restart, into[0], into[1], buf.reward, buf.agent_reward.numpy(), buf.alive.numpy(), buf.terms, term, trunc,
                       buf.success, buf.reset, state=into[2], final_state=into[3], steps=into[4],
                       episodes=None if buf.episodes is None else buf.episodes.numpy(), agent_done=(rt, rr, rd, done))
        torch._foreach_copy_([x[:, t] for x in next_dst], next_src)
        if not restart:
            break
        # The root at t + 1: the step's flags; a restarted world's are off, every robot
        # alive, no episode statistics, and the other keys zero (TorchRL's reset merge).
        reset = torch.from_numpy(buf.reset)
        keep = ~reset
        robot_keep = keep.unsqueeze(-1)
        src = [(buf.alive | reset.unsqueeze(-1)), *((f & robot_keep).unsqueeze(-1) for f in buf.robot_flags),
               *((f & keep).unsqueeze(-1) for f in buf.world_flags), *episode_cols, *(view[k] for k in carried)]
        new = [x[:, t + 1] for x in root_dst]
        torch._foreach_copy_(new, src)
        if buf.reset.any():
            rows = torch.from_numpy(np.flatnonzero(buf.reset))
            for x in new[7:]:  # episode statistics NaN, the carried keys zero
                x[rows] = 0
            for x in new[7 : 7 + len(episodes)]:
                x[rows] = float("nan")
    return out.refine_names(..., "time")


def _generic(env: FormationTorchRLEnv, td: TensorDictBase, steps: int, policy: Policy, out: TensorDictBase | None) -> TensorDictBase:
    """TorchRL's own rollout loop and stack, from a root the policy has acted on."""
    tds = []
    for i in range(steps):
        if i:
            td.update(policy(td))
        if i == steps - 1:
            tds.append(env.step(td))
        else:
            cur, td = env.step_and_maybe_reset(td)
            tds.append(cur)
    return torch.stack(tds, len(env.batch_size), out=out).refine_names(..., "time")


def _check_out(out: TensorDictBase, td: TensorDictBase, b: int, steps: int) -> None:
    if tuple(out.batch_size) != (b, steps):
        raise ValueError(f"rollout: out has batch size {tuple(out.batch_size)}, expected {(b, steps)} (num_envs, max_steps)")
    have = _leaves(out)
    for k, v in _leaves(td).items():
        o = have.get(k)
        if o is None or o.shape[2:] != v.shape[1:] or o.dtype != v.dtype:
            raise ValueError(f"rollout: out has no entry {k!r} of shape {(b, steps, *v.shape[1:])} and dtype {v.dtype}")
