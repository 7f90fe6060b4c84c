"""Side-by-side speed of formation_env, MPE2 and VMAS: env-steps/s and agent-steps/s.

Installs nothing. Run it in an environment that has formation_env and, for the
comparison rows, `mpe2` and `vmas` (`bash benchmarks/make_compare_venv.sh` builds one
next to the project's .venv):

    benchmarks/.venv-compare/bin/python benchmarks/compare.py [--seconds 5] [--repeat 3] [--json OUT]

Every row runs in its own process (no shared thread pools, caches or imports), steps
for `--seconds` after a warm-up and counts env-steps (one world advanced by one step)
and agent-steps (env-steps × agents). Actions are drawn before timing, from a pool
cycled through, for every simulator alike; episodes that end are reset inside the timed
loop, as in training. All rows have 9 agents; ours run the ShapeFormation-v0 family
(9 robots, 0–3 circular obstacles, a moving target), with random accelerations and
again with the analytic AVF controller acting (residual mode, zero residual: the
controller's u is computed in Rust inside the same native step call). Two more rows
run one preset (`FLOOR_PRESET`) with its formation controller and again with controller
"none": the difference is what the controller's per-step update (nodes, roles, errors,
which the observations and rewards read) costs.

The trainers' doors are measured against our native batch of the same size: the SB3
`VecEnv`, TorchRL's `step_and_maybe_reset` (what its collectors call), `rollout` and
`Collector` (16 steps per call, default settings; `rollout` again with torch's
allocator on transparent huge pages, `THP_MEM_ALLOC_ENABLE=1`, against the row
without), and the PettingZoo parallel env against one `gym.make` env.

Two groups run only when named (`--rows trajectories`, `--rows large_worlds`). Where
TorchRL's trajectories lose their time: `rollout(..., out=)` the previous trajectory,
`Collector(return_same_td=True)`, both with the memory reused; `step_and_maybe_reset`,
`rollout` and `Collector` after `formation_env.keep_freed_memory()` (against the row
without); a row that only allocates and writes fresh memory the size of one rollout's
trajectory; and two references, the native batch copying each step into a reused
trajectory of TorchRL's (B, T) layout, and into a reused (T, B) buffer copied into the
trajectory every 16 steps, against the native batch. Large worlds: one world of N
robots (the cooperative family, AVF acting) on 1 and on 2 threads (`RAYON_NUM_THREADS`),
each against its 1-thread row.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from passes import best_of

N_AGENTS = 9
POOL = 64  # pre-drawn actions cycled through
# 9 robots, 3 obstacles, sensing noise, the shape controller: run again with controller
# "none" it shows what a step costs without the formation controller's update.
FLOOR_PRESET = "ch3_noise_obstacles"


def _timed(step: Callable[[int], int], seconds: float, warmup: float) -> tuple[float, int]:
    """Calls `step(k)` (returning env-steps done) for `seconds` after `warmup`."""
    k = 0
    t_end = time.perf_counter() + warmup
    while time.perf_counter() < t_end:
        step(k)
        k += 1
    done = 0
    t0 = time.perf_counter()
    t_end = t0 + seconds
    while True:
        done += step(k)
        k += 1
        now = time.perf_counter()
        if now >= t_end:
            return now - t0, done


def _parallel_stepper(env: Any, pool: list[dict[str, Any]]) -> Callable[[int], int]:
    """Steps a PettingZoo parallel env through the action pool, resetting when no agent is left."""

    def step(k: int) -> int:
        env.step(pool[k % POOL])
        if not env.agents:
            env.reset()
        return 1

    return step


# -- rows: each returns (step function, envs per call, agents per env) --------------------


def _ours_gym(avf: bool) -> tuple[Callable[[int], int], int, int]:
    import gymnasium as gym

    import formation_env  # noqa: F401  (registers the ids)

    env = gym.make("formation_env/ShapeFormation-v0", action_mode="residual" if avf else "acceleration")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    shape = env.action_space.shape
    pool = [np.zeros(shape, np.float32) if avf else rng.uniform(-1, 1, shape).astype(np.float32) for _ in range(POOL)]

    def step(k: int) -> int:
        _, _, terminated, truncated, _ = env.step(pool[k % POOL])
        if terminated or truncated:
            env.reset()
        return 1

    return step, 1, N_AGENTS


def _ours_parallel(avf: bool) -> tuple[Callable[[int], int], int, int]:
    from formation_env.envs import parallel_env

    env = parallel_env(scenario="shape", action_mode="residual" if avf else "acceleration")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    names = list(env.possible_agents)
    shape = env.action_space(names[0]).shape
    pool = [
        {a: (np.zeros(shape, np.float32) if avf else rng.uniform(-1, 1, shape).astype(np.float32)) for a in names}
        for _ in range(POOL)
    ]

    return _parallel_stepper(env, pool), 1, N_AGENTS


def _ours_vector(n_envs: int, avf: bool, controller: str | None = None) -> tuple[Callable[[int], int], int, int]:
    """The ShapeFormation-v0 family, or with `controller` the FLOOR_PRESET scenario run by it."""
    import gymnasium as gym

    import formation_env  # noqa: F401

    mode = "residual" if avf else "acceleration"
    if controller is None:
        envs = gym.make_vec("formation_env/ShapeFormation-v0", n_envs, action_mode=mode)
    else:
        from formation_env.envs import FormationVectorEnv

        envs = FormationVectorEnv(n_envs, FLOOR_PRESET, mode, overrides={"controller": controller})
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    shape = envs.action_space.shape
    pool = [np.zeros(shape, np.float32) if avf else rng.uniform(-1, 1, shape).astype(np.float32) for _ in range(8)]

    def step(k: int) -> int:
        envs.step(pool[k % 8])  # autoreset (SAME_STEP) inside the native call
        return n_envs

    return step, n_envs, N_AGENTS


def _ours_sb3(n_envs: int) -> tuple[Callable[[int], int], int, int]:
    from formation_env.envs.sb3_vec_env import FormationSB3VecEnv

    env = FormationSB3VecEnv(n_envs, "shape", "acceleration")
    env.seed(0)
    env.reset()
    rng = np.random.default_rng(0)
    pool = [rng.uniform(-1, 1, (n_envs, *env.action_space.shape)).astype(np.float32) for _ in range(8)]

    def step(k: int) -> int:
        env.step_async(pool[k % 8])
        env.step_wait()  # SB3 resets finished envs inside the step
        return n_envs

    return step, n_envs, N_AGENTS


T_CHUNK = 16  # steps per rollout / collector batch

# The environment each row of a suffix runs under. A `_heap` row calls
# formation_env.keep_freed_memory() before it builds its env instead.
ROW_ENV = {"_thp": {"THP_MEM_ALLOC_ENABLE": "1"}}


def _ours_torchrl(n_envs: int, how: str) -> tuple[Callable[[int], int], int, int]:
    import torch

    torch.set_num_threads(1)  # the env's own threads do the work; torch only moves tensors
    from formation_env.envs.torchrl_env import GROUP, FormationTorchRLEnv

    env = FormationTorchRLEnv(n_envs, "shape", "acceleration")
    env.set_seed(0)
    g = torch.Generator().manual_seed(0)
    pool = [torch.rand((n_envs, N_AGENTS, 2), generator=g) * 2 - 1 for _ in range(8)]
    calls = [0]

    def policy(td: Any) -> Any:  # actions drawn before timing, as for every row
        calls[0] += 1
        return td.set((GROUP, "action"), pool[calls[0] % 8])

    if how == "step":
        state = {"td": env.reset()}

        def step(k: int) -> int:
            _, state["td"] = env.step_and_maybe_reset(policy(state["td"]))
            return n_envs

    elif how in ("rollout", "rollout_out"):
        state = {"td": env.reset(), "out": None}

        def step(k: int) -> int:
            # rollout_out: each chunk written into the previous chunk's trajectory (out=).
            out = env.rollout(T_CHUNK, policy, break_when_any_done=False, auto_reset=False, tensordict=state["td"], out=state["out"])
            if how == "rollout_out":
                state["out"] = out
            state["td"] = env.step_mdp(out[..., -1])  # the next chunk goes on from the last step
            return n_envs * T_CHUNK

    elif how == "fresh":
        # No stepping: only allocating and writing fresh memory the size of a rollout's
        # trajectory, what every rollout without out= pays (page faults) on top of its steps.
        template = env.rollout(T_CHUNK, policy, break_when_any_done=False)

        def step(k: int) -> int:
            template.apply(lambda x: torch.empty_like(x).zero_())
            return n_envs * T_CHUNK

    else:
        from torchrl.collectors import Collector

        # collector_same: the collector hands out its own buffer (return_same_td=True).
        batches = iter(Collector(env, policy, frames_per_batch=n_envs * T_CHUNK, total_frames=-1, return_same_td=how == "collector_same"))

        def step(k: int) -> int:
            next(batches)
            return n_envs * T_CHUNK

    return step, n_envs, N_AGENTS


def _ours_trajectory(n_envs: int, time_major: bool = False) -> tuple[Callable[[int], int], int, int]:
    """The native batch writing what `rollout(T_CHUNK, out=)` writes: after each step every
    leaf of a reused trajectory laid out as TorchRL's (B, T, ...) gets that step's slice,
    copied from the step's output buffers (the observations twice, as the root and as
    "next"). A reference for what writing a rollout's bytes costs, with none of TorchRL's
    per-step work; the trajectory comes from torch's allocator, as TorchRL's does. `time_major`:
    each step's slices go to a reused (T, B, ...) buffer instead, in one contiguous block
    each, and every T_CHUNK steps the buffer is copied into the (B, T, ...) trajectory."""
    import torch

    torch.set_num_threads(1)
    from formation_env.envs import FormationVectorEnv
    from formation_env.envs.torchrl_env import FormationTorchRLEnv

    layout = FormationTorchRLEnv(n_envs, "shape", "acceleration").rollout(T_CHUNK, break_when_any_done=False)
    leaves = [(k[-1] == "observation", tuple(v.shape), v.dtype) for k, v in layout.items(include_nested=True, leaves_only=True)]
    del layout
    envs = FormationVectorEnv(n_envs, "shape", "acceleration", copy=False)
    envs.reset(seed=0)
    rng = np.random.default_rng(0)
    pool = [rng.uniform(-1, 1, envs.action_space.shape).astype(np.float32) for _ in range(8)]
    obs_rows = (N_AGENTS, envs.single_observation_space.shape[0] // N_AGENTS)
    trajectory = [torch.zeros(shape, dtype=dtype) for _, shape, dtype in leaves]
    # What each leaf is copied from: the step's observations, else a per-step row of its shape.
    others = [None if is_obs else torch.zeros((n_envs, *shape[2:]), dtype=dtype).numpy() for is_obs, shape, dtype in leaves]
    # Where each step's slice goes: the trajectory's column t, or row t of a (T, B) buffer.
    steps = [torch.zeros((T_CHUNK, shape[0], *shape[2:]), dtype=dtype) for _, shape, dtype in leaves] if time_major else trajectory
    slots = [[(x[t] if time_major else x[:, t]).numpy() for t in range(T_CHUNK)] for x in steps]

    def step(k: int) -> int:
        t = k % T_CHUNK
        obs = envs.step(pool[k % 8])[0].reshape(n_envs, *obs_rows)
        for slot, src in zip(slots, others):
            slot[t][...] = obs if src is None else src
        if time_major and t == T_CHUNK - 1:
            for out, buf in zip(trajectory, steps):
                out.copy_(buf.transpose(0, 1))
        return n_envs

    return step, n_envs, N_AGENTS


def _ours_world(robots: int) -> tuple[Callable[[int], int], int, int]:
    """One world of `robots` robots (threads from RAYON_NUM_THREADS, set per row)."""
    from formation_env.envs import FormationVectorEnv

    env = FormationVectorEnv(1, "cooperative", "residual", robots=robots, copy=False)
    env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)

    def step(k: int) -> int:
        env.step(zero)
        return 1

    return step, 1, robots


def _mpe2_spread() -> tuple[Callable[[int], int], int, int]:
    from mpe2 import simple_spread_v3

    # max_cycles 500 (default 25): fewer resets, in MPE2's favour.
    env = simple_spread_v3.parallel_env(N=N_AGENTS, continuous_actions=True, max_cycles=500)
    env.reset(seed=0)
    names = list(env.possible_agents)
    spaces = {a: env.action_space(a) for a in names}
    for s in spaces.values():
        s.seed(0)
    pool = [{a: spaces[a].sample() for a in names} for _ in range(POOL)]

    return _parallel_stepper(env, pool), 1, N_AGENTS


def _vmas(scenario: str, n_envs: int) -> tuple[Callable[[int], int], int, int]:
    import torch
    import vmas

    env = vmas.make_env(
        scenario=scenario, num_envs=n_envs, device="cpu", continuous_actions=True, seed=0, n_agents=N_AGENTS
    )
    env.reset()
    assert len(env.agents) == N_AGENTS, f"{scenario}: {len(env.agents)} agents"
    g = torch.Generator().manual_seed(0)
    pool = [
        [torch.rand((n_envs, env.get_agent_action_size(a)), generator=g) * 2 - 1 for a in env.agents] for _ in range(8)
    ]

    def step(k: int) -> int:
        _, _, dones, _ = env.step(pool[k % 8])
        if bool(dones.any()):
            for i in torch.nonzero(dones).flatten().tolist():
                env.reset_at(i)
        return n_envs

    return step, n_envs, N_AGENTS


ROWS: dict[str, tuple[str, Callable[[], tuple[Callable[[int], int], int, int]]]] = {
    "mpe2_spread": ("MPE2 simple_spread_v3 parallel", _mpe2_spread),
    **{
        f"vmas_{s}_{b}": (f"VMAS {s} (CPU) × {b}", (lambda s=s, b=b: _vmas(s, b)))
        for s in ("navigation", "simple_spread")
        for b in (1, 1024, 4096)
    },
    "ours_gym": ("ours gym.make, random accelerations", lambda: _ours_gym(False)),
    "ours_gym_avf": ("ours gym.make, AVF controller acting", lambda: _ours_gym(True)),
    "ours_parallel": ("ours PettingZoo parallel, random", lambda: _ours_parallel(False)),
    "ours_parallel_avf": ("ours PettingZoo parallel, AVF acting", lambda: _ours_parallel(True)),
    **{
        f"ours_vector_{b}{'_avf' if avf else ''}": (
            f"ours VectorEnv × {b}, {'AVF acting' if avf else 'random'}",
            (lambda b=b, avf=avf: _ours_vector(b, avf)),
        )
        for b in (8, 1024, 4096)
        for avf in (False, True)
    },
    **{f"ours_sb3_{b}": (f"ours FormationSB3VecEnv × {b}, random", (lambda b=b: _ours_sb3(b))) for b in (1024, 4096)},
    **{
        f"ours_torchrl_{how}_{b}": (f"ours FormationTorchRLEnv × {b}, {label}{'' if how == 'fresh' else ', random'}", (lambda b=b, how=how: _ours_torchrl(b, how)))
        for how, label in (
            ("step", "step_and_maybe_reset"),
            ("rollout", f"rollout({T_CHUNK})"),
            ("rollout_out", f"rollout({T_CHUNK}, out=last trajectory)"),
            ("collector", f"Collector ({T_CHUNK} steps a batch)"),
            ("collector_same", f"Collector ({T_CHUNK} steps a batch, return_same_td=True)"),
            ("fresh", f"no steps, a fresh rollout({T_CHUNK}) trajectory's memory allocated and written"),
        )
        for b in (1024, 4096)
    },
    # torch's allocator with transparent huge pages (ROW_ENV), and glibc's malloc keeping
    # what is freed (`keep_freed_memory`, called in the row's process).
    **{
        f"ours_torchrl_rollout_{b}_thp": (
            f"ours FormationTorchRLEnv × {b}, rollout({T_CHUNK}), random, THP_MEM_ALLOC_ENABLE=1",
            (lambda b=b: _ours_torchrl(b, "rollout")),
        )
        for b in (1024, 4096)
    },
    **{
        f"ours_torchrl_{how}_{b}_heap": (
            f"ours FormationTorchRLEnv × {b}, {label}, random, keep_freed_memory()",
            (lambda b=b, how=how: _ours_torchrl(b, how)),
        )
        for how, label in (("step", "step_and_maybe_reset"), ("rollout", f"rollout({T_CHUNK})"), ("collector", f"Collector ({T_CHUNK} steps a batch)"))
        for b in (1024, 4096)
    },
    **{
        f"ours_vector_{b}_trajectory": (
            f"ours VectorEnv × {b}, random, each step copied into a reused rollout({T_CHUNK}) trajectory",
            (lambda b=b: _ours_trajectory(b)),
        )
        for b in (1024, 4096)
    },
    **{
        f"ours_vector_{b}_trajectory_time_major": (
            f"ours VectorEnv × {b}, random, each step copied into a reused ({T_CHUNK}, {b}) buffer, then into the trajectory",
            (lambda b=b: _ours_trajectory(b, time_major=True)),
        )
        for b in (1024, 4096)
    },
    **{
        f"ours_world_{n}_t{t}": (f"ours one world of {n:,} robots (cooperative, AVF acting), {t} thread{'s' if t > 1 else ''}", (lambda n=n: _ours_world(n)))
        for n in (10_000, 100_000)
        for t in (1, 2)
    },
    # What the formation controller's update costs a step: one preset, with and without it.
    "ours_vector_4096_preset": (f"ours VectorEnv × 4096, {FLOOR_PRESET}, random", lambda: _ours_vector(4096, False, "shape")),
    "ours_vector_4096_preset_none": (
        f"ours VectorEnv × 4096, {FLOOR_PRESET} without a controller, random",
        lambda: _ours_vector(4096, False, "none"),
    ),
}

# Each of our rows against the comparison row the issue names.
BASELINE = {
    "ours_gym": "mpe2_spread",
    "ours_gym_avf": "mpe2_spread",
    "ours_vector_1024": "vmas_navigation_1024",
    "ours_vector_1024_avf": "vmas_navigation_1024",
    "ours_vector_4096": "vmas_navigation_4096",
    "ours_vector_4096_avf": "vmas_navigation_4096",
    "ours_vector_4096_preset": "vmas_navigation_4096",
    "ours_vector_4096_preset_none": "vmas_navigation_4096",
    "ours_parallel": "ours_gym",
    "ours_parallel_avf": "ours_gym_avf",
    **{f"ours_sb3_{b}": f"ours_vector_{b}" for b in (1024, 4096)},
    **{f"ours_torchrl_{how}_{b}": f"ours_vector_{b}" for how in ("step", "rollout", "rollout_out", "collector", "collector_same", "fresh") for b in (1024, 4096)},
    **{f"ours_torchrl_rollout_{b}_thp": f"ours_torchrl_rollout_{b}" for b in (1024, 4096)},
    **{f"ours_torchrl_{how}_{b}_heap": f"ours_torchrl_{how}_{b}" for how in ("step", "rollout", "collector") for b in (1024, 4096)},
    **{f"ours_vector_{b}_trajectory{m}": f"ours_vector_{b}" for b in (1024, 4096) for m in ("", "_time_major")},
    **{f"ours_world_{n}_t2": f"ours_world_{n}_t1" for n in (10_000, 100_000)},
}

# Rows run only when named, by group: where TorchRL's trajectories lose their time, and
# one large world by thread count. The trajectories group also reruns the default run's
# native, step, rollout and Collector rows, to compare within its own run.
TRAJECTORY_ONLY = [
    *(f"ours_vector_{b}_trajectory{m}" for b in (1024, 4096) for m in ("", "_time_major")),
    *(f"ours_torchrl_{how}_{b}" for how in ("rollout_out", "collector_same", "fresh") for b in (1024, 4096)),
    *(f"ours_torchrl_{how}_{b}_heap" for how in ("step", "rollout", "collector") for b in (1024, 4096)),
]
GROUPS = {
    "trajectories": [
        *(f"ours_vector_{b}" for b in (1024, 4096)),
        *(f"ours_torchrl_{how}_{b}" for how in ("step", "rollout", "collector") for b in (1024, 4096)),
        *TRAJECTORY_ONLY,
    ],
    "large_worlds": [f"ours_world_{n}_t{t}" for n in (10_000, 100_000) for t in (1, 2)],
}
# The default run: every row but those only a group names.
DEFAULT_ROWS = [r for r in ROWS if r not in {*TRAJECTORY_ONLY, *GROUPS["large_worlds"]}]


def run_row(name: str, seconds: float) -> dict[str, Any]:
    """One row in this process; an import error of another simulator is a skip."""
    settings = {k: os.environ[k] for k in ("RAYON_NUM_THREADS", "THP_MEM_ALLOC_ENABLE", "GLIBC_TUNABLES") if k in os.environ}
    if name.endswith("_heap"):
        from formation_env import keep_freed_memory

        settings["keep_freed_memory"] = str(keep_freed_memory())
    try:
        step, _, agents = ROWS[name][1]()
    except ImportError as e:
        return {"row": name, "skipped": f"not installed: {e.name or e}"}
    elapsed, env_steps = _timed(step, seconds, warmup=min(1.0, seconds / 3))
    rate = env_steps / elapsed
    return {"row": name, "env_steps_per_s": rate, "agent_steps_per_s": rate * agents, "seconds": elapsed, "env": settings}


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for pkg in ("formation_env", "mpe2", "vmas", "torch", "numpy", "gymnasium", "pettingzoo", "stable_baselines3", "torchrl"):
        try:
            out[pkg] = version(pkg)
        except PackageNotFoundError:
            out[pkg] = "-"
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=5.0, help="timed seconds per row")
    ap.add_argument("--rows", nargs="*", default=DEFAULT_ROWS, choices=[*ROWS, *GROUPS], metavar="ROW",
                    help=f"rows to run, or groups of them ({', '.join(GROUPS)}); default: all rows but those only a group names")
    ap.add_argument("--repeat", type=int, default=1, help="passes over all rows, round-robin; each row keeps its best pass "
                    "(on a shared machine other jobs only ever slow a pass down)")
    ap.add_argument("--json", help="also write the results here")
    ap.add_argument("--from-json", help="print the table of a run saved with --json (runs nothing)")
    ap.add_argument("--row", help=argparse.SUPPRESS)  # internal: run one row, print JSON
    args = ap.parse_args()
    args.rows = list(dict.fromkeys(r for name in args.rows for r in GROUPS.get(name, [name])))
    if args.row:
        print(json.dumps(run_row(args.row, args.seconds)))
        return
    if args.from_json:
        with open(args.from_json) as f:
            saved = json.load(f)
        args.seconds, args.repeat = saved["seconds"], saved["repeat"]
        args.rows = [r for r in ROWS if r in saved["results"]]
        print_table(args, saved["results"], saved["versions"])
        return

    def run(name: str) -> dict[str, Any]:
        cmd = [sys.executable, os.path.abspath(__file__), "--row", name, "--seconds", str(args.seconds)]
        env = dict(os.environ)
        if name.startswith("ours_world_"):
            env["RAYON_NUM_THREADS"] = name.rsplit("_t", 1)[1]
        env.update(next((e for suffix, e in ROW_ENV.items() if name.endswith(suffix)), {}))
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if proc.returncode != 0:
            return {"row": name, "failed": proc.stderr.strip().splitlines()[-1:]}
        return json.loads(proc.stdout.strip().splitlines()[-1])

    results = best_of(args.rows, args.repeat, run, "env_steps_per_s")
    print_table(args, results, _versions())
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"seconds": args.seconds, "repeat": args.repeat, "versions": _versions(), "results": results}, f, indent=1)


def print_table(args: argparse.Namespace, results: dict[str, dict[str, Any]], versions: dict[str, str]) -> None:
    """The markdown table of a run, each of our rows with its ratio to its comparison row."""
    passes = f", best of {args.repeat} passes" if args.repeat > 1 else ""
    print(f"{os.cpu_count()} CPUs; {args.seconds:g} s per row{passes}; versions {versions}")
    print()
    print("| row | env-steps/s | agent-steps/s | ratio | against |")
    print("|---|---:|---:|---:|---|")
    for name in args.rows:
        r = results[name]
        label = ROWS[name][0]
        if "env_steps_per_s" not in r:
            print(f"| {label} | {r.get('skipped') or 'failed: ' + ' '.join(r.get('failed', []))} | | | |")
            continue
        base = results.get(BASELINE.get(name, ""), {})
        ratio = r["env_steps_per_s"] / base["env_steps_per_s"] if "env_steps_per_s" in base else None
        against = ROWS[BASELINE[name]][0] if BASELINE.get(name) in results else ""  # named only where it is in this run
        print(
            f"| {label} | {r['env_steps_per_s']:,.0f} | {r['agent_steps_per_s']:,.0f} | "
            f"{'' if ratio is None else f'{ratio:,.2f}×' if ratio < 10 else f'{ratio:,.1f}×'} | {against} |"
        )


if __name__ == "__main__":
    main()
