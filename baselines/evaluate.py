"""Paired evaluation: the analytic controller and each learned policy on the same
held-out seeds (eval split: identical initial conditions, obstacle courses and target
paths, checked by fingerprint), with 95% percentile-bootstrap intervals and paired
differences learned − analytic.

    python -m baselines.evaluate --family cooperative --seeds 100 \
        --models baselines/models/ppo_cooperative_gains_s0 --out out/eval_coop

Writes ``results.md`` (the tables), ``episodes.csv`` (one row per policy and seed),
``results.png`` (the plot) and prints the tables.
"""

from __future__ import annotations

import argparse
import csv
import time
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from baselines.episodes import METRICS, run_episode
from baselines.eval_policies import AnalyticPolicy, EvalPolicy, load_policy
from baselines.stats import Interval, bootstrap_mean, paired_difference
from formation_env._core import families


class PairingError(RuntimeError):
    """Two policies were given different episodes for the same seed."""


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--family", default="cooperative", choices=families())
    p.add_argument("--models", nargs="*", default=[], help="training run folders (config.json + policy)")
    p.add_argument("--seeds", type=int, default=100, help="held-out episodes")
    p.add_argument("--first-seed", type=int, default=0)
    p.add_argument("--robots", type=int, default=None)
    p.add_argument("--analytic-mode", default="residual", choices=["acceleration", "residual", "gains"],
                   help="action mode the analytic policy acts through (residual/gains: exactly the dissertation controller)")
    p.add_argument("--profile", default=None, choices=["dissertation", "robust"],
                   help="the analytic controller's profile (default: the one the models were trained with; dissertation without models)")
    p.add_argument("--out", default="out/eval")
    p.add_argument("--no-plot", action="store_true")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (CI logs)")
    return p.parse_args(argv)


def evaluate(policies: Sequence[EvalPolicy], seeds: Sequence[int], progress: bool = False) -> list[dict[str, Any]]:
    """Every policy on every seed; raises ``PairingError`` unless each seed gave every
    policy the same initial conditions. ``progress`` shows a bar over the seeds."""
    from tqdm import tqdm

    envs = [p.make_env() for p in policies]
    rows: list[dict[str, Any]] = []
    for seed in tqdm(seeds, desc=f"{len(policies)} policies", unit="seed", disable=not progress):
        batch = [run_episode(p, e, seed) for p, e in zip(policies, envs)]
        prints = {r["fingerprint"] for r in batch}
        if len(prints) != 1:
            raise PairingError(f"seed {seed}: policies saw different episodes: " +
                               ", ".join(f"{r['policy']}={r['fingerprint'][:12]}" for r in batch))
        rows.extend(batch)
    for e in envs:
        e.close()
    return rows


def column(rows: list[dict[str, Any]], policy: str, key: str) -> np.ndarray:
    return np.array([r[key] for r in rows if r["policy"] == policy], np.float64)


def summarize(rows: list[dict[str, Any]], names: Sequence[str]) -> tuple[dict[str, dict[str, Interval]], dict[str, dict[str, Interval]]]:
    """Per policy and metric: the mean with its interval; per learned policy: the
    paired difference to the first (analytic) policy."""
    base = names[0]
    means = {n: {k: bootstrap_mean(column(rows, n, k)) for k in METRICS} for n in names}
    diffs = {n: {k: paired_difference(column(rows, n, k), column(rows, base, k)) for k in METRICS} for n in names[1:]}
    return means, diffs


def metric_tables(means: dict[str, dict[str, Interval]], diffs: dict[str, dict[str, Interval]], n_seeds: int) -> str:
    """The means table and, below it, the paired differences against the first policy
    (with n where a difference covers fewer than all ``n_seeds`` episodes)."""
    heads = [t for t, _ in METRICS.values()]
    lines = ["| policy | " + " | ".join(heads) + " |", "|---" * (len(heads) + 1) + "|"]
    for name, row in means.items():
        lines.append(f"| {name} | " + " | ".join(row[k].fmt(d) for k, (_, d) in METRICS.items()) + " |")
    if diffs:
        base = next(iter(means))
        lines += ["", f"Paired differences, policy − {base}, same episodes (time to target, clearance and "
                  "formation error: over the n episodes where both are defined, when fewer than all):", "",
                  "| policy | " + " | ".join(heads) + " |", "|---" * (len(heads) + 1) + "|"]
        for name, row in diffs.items():
            cells = [row[k].fmt(d) + (f" (n={row[k].n})" if 0 < row[k].n < n_seeds else "") for k, (_, d) in METRICS.items()]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def markdown(means: dict[str, dict[str, Interval]], diffs: dict[str, dict[str, Interval]], n_seeds: int, family: str,
             profile: str = "dissertation") -> str:
    head = (f"Family `{family}`, analytic controller: the `{profile}` profile, {n_seeds} held-out seeds (eval split), mean [95% percentile-bootstrap CI, 10,000 resamples]. "
            "Time to target: over the policy's successful episodes only; collisions: robot–robot and obstacle onsets; "
            "formation error (time mean) and control effort (∫Σ|u|² dt) up to the episode's end, which is the target where reached.")
    return head + "\n\n" + metric_tables(means, diffs, n_seeds) + "\n"


