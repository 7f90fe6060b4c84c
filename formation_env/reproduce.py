"""`formation-env reproduce`: every preset run under both controller profiles over seeds,
each `[[expect]]` claim held against the dissertation's number by the tolerance rule,
and a markdown report with pass rates, departures, an ablation of the robust rules and
figures."""

from __future__ import annotations

import fnmatch
import json
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence, TypeVar

from formation_env._core import Scenario, Simulator, rule_table
from formation_env.runner import RunResult, run_scenario
from formation_env.scenario import load_scenario, preset_names

T = TypeVar("T")

PROFILES = ("dissertation", "robust")
#: Seeds of a full reproduction (presets whose runs depend on the seed) and of `--quick`.
SEEDS = 20
QUICK_SEEDS = 5

#: The tolerance rule, stated once for the report (`expect.rs` applies it).
TOLERANCE_RULE = (
    "A claim holds when its statistic is within max(floor, 10 % of |reported|) of the number the "
    "dissertation reports: the floor is 10 s for times, 2 m for distances, 0.1 m/s for speeds and "
    "0.05 rad for angles; counts (robots, groups, collisions, hand-overs, swaps) hold exactly. "
    "\"at most\" claims (\"by ~70 s\", \"→ 0\", \"no collision\") bound one side only."
)


@dataclass
class ClaimRate:
    """One claim over the seeds of one variant: the first seed's outcome and the tally."""

    outcome: dict
    measured: list[float | None]
    passed: list[bool]
    departs: str | None = None

    @property
    def rate(self) -> float:
        return sum(self.passed) / len(self.passed) if self.passed else 0.0

    @property
    def failing(self) -> list[int]:
        return [i for i, p in enumerate(self.passed) if not p]


@dataclass
class VariantResult:
    """One preset under one controller variant (a profile, possibly with a rule off)."""

    name: str
    variant: str
    seeds: list[int]
    claims: list[ClaimRate]

    @property
    def every(self) -> int:
        """Seeds that pass every claim."""
        return sum(all(c.passed[k] for c in self.claims) for k in range(len(self.seeds)))

    @property
    def rate(self) -> float:
        return self.every / len(self.seeds) if self.seeds else 0.0


@dataclass
class Experiment:
    name: str
    scenario: Scenario
    profiles: dict[str, VariantResult] = field(default_factory=dict)
    figures: dict[str, RunResult] = field(default_factory=dict)


def variant_overrides(variant: str) -> dict[str, object]:
    """`"robust"`, `"dissertation"`, or `"robust-<rule>"` (the robust profile with one rule off)."""
    if variant in PROFILES:
        return {"options.profile": variant}
    profile, _, rule = variant.partition("-")
    return {"options.profile": profile, f"options.rules.{rule}": False}


def seeds_of(sc: Scenario, k: int) -> list[int]:
    """Seeds 0..k-1 for a preset whose run depends on the seed, else its one run (seed 0)."""
    return list(range(k)) if sc.seed_dependent else [0]


def _parallel(fn: Callable[..., T], jobs: Sequence[tuple], desc: str, progress: bool) -> list[T]:
    """Runs `fn(*job)` on threads (the simulator releases the GIL), in order, with a bar."""
    bar: Any = None
    if progress:
        try:
            from tqdm import tqdm

            bar = tqdm(total=len(jobs), desc=desc, unit="run")
        except ImportError:  # pragma: no cover - tqdm is a dependency
            bar = None

    def one(job: tuple) -> T:
        out = fn(*job)
        if bar is not None:
            bar.update(1)
        return out

    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        results = list(pool.map(one, jobs))
    if bar is not None:
        bar.close()
    return results


def _departs(sc: Scenario, variant: str) -> list[str | None]:
    profile = variant.partition("-")[0]
    return [(e.get("departs") or {}).get(profile) for e in json.loads(sc.to_json())["expect"]]


