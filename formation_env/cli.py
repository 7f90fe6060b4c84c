"""The `formation-env` command: list presets, run the analytic controller on a scenario,
reproduce the dissertation's experiments into a report."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from formation_env import __version__
from formation_env._core import ScenarioError, default_gains
from formation_env.scenario import presets


def first_sentence(text: str, limit: int = 110) -> str:
    """The first sentence of a description, not cut inside parentheses or after an
    abbreviation ("Fig. 2.13"), shortened on a word boundary to `limit` characters."""
    depth, out = 0, []
    words = text.strip().split()
    for k, w in enumerate(words):
        out.append(w)
        depth += w.count("(") - w.count(")")
        nxt = words[k + 1] if k + 1 < len(words) else ""
        if depth <= 0 and w.endswith(".") and not w.rstrip(".").endswith(("Fig", "Figs", "Eq", "e.g", "i.e")) and nxt[:1].isupper():
            break
    sentence = " ".join(out).rstrip(".")
    if len(sentence) > limit:
        sentence = sentence[:limit].rsplit(" ", 1)[0].rstrip(",;:") + " …"
    return sentence


def cmd_list(_: argparse.Namespace) -> int:
    items = presets()
    width = max((len(p.name) for p in items), default=0)
    for p in items:
        print(f"{p.name:<{width}}  {first_sentence(p.description)}")
    return 0


def cmd_run(a: argparse.Namespace) -> int:
    from formation_env.runner import format_metrics, run_scenario

    r = run_scenario(a.scenario, seed=a.seed, duration=a.duration, overrides=a.set, check=True)
    import json

    from formation_env.reproduce import target_text

    sc = r.scenario
    print(f"{sc.name}: {r.steps} steps, {r.duration:g} s simulated, seed {r.seed}, controller {sc.controller}, {sc.profile} profile")
    print(format_metrics(r.metrics))
    reasons = [(c.get("departs") or {}).get(sc.profile) for c in json.loads(sc.to_json())["expect"]]
    for e, why in zip(r.expectations, reasons):
        mark = "PASS" if e["pass"] else ("DEPARTS" if why else "FAIL")
        measured = "n/a" if e["measured"] is None else f"{e['measured']:.4g}"
        target = f" (reported {target_text(e)})" if e.get("reported") is not None else ""
        print(f"  [{mark}] {e['claim']} — {e['measure']} = {measured}{target}")
        if not e["pass"] and why:
            print(f"           why: {why}")
    if a.json:
        print(f"metrics: {r.write_json(a.json)}")
    if a.plot:
        print(f"figure: {r.write_plot(a.plot)}")
    if a.video:
        from formation_env.video import record_video

        print(f"video: {record_video(a.scenario, a.video, seed=a.seed, duration=a.duration, overrides=a.set)}")
    failed = sum(not e["pass"] for e in r.expectations)
    if a.check and failed:
        print(f"{failed} of {len(r.expectations)} claims fail", file=sys.stderr)
        return 1
    return 0


def cmd_reproduce(a: argparse.Namespace) -> int:
    import json

    from formation_env.reproduce import rate_table, reproduce

    if a.rates:
        from formation_env.scenario import preset_names
        import fnmatch

        names = [n for n in preset_names() if fnmatch.fnmatch(n, a.only or "*")]
        table = rate_table(names, seeds=a.seeds or 20, progress=True)
        Path(a.rates).write_text(json.dumps(table, indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
        print(f"pass rates: {a.rates}")
        return 0
    report = reproduce(Path(a.out), only=a.only, quick=a.quick, seeds=a.seeds, ablation=False if a.no_ablation else None)
    print(f"report: {report}")
    return 0


def cmd_gains(a: argparse.Namespace) -> int:
    rows = default_gains(a.controller)
    print("| name | symbol | default | kind | meaning |\n|---|---|---|---|---|")
    for g in rows:
        kind = "gain" if g["tunable"] else "param"
        print(f"| `{g['name']}` | {g['symbol']} | {g['default']:g} | {kind} | {g['doc']} |")
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="formation-env", description=__doc__)
    p.add_argument("--version", action="version", version=f"formation-env {__version__}")
    sub = p.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the shipped presets").set_defaults(func=cmd_list)
    r = sub.add_parser("run", help="run the analytic controller on a preset or scenario file")
    r.add_argument("scenario", help="preset name (see `list`) or path to a .toml file")
    r.add_argument("--seed", type=int, default=None, help="seed (default: the scenario's)")
    r.add_argument("--duration", type=float, default=None, help="simulated seconds (default: the scenario's)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario field, e.g. gains.target_attraction=4 or options.profile=robust")
    r.add_argument("--json", type=Path, help="write the metrics JSON here")
    r.add_argument("--plot", type=Path, help="write the figure (PNG) here")
    r.add_argument("--video", type=Path, help="write an MP4/GIF of the run here")
    r.add_argument("--check", action="store_true", help="exit with status 1 when a claim of the scenario fails (for scripts)")
    r.set_defaults(func=cmd_run)
    rep = sub.add_parser("reproduce", help="run every preset under both profiles over seeds; write report.md with figures")
    rep.add_argument("--out", default="report", help="output directory (default: report)")
    rep.add_argument("--only", default=None, metavar="PATTERN", help="glob on preset names, e.g. 'ch3_*'")
    rep.add_argument("--quick", action="store_true", help="5 seeds and no ablation (default: 20 seeds, ablation)")
    rep.add_argument("--seeds", type=int, default=None, metavar="K",
                     help="seeds 0..K-1 for the presets whose runs depend on the seed (default 20; 5 with --quick)")
    rep.add_argument("--no-ablation", action="store_true", help="skip the runs with each robust rule off")
    rep.add_argument("--rates", type=Path, default=None, metavar="JSON",
                     help="only write the pass-rate table (per preset, profile and claim) to this file")
    rep.set_defaults(func=cmd_reproduce)
    g = sub.add_parser("gains", help="print a controller's gains table (markdown)")
    g.add_argument("controller", help="single | shape | collinear | cooperative | adaptive | sensor_network")
    g.set_defaults(func=cmd_gains)
    return p


def main(argv: list[str] | None = None) -> int:
    a = parser().parse_args(argv)
    try:
        return int(a.func(a))
    except BrokenPipeError:  # `formation-env list | head`: the reader has gone
        sys.stdout = open(os.devnull, "w")
        return 0
    except (ScenarioError, FileNotFoundError, ValueError) as e:
        print(f"formation-env: error: {e}", file=sys.stderr)
        return 2
    except ImportError as e:  # a missing extra: one line that names it
        print(f"formation-env: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
