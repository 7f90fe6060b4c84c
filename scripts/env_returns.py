#!/usr/bin/env python3
"""Typical returns of every registered environment family, so that a user knows what a
good return is. Writes docs/data/env_returns.json and prints the markdown tables of
docs/environments.md.

For each family id (formation_env/ShapeFormation-v0, ...) it runs 30 episodes of the
evaluation split, `env.reset(seed=s)` for s = 0..29, under five policies:

| key | environment | action |
|---|---|---|
| `analytic_dissertation` | `gym.make(id, action_mode="residual", split="eval", profile="dissertation")` | `formation_env.AVFPolicy(env.unwrapped)`: zeros, i.e. the analytic controller as printed |
| `analytic_robust` | the same with `profile="robust"` | zeros: the analytic controller with the engineered rules |
| `random_residual` | the same with `profile="dissertation"` | `env.action_space.sample()` (after `env.action_space.seed(s)`): the dissertation controller plus a uniform correction of up to `residual_scale` (0.5) · max_accel |
| `random_acceleration` | `gym.make(id, action_mode="acceleration", split="eval")` | `env.action_space.sample()` (after `env.action_space.seed(s)`): uniform accelerations, no controller |
| `zero_acceleration` | the same | all zeros: every robot keeps its start velocity (zero), i.e. stays put |

Per family and policy it records the mean episode return with a 95 % percentile
bootstrap interval (numpy `default_rng(0)`, 2000 resamples of the 30 episodes), the
success rate (`info["is_success"]` at the last step of the episode) and the mean episode
length in steps, plus every episode's return, success and length. Everything is
deterministic: the same numbers on every run, bit for bit on one machine.

    python scripts/env_returns.py            # measure (about a minute on 1 core), write the JSON, print the tables
    python scripts/env_returns.py --tables   # rewrite the tables of docs/environments.md from the JSON (no measuring)
    python scripts/env_returns.py --check    # fail if the tables of docs/environments.md differ from the JSON

The tables of docs/environments.md sit between `<!-- returns:FAMILY -->` and
`<!-- /returns:FAMILY -->` markers (and `<!-- env:FAMILY -->` for the facts table).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

import formation_env as fe
from formation_env._core import family_info
from formation_env.envs.registration import FAMILY_IDS

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "data" / "env_returns.json"
DOC = ROOT / "docs" / "environments.md"
SEEDS = list(range(30))
RESAMPLES = 2000
RNG_SEED = 0
MODES = ("acceleration", "residual", "gains")

#: key → (label in the tables, action_mode, profile, action)
POLICIES: dict[str, tuple[str, str, str, str]] = {
    "analytic_dissertation": ("analytic, dissertation profile", "residual", "dissertation", "avf"),
    "analytic_robust": ("analytic, robust profile", "residual", "robust", "avf"),
    "random_residual": ("random residual (on the dissertation controller)", "residual", "dissertation", "random"),
    "random_acceleration": ("random acceleration", "acceleration", "dissertation", "random"),
    "zero_acceleration": ("zero acceleration", "acceleration", "dissertation", "zero"),
}


def episode(env: gym.Env, kind: str, policy: fe.AVFPolicy, seed: int) -> tuple[float, bool, int]:
    obs, info = env.reset(seed=seed)
    env.action_space.seed(seed)
    zeros = np.zeros(env.action_space.shape or (), np.float32)
    total, steps = 0.0, 0
    while True:
        if kind == "avf":
            action = policy(obs)
        elif kind == "random":
            action = env.action_space.sample()
        else:
            action = zeros
        obs, reward, terminated, truncated, info = env.step(action)
        total += float(reward)
        steps += 1
        if terminated or truncated:
            return total, bool(info["is_success"]), steps


def bootstrap(x: np.ndarray) -> tuple[float, float]:
    rng = np.random.default_rng(RNG_SEED)
    means = x[rng.integers(0, len(x), size=(RESAMPLES, len(x)))].mean(axis=1)
    lo, hi = np.percentile(means, [2.5, 97.5])
    return float(lo), float(hi)


def measure_policy(env_id: str, key: str) -> dict[str, Any]:
    label, mode, profile, kind = POLICIES[key]
    env = gym.make(env_id, action_mode=mode, split="eval", profile=profile)
    policy = fe.AVFPolicy(env.unwrapped, profile=profile)
    runs = [episode(env, kind, policy, s) for s in SEEDS]
    env.close()
    returns = np.array([r[0] for r in runs])
    lo, hi = bootstrap(returns)
    return {
        "label": label,
        "action_mode": mode,
        "profile": profile,
        # The summary is rounded as the tables show it, so the tables are the JSON's numbers.
        "return_mean": round(float(returns.mean()), 1),
        "return_ci95": [round(lo, 1), round(hi, 1)],
        "success_rate": round(float(np.mean([r[1] for r in runs])), 2),
        "length_mean": round(float(np.mean([r[2] for r in runs])), 1),
        "returns": [r[0] for r in runs],
        "successes": [r[1] for r in runs],
        "lengths": [r[2] for r in runs],
    }


def facts(env_id: str, family: str) -> dict[str, Any]:
    controller, robots, dt, steps = family_info(family)
    shapes = {}
    for mode in MODES:
        env = gym.make(env_id, action_mode=mode)
        shapes[mode] = list(env.action_space.shape or ())
        obs_shape = list(env.observation_space.shape or ())
        assert env.spec is not None and env.spec.max_episode_steps == steps
        env.close()
    return {"id": env_id, "controller": controller, "robots": robots, "dt": dt, "time_limit_steps": steps,
            "obs_shape": obs_shape, "action_shapes": shapes}


def measure() -> dict[str, Any]:
    families: dict[str, Any] = {}
    for env_id, family in FAMILY_IDS.items():
        t = time.perf_counter()
        families[family] = {**facts(env_id, family), "policies": {key: measure_policy(env_id, key) for key in POLICIES}}
        print(f"{family}: {time.perf_counter() - t:.1f} s", file=sys.stderr)
    return {
        "about": "Typical returns of the formation_env task families: scripts/env_returns.py",
        "split": "eval",
        "seeds": SEEDS,
        "bootstrap": {"interval": 0.95, "resamples": RESAMPLES, "rng_seed": RNG_SEED, "method": "percentile"},
        "formation_env_version": getattr(fe, "__version__", None),
        "families": families,
    }


def shape(s: list[int]) -> str:
    return "(" + ", ".join(map(str, s)) + ("," if len(s) == 1 else "") + ")"


def env_table(f: dict[str, Any]) -> str:
    a = f["action_shapes"]
    rows = [
        "| | |",
        "|---|---|",
        f"| id | `{f['id']}` |",
        f"| controller | `{f['controller']}` |",
        f"| robots N (default) | {f['robots']} |",
        f"| dt | {f['dt']} s |",
        f"| time limit | {f['time_limit_steps']} steps ({f['time_limit_steps'] * f['dt']:.0f} s) |",
        f"| observation space | `Box(-1000, 1000, {shape(f['obs_shape'])}, float32)` |",
        f"| action space | `Box(-1, 1, {shape(a['acceleration'])}, float32)` in `\"acceleration\"` and `\"residual\"` mode, "
        f"`Box(-1, 1, {shape(a['gains'])}, float32)` in `\"gains\"` mode |",
    ]
    return "\n".join(rows)


def returns_table(f: dict[str, Any]) -> str:
    rows = ["| policy | action_mode | mean return [95 % CI] | success rate | mean length (steps) |", "|---|---|---:|---:|---:|"]
    for p in f["policies"].values():
        lo, hi = p["return_ci95"]
        rows.append(f"| {p['label']} | `{p['action_mode']}` | {p['return_mean']:.1f} [{lo:.1f}, {hi:.1f}] | "
                    f"{p['success_rate']:.2f} | {p['length_mean']:.1f} |")
    return "\n".join(rows)


def summary_table(data: dict[str, Any]) -> str:
    keys = list(POLICIES)
    rows = ["| family | " + " | ".join(POLICIES[k][0] for k in keys) + " |", "|---|" + "---:|" * len(keys)]
    for family, f in data["families"].items():
        rows.append(f"| `{family}` | " + " | ".join(f"{f['policies'][k]['return_mean']:.1f}" for k in keys) + " |")
    return "\n".join(rows)


def blocks(data: dict[str, Any]) -> dict[str, str]:
    out = {}
    for family, f in data["families"].items():
        out[f"env:{family}"] = env_table(f)
        out[f"returns:{family}"] = returns_table(f)
    return out


def rewrite(text: str, data: dict[str, Any]) -> str:
    for name, table in blocks(data).items():
        pattern = re.compile(rf"(<!-- {re.escape(name)} -->\n).*?(<!-- /{re.escape(name)} -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"{DOC.name}: no <!-- {name} --> ... <!-- /{name} --> markers")
        text = pattern.sub(lambda m: m.group(1) + table + "\n" + m.group(2), text)
    return text


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--tables", action="store_true", help="rewrite the tables of docs/environments.md from the JSON")
    g.add_argument("--check", action="store_true", help="fail if docs/environments.md's tables differ from the JSON")
    args = ap.parse_args()
    if args.tables or args.check:
        data = json.loads(OUT.read_text(encoding="utf-8"))
        text = DOC.read_text(encoding="utf-8")
        new = rewrite(text, data)
        if args.check:
            if new != text:
                raise SystemExit(f"{DOC} tables differ from {OUT}: run scripts/env_returns.py --tables")
            print("tables current")
        elif new != text:
            DOC.write_text(new, encoding="utf-8")
            print(f"rewrote {DOC}")
        return
    data = measure()
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"written {OUT.relative_to(ROOT)}\n", file=sys.stderr)
    print("Mean episode return, eval split, seeds 0..29:\n")
    print(summary_table(data))
    for family, f in data["families"].items():
        print(f"\n### {family}\n\n{env_table(f)}\n\n{returns_table(f)}")


if __name__ == "__main__":
    main()
