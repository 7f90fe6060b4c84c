#!/usr/bin/env python3
"""Regenerates the tables of docs/ that come from the code or from measured data, between
`<!-- NAME -->` markers: the gains tables of controller.md (from the controllers'
defaults), its ablation table and the claim tables of reproduction.md (from the presets
and tests/data/pass_rates.json, which `formation-env reproduce --rates` writes).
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
            README: fill(README.read_text(encoding="utf-8"), {"summary": summary}, README.name)}
    if "--check" in sys.argv:
        sys.exit(0 if all(new == path.read_text(encoding="utf-8") for path, new in docs.items()) else 1)
    for path, new in docs.items():
        path.write_text(new, encoding="utf-8")
