"""The randomized families' train and eval episodes are pinned: a change to a generator
that moves them (and so every trained model's and committed result's episodes) fails
here, while the hard split is free to change. The hashes are of `Scenario.to_json()` of
episode seed 3, as of the release that added the hard split."""

from __future__ import annotations

import hashlib

import pytest

import formation_env as fe

PINNED = {
    ("shape", "train"): "3f6b8e053c3f557b", ("shape", "eval"): "370c98008c0b22c8",
    ("collinear", "train"): "f4bbd9cdbcf16a5a", ("collinear", "eval"): "a30fd5530761cbb2",
    ("u_trap", "train"): "f936e03103cce19b", ("u_trap", "eval"): "1836d8cba336997b",
    ("cooperative", "train"): "8638ab48ec085bdc", ("cooperative", "eval"): "700ebc964242c9c7",
    ("adaptive", "train"): "53edcebb69da554e", ("adaptive", "eval"): "35629fc051f12c57",
    ("sensor_network", "train"): "b1895707874227f3", ("sensor_network", "eval"): "f20377d8974ecccc",
}


def scenario_hash(family: str, split: str, seed: int = 3) -> str:
    env = fe.FormationEnv(scenario=family, split=split)
    env.reset(seed=seed)
    return hashlib.sha256(env.unwrapped.task.scenario.to_json().encode()).hexdigest()[:16]


@pytest.mark.parametrize(("family", "split"), sorted(PINNED))
def test_train_and_eval_episodes_are_pinned(family: str, split: str) -> None:
    assert scenario_hash(family, split) == PINNED[(family, split)]


@pytest.mark.parametrize("family", sorted({f for f, _ in PINNED}))
def test_hard_split_is_its_own_stream(family: str) -> None:
    hard = scenario_hash(family, "hard")
    assert hard not in {scenario_hash(family, "train"), scenario_hash(family, "eval")}
    env = fe.FormationEnv(scenario=family, split="hard")
    env.reset(seed=3)
    assert env.unwrapped.task.scenario.to_json() and hard == scenario_hash(family, "hard"), "same seed, same episode"