def check_runs(names: Sequence[str], variants: Sequence[str], seeds: int, progress: bool = True) -> dict[tuple[str, str], VariantResult]:
    """Every preset of `names` under every variant over its seeds; claims only, no
    trajectories (each run stops once its claims are decided)."""
    scenarios = {(n, v): load_scenario(n, variant_overrides(v)) for n in names for v in variants}

    def one(name: str, variant: str, seed: int) -> list[dict]:
        sc = scenarios[(name, variant)]
        steps = int(round(sc.expectation_horizon / sc.dt))
        sim = Simulator(sc, seed=seed)
        return sim.run(steps=steps, record_every=max(steps, 1), check=True)["expectations"]

    jobs = [(n, v, s) for n in names for v in variants for s in seeds_of(scenarios[(n, v)], seeds)]
    outs = _parallel(one, jobs, f"{len(variants)} variant(s) x seeds", progress)
    grouped: dict[tuple[str, str], list[tuple[int, list[dict]]]] = {}
    for (n, v, s), out in zip(jobs, outs):
        grouped.setdefault((n, v), []).append((s, out))
    results = {}
    for (n, v), runs in grouped.items():
        reasons = _departs(scenarios[(n, v)], v)
        claims = [
            ClaimRate(runs[0][1][c], [r[c]["measured"] for _, r in runs], [r[c]["pass"] for _, r in runs], reasons[c])
            for c in range(len(runs[0][1]))
        ]
        results[(n, v)] = VariantResult(n, v, [s for s, _ in runs], claims)
    return results


# ---------------------------------------------------------------------------- report


def _fmt(x: float | None) -> str:
    return "—" if x is None else f"{x:.4g}"


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def target_text(o: dict) -> str:
    """The claim's target: the reported number with its tolerance, or the explicit bound."""
    unit = f" {o['unit']}" if o["unit"] else ""
    if o["reported"] is None:
        lo, hi = o["min"], o["max"]
        if lo is not None and hi is not None:
            return f"[{lo:g}, {hi:g}]{unit}"
        return (f"≥ {lo:g}" if lo is not None else f"≤ {hi:g}") + unit
    x, t = o["reported"], o["tolerance"]
    if o["compare"] == "about":
        return f"{x:g} ± {t:.3g}{unit}"
    word, sign = ("at most", "+") if o["compare"] == "at_most" else ("at least", "−")
    return f"{word} {x:g}{unit} ({sign}{t:.3g})"


