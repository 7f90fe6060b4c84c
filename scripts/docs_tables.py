#!/usr/bin/env python3
"""Regenerates the tables of docs/ that come from the code or from measured data, between
`<!-- NAME -->` markers: the gains tables of controller.md (from the controllers'
defaults), its ablation table and the claim tables of reproduction.md (from the presets
and tests/data/pass_rates.json, which `formation-env reproduce --rates` writes), and the
benchmark tables of baselines.md (from baselines/results/summary.json, which
`python -m baselines.benchmark` writes).
`tests/test_docs.py` fails when they are stale."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

from formation_env import default_gains
from formation_env._core import rule_table

ROOT = Path(__file__).resolve().parent.parent
CONTROLLERS = ["single", "shape", "collinear", "cooperative", "adaptive", "sensor_network"]
DOC = ROOT / "docs" / "controller.md"
REPRO = ROOT / "docs" / "reproduction.md"
README = ROOT / "README.md"
BASELINES = ROOT / "docs" / "baselines.md"
BENCH = ROOT / "baselines" / "results" / "summary.json"
#: The benchmark's rows in the docs' column order (the dissertation profile is the reference).
BENCH_ROWS = ("analytic (robust)", "PPO gains", "PPO residual", "PPO acceleration", "MAPPO gains")
CONDITIONS = {"held_out": "held-out", "more_robots": "1.5× robots", "hard": "hard split"}
sys.path.insert(0, str(ROOT))
from baselines.benchmark import row_of  # noqa: E402
from baselines.plan import FAMILIES  # noqa: E402
RATES = ROOT / "tests" / "data" / "pass_rates.json"
PROFILES = ("dissertation", "robust")


def gains(controller: str) -> str:
    rows = ["| name | symbol | default | kind | meaning |", "|---|---|---|---|---|"]
    for g in default_gains(controller):
        kind = "gain" if g["tunable"] else "param"
        rows.append(f"| `{g['name']}` | {g['symbol']} | {g['default']:g} | {kind} | {g['doc']} |")
    return "\n".join(rows)


def ablation() -> str:
    presets = json.loads(RATES.read_text(encoding="utf-8"))["presets"]
    rows = ["| rule | claims that fall without it | claims that rise without it |", "|---|---|---|"]
    for rule, _ in rule_table():
        falls: dict[str, int] = {}
        rises: dict[str, int] = {}
        for name, d in presets.items():
            robust, off = d["robust"]["claims"], d[f"robust-{rule}"]["claims"]
            for (_, a), (_, b) in zip(robust, off):
                if b < a:
                    falls[name] = falls.get(name, 0) + 1
                elif b > a:
                    rises[name] = rises.get(name, 0) + 1

        def cell(c: dict[str, int]) -> str:
            if not c:
                return "none"
            return f"{sum(c.values())} in {len(c)} experiment(s): " + ", ".join(f"`{n}` ({k})" for n, k in sorted(c.items()))

        rows.append(f"| `{rule}` | {cell(falls)} | {cell(rises)} |")
    return "\n".join(rows)


def claim_tables() -> tuple[str, str]:
    """The summary per profile and, per experiment, every claim with its pass rates."""
    import formation_env as fe
    from formation_env.reproduce import target_text
    presets = json.loads(RATES.read_text(encoding="utf-8"))["presets"]
    summary = {p: {"claims": 0, "holds": 0, "experiments": 0} for p in PROFILES}
    body = []
    for name, d in presets.items():
        sc = fe.load_scenario(name)
        claims = json.loads(sc.to_json())["expect"]
        k = d["dissertation"]["seeds"]
        seeds = f"seeds 0–{k - 1}" if k > 1 else "one run (fixed starts, no noise)"
        body += [f"### {name}", "", f"{sc.description}", "", f"`{sc.controller}`, {seeds}.", "",
                 "| claim | source | reported | dissertation | robust |", "|---|---|---|---:|---:|"]
        whys = []
        for i, (e, (unit, tol)) in enumerate(zip(claims, sc.claim_tolerances)):
            cells = []
            for p in PROFILES:
                n = d[p]["claims"][i][1]
                cells.append(f"{'✅' if n == k else ('❌' if n == 0 else '◐')} {n}/{k}")
                why = (e.get("departs") or {}).get(p)
                if why:
                    whys.append(f"- *{e['claim']}*, {p}: {why}")
            target = target_text({"reported": e["reported"], "compare": e["compare"], "tolerance": tol, "unit": unit})
            body.append(f"| {e['claim']} | {e['source']} | {target} | {cells[0]} | {cells[1]} |")
        for p in PROFILES:
            counts = [n for _, n in d[p]["claims"]]
            summary[p]["claims"] += len(counts)
            summary[p]["holds"] += sum(n == k for n in counts)
            summary[p]["experiments"] += all(n == k for n in counts)
        if whys:
            body += ["", "Why a profile departs:", "", *whys]
        body.append("")
    head = ["| profile | claims | hold on every seed | depart | experiments with every claim on every seed |", "|---|---:|---:|---:|---:|"]
    for p in PROFILES:
        s = summary[p]
        head.append(f"| {p} | {s['claims']} | {s['holds']} | {s['claims'] - s['holds']} | {s['experiments']} of {len(presets)} |")
    return "\n".join(head), "\n".join(body).rstrip()


def ci(v: list[float] | None, digits: int = 2) -> str:
    return "–" if v is None else f"{v[0]:.{digits}f} [{v[1]:.{digits}f}, {v[2]:.{digits}f}]"


def seeds_of(cond: dict, row: str) -> list[str]:
    """The policies of a benchmark row ("PPO gains s0", ...), references as themselves."""
    return sorted(n for n in cond if n != "rows" and row_of(n) == row)


def benchmark_tables() -> dict[str, str]:
    """From baselines/results/summary.json: held-out scores and success per family, the
    generalization scores, and the aggregates across families."""
    data = json.loads(BENCH.read_text(encoding="utf-8"))
    fams = {f: data["families"][f] for f in FAMILIES if f in data["families"]}
    head = "| family | " + " | ".join(BENCH_ROWS) + " |\n" + "|---" * (len(BENCH_ROWS) + 1) + "|"
    score, success = [head], ["| family | analytic (dissertation) | " + " | ".join(BENCH_ROWS) + " |",
                              "|---" * (len(BENCH_ROWS) + 2) + "|"]
    for fam, conds in fams.items():
        held = conds["held_out"]
        score.append(f"| `{fam}` | " + " | ".join(ci(held["rows"][r]["score"]) if r in held["rows"] else "" for r in
                                                  BENCH_ROWS) + " |")
        cells = [" / ".join(f"{held[n]['success'][0]:.2f}" for n in seeds_of(held, r)) for r in ("analytic (dissertation)", *BENCH_ROWS)]
        success.append(f"| `{fam}` | " + " | ".join(cells) + " |")
    gen = ["| family | row | " + " | ".join(CONDITIONS.values()) + " |", "|---|---|---|---|---|"]
    for fam, conds in fams.items():
        for r in BENCH_ROWS:
            if r not in conds["held_out"]["rows"]:
                continue
            gen.append(f"| `{fam}` | {r} | " + " | ".join(ci(conds[c]["rows"][r]["score"]) if c in conds and r in conds[c]["rows"]
                                                         else "–" for c in CONDITIONS) + " |")
    agg = data["aggregates"]["episodes"]
    rows = ["| row | families | " + " | ".join(f"IQM, {t}" for t in CONDITIONS.values()) + " | P(> dissertation), held-out |",
            "|---|---|---|---|---|---|"]
    for r in ("analytic (dissertation)", *BENCH_ROWS):
        if r in agg["held_out"]:
            poi = agg["held_out"][r].get("P(> dissertation)")
            rows.append(f"| {r} | {len(agg['held_out'][r]['families'])} | " +
                        " | ".join(ci(agg[c][r]["IQM"]) if r in agg.get(c, {}) else "–" for c in CONDITIONS) +
                        f" | {ci(poi) if poi else '–'} |")
    seeds = ["| row | families | score of each training seed | IQM over seeds | mean over seeds |", "|---|---|---|---|---|"]
    for r, v in data["aggregates"]["training_seeds"].items():
        per = "; ".join(f"{f}: " + ", ".join(f"{run[j]:.2f}" for run in v["runs"]) for j, f in enumerate(v["families"]))
        seeds.append(f"| {r} | {', '.join(v['families'])} | {per} | {ci(v['IQM'])} | {ci(v['mean'])} |")
    return {"bench:score": "\n".join(score), "bench:success": "\n".join(success), "bench:generalization": "\n".join(gen),
            "bench:aggregate": "\n".join(rows), "bench:seeds": "\n".join(seeds)}


def fill(text: str, tables: dict[str, str], doc: str) -> str:
    for name, table in tables.items():
        pattern = re.compile(rf"(<!-- {name} -->\n)(?:.*?\n)?(<!-- /{name} -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"{doc} lacks the <!-- {name} --> markers")
        text = pattern.sub(lambda m: m.group(1) + table + "\n" + m.group(2), text)
    return text


def render(text: str) -> str:
    return fill(text, {f"gains:{c}": gains(c) for c in CONTROLLERS} | {"ablation": ablation()}, DOC.name)


if __name__ == "__main__":
    summary, claims = claim_tables()
    docs = {DOC: render(DOC.read_text(encoding="utf-8")),
            REPRO: fill(REPRO.read_text(encoding="utf-8"), {"summary": summary, "claims": claims}, REPRO.name),
            README: fill(README.read_text(encoding="utf-8"), {"summary": summary}, README.name),
            BASELINES: fill(BASELINES.read_text(encoding="utf-8"), benchmark_tables(), BASELINES.name)}
    if "--check" in sys.argv:
        sys.exit(0 if all(new == path.read_text(encoding="utf-8") for path, new in docs.items()) else 1)
    for path, new in docs.items():
        path.write_text(new, encoding="utf-8")
