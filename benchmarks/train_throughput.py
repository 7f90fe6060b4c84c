"""End-to-end training throughput: simulator steps per second of the project's own
trainers (`baselines.train_sb3`, PPO through `FormationSB3VecEnv`; `baselines.train_torchrl`,
MAPPO through `FormationTorchRLEnv` and TorchRL's `Collector`) at a few batch sizes, and
the share of the wall time spent in the environment's step and reset calls.

    python benchmarks/train_throughput.py [--minutes 0.5] [--json OUT]

Needs the `train` extra. Every configuration runs in its own process for `--minutes` of
training (after setup), the simulator on rayon's threads (all cores); a configuration is
`trainer:family:mode:envs:action_repeat[:torch_threads]` (one torch thread by default).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from typing import Any

from passes import best_of

CONFIGS = [
    "sb3:cooperative:gains:16:10",
    "sb3:cooperative:gains:64:10",
    "sb3:cooperative:gains:256:10",
    "sb3:cooperative:gains:64:1",
    "torchrl:cooperative:gains:32:1",
    "torchrl:cooperative:gains:256:1",
    "torchrl:cooperative:gains:1024:1",
    "sb3:cooperative:gains:64:10:2",
    "torchrl:cooperative:gains:256:1:2",
]


def _timed(cls: Any, names: tuple[str, ...], clock: list[float]) -> None:
    """Adds the time spent in `cls.<name>` calls to `clock[0]`."""
    for name in names:
        inner = getattr(cls, name)

        def wrapper(self: Any, *a: Any, _inner: Any = inner, **k: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return _inner(self, *a, **k)
            finally:
                clock[0] += time.perf_counter() - t0

        setattr(cls, name, wrapper)


def run_one(config: str, minutes: float) -> dict[str, Any]:
    """Trains one configuration in this process; returns its rates and env share."""
    trainer, family, mode, envs, repeat, *threads = config.split(":")
    threads = threads[0] if threads else "1"
    clock = [0.0]
    with tempfile.TemporaryDirectory() as out:
        common = ["--family", family, "--mode", mode, "--n-envs", envs, "--max-minutes", str(minutes), "--out", out,
                  "--no-progress", "--no-tensorboard", "--seed", "0", "--threads", threads]
        if trainer == "sb3":
            from baselines import train_sb3
            from formation_env.envs.vector_env import FormationVectorEnv

            _timed(FormationVectorEnv, ("_step_native", "reset"), clock)
            res = train_sb3.main([*common, "--steps", str(10**9), "--action-repeat", repeat])
        else:
            from baselines import train_torchrl
            from formation_env.envs.torchrl_env import FormationTorchRLEnv

            _timed(FormationTorchRLEnv, ("_step", "_reset"), clock)
            # One batch = 32 steps of every world (at least the trainer's default 8192 frames).
            fpb = max(8192, 32 * int(envs))
            res = train_torchrl.main([*common, "--frames", str(10**9), "--frames-per-batch", str(fpb)])
    wall, steps = float(res["wall_time_s"]), int(res["sim_steps"])
    return {"config": config, "trainer": trainer, "envs": int(envs), "action_repeat": int(repeat), "torch_threads": int(threads),
            "sim_steps": steps,
            "wall_s": wall, "steps_per_s": steps / wall, "decisions_per_s": steps / int(repeat) / wall,
            "env_share": min(1.0, clock[0] / wall)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=0.5, help="training wall time per configuration")
    ap.add_argument("--configs", nargs="*", default=CONFIGS, metavar="CONFIG")
    ap.add_argument("--repeat", type=int, default=1, help="passes over all configurations, round-robin; each keeps its "
                    "fastest pass (on a shared machine other jobs only ever slow a pass down)")
    ap.add_argument("--json", help="also write the results here")
    ap.add_argument("--from-json", help="print the table of a run saved with --json (runs nothing)")
    ap.add_argument("--one", help=argparse.SUPPRESS)  # internal: run one configuration, print JSON
    args = ap.parse_args()
    if args.one:
        print(json.dumps(run_one(args.one, args.minutes)))
        return
    if args.from_json:
        with open(args.from_json) as f:
            saved = json.load(f)
        print_table(saved["minutes"], saved["results"], saved.get("repeat", 1))
        return
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def run(config: str) -> dict[str, Any]:
        cmd = [sys.executable, os.path.abspath(__file__), "--one", config, "--minutes", str(args.minutes)]
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=root)
        if proc.returncode != 0:
            raise SystemExit(f"{config} failed:\n{proc.stderr[-3000:]}")
        return json.loads(proc.stdout.strip().splitlines()[-1])

    best = best_of(args.configs, args.repeat, run, "steps_per_s")
    results = [best[c] for c in args.configs]
    print_table(args.minutes, results, args.repeat)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"minutes": args.minutes, "repeat": args.repeat, "results": results}, f, indent=1)


def print_table(minutes: float, results: list[dict[str, Any]], repeat: int = 1) -> None:
    """The markdown table of a run."""
    print(f"{os.cpu_count()} CPUs; {minutes:g} min of training per row, best of {repeat} pass{'es' if repeat > 1 else ''}")
    print()
    print("| trainer | worlds | action repeat | torch threads | simulator steps/s | decisions/s | time in the env |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    names = {"sb3": "SB3 PPO, `FormationSB3VecEnv`", "torchrl": "TorchRL MAPPO, `FormationTorchRLEnv` + `Collector`"}
    for r in results:
        print(f"| {names[r['trainer']]} | {r['envs']} | {r['action_repeat']} | {r['torch_threads']} | {r['steps_per_s']:,.0f} | "
              f"{r['decisions_per_s']:,.0f} | {100 * r['env_share']:.0f} % |")


if __name__ == "__main__":
    main()
