"""Train MAPPO (centralised critic) or IPPO with TorchRL on the multi-agent formation
task: one agent per robot, one actor shared by all robots, ``gains`` (per-robot gain
multipliers) or ``residual`` mode.

    python -m baselines.train_torchrl --family cooperative --mode gains --algo mappo \
        --frames 2000000 --n-envs 32 --seed 0 --out out/baselines/mappo_coop_gains

``--env native`` (default) steps B worlds in one native call (``FormationTorchRLEnv``,
same keys as TorchRL's PettingZoo wrapper); ``--env pettingzoo`` trains on
``PettingZooWrapper(FormationParallelEnv(...))``, one world. Writes ``actor.pt``,
``critic.pt``, ``config.json``, ``progress.csv`` and TensorBoard events to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import EnvBase, RewardScaling, RewardSum, TransformedEnv
from torchrl.objectives import ClipPPOLoss, ValueEstimators
from tqdm import tqdm

import formation_env as fe
from baselines.run_config import prepare_out, write_config
from baselines.torchrl_model import ACTION, GROUP, LOG_PROB, OBS, VALUE, act_deterministic, build_critic, actor_from_config, load_actor
from formation_env._core import families


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--family", default="cooperative", choices=families(), help="randomized task family (train split)")
    p.add_argument("--mode", default="gains", choices=["gains", "residual", "acceleration"])
    p.add_argument("--algo", default="mappo", choices=["mappo", "ippo"])
    p.add_argument("--env", default="native", choices=["native", "pettingzoo"])
    p.add_argument("--frames", type=int, default=1_000_000, help="simulator steps (all envs together)")
    p.add_argument("--n-envs", type=int, default=32, help="worlds per native batch (--env native)")
    p.add_argument("--frames-per-batch", type=int, default=8192)
    p.add_argument("--minibatch", type=int, default=1024)
    p.add_argument("--epochs", type=int, default=4)
    p.add_argument("--gamma", type=float, default=0.99)
    p.add_argument("--lmbda", type=float, default=0.95)
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--reward-scale", type=float, default=0.05, help="rewards × this for the critic (logged returns unscaled)")
    p.add_argument("--entropy", type=float, default=1e-4)
    p.add_argument("--init-scale", type=float, default=0.4, help="initial policy scale (before tanh)")
    p.add_argument("--cells", type=int, default=64)
    p.add_argument("--depth", type=int, default=2)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--robots", type=int, default=None)
    p.add_argument("--out", default="out/baselines/torchrl")
    p.add_argument("--max-minutes", type=float, default=None, help="stop (and save) after this wall time")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--profile", default="dissertation", choices=["dissertation", "robust"],
                   help="the analytic controller the residual and gains modes build on")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--tensorboard", action=argparse.BooleanOptionalAction, default=True)
    return p.parse_args(argv)


def make_env(args: argparse.Namespace, env_kwargs: dict[str, Any]) -> EnvBase:
    if args.env == "native":
        from formation_env.envs.torchrl_env import FormationTorchRLEnv

        base: EnvBase = FormationTorchRLEnv(args.n_envs, **env_kwargs)
    else:
        from torchrl.envs.libs.pettingzoo import PettingZooWrapper

        base = PettingZooWrapper(fe.FormationParallelEnv(**env_kwargs), use_mask=True, done_on_any=False)
    env = TransformedEnv(base, RewardSum(in_keys=[(GROUP, "reward")], out_keys=[(GROUP, "episode_reward")]))
    env.append_transform(RewardScaling(loc=0.0, scale=args.reward_scale, in_keys=[(GROUP, "reward")]))
    env.set_seed(args.seed)
    return env


def episode_rewards(td: TensorDictBase) -> np.ndarray:
    """Team-mean returns of the episodes that ended in this batch."""
    done = td.get(("next", "done")).squeeze(-1)
    ret = td.get(("next", GROUP, "episode_reward")).mean(-2).squeeze(-1)
    return ret[done].numpy()


def main(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    out = prepare_out(args.out)
    env_kwargs: dict[str, Any] = {"scenario": args.family, "action_mode": args.mode, "split": "train", "profile": args.profile}
    if args.robots is not None:
        env_kwargs["robots"] = args.robots
    env = make_env(args, env_kwargs)
    obs_spec = env.observation_spec[OBS]
    n_agents, obs_dim = obs_spec.shape[-2], obs_spec.shape[-1]
    act_dim = env.full_action_spec[ACTION].shape[-1]
    net = {"n_agents": int(n_agents), "obs_dim": int(obs_dim), "act_dim": int(act_dim), "cells": args.cells,
           "depth": args.depth, "init_scale": args.init_scale}
    actor = actor_from_config({"net": net})
    critic = build_critic(net["n_agents"], net["obs_dim"], args.cells, args.depth, centralised=args.algo == "mappo")
    frames_per_batch = min(args.frames_per_batch, args.frames)
    # return_same_td: each batch is used up before the next is collected, so the collector
    # need not clone it.
    collector = Collector(env, actor, frames_per_batch=frames_per_batch, total_frames=args.frames, device="cpu",
                          auto_register_policy_transforms=False, return_same_td=True)
    # Advantages normalized per robot (the agent dimension kept apart).
    loss = ClipPPOLoss(actor, critic, clip_epsilon=0.2, entropy_coeff=args.entropy, normalize_advantage=True,
                       normalize_advantage_exclude_dims=(-2,))
    loss.set_keys(reward=(GROUP, "reward"), action=ACTION, sample_log_prob=LOG_PROB, value=VALUE,
                  done=(GROUP, "done"), terminated=(GROUP, "terminated"))
    loss.make_value_estimator(ValueEstimators.GAE, gamma=args.gamma, lmbda=args.lmbda)
    optim = torch.optim.Adam(loss.parameters(), args.lr)
    env_batch = max(1, int(np.prod(env.batch_size)))
    buffer = ReplayBuffer(storage=LazyTensorStorage(frames_per_batch // env_batch * env_batch),
                          sampler=SamplerWithoutReplacement(), batch_size=min(args.minibatch, frames_per_batch))
    writer = None
    if args.tensorboard:
        from torch.utils.tensorboard import SummaryWriter

        writer = SummaryWriter(str(out))
    log_path = out / "progress.csv"
    fields = ["iteration", "frames", "wall_s", "episodes", "episode_reward_mean", "loss_objective", "loss_critic", "loss_entropy"]
    bar = tqdm(total=args.frames, disable=args.no_progress, unit="step")
    t0 = time.perf_counter()
    frames = 0
    recent: list[float] = []
    with log_path.open("w", newline="") as f:
        log = csv.DictWriter(f, fieldnames=fields)
        log.writeheader()
        for it, td in enumerate(collector):
            n = td.numel()
            frames += n
            with torch.no_grad():
                loss.value_estimator(td, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
            buffer.extend(td.reshape(-1))
            sums = {"loss_objective": 0.0, "loss_critic": 0.0, "loss_entropy": 0.0}
            updates = 0
            for _ in range(args.epochs):
                for _ in range(max(1, n // buffer.batch_size)):
                    vals = loss(buffer.sample())
                    total = vals["loss_objective"] + vals["loss_critic"] + vals["loss_entropy"]
                    optim.zero_grad()
                    total.backward()
                    torch.nn.utils.clip_grad_norm_(loss.parameters(), 1.0)
                    optim.step()
                    for k in sums:
                        sums[k] += float(vals[k].detach())
                    updates += 1
            collector.update_policy_weights_()
            ended = episode_rewards(td)
            recent = (recent + ended.tolist())[-100:]
            row = {"iteration": it, "frames": frames, "wall_s": round(time.perf_counter() - t0, 1), "episodes": len(ended),
                   "episode_reward_mean": float(np.mean(recent)) if recent else math.nan,
                   **{k: v / updates for k, v in sums.items()}}
            log.writerow(row)
            f.flush()
            if writer is not None:
                for k, v in row.items():
                    if k not in ("iteration", "frames"):
                        writer.add_scalar(f"train/{k}", v, frames)
            bar.update(n)
            bar.set_postfix(reward=f"{row['episode_reward_mean']:.1f}", critic=f"{row['loss_critic']:.3f}")
            if args.max_minutes is not None and time.perf_counter() - t0 > 60.0 * args.max_minutes:
                break
    wall = time.perf_counter() - t0
    bar.close()
    collector.shutdown()
    if writer is not None:
        writer.close()
    torch.save(actor.state_dict(), out / "actor.pt")
    torch.save(critic.state_dict(), out / "critic.pt")
    cfg = write_config(out, trainer="torchrl", algo=args.algo, env=env_kwargs, action_repeat=1, seed=args.seed, net=net,
                       backend=args.env, sim_steps=frames, wall_time_s=round(wall, 1), stopped_by_budget=frames < args.frames,
                       args=vars(args), versions={"torch": torch.__version__, "formation_env": fe.__version__})
    # The saved actor must act exactly as the trained one.
    rows = np.random.default_rng(args.seed).normal(size=(net["n_agents"], net["obs_dim"])).astype(np.float32)
    again = load_actor(out, {"net": net})
    if not np.array_equal(act_deterministic(actor, rows), act_deterministic(again, rows)):
        raise SystemExit("reloaded actor gives different actions")
    print(f"trained {args.algo} on {args.family}/{args.mode} ({args.env}): {frames} simulator steps in {wall:.0f} s "
          f"({frames / wall:.0f} steps/s); saved to {out}; reload check passed; {cfg.name} written")
    env.close()
    return {"out": out, "wall_time_s": wall, "sim_steps": frames}


if __name__ == "__main__":
    main()
