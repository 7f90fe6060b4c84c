"""Train PPO or SAC with stable-baselines3 on a formation_env task family through the
batched SB3 VecEnv (``FormationSB3VecEnv``), in ``gains`` or ``residual`` mode.

    python -m baselines.train_sb3 --family cooperative --mode gains --algo ppo \
        --steps 2000000 --n-envs 16 --action-repeat 10 --seed 0 --out runs/ppo_coop

Writes ``model.zip`` (full SB3 model), ``policy.pt`` (policy only, what evaluation
loads), ``config.json``, ``progress.csv`` and TensorBoard events to ``--out``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3 import PPO, SAC
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import configure
from stable_baselines3.common.vec_env import VecEnv, VecMonitor, VecNormalize

import formation_env as fe
from formation_env._core import families
from baselines.action_repeat import VecActionRepeat
from baselines.run_config import prepare_out, write_config

ALGOS = {"ppo": PPO, "sac": SAC}


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--family", default="cooperative", choices=families(),
                   help="randomized task family (train split)")
    p.add_argument("--mode", default="gains", choices=["gains", "residual", "acceleration"],
                   help="action mode: tune the gains, correct the controller, or replace it (from scratch)")
    p.add_argument("--algo", default="ppo", choices=list(ALGOS))
    p.add_argument("--steps", type=int, default=1_000_000, help="simulator steps (all envs together)")
    p.add_argument("--n-envs", type=int, default=16)
    p.add_argument("--action-repeat", type=int, default=10, help="simulator steps per decision")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/sb3")
    p.add_argument("--robots", type=int, default=None, help="robots per episode (default: the family's)")
    p.add_argument("--residual-scale", type=float, default=None,
                   help="residual mode: |correction| ≤ this × max_accel (default: the env's)")
    p.add_argument("--gamma", type=float, default=0.99, help="discount per decision")
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--n-steps", type=int, default=128, help="PPO: decisions per env per rollout")
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--n-epochs", type=int, default=5, help="PPO: epochs per rollout")
    p.add_argument("--log-std-init", type=float, default=-1.0, help="initial log std of the Gaussian policy")
    p.add_argument("--net", type=int, nargs="+", default=[64, 64], help="hidden layer sizes")
    p.add_argument("--max-minutes", type=float, default=None, help="stop (and save) after this wall time")
    p.add_argument("--threads", type=int, default=1, help="torch threads (the machine is shared)")
    p.add_argument("--profile", default="dissertation", choices=["dissertation", "robust"],
                   help="the analytic controller the residual and gains modes build on")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (CI logs)")
    p.add_argument("--tensorboard", action=argparse.BooleanOptionalAction, default=True)
    return p.parse_args(argv)


def make_venv(args: argparse.Namespace) -> tuple[VecEnv, dict[str, Any]]:
    env_kwargs: dict[str, Any] = {"scenario": args.family, "action_mode": args.mode, "split": "train", "profile": args.profile}
    if args.robots is not None:
        env_kwargs["robots"] = args.robots
    if args.residual_scale is not None:
        env_kwargs["residual_scale"] = args.residual_scale
    native = fe.FormationSB3VecEnv(args.n_envs, **env_kwargs)
    native.seed(args.seed)
    # Monitor the native steps, so logged returns and lengths are the true episodes'.
    venv: VecEnv = VecActionRepeat(VecMonitor(native), args.action_repeat)
    # Rewards scaled by a running return std (training only; the policy never sees it).
    venv = VecNormalize(venv, norm_obs=False, norm_reward=True, gamma=args.gamma)
    return venv, env_kwargs


def build_model(args: argparse.Namespace, venv: VecEnv) -> BaseAlgorithm:
    policy_kwargs: dict[str, Any] = {"net_arch": list(args.net), "log_std_init": args.log_std_init}
    if args.algo == "ppo":
        return PPO("MlpPolicy", venv, learning_rate=args.lr, n_steps=args.n_steps, batch_size=args.batch_size,
                   n_epochs=args.n_epochs, gamma=args.gamma, gae_lambda=0.95, ent_coef=0.0, seed=args.seed,
                   policy_kwargs=policy_kwargs, device="cpu", verbose=0)
    if args.mode != "gains":
        raise SystemExit("--algo sac: for the continuous gains mode only (residual uses PPO)")
    return SAC("MlpPolicy", venv, learning_rate=args.lr, batch_size=args.batch_size, gamma=args.gamma,
               buffer_size=200_000, learning_starts=min(1000, args.steps // (2 * args.action_repeat)),
               train_freq=1, gradient_steps=1, seed=args.seed, device="cpu",
               policy_kwargs={"net_arch": list(args.net), "log_std_init": args.log_std_init}, verbose=0)


class WallClockBudget(BaseCallback):
    """Stops training once ``minutes`` of wall time have passed (checked every step)."""

    def __init__(self, minutes: float) -> None:
        super().__init__()
        self.deadline = time.perf_counter() + 60.0 * minutes

    def _on_step(self) -> bool:
        return time.perf_counter() < self.deadline


def check_reload(model: BaseAlgorithm, out: Path, obs: np.ndarray) -> float:
    """Reloads the saved model and policy; returns the largest action difference."""
    again = type(model).load(out / "model.zip", device="cpu")
    policy = type(model.policy).load(str(out / "policy.pt"), device="cpu")
    a0, _ = model.predict(obs, deterministic=True)
    a1, _ = again.predict(obs, deterministic=True)
    a2, _ = policy.predict(obs, deterministic=True)
    return float(max(np.abs(a0 - a1).max(), np.abs(a0 - a2).max()))


def main(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    torch.set_num_threads(args.threads)
    out = prepare_out(args.out)
    venv, env_kwargs = make_venv(args)
    model = build_model(args, venv)
    formats = ["stdout", "csv"] + (["tensorboard"] if args.tensorboard else [])
    model.set_logger(configure(str(out), formats))
    decisions = max(1, args.steps // args.action_repeat)
    t0 = time.perf_counter()
    budget = None if args.max_minutes is None else WallClockBudget(args.max_minutes)
    model.learn(total_timesteps=decisions, progress_bar=not args.no_progress, callback=budget)
    wall = time.perf_counter() - t0
    if args.algo == "sac":
        # SAC logs once per few episodes; the losses of the last updates still go to the logs.
        model.logger.dump(model.num_timesteps)
    model.save(out / "model.zip")
    model.policy.save(str(out / "policy.pt"))
    obs = venv.reset()
    diff = check_reload(model, out, obs)
    if diff != 0.0:
        raise SystemExit(f"reloaded model gives different actions (max |Δa| = {diff})")
    sim_steps = int(model.num_timesteps) * args.action_repeat
    cfg = write_config(
        out, trainer="sb3", algo=args.algo, env=env_kwargs, action_repeat=args.action_repeat, seed=args.seed,
        n_envs=args.n_envs, sim_steps=sim_steps, decisions=int(model.num_timesteps), wall_time_s=round(wall, 1),
        stopped_by_budget=bool(model.num_timesteps < decisions),
        args=vars(args), versions={"torch": torch.__version__, "formation_env": fe.__version__},
    )
    print(f"trained {args.algo} on {args.family}/{args.mode}: {sim_steps} simulator steps in {wall:.0f} s "
          f"({sim_steps / wall:.0f} steps/s); saved to {out}; reload check passed; {cfg.name} written")
    venv.close()
    return {"out": out, "wall_time_s": wall, "sim_steps": sim_steps}


if __name__ == "__main__":
    main()
