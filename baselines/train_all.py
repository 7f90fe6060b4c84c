"""Train every run of the benchmark plan (``baselines.plan``) that has no model yet,
``--jobs`` at a time, each on one torch thread, into ``--models``/<run name>.

    python -m baselines.train_all --jobs 2            # all missing runs
    python -m baselines.train_all --only cooperative  # one family's runs
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

from baselines.plan import FAMILIES, TOTAL_MINUTES, Run, runs


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--models", default="baselines/models", help="where each run's folder goes")
    p.add_argument("--jobs", type=int, default=2, help="runs at a time (one CPU core each)")
    p.add_argument("--only", nargs="*", choices=FAMILIES, default=None, help="only these families")
    p.add_argument("--logs", default="out/train_logs", help="each run's stdout and stderr")
    p.add_argument("--minutes", type=float, default=None, help="override every run's wall-time budget (smoke tests)")
    p.add_argument("--dry-run", action="store_true", help="list the runs and their commands")
    return p.parse_args(argv)


def pending(models: Path, only: list[str] | None) -> list[Run]:
    return [r for r in runs() if (only is None or r.family in only) and not (models / r.name / "config.json").is_file()]


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    models = Path(args.models)
    todo = pending(models, args.only)
    print(f"{len(todo)} of {len(runs())} runs to train ({TOTAL_MINUTES:.0f} min of runs in the whole plan), {args.jobs} at a time")
    live: list[tuple[Run, subprocess.Popen[bytes], float]] = []
    failed: list[str] = []
    queue = list(todo)
    while queue or live:
        while queue and len(live) < args.jobs:
            run = queue.pop(0)
            if args.minutes is not None:
                run = replace(run, minutes=args.minutes)
            cmd = [sys.executable, *run.command(str(models / run.name)), "--no-progress", "--no-tensorboard"]
            print(" ".join(cmd[1:]), flush=True)
            if args.dry_run:
                continue
            Path(args.logs).mkdir(parents=True, exist_ok=True)
            log = (Path(args.logs) / f"{run.name}.log").open("wb")
            with log:
                live.append((run, subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT), time.perf_counter()))
        for item in list(live):
            run, proc, t0 = item
            if proc.poll() is not None:
                live.remove(item)
                status = "done" if proc.returncode == 0 else f"FAILED (exit {proc.returncode}, see its log in --logs)"
                if proc.returncode != 0:
                    failed.append(run.name)
                print(f"{run.name}: {status} after {time.perf_counter() - t0:.0f} s", flush=True)
        time.sleep(1.0)
    if failed:
        print("failed: " + ", ".join(failed))
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
