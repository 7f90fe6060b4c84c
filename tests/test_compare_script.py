"""benchmarks/compare.py runs its rows: ours step and report a rate, another simulator
that is not installed is reported as skipped (CI's venv has neither mpe2 nor vmas)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

import formation_env

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "compare.py"


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, cwd=ROOT, timeout=600)


def _run_rows(tmp_path: Path, seconds: float, rows: list[str]) -> tuple[subprocess.CompletedProcess[str], dict[str, Any]]:
    """Runs `rows` for `seconds` each: the process and its saved results, every row stepped."""
    out = tmp_path / "r.json"
    r = _run("--seconds", str(seconds), "--rows", *rows, "--json", str(out))
    assert r.returncode == 0, r.stderr
    results = json.loads(out.read_text())["results"]
    for name in rows:
        assert results[name]["env_steps_per_s"] > 0, results[name]
    return r, results


def test_our_rows_step_and_the_table_names_their_baseline(tmp_path: Path) -> None:
    rows = ["ours_gym", "ours_parallel", "ours_vector_8", "ours_vector_4096_preset", "ours_vector_4096_preset_none"]
    r, results = _run_rows(tmp_path, 0.2, rows)
    for name in rows:
        assert results[name]["agent_steps_per_s"] == results[name]["env_steps_per_s"] * 9
    lines = {line.split(" | ")[0].lstrip("| "): line for line in r.stdout.splitlines() if line.startswith("| ours")}
    # A baseline in the run is named with the ratio; one not in it (VMAS here) is not named.
    assert lines["ours PettingZoo parallel, random"].endswith("× | ours gym.make, random accelerations |")
    assert lines["ours VectorEnv × 4096, ch3_noise_obstacles without a controller, random"].endswith("|  |  |")


def test_a_missing_simulator_is_a_skip_not_a_failure() -> None:
    if importlib.util.find_spec("mpe2") is not None:
        pytest.skip("mpe2 is installed here: nothing to skip")
    r = _run("--seconds", "0.1", "--rows", "mpe2_spread")
    assert r.returncode == 0, r.stderr
    assert "not installed" in r.stdout


def test_trainer_and_large_world_rows_run_against_our_native_rows(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torchrl")
    torchrl = [f"ours_torchrl_{how}_1024" for how in ("step", "collector", "rollout", "rollout_out", "collector_same", "fresh")]
    rows = ["ours_vector_1024", "ours_sb3_1024", *torchrl, "ours_torchrl_rollout_1024_thp", "ours_torchrl_collector_1024_heap",
            "ours_vector_1024_trajectory", "ours_vector_1024_trajectory_time_major", "ours_world_10000_t1", "ours_world_10000_t2"]
    r, results = _run_rows(tmp_path, 0.3, rows)
    assert results["ours_world_10000_t2"]["agent_steps_per_s"] == results["ours_world_10000_t2"]["env_steps_per_s"] * 10_000
    # Each trainer row's ratio is against the native batch of its size; 2 threads against 1.
    lines = {line.split(" | ")[0].lstrip("| "): line for line in r.stdout.splitlines() if line.startswith("| ours")}
    assert lines["ours FormationSB3VecEnv × 1024, random"].endswith("| ours VectorEnv × 1024, random |")
    assert lines["ours one world of 10,000 robots (cooperative, AVF acting), 2 threads"].endswith(
        "| ours one world of 10,000 robots (cooperative, AVF acting), 1 thread |")
    assert lines["ours FormationTorchRLEnv × 1024, rollout(16, out=last trajectory), random"].endswith("| ours VectorEnv × 1024, random |")
    assert lines["ours FormationTorchRLEnv × 1024, Collector (16 steps a batch, return_same_td=True), random"].endswith(
        "| ours VectorEnv × 1024, random |")
    assert lines["ours VectorEnv × 1024, random, each step copied into a reused rollout(16) trajectory"].endswith(
        "| ours VectorEnv × 1024, random |")
    assert lines["ours VectorEnv × 1024, random, each step copied into a reused (16, 1024) buffer, then into the trajectory"].endswith(
        "| ours VectorEnv × 1024, random |")
    assert lines["ours FormationTorchRLEnv × 1024, rollout(16), random, THP_MEM_ALLOC_ENABLE=1"].endswith(
        "| ours FormationTorchRLEnv × 1024, rollout(16), random |")
    # Each row ran under its own settings.
    assert results["ours_world_10000_t2"]["env"] == {"RAYON_NUM_THREADS": "2"}
    assert results["ours_torchrl_rollout_1024_thp"]["env"]["THP_MEM_ALLOC_ENABLE"] == "1"
    assert "THP_MEM_ALLOC_ENABLE" not in results["ours_torchrl_rollout_1024"]["env"]
    applies = str(formation_env.memory._glibc() is not None)  # False off glibc
    assert results["ours_torchrl_collector_1024_heap"]["env"]["keep_freed_memory"] == applies
    assert "keep_freed_memory" not in results["ours_torchrl_collector_1024"]["env"]
    assert lines["ours FormationTorchRLEnv × 1024, Collector (16 steps a batch), random, keep_freed_memory()"].endswith(
        "| ours FormationTorchRLEnv × 1024, Collector (16 steps a batch), random |")


def test_train_throughput_runs_both_trainers(tmp_path: Path) -> None:
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("torchrl")
    out = tmp_path / "t.json"
    script = ROOT / "benchmarks" / "train_throughput.py"
    r = subprocess.run([sys.executable, str(script), "--minutes", "0.02", "--configs", "sb3:cooperative:gains:8:2",
                        "torchrl:cooperative:gains:8:1", "--json", str(out)], capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr[-3000:]
    results = json.loads(out.read_text())["results"]
    assert [x["trainer"] for x in results] == ["sb3", "torchrl"]
    for x in results:
        assert x["sim_steps"] > 0 and x["steps_per_s"] > 0 and 0 < x["env_share"] <= 1, x
    assert "| SB3 PPO, `FormationSB3VecEnv` | 8 | 2 | 1 |" in r.stdout


def _shown(page: str, marker: str) -> list[str]:
    return page.split(f"<!-- {marker} -->\n")[1].split("\n<!-- /")[0].splitlines()


def test_the_performance_page_shows_the_saved_runs() -> None:
    """docs/performance.md's tables are the committed runs, rendered by their scripts."""
    page = (ROOT / "docs" / "performance.md").read_text()
    for saved in ("compare.json", "compare_large_worlds.json", "compare_trajectories.json"):
        r = _run("--from-json", str(ROOT / "benchmarks" / "results" / saved))
        assert r.returncode == 0, r.stderr
        assert _shown(page, f"compare: benchmarks/results/{saved}") == [line for line in r.stdout.splitlines() if line.startswith("|")]
    script = ROOT / "benchmarks" / "train_throughput.py"
    r = subprocess.run([sys.executable, str(script), "--from-json", str(ROOT / "benchmarks" / "results" / "train_throughput.json")],
                       capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 0, r.stderr
    table = [line for line in r.stdout.splitlines() if line.startswith("|")]
    assert _shown(page, "train: benchmarks/results/train_throughput.json") == table
