"""The per-task PettingZoo modules, in the manner of MPE2's: each passes PettingZoo's API,
parallel API and seed tests, has its own `metadata["name"]` and pickles."""

from __future__ import annotations

import importlib
import pickle

import numpy as np
import pytest
from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test

MODULES = ["shape_v0", "collinear_v0", "u_trap_v0", "cooperative_v0", "adaptive_v0", "sensor_network_v0"]


@pytest.mark.parametrize("name", MODULES)
def test_module_passes_pettingzoo_tests(name: str) -> None:
    mod = importlib.import_module(f"formation_env.pettingzoo.{name}")
    par = mod.parallel_env(max_cycles=30)
    assert par.metadata["name"] == name
    parallel_api_test(par, num_cycles=30)
    parallel_seed_test(lambda: mod.parallel_env(max_cycles=20), num_cycles=20)
    api_test(mod.env(max_cycles=20), num_cycles=20)
    again = pickle.loads(pickle.dumps(par))
    assert again.metadata["name"] == name and type(again) is mod.raw_env


def test_a_module_is_its_family_and_takes_no_other_scenario() -> None:
    from formation_env.pettingzoo import sensor_network_v0

    env = sensor_network_v0.parallel_env(action_mode="gains")
    obs, _ = env.reset(seed=0)
    assert len(env.possible_agents) == 12 and all(o.dtype == np.float32 for o in obs.values())
    with pytest.raises(ValueError, match="the task is the 'sensor_network' family"):
        sensor_network_v0.parallel_env(scenario="shape")
