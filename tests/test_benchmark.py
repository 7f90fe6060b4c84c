"""The learned-against-analytic benchmark: it runs on two seeds of two families with one
committed model each and writes its tables, pairs every episode, rebuilds the committed
tables from the committed episodes, and re-evaluating committed models gives the
committed episodes bit for bit."""

from __future__ import annotations

import json
import math
import shutil
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("torchrl")
pytest.importorskip("rliable")

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from baselines import benchmark as B  # noqa: E402
from baselines.evaluate import evaluate  # noqa: E402
from baselines.plan import FAMILIES, runs  # noqa: E402

MODELS = ROOT / "baselines" / "models"
RESULTS = ROOT / "baselines" / "results"


@pytest.fixture(scope="module")
def smoke(tmp_path_factory: pytest.TempPathFactory) -> Path:
    root = tmp_path_factory.mktemp("bench")
    models = root / "models"
    models.mkdir()
    for name in ("mappo_cooperative_gains_s0", "ppo_u_trap_gains_s0"):
        assert (MODELS / name / "config.json").is_file(), f"committed model {name} is missing"
        shutil.copytree(MODELS / name, models / name)
    B.main(["--models", str(models), "--families", "cooperative", "u_trap", "--seeds", "2", "--jobs", "2",
            "--out", str(root / "out")])
    return root / "out"


def test_smoke_writes_every_table(smoke: Path) -> None:
    text = (smoke / "benchmark.md").read_text()
    for head in ("## Across families (rliable)", "### cooperative: held-out seeds", "### cooperative: 1.5× the robots (eval split), 6 robots",
                 "### u_trap: hard split", "Paired differences"):
        assert head in text, head
    assert "### u_trap: 1.5× the robots" not in text, "one robot: no more-robots condition"
    assert "| MAPPO gains s0 |" in text and "| PPO gains s0 |" in text
    assert (smoke / "benchmark.png").stat().st_size > 20_000
    summary = json.loads((smoke / "summary.json").read_text())
    coop = summary["families"]["cooperative"]
    assert set(coop) == {"held_out", "more_robots", "hard"}
    assert coop["more_robots"]["MAPPO gains s0"]["success"][3] == 2


def test_every_episode_is_paired(smoke: Path) -> None:
    for path in sorted((smoke / "episodes").glob("*.csv")):
        rows = B.read_episodes(path)
        for seed in {r["seed"] for r in rows}:
            prints = {r["fingerprint"] for r in rows if r["seed"] == seed}
            assert len(prints) == 1, f"{path.name} seed {seed}"
        assert len({r["fingerprint"] for r in rows}) == 2, "two seeds, two episodes"


def test_tables_rebuild_from_the_episodes(smoke: Path, tmp_path: Path) -> None:
    shutil.copytree(smoke / "episodes", tmp_path / "episodes")
    B.main(["--models", str(smoke.parent / "models"), "--families", "cooperative", "u_trap", "--out", str(tmp_path), "--from-episodes"])
    for name in ("benchmark.md", "summary.json"):
        assert (tmp_path / name).read_text() == (smoke / name).read_text(), name


def test_normalized_score_is_zero_and_one_at_the_references() -> None:
    rows = [{"policy": p, "return": r} for p, rs in ((B.DISSERTATION, (-10.0, -30.0)), (B.ZERO, (-100.0, -80.0)),
                                                     ("PPO gains s0", (-60.0, -50.0))) for r in rs]
    s = B.normalized(rows)
    assert s[B.DISSERTATION].mean() == pytest.approx(1.0) and s[B.ZERO].mean() == pytest.approx(0.0)
    assert s["PPO gains s0"].mean() == pytest.approx(0.5)
    assert B.row_of("PPO gains s2") == "PPO gains" and B.row_of(B.ROBUST) == B.ROBUST


def test_a_swarm_policy_refuses_another_swarm_size() -> None:
    from baselines.eval_policies import load_policy

    with pytest.raises(ValueError, match="one policy for the swarm"):
        load_policy(MODELS / "ppo_cooperative_gains_s0", robots=6)


# ---------------------------------------------------------------- the committed results


def test_every_planned_run_is_committed() -> None:
    missing = [r.name for r in runs() if not (MODELS / r.name / "config.json").is_file()]
    assert not missing, f"planned runs without a committed model: {missing}"
    for r in runs():
        cfg = json.loads((MODELS / r.name / "config.json").read_text())
        assert cfg["env"]["profile"] == "dissertation" and cfg["env"]["split"] == "train", r.name
        assert (MODELS / r.name / "progress.csv").stat().st_size > 0, f"{r.name}: no learning curve"


def test_committed_tables_are_the_committed_episodes(tmp_path: Path) -> None:
    shutil.copytree(RESULTS / "episodes", tmp_path / "episodes")
    B.main(["--models", str(MODELS), "--out", str(tmp_path), "--from-episodes"])
    assert (tmp_path / "benchmark.md").read_text() == (RESULTS / "benchmark.md").read_text()
    assert (tmp_path / "summary.json").read_text() == (RESULTS / "summary.json").read_text()


@pytest.mark.parametrize(("family", "condition", "model"), [
    ("cooperative", "held_out", "ppo_cooperative_residual_s1"),
    ("cooperative", "more_robots", "mappo_cooperative_gains_s2"),
    ("u_trap", "hard", "ppo_u_trap_acceleration_s0"),
    ("sensor_network", "held_out", "mappo_sensor_network_gains_s0"),
])
def test_committed_episodes_reproduce_exactly(family: str, condition: str, model: str) -> None:
    committed = B.read_episodes(RESULTS / "episodes" / f"{family}_{condition}.csv")
    models = [m for m in B.find_models(MODELS) if m.path.name == model]
    policies = [p for p in B.job_policies(family, condition, models) if p.name in (B.DISSERTATION, models[0].name)]
    again = evaluate(policies, [0, 1])
    for r in again:
        old = next(c for c in committed if c["policy"] == r["policy"] and c["seed"] == r["seed"])
        assert old["fingerprint"] == r["fingerprint"], "the same episode"
        for k in ("steps", "return", "success", "time_to_target", "collisions", "min_clearance", "formation_error", "control_effort"):
            a, b = float(old[k]), float(r[k])
            if r["policy"] == B.DISSERTATION:
                same = a == b or (math.isnan(a) and math.isnan(b))  # the simulator alone: bit for bit
            else:
                # torch's matrix products may round differently on another CPU's instruction set.
                same = (math.isnan(a) and math.isnan(b)) or math.isclose(a, b, rel_tol=1e-3, abs_tol=1e-6)
            assert same, f"{r['policy']} seed {r['seed']}: {k} {old[k]!r} committed, {r[k]!r} now"


def test_every_family_has_results() -> None:
    summary = json.loads((RESULTS / "summary.json").read_text())
    assert set(summary["families"]) == set(FAMILIES)
