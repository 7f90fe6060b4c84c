"""The learned-against-analytic benchmark: every model in ``--models`` and both analytic
profiles (plus the zero action, the score's zero point) on every family, paired on the
same held-out seeds, under three conditions:

- ``held_out``: the family's eval split (episodes never trained on);
- ``more_robots``: the eval split with 1.5× the training swarm (per-robot policies only:
  one policy for the swarm cannot act on another swarm size);
- ``hard``: the hard split (two more circles on the way, targets 1.3× faster, passages
  0.85× as wide).

    python -m baselines.benchmark --seeds 100 --out baselines/results

Writes ``benchmark.md`` (per family and condition: means with 95 % CIs and paired
differences against the dissertation profile; across families: normalized scores with
interquartile means and stratified-bootstrap CIs from ``rliable``), ``benchmark.png``
(the figure), ``learning_curves.png``, ``summary.json`` (the numbers the docs quote) and ``episodes/*.csv`` (one
row per policy and episode). Deterministic: a rerun writes the same files.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from baselines.episodes import METRICS
from baselines.eval_policies import AnalyticPolicy, EvalPolicy, ZeroPolicy, load_policy
from baselines.evaluate import column, evaluate, metric_tables, summarize
from baselines.plan import FAMILIES
from baselines.run_config import read_config
from baselines.stats import Interval, bootstrap_mean
from formation_env._core import family_info

CONDITIONS = ("held_out", "more_robots", "hard")
CONDITION_TEXT = {
    "held_out": "held-out seeds (eval split)",
    "more_robots": "1.5× the robots (eval split)",
    "hard": "hard split (more circles, faster targets, narrower gaps)",
}
DISSERTATION = "analytic (dissertation)"
ROBUST = "analytic (robust)"
ZERO = "zero action"
REFERENCES = (DISSERTATION, ROBUST, ZERO)
#: Resamples of rliable's stratified bootstrap (its default, 50,000, takes minutes here
#: through arch's per-resample loop; 5,000 moves the 95 % bounds by about 0.01).
RELIABLE_REPS = 5_000
#: The probability of improvement runs a Mann–Whitney test per family and resample: fewer.
IMPROVEMENT_REPS = 1_000


@dataclass(frozen=True)
class Model:
    """A committed training run: its folder, family, row ("PPO gains") and seed."""

    path: Path
    family: str
    row: str
    seed: int
    per_robot: bool

    @property
    def name(self) -> str:
        return f"{self.row} s{self.seed}"


def find_models(root: Path) -> list[Model]:
    """Every training run folder under ``root`` (sorted by name)."""
    out = []
    for d in sorted(p for p in root.iterdir() if (p / "config.json").is_file()):
        cfg = read_config(d)
        out.append(Model(d, cfg["env"]["scenario"], f"{cfg['algo'].upper()} {cfg['env']['action_mode']}", int(cfg["seed"]),
                         cfg["trainer"] == "torchrl"))
    return out


def more_robots(family: str) -> int:
    return math.ceil(1.5 * family_info(family)[1])


def job_policies(family: str, condition: str, models: Sequence[Model]) -> list[EvalPolicy]:
    """The analytic references first (the dissertation profile is the pairing base),
    then the family's models that can act under the condition."""
    robots = more_robots(family) if condition == "more_robots" else None
    opts: dict[str, Any] = {} if robots is None else {"robots": robots}
    policies: list[EvalPolicy] = [AnalyticPolicy(family, "residual", name=DISSERTATION, profile="dissertation", **opts),
                                  AnalyticPolicy(family, "residual", name=ROBUST, profile="robust", **opts),
                                  ZeroPolicy(family, name=ZERO, **opts)]
    for m in models:
        if m.family == family and (condition != "more_robots" or m.per_robot):
            policies.append(load_policy(m.path, m.name, robots))
    for p in policies:
        p.split = "hard" if condition == "hard" else "eval"
    names = [p.name for p in policies]
    if len(set(names)) != len(names):
        raise ValueError(f"{family}: two models have the same row and training seed: {sorted(n for n in names if names.count(n) > 1)}")
    return policies


