"""The reproduction of the dissertation, held to its recorded pass rates: every preset under
both profiles over 20 seeds, per claim, must pass on exactly the recorded number of seeds
(a claim a profile honestly fails is held to failing, so a change that fixes or breaks it
shows). Regenerate after a deliberate change with
``formation-env reproduce --rates tests/data/pass_rates.json`` and say why in the commit."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import formation_env as fe
from formation_env.cli import main
from formation_env.reproduce import PROFILES, SEEDS, ablation_variants, rate_table

RATES = Path(__file__).parent / "data" / "pass_rates.json"


def recorded() -> dict:
    return json.loads(RATES.read_text(encoding="utf-8"))


def claims(name: str) -> list[dict]:
    return json.loads(fe.load_scenario(name).to_json())["expect"]


@pytest.fixture(scope="module")
def measured() -> dict:
    return rate_table(fe.preset_names(), seeds=SEEDS)


def test_every_preset_has_recorded_rates() -> None:
    rec = recorded()
    assert rec["seeds"] == SEEDS
    assert sorted(rec["presets"]) == fe.preset_names()


def test_pass_rates_are_the_recorded_ones(measured: dict) -> None:
    rec = recorded()["presets"]
    changed = []
    for name, by_profile in measured["presets"].items():
        assert sorted(by_profile) == sorted(rec[name]), f"{name}: the recorded variants"
        for p in [*PROFILES, *ablation_variants()]:
            want, got = rec[name][p], by_profile[p]
            assert want["seeds"] == got["seeds"], f"{name} ({p}): seeds run"
            for (claim, n_want), (_, n_got) in zip(want["claims"], got["claims"], strict=True):
                if n_want != n_got:
                    changed.append(f"{name} ({p}) \"{claim}\": {n_want} -> {n_got} of {got['seeds']} seeds")
    assert not changed, "pass rates changed:\n" + "\n".join(changed)


@pytest.mark.parametrize("name", fe.preset_names())
def test_a_departure_is_stated_exactly_where_a_profile_fails(name: str) -> None:
    rec = recorded()["presets"][name]
    for p in PROFILES:
        k = rec[p]["seeds"]
        for (claim, passed), e in zip(rec[p]["claims"], claims(name), strict=True):
            assert claim == e["claim"], f"{name}: the recorded claims are the file's"
            why = (e.get("departs") or {}).get(p)
            assert e["reported"] is not None and e["min"] is None and e["max"] is None, \
                f"{name} \"{claim}\": the bound follows from the reported number by the tolerance rule"
            if passed < k:
                assert why, f"{name} ({p}) \"{claim}\": fails on {k - passed} of {k} seeds without a stated reason"
            else:
                assert not why, f"{name} ({p}) \"{claim}\": holds on every seed, yet states a departure"


def test_seed_dependent_presets_run_twenty_seeds() -> None:
    rec = recorded()["presets"]
    for name in fe.preset_names():
        sc = fe.load_scenario(name)
        assert sc.seed == 0, f"{name}: the shipped seed is 0, not one chosen to pass"
        for p in PROFILES:
            assert rec[name][p]["seeds"] == (SEEDS if sc.seed_dependent else 1)


def test_reproduce_writes_both_profiles_and_the_ablation(tmp_path: Path) -> None:
    name = "ch4_u_shape_b"
    assert main(["reproduce", "--only", name, "--seeds", "1", "--out", str(tmp_path)]) == 0
    report = (tmp_path / "report.md").read_text(encoding="utf-8")
    assert "> A claim holds when its statistic is within max(floor, 10 % of |reported|)" in report
    assert "| dissertation | " in report and "| robust | " in report
    assert "## What each robust rule buys" in report and "| `escape_traps` |" in report
    for e in claims(name):
        assert f"| {e['claim']} ({e['source']}) |" in report
    for p in PROFILES:
        png = tmp_path / f"{name}_{p}.png"
        assert png.read_bytes()[:4] == b"\x89PNG" and png.stat().st_size > 20_000
        assert f"]({name}_{p}.png)" in report
    # The dissertation profile does not reach the target here; its stated reason is shown.
    assert "dissertation **departs** on *the swarm follows the target round the U and reaches it*" in report


def test_reproduce_rejects_bad_arguments(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["reproduce", "--only", "no_such_*", "--out", str(tmp_path)]) == 2
    assert "no preset matches" in capsys.readouterr().err
    assert main(["reproduce", "--only", "ch2_free", "--seeds", "0", "--out", str(tmp_path)]) == 2
    assert "--seeds 0: must be >= 1" in capsys.readouterr().err


@pytest.mark.parametrize("name", fe.preset_names())
def test_every_preset_claims_its_safety(name: str) -> None:
    sc = fe.load_scenario(name)
    kinds = {e["quantity"] for e in claims(name)}
    if sc.n_robots > 1:
        assert "collisions" in kinds, f"{name}: no-collision claim"
    if sc.n_obstacles:
        assert "penetrations" in kinds, f"{name}: no-contact claim"
