"""benchmarks/compare.py runs its rows: ours step and report a rate, another simulator
that is not installed is reported as skipped (CI's venv has neither mpe2 nor vmas)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "benchmarks" / "compare.py"


def _run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True, cwd=ROOT, timeout=600)


def test_our_rows_step_and_the_table_names_their_baseline(tmp_path: Path) -> None:
    rows = ["ours_gym", "ours_vector_8", "ours_vector_4096_preset", "ours_vector_4096_preset_none"]
    out = tmp_path / "r.json"
    r = _run("--seconds", "0.2", "--rows", *rows, "--json", str(out))
    assert r.returncode == 0, r.stderr
    results = json.loads(out.read_text())["results"]
    for name in rows:
        assert results[name]["env_steps_per_s"] > 0, results[name]
        assert results[name]["agent_steps_per_s"] == results[name]["env_steps_per_s"] * 9
    # The floor row runs the same preset without a controller, against VMAS navigation.
    assert "ch3_noise_obstacles without a controller" in r.stdout
    assert "VMAS navigation (CPU) × 4096" in r.stdout


def test_a_missing_simulator_is_a_skip_not_a_failure() -> None:
    if importlib.util.find_spec("mpe2") is not None:
        pytest.skip("mpe2 is installed here: nothing to skip")
    r = _run("--seconds", "0.1", "--rows", "mpe2_spread")
    assert r.returncode == 0, r.stderr
    assert "not installed" in r.stdout