def applies(family: str, condition: str) -> bool:
    return condition != "more_robots" or family_info(family)[1] > 1


def run_job(family: str, condition: str, models: Sequence[Model], seeds: Sequence[int]) -> list[dict[str, Any]]:
    import torch

    torch.set_num_threads(1)
    rows = evaluate(job_policies(family, condition, models), seeds)
    for r in rows:
        r["family"], r["condition"] = family, condition
    return rows


def write_episodes(rows: list[dict[str, Any]], path: Path) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = ["family", "condition", "policy", "seed", "fingerprint", "steps", *METRICS]
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        # repr() keeps every bit, so that a rerun can be compared exactly.
        w.writerows({k: repr(r[k]) if isinstance(r[k], float) else r[k] for k in keys} for r in rows)


def read_episodes(path: Path) -> list[dict[str, Any]]:
    with path.open() as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        for k in ("seed", "steps"):
            r[k] = int(r[k])
        for k in METRICS:
            r[k] = float(r[k])
    return rows


def policies_of(rows: list[dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(r["policy"] for r in rows))


def row_of(policy: str) -> str:
    """"PPO gains s1" → "PPO gains"; references are their own row."""
    head, _, tail = policy.rpartition(" s")
    return head if head and tail.isdigit() else policy


# ---------------------------------------------------------------- per family tables


def family_table(rows: list[dict[str, Any]]) -> str:
    return metric_tables(*summarize(rows, policies_of(rows)), len({r["seed"] for r in rows}))


# ---------------------------------------------------------------- normalized scores


def normalized(rows: list[dict[str, Any]]) -> dict[str, np.ndarray]:
    """Per policy: each episode's return as a score, 0 = the zero action's mean return
    on these episodes, 1 = the dissertation controller's."""
    lo, hi = column(rows, ZERO, "return").mean(), column(rows, DISSERTATION, "return").mean()
    if not hi - lo > 1e-9 * max(1.0, abs(lo)):
        where = f"{rows[0].get('family', '?')} / {rows[0].get('condition', '?')}"
        raise ValueError(f"{where}: the zero action's mean return {lo:g} is not below the dissertation profile's {hi:g}; "
                         "the normalized score is undefined")
    return {n: (column(rows, n, "return") - lo) / (hi - lo) for n in policies_of(rows)}


def aggregates(all_rows: dict[tuple[str, str], list[dict[str, Any]]]) -> dict[str, Any]:
    """rliable's IQM, median and mean of normalized scores with stratified-bootstrap
    95 % CIs: (a) per condition over held-out episodes (tasks = families; a learned row's
    score per episode is the mean over its training seeds), (b) over training seeds on the
    families trained with three seeds (one score per training run)."""
    from rliable import library as rly
    from rliable import metrics

    funcs = {"IQM": metrics.aggregate_iqm, "median": metrics.aggregate_median, "mean": metrics.aggregate_mean}
    out: dict[str, Any] = {"episodes": {}, "training_seeds": {}, "profiles": {}}
    for cond in CONDITIONS:
        per_row: dict[str, dict[str, np.ndarray]] = {}
        for (fam, c), rows in all_rows.items():
            if c != cond:
                continue
            scores = normalized(rows)
            grouped: dict[str, list[np.ndarray]] = {}
            for n, s in scores.items():
                grouped.setdefault(row_of(n), []).append(s)
            for r, ss in grouped.items():
                per_row.setdefault(r, {})[fam] = np.mean(ss, axis=0)
        table = {}
        for r, fams in per_row.items():
            shared = [f for f in FAMILIES if f in fams]
            matrix = np.stack([fams[f] for f in shared], axis=1)
            table[r] = {"families": shared, **estimate(rly, funcs, matrix)}
            if r != DISSERTATION:
                # Like for like: against the dissertation profile on this row's own families.
                base = np.stack([per_row[DISSERTATION][f] for f in shared], axis=1)
                table[r]["P(> dissertation)"] = improvement(rly, metrics, matrix, base)
        out["episodes"][cond] = table
        if cond == "held_out":
            out["profiles"] = profile_curves(rly, {r: np.stack([fams[f] for f in FAMILIES if f in fams], axis=1)
                                                   for r, fams in per_row.items()})
    runs: dict[str, dict[str, dict[int, float]]] = {}
    for (fam, c), rows in all_rows.items():
        if c != "held_out":
            continue
        for n, s in normalized(rows).items():
            r = row_of(n)
            if r != n:
                runs.setdefault(r, {}).setdefault(fam, {})[int(n.rpartition(" s")[2])] = float(s.mean())
    for r, fams in runs.items():
        three = {f: v for f, v in fams.items() if len(v) >= 3}
        if three:
            keys = {tuple(sorted(v)) for v in three.values()}
            if len(keys) != 1:
                raise ValueError(f"{r}: the families trained three times have different training seeds {sorted(keys)}")
            matrix = np.array([[three[f][k] for f in three] for k in keys.pop()], np.float64)
            out["training_seeds"][r] = {"families": list(three), "runs": matrix.tolist(), **estimate(rly, funcs, matrix)}
    return out


def estimate(rly: Any, funcs: dict[str, Any], matrix: np.ndarray) -> dict[str, list[float]]:
    """Point estimate and CI of each aggregate of a (runs × tasks) score matrix."""
    res: dict[str, list[float]] = {}
    for name, f in funcs.items():
        # arch's bootstrap draws from numpy's global generator: seeded for a reproducible table.
        np.random.seed(0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            point, interval = rly.get_interval_estimates({"x": matrix}, lambda s, f=f: np.array([f(s)]), reps=RELIABLE_REPS)
        res[name] = [float(point["x"][0]), float(interval["x"][0, 0]), float(interval["x"][1, 0])]
    return res


def improvement(rly: Any, metrics: Any, x: np.ndarray, y: np.ndarray) -> list[float]:
    """rliable's probability of improvement P(X > Y), averaged over the families, with its
    stratified-bootstrap CI."""
    np.random.seed(0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        point, interval = rly.get_interval_estimates({"x": [x, y]}, lambda a, b: np.array([metrics.probability_of_improvement(a, b)]),
                                                     reps=IMPROVEMENT_REPS)
    return [float(point["x"][0]), float(interval["x"][0, 0]), float(interval["x"][1, 0])]


TAUS = np.linspace(-0.5, 1.5, 41)


def profile_curves(rly: Any, matrices: dict[str, np.ndarray]) -> dict[str, Any]:
    """Performance profiles: the fraction of held-out episodes scoring above τ."""
    np.random.seed(0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prof, cis = rly.create_performance_profile(matrices, TAUS, reps=2000)
    return {"tau": TAUS.tolist(), **{r: {"p": prof[r].tolist(), "lo": cis[r][0].tolist(), "hi": cis[r][1].tolist()} for r in prof}}


# ---------------------------------------------------------------- report


def fmt3(v: list[float], digits: int = 2) -> str:
    return f"{v[0]:.{digits}f} [{v[1]:.{digits}f}, {v[2]:.{digits}f}]"


def report(all_rows: dict[tuple[str, str], list[dict[str, Any]]], agg: dict[str, Any], models: Sequence[Model], seeds: int) -> str:
    lines = [
        "# Learned against analytic: the benchmark",
        "",
        f"Written by `python -m baselines.benchmark --seeds {seeds}`. Every policy runs the same {seeds} episodes per family and "
        "condition (pairing checked by fingerprint). Mean [95 % percentile-bootstrap CI over episodes]. Time to target: over "
        "the policy's successful episodes; collisions: robot–robot and obstacle onsets; formation error (time mean) and "
        "control effort (∫Σ|u|² dt) up to the episode's end. Scores: return normalized per family and condition, "
        f"0 = `{ZERO}`, 1 = `{DISSERTATION}`.",
        "",
        "## Across families (rliable)",
        "",
        f"Interquartile mean (IQM), median and mean of the normalized score, stratified bootstrap ({RELIABLE_REPS:,} resamples) over "
        "episodes within families; a learned row's episode score is the mean over its training seeds. These intervals hold "
        "the trained models fixed (episode-to-episode spread only); the spread between training runs is in the next table. "
        "The median is rliable's median of the per-family means. P(> dissertation): rliable's probability of improvement "
        f"over the dissertation profile on the row's own families ({IMPROVEMENT_REPS:,} resamples; the chance that an episode of the row scores above one of "
        "the dissertation profile, averaged over families); 0.5 = no difference.",
        "",
    ]
    for cond in CONDITIONS:
        table = agg["episodes"].get(cond, {})
        if not table:
            continue
        lines += [f"### {CONDITION_TEXT[cond]}", "", "| row | families | IQM | median | mean | P(> dissertation) |",
                  "|---|---|---|---|---|---|"]
        for r, v in table.items():
            p = fmt3(v["P(> dissertation)"]) if "P(> dissertation)" in v else "–"
            lines.append(f"| {r} | {len(v['families'])} | {fmt3(v['IQM'])} | {fmt3(v['median'])} | {fmt3(v['mean'])} | {p} |")
        lines.append("")
    if agg["training_seeds"]:
        lines += ["### Over training seeds (held-out episodes)", "",
                  "One score per training run (its mean over the held-out episodes); IQM and mean over runs, stratified "
                  "bootstrap over runs within families.", "",
                  "| row | families | runs (score per seed) | IQM | mean |", "|---|---|---|---|---|"]
        for r, v in agg["training_seeds"].items():
            per = "; ".join(f"{f}: " + ", ".join(f"{x:.2f}" for x in col) for f, col in zip(v["families"], np.array(v["runs"]).T))
            lines.append(f"| {r} | {', '.join(v['families'])} | {per} | {fmt3(v['IQM'])} | {fmt3(v['mean'])} |")
        lines.append("")
    lines += ["## Per family", ""]
    for fam in FAMILIES:
        for cond in CONDITIONS:
            rows = all_rows.get((fam, cond))
            if not rows:
                continue
            extra = f", {more_robots(fam)} robots" if cond == "more_robots" else ""
            lines += [f"### {fam}: {CONDITION_TEXT[cond]}{extra}", "", family_table(rows), ""]
    lines += ["## Models", "", "| model | family | row | seed | simulator steps | wall time (s) |", "|---|---|---|---|---|---|"]
    for m in models:
        cfg = read_config(m.path)
        lines.append(f"| `{m.path.name}` | {m.family} | {m.row} | {m.seed} | {cfg['sim_steps']:,} | {cfg['wall_time_s']:.0f} |")
    return "\n".join(lines) + "\n"


def summary(all_rows: dict[tuple[str, str], list[dict[str, Any]]], agg: dict[str, Any]) -> dict[str, Any]:
    """The numbers the docs quote: per family and condition, each row's mean and paired
    difference against the dissertation profile of every metric, and the aggregates."""
    fams: dict[str, Any] = {}
    for (fam, cond), rows in all_rows.items():
        d: dict[str, Any] = {}
        scores = normalized(rows)
        means, diffs = summarize(rows, policies_of(rows))
        for n, row in means.items():
            d[n] = {k: interval_list(iv) for k, iv in row.items()}
            d[n]["score"] = interval_list(bootstrap_mean(scores[n]))
            if n in diffs:
                d[n]["vs_dissertation"] = {k: interval_list(iv) for k, iv in diffs[n].items()}
        # A learned row: each episode's score averaged over its training seeds.
        pooled: dict[str, list[np.ndarray]] = {}
        for n, sc in scores.items():
            pooled.setdefault(row_of(n), []).append(sc)
        d["rows"] = {r: {"score": interval_list(bootstrap_mean(np.mean(v, axis=0))), "seeds": len(v)} for r, v in pooled.items()}
        fams.setdefault(fam, {})[cond] = d
    return {"families": fams, "aggregates": {k: v for k, v in agg.items() if k != "profiles"}}


def interval_list(iv: Interval) -> list[float] | None:
    return None if iv.n == 0 else [round(iv.mean, 6), round(iv.lo, 6), round(iv.hi, 6), iv.n]


ROW_COLORS = {DISSERTATION: "k", ROBUST: "0.45", ZERO: "0.75", "PPO gains": "C0", "PPO residual": "C1",
              "PPO acceleration": "C3", "MAPPO gains": "C2"}


def collisions_per_row(all_rows: dict[tuple[str, str], list[dict[str, Any]]]) -> dict[str, float]:
    """Mean collision onsets per held-out episode of each row, over its families and seeds."""
    out: dict[str, list[float]] = {}
    for (_, cond), rows in all_rows.items():
        if cond == "held_out":
            for r in rows:
                out.setdefault(row_of(r["policy"]), []).append(r["collisions"])
    return {r: float(np.mean(v)) for r, v in out.items()}


def figure(agg: dict[str, Any], path: Path, seeds: int, collisions: dict[str, float] | None = None) -> None:
    """Left: the IQM score with its CI per row and condition; middle: collisions per
    held-out episode; right: the held-out performance profiles."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    if "held_out" not in agg["episodes"] or not agg["episodes"]["held_out"]:
        return
    fig, (ax, axc, axp) = plt.subplots(1, 3, figsize=(15, 5.2), gridspec_kw={"width_ratios": [1.15, 0.45, 1]})
    rows = [r for r in agg["episodes"]["held_out"] if r != ZERO]
    marks = {"held_out": "o", "more_robots": "^", "hard": "s"}
    for j, cond in enumerate(CONDITIONS):
        table = agg["episodes"].get(cond, {})
        for i, r in enumerate(rows):
            if r not in table:
                continue
            m, lo, hi = table[r]["IQM"]
            y = i + (j - 1) * 0.22
            ax.errorbar([m], [y], xerr=[[m - lo], [hi - m]], fmt=marks[cond], color=ROW_COLORS.get(r, "C4"), capsize=3,
                        label=CONDITION_TEXT[cond] if i == 0 else None, mfc="white" if cond != "held_out" else None)
    ax.axvline(1.0, color="k", lw=0.7, ls=":")
    hi = max(v["IQM"][2] for t in agg["episodes"].values() for v in t.values())
    ax.set_xlim(0.8, hi + 0.08)
    ax.set_yticks(range(len(rows)), [f"{r} ({len(agg['episodes']['held_out'][r]['families'])})" for r in rows])
    ax.invert_yaxis()
    ax.set_xlabel("IQM normalized return (0 = zero action, 1 = dissertation controller)")
    ax.set_title("Across families (number of families), 95 % stratified-bootstrap CI", fontsize=10)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, frameon=False)
    coll = collisions or {}
    axc.barh(range(len(rows)), [coll.get(r, 0.0) for r in rows], color=[ROW_COLORS.get(r, "C4") for r in rows])
    for i, r in enumerate(rows):
        axc.text(coll.get(r, 0.0), i, f" {coll.get(r, 0.0):.2f}", va="center", fontsize=7)
    axc.set_yticks(range(len(rows)), [])
    axc.set_ylim(ax.get_ylim())
    axc.set_xlabel("collision onsets per episode")
    axc.set_title("Collisions, held-out", fontsize=10)
    axc.set_xlim(0, max([*coll.values(), 0.1]) * 1.35)
    prof = agg["profiles"]
    tau = np.array(prof["tau"])
    for r in rows:
        if r in prof:
            c = ROW_COLORS.get(r, "C4")
            axp.plot(tau, prof[r]["p"], color=c, label=r)
            axp.fill_between(tau, prof[r]["lo"], prof[r]["hi"], color=c, alpha=0.15)
    axp.axvline(1.0, color="k", lw=0.7, ls=":")
    axp.set_xlabel("normalized return τ")
    axp.set_ylabel("fraction of held-out episodes with score > τ")
    axp.set_title("Performance profiles, held-out episodes", fontsize=10)
    axp.legend(fontsize=7)
    fig.suptitle("Learned policies against the dissertation controller, every task family", fontsize=12)
    fig.text(0.5, 0.01, f"{seeds} episodes per family and condition; rows pool a learned row's training seeds per episode",
             ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.03, 1, 0.95))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def learning_curves(models: Sequence[Model], path: Path) -> None:
    """Per family: each run's training return (mean of its last 100 episodes, as its
    trainer logged it) against simulator steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fams = [f for f in FAMILIES if any(m.family == f for m in models)]
    if not fams:
        return
    fig, axes = plt.subplots(2, 3, figsize=(13, 6.6), squeeze=False)
    for ax, fam in zip(axes.flat, fams):
        for m in (m for m in models if m.family == fam):
            cfg = read_config(m.path)
            with (m.path / "progress.csv").open() as f:
                log = list(csv.DictReader(f))
            if cfg["trainer"] == "sb3":
                pts = [(float(r["time/total_timesteps"]) * cfg["action_repeat"], float(r["rollout/ep_rew_mean"]))
                       for r in log if r.get("rollout/ep_rew_mean")]
            else:
                pts = [(float(r["frames"]), float(r["episode_reward_mean"])) for r in log
                       if r.get("episode_reward_mean") not in (None, "", "nan")]
            if pts:
                x, y = zip(*pts)
                ax.plot(x, y, color=ROW_COLORS.get(m.row, "C4"), lw=1.0, alpha=max(0.3, 0.9 - 0.25 * m.seed),
                        label=m.row if m.seed == 0 else None)
        ax.set_title(fam, fontsize=10)
        ax.set_xlabel("simulator steps", fontsize=8)
        ax.set_ylabel("training return", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.legend(fontsize=7)
    for ax in list(axes.flat)[len(fams):]:
        ax.set_visible(False)
    fig.suptitle("Learning curves: mean return of the last 100 training episodes (train split; lighter: seeds 1, 2)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.95))
    fig.savefig(path, dpi=100)
    plt.close(fig)


# ---------------------------------------------------------------- main


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--models", default="baselines/models", help="folder of training runs")
    p.add_argument("--families", nargs="*", choices=FAMILIES, default=list(FAMILIES))
    p.add_argument("--conditions", nargs="*", choices=CONDITIONS, default=list(CONDITIONS))
    p.add_argument("--seeds", type=int, default=100, help="episodes per family and condition (seeds 0..N-1)")
    p.add_argument("--jobs", type=int, default=2, help="processes (family × condition jobs in parallel)")
    p.add_argument("--out", default="baselines/results")
    p.add_argument("--from-episodes", action="store_true", help="rebuild the tables and figure from --out/episodes only")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> dict[str, Any]:
    args = parse_args(argv)
    out = Path(args.out)
    models = find_models(Path(args.models))
    jobs = [(f, c) for f in args.families for c in args.conditions if applies(f, c)]
    seeds = list(range(args.seeds))
    t0 = time.perf_counter()
    all_rows: dict[tuple[str, str], list[dict[str, Any]]] = {}
    if args.from_episodes:
        for f, c in jobs:
            all_rows[(f, c)] = read_episodes(out / "episodes" / f"{f}_{c}.csv")
    else:
        with ProcessPoolExecutor(max_workers=args.jobs) as pool:
            futures = {job: pool.submit(run_job, *job, models, seeds) for job in jobs}
            for job, fut in futures.items():
                all_rows[job] = fut.result()
                write_episodes(all_rows[job], out / "episodes" / f"{job[0]}_{job[1]}.csv")
                print(f"{job[0]} / {job[1]}: {len(policies_of(all_rows[job]))} policies × {len(seeds)} episodes, "
                      f"{time.perf_counter() - t0:.0f} s", flush=True)
        # Read back what was written, so that the tables are those of the committed files.
        all_rows = {job: read_episodes(out / "episodes" / f"{job[0]}_{job[1]}.csv") for job in jobs}
    agg = aggregates(all_rows)
    n_seeds = len({r["seed"] for rows in all_rows.values() for r in rows})
    text = report(all_rows, agg, models, n_seeds)
    (out / "benchmark.md").write_text(text)
    (out / "summary.json").write_text(json.dumps(summary(all_rows, agg), indent=1, sort_keys=True, allow_nan=False) + "\n")
    figure(agg, out / "benchmark.png", n_seeds, collisions_per_row(all_rows))
    learning_curves(models, out / "learning_curves.png")
    wall = time.perf_counter() - t0
    print(f"{len(jobs)} family × condition jobs, {len(models)} models, {n_seeds} seeds: {wall:.0f} s; written to {out}")
    return {"rows": all_rows, "aggregates": agg, "wall_time_s": wall}


if __name__ == "__main__":
    main()