def _measured(c: ClaimRate) -> str:
    """The measured value: the run's, or the median and range over seeds."""
    vals = sorted(v for v in c.measured if v is not None)
    undefined = len(c.measured) - len(vals)
    if len(c.measured) == 1:
        return _fmt(c.measured[0])
    if not vals:
        return "undefined"
    k = len(vals)
    mid = vals[k // 2] if k % 2 else 0.5 * (vals[k // 2 - 1] + vals[k // 2])
    out = f"{mid:.4g} [{vals[0]:.4g}, {vals[-1]:.4g}]"
    return out + (f", {undefined} undefined" if undefined else "")


def _rate(c: ClaimRate) -> str:
    n, k = sum(c.passed), len(c.passed)
    mark = "✅" if n == k else ("❌" if n == 0 else "◐")
    return f"{mark} {n}/{k}"


def status(c: ClaimRate) -> str:
    """`holds` (every seed), `departs` (some seed fails, with a stated reason) or `fails`."""
    if all(c.passed):
        return "holds"
    return "departs" if c.departs else "fails"


def _needed(c: ClaimRate) -> str:
    """The tolerance the failing seeds would need (largest), or — if undefined."""
    o = c.outcome
    if o["reported"] is None or all(c.passed):
        return ""
    gaps = [abs(m - o["reported"]) for m, p in zip(c.measured, c.passed) if not p and m is not None]
    undefined = sum(1 for m, p in zip(c.measured, c.passed) if not p and m is None)
    parts = [f"needs ±{max(gaps):.3g}" if gaps else ""] + ([f"{undefined} seed(s) never meet it"] if undefined else [])
    return "; ".join(p for p in parts if p)


def experiment_section(e: Experiment, ablation: Mapping[str, VariantResult] | None = None) -> str:
    sc = e.scenario
    heads = " | ".join(f"{p} measured | {p}" for p in e.profiles)
    lines = [
        f"## {sc.name}",
        "",
        sc.description.strip(),
        "",
        f"Controller `{sc.controller}`; "
        + ", ".join(f"{p}: **{r.every}/{len(r.seeds)}** seeds pass every claim" for p, r in e.profiles.items())
        + (f" (seeds {e.profiles[PROFILES[0]].seeds[0]}–{e.profiles[PROFILES[0]].seeds[-1]})." if len(next(iter(e.profiles.values())).seeds) > 1
           else " (one run: fixed starts, no noise)."),
        "",
        f"| claim (source) | reported ± tolerance | {heads} |",
        "|---|---|" + "---|---|" * len(e.profiles),
    ]
    first = next(iter(e.profiles.values()))
    for i, c in enumerate(first.claims):
        o = c.outcome
        row = f"| {_cell(o['claim'])} ({_cell(o['source'])}) | {target_text(o)} |"
        for r in e.profiles.values():
            ci = r.claims[i]
            row += f" {_measured(ci)} | {_rate(ci)} |"
        lines.append(row)
    lines.append("")
    lines.append("Statistic of each claim: " + "; ".join(f"({i + 1}) {c.outcome['measure']}" for i, c in enumerate(first.claims)) + ".")
    notes = [c.outcome for c in first.claims if c.outcome["note"]]
    if notes:
        lines.append("")
        lines.extend(f"- *{_cell(o['claim'])}*: {o['note']}" for o in notes)
    departures = []
    for p, r in e.profiles.items():
        for c in r.claims:
            if not all(c.passed):
                why = c.departs or "**no reason stated: an unexplained failure**"
                need = _needed(c)
                departures.append(f"- {p} **{status(c)}** on *{_cell(c.outcome['claim'])}* ({_rate(c)}{', ' + need if need else ''}): {why}")
    if departures:
        lines += ["", "Departures:", ""] + departures
    if ablation:
        robust = e.profiles.get("robust")
        drops = []
        for rule, r in ablation.items():
            if robust is None:
                continue
            worse = [(robust.claims[i], c) for i, c in enumerate(r.claims) if c.rate < robust.claims[i].rate]
            if worse:
                drops.append(f"`{rule}` off: " + "; ".join(f"*{_cell(a.outcome['claim'])}* {sum(a.passed)}→{sum(b.passed)}/{len(b.passed)}" for a, b in worse))
        if drops:
            lines += ["", "Robust rules this experiment needs (claims whose pass rate falls with only that rule off):", ""]
            lines += [f"- {d}" for d in drops]
    lines.append("")
    for p in e.figures:
        lines += [f"![{sc.name}, {p} profile, seed {e.figures[p].seed}]({sc.name}_{p}.png)", ""]
    return "\n".join(lines)


def summary_table(exps: Sequence[Experiment]) -> list[str]:
    lines = ["| profile | claims | hold on every seed | depart (reason stated) | fail (no reason) | experiments passing every claim on every seed |",
             "|---|---:|---:|---:|---:|---:|"]
    for p in PROFILES:
        rs = [e.profiles[p] for e in exps if p in e.profiles]
        if not rs:
            continue
        claims = [c for r in rs for c in r.claims]
        count = {s: sum(status(c) == s for c in claims) for s in ("holds", "departs", "fails")}
        whole = sum(r.every == len(r.seeds) for r in rs)
        lines.append(f"| {p} | {len(claims)} | {count['holds']} | {count['departs']} | {count['fails']} | {whole}/{len(rs)} |")
    lines += ["", "| experiment | " + " | ".join(f"{p}: seeds passing every claim" for p in PROFILES) + " |",
              "|---|" + "---:|" * len(PROFILES)]
    for e in exps:
        cells = [f"{e.profiles[p].every}/{len(e.profiles[p].seeds)}" if p in e.profiles else "—" for p in PROFILES]
        lines.append(f"| [{e.name}](#{e.name}) | " + " | ".join(cells) + " |")
    return lines + [""]


def ablation_table(exps: Sequence[Experiment], ablation: Mapping[tuple[str, str], VariantResult]) -> list[str]:
    rules = [r for r, _ in rule_table()]
    lines = [
        "## What each robust rule buys",
        "",
        "Each row runs the robust profile with that one rule off, on every experiment and seed: the",
        "claims whose pass rate falls without the rule (what it buys) and those whose rate rises (what",
        "it costs), as seeds passing with the robust profile → without the rule.",
        "",
        "| rule | claims that fall without it | claims that rise without it |",
        "|---|---|---|",
    ]
    for rule in rules:
        falls, rises = [], []
        for e in exps:
            robust = e.profiles.get("robust")
            r = ablation.get((e.name, f"robust-{rule}"))
            if robust is None or r is None:
                continue
            for a, b in zip(robust.claims, r.claims):
                cell = f"{e.name}: *{_cell(a.outcome['claim'])}* {sum(a.passed)}→{sum(b.passed)}/{len(b.passed)}"
                if b.rate < a.rate:
                    falls.append(cell)
                elif b.rate > a.rate:
                    rises.append(cell)
        lines.append(f"| `{rule}` | " + ("; ".join(falls) or "none") + " | " + ("; ".join(rises) or "none") + " |")
    return lines + [""]


def reproduce(out: Path, only: str | None = None, quick: bool = False, seeds: int | None = None,
              ablation: bool | None = None, figures: bool = True, progress: bool = True) -> Path:
    """Runs the presets matching `only` (a glob) under both profiles over `seeds` seeds
    (default 20, 5 with `quick`) and writes `out/report.md` with figures; `ablation`
    (default: on unless `quick`) adds the robust profile with each rule off."""
    names = [n for n in preset_names() if fnmatch.fnmatch(n, only or "*")]
    if not names:
        raise ValueError(f"--only {only!r}: no preset matches; presets: {', '.join(preset_names())}")
    k = seeds if seeds is not None else (QUICK_SEEDS if quick else SEEDS)
    if k < 1:
        raise ValueError(f"--seeds {k}: must be >= 1")
    ablation = (not quick) if ablation is None else ablation
    out.mkdir(parents=True, exist_ok=True)
    rates = check_runs(names, PROFILES, k, progress)
    abl: dict[tuple[str, str], VariantResult] = {}
    if ablation:
        abl = check_runs(names, [f"robust-{r}" for r, _ in rule_table()], k, progress)
    exps = [Experiment(n, load_scenario(n), {p: rates[(n, p)] for p in PROFILES}) for n in names]
    if figures:
        jobs = [(e, p) for e in exps for p in PROFILES]

        def draw(e: Experiment, p: str) -> RunResult:
            return run_scenario(e.name, seed=0, overrides=variant_overrides(p))

        runs = _parallel(draw, jobs, "figure runs", progress)
        for (e, p), r in zip(jobs, runs):
            e.figures[p] = r
        it: Iterable = [(e, p) for e in exps for p in PROFILES]
        if progress:
            from tqdm import tqdm

            it = tqdm(list(it), desc="figures", unit="figure")
        for e, p in it:  # matplotlib is not thread-safe: figures are drawn here
            e.figures[p].write_plot(out / f"{e.name}_{p}.png", title_extra=f"{p} profile")
            e.figures[p].write_json(out / f"{e.name}_{p}.json")
    head = [
        "# Reproduction of Dang (2017) with formation_env",
        "",
        "Every experiment of the dissertation runs under both controller profiles: `dissertation`, the laws",
        "as printed (the default), and `robust`, the same laws plus the engineered rules of the controller",
        f"docs. Presets whose runs depend on the seed (random starts, sensing noise) run seeds 0–{k - 1}; the",
        "others run once. Each claim is held against the number the dissertation reports:",
        "",
        f"> {TOLERANCE_RULE}",
        "",
        "A claim that needs more than its tolerance is not a pass: it **departs**, with the seeds that",
        "pass, the tolerance the failing seeds would need and the reason; a failure without a stated",
        "reason is marked as such.",
        "",
        "## Summary",
        "",
    ] + summary_table(exps)
    if ablation:
        head += ablation_table(exps, abl)
    body = [experiment_section(e, {r: abl[(e.name, f"robust-{r}")] for r, _ in rule_table() if (e.name, f"robust-{r}") in abl}) for e in exps]
    path = out / "report.md"
    path.write_text("\n".join(head) + "\n" + "\n".join(body), encoding="utf-8")
    return path


def ablation_variants() -> list[str]:
    """The robust profile with each rule off in turn."""
    return [f"robust-{r}" for r, _ in rule_table()]


def rate_table(names: Sequence[str] | None = None, seeds: int = SEEDS, progress: bool = False) -> dict[str, Any]:
    """Per preset, per profile and per ablation variant (`robust-<rule>`), the seeds run and
    how many pass each claim: what `tests/test_reproduction.py` holds the presets to, and
    the source of the ablation table of `docs/controller.md`."""
    names = list(names) if names is not None else preset_names()
    variants = [*PROFILES, *ablation_variants()]
    rates = check_runs(names, variants, seeds, progress)
    out: dict[str, Any] = {"seeds": seeds, "presets": {}}
    for n in names:
        out["presets"][n] = {
            v: {"seeds": len(rates[(n, v)].seeds), "claims": [[c.outcome["claim"], sum(c.passed)] for c in rates[(n, v)].claims]}
            for v in variants
        }
    return out