def plot(means: dict[str, dict[str, Interval]], diffs: dict[str, dict[str, Interval]], path: Path,
         title: str = "", n_seeds: int = 0) -> list[str]:
    """One column per metric: means with 95 % CIs (top), paired differences against the
    analytic controller (bottom). A metric equal for every policy in every episode (no
    collisions, say) gets no panel; the caption names it instead. Returns the metrics drawn."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(means)
    flat = [k for k in METRICS if all(means[n][k].lo == means[n][k].hi == means[names[0]][k].mean for n in names)]
    shown = [k for k in METRICS if k not in flat]
    rows = 2 if diffs else 1
    fig, axes = plt.subplots(rows, len(shown), figsize=(3.0 * len(shown), 2.9 * rows + 0.9), squeeze=False)
    for j, key in enumerate(shown):
        label = METRICS[key][0]
        ax = axes[0, j]
        for i, n in enumerate(names):
            iv = means[n][key]
            ax.errorbar([i], [iv.mean], yerr=[[iv.mean - iv.lo], [iv.hi - iv.mean]], fmt="o", capsize=4)
        ax.set_xticks(range(len(names)), [n.split(" (")[0] for n in names], rotation=20, fontsize=7)
        ax.set_title(label, fontsize=9)
        if diffs:
            ax = axes[1, j]
            for i, n in enumerate(diffs):
                iv = diffs[n][key]
                ax.errorbar([i], [iv.mean], yerr=[[iv.mean - iv.lo], [iv.hi - iv.mean]], fmt="s", capsize=4, color="C3")
            ax.axhline(0.0, color="k", lw=0.8)
            ax.set_xticks(range(len(diffs)), [n.split(" (")[0] for n in diffs], rotation=20, fontsize=7)
            ax.set_title(f"{label}: learned − analytic", fontsize=8)
    note = f"mean and 95 % percentile-bootstrap CI over n = {n_seeds} held-out seeds" + ("; bottom: paired differences on the same seeds" if diffs else "")
    if flat:
        note += "; the same for every policy and episode, not drawn: " + ", ".join(f"{METRICS[k][0]} = {means[names[0]][k].mean:g}" for k in flat)
    fig.suptitle(title, fontsize=11)
    fig.text(0.5, 0.005, note, ha="center", va="bottom", fontsize=8)
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return shown


def write_csv(rows: list[dict[str, Any]], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    learned = [load_policy(m) for m in args.models]
    robots = {p.env_kwargs.get("robots", args.robots) for p in learned} or {args.robots}
    if len(robots) != 1:
        raise SystemExit(f"the models were trained with different robot counts {sorted(map(str, robots))}")
    for p in learned:
        if p.env_kwargs["scenario"] != args.family:
            raise SystemExit(f"{p.name}: trained on {p.env_kwargs['scenario']!r}, not --family {args.family!r}")
    # The episode depends on the family, seed and robot count only (checked by fingerprint).
    options: dict[str, Any] = {} if robots == {None} else {"robots": robots.pop()}
    trained = {p.env_kwargs.get("profile", "dissertation") for p in learned}
    if len(trained) > 1:
        raise SystemExit(f"the models were trained over different controller profiles {sorted(trained)}")
    profile = args.profile or (trained.pop() if trained else "dissertation")
    for p in learned:
        if p.env_kwargs.get("profile", "dissertation") != profile:
            raise SystemExit(f"{p.name}: trained over the {p.env_kwargs.get('profile', 'dissertation')!r} controller, not --profile {profile!r}")
    policies: list[EvalPolicy] = [AnalyticPolicy(args.family, args.analytic_mode, profile=profile, **options), *learned]
    names = [p.name for p in policies]
    if len(set(names)) != len(names):
        raise SystemExit(f"policy names must differ: {names}")
    seeds = list(range(args.first_seed, args.first_seed + args.seeds))
    t0 = time.perf_counter()
    rows = evaluate(policies, seeds, progress=not args.no_progress)
    wall = time.perf_counter() - t0
    means, diffs = summarize(rows, names)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table = markdown(means, diffs, len(seeds), args.family, profile)
    (out / "results.md").write_text(table)
    write_csv(rows, out / "episodes.csv")
    if not args.no_plot:
        plot(means, diffs, out / "results.png", title=f"Learned against analytic: family {args.family}, analytic controller = {profile} profile", n_seeds=len(seeds))
    print(table)
    print(f"{len(policies)} policies × {len(seeds)} seeds in {wall:.0f} s; pairing verified; written to {out}")
    return {"rows": rows, "means": means, "diffs": diffs, "table": table, "wall_time_s": wall}


if __name__ == "__main__":
    main()
