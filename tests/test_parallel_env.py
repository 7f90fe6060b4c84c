"""The PettingZoo env on every family and action mode: the PettingZoo test suite,
determinism, agents leaving, groups, bad actions, TorchRL (wrapper and batched env)."""

from __future__ import annotations

import os
import types

os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from pettingzoo.test import api_test, max_cycles_test, parallel_api_test, parallel_seed_test, render_test, state_test

import formation_env as fe
from conftest import same
from formation_env.envs import env, parallel_env

FAMILIES = ["shape", "collinear", "u_trap", "cooperative", "adaptive", "sensor_network"]
MODES = ["acceleration", "residual", "gains"]
CASES = [(f, m) for f in FAMILIES for m in MODES]

BREAKS = """
name = "breaks"
duration = 30.0
controller = "cooperative"

[robots]
positions = [[0.0, 0.0], [12.0, 0.0], [0.0, 12.0], [12.0, 12.0]]
max_speed = 1.5
breaks = [{ robot = 1, at = 1.0 }, { robot = 3, at = 2.5 }]

[[targets]]
start = [200.0, 0.0]
"""


@pytest.mark.parametrize("family,mode", CASES)
def test_pettingzoo_suite(family: str, mode: str) -> None:
    kw = dict(scenario=family, action_mode=mode)
    parallel_api_test(parallel_env(**kw), num_cycles=60)
    parallel_seed_test(lambda: parallel_env(**kw), num_cycles=60)
    api_test(env(**kw), num_cycles=20)
    state_test(env(**kw), parallel_env(**kw))
    mod = types.SimpleNamespace(parallel_env=lambda **k: parallel_env(**kw, **k), env=lambda **k: env(**kw, **k))
    max_cycles_test(mod)


@pytest.mark.parametrize("family", FAMILIES)
def test_render(family: str) -> None:
    render_test(lambda render_mode=None: env(scenario=family, render_mode=render_mode, render_size=(128, 96)))


def run(p: fe.FormationParallelEnv, seed: int, steps: int) -> list:
    rng = np.random.default_rng(seed)
    out = [p.reset(seed=seed)]
    for _ in range(steps):
        if not p.agents:
            out.append(p.reset())
            continue
        acts = {a: rng.uniform(-1, 1, p.action_space(a).shape).astype(np.float32) for a in p.agents}
        out.append(p.step(acts))
    out.append(p.state())
    return out


@pytest.mark.parametrize("family,mode", [("sensor_network", "gains"), ("shape", "acceleration"), ("cooperative", "residual")])
def test_bit_exact_determinism_over_200_steps(family: str, mode: str) -> None:
    a = run(parallel_env(scenario=family, action_mode=mode, max_cycles=80), 5, 200)
    b = run(parallel_env(scenario=family, action_mode=mode, max_cycles=80), 5, 200)
    assert same(a, b)
    c = run(parallel_env(scenario=family, action_mode=mode, max_cycles=80), 6, 200)
    assert not data_equivalence(a, c)


def test_spaces_are_the_same_objects_on_every_call() -> None:
    p = parallel_env(scenario="shape", action_mode="gains")
    assert p.observation_space("robot_0") is p.observation_space("robot_0") is p.observation_space("robot_8")
    assert p.action_space("robot_3") is p.action_space("robot_3")
    assert p.action_space("robot_0").shape == (len(p.tunable_gains),)
    assert p.metadata["name"] == "formation_v0" and p.metadata["is_parallelizable"]


def test_agents_leave_when_robots_break() -> None:
    p = parallel_env(scenario=fe.Scenario.from_toml(BREAKS), action_mode="residual")
    p.reset(seed=0)
    zero = np.zeros(2, np.float32)
    left = {}
    for k in range(40):
        acts = {a: zero for a in p.possible_agents}  # actions for departed agents are ignored
        before = list(p.agents)
        obs, rew, term, trunc, info = p.step(acts)
        assert set(obs) == set(before) == set(term)
        for a in before:
            if term[a]:
                left[a] = k + 1
                assert not np.any(obs[a])  # a broken robot's observation is all zeros
    assert left == {"robot_1": 10, "robot_3": 25}
    assert p.agents == ["robot_0", "robot_2"]
    assert p.state()[8 * 1 + 4] == 0.0  # robot_1's alive flag in the global state


def test_sensor_network_groups_are_observed() -> None:
    p = parallel_env(scenario="sensor_network", action_mode="residual")
    obs, _ = p.reset(seed=2)
    assert {o[17] for o in obs.values()} == {0.0}
    zero = np.zeros(2, np.float32)
    groups: set[float] = set()
    for _ in range(400):
        obs, *_ = p.step({a: zero for a in p.agents})
        groups |= {float(o[17]) for o in obs.values()}
    assert 1.0 in groups and len(p.agents) == len(p.possible_agents)


def test_bad_actions_give_clear_errors() -> None:
    p = parallel_env(scenario="shape")
    p.reset(seed=0)
    good = {a: np.zeros(2, np.float32) for a in p.agents}
    with pytest.raises(fe.ActionError, match=r"unknown agent\(s\) \['robot_99'\]"):
        p.step({**good, "robot_99": np.zeros(2, np.float32)})
    with pytest.raises(fe.ActionError, match=r"actions\['robot_4'\]: every entry must be a finite"):
        p.step({**good, "robot_4": np.array([np.nan, 0.0], np.float32)})
    with pytest.raises(fe.ActionError, match=r"actions\['robot_2'\]: expected a float32 array of shape \(2,\)"):
        p.step({**good, "robot_2": np.zeros(3, np.float32)})
    with pytest.raises(fe.ActionError, match=r"missing for alive agent\(s\) \['robot_0'\]"):
        p.step({a: v for a, v in good.items() if a != "robot_0"})
    ref = parallel_env(scenario="shape")
    ref.reset(seed=0)
    assert same(p.step(good), ref.step(good))


def test_avf_policy_per_agent_equals_the_analytic_episode() -> None:
    p = parallel_env(scenario="collinear", action_mode="gains", terminate_on_success=False)
    p.reset(seed=4)
    sim = fe.Simulator(p.task.scenario, seed=p.task.episode_seed)
    policy = fe.AVFPolicy(p)
    for _ in range(200):
        p.step(policy(None))
        sim.step_avf()
        assert np.array_equal(p.task.positions, sim.positions)
    aec = env(scenario="shape")
    aec.reset(seed=1)
    agent_policy = fe.AVFPolicy(aec)
    for agent in aec.agent_iter(30):
        *_, terminated, truncated, _ = aec.last()
        aec.step(None if terminated or truncated else agent_policy.act(agent))


def test_torchrl_pettingzoo_wrapper() -> None:
    pytest.importorskip("torchrl")
    from torchrl.envs.libs.pettingzoo import PettingZooWrapper
    from torchrl.envs.utils import check_env_specs

    for mode in MODES:
        w = PettingZooWrapper(parallel_env(scenario="sensor_network", action_mode=mode), use_mask=True, done_on_any=False)
        check_env_specs(w, seed=0)


def test_torchrl_batched_env() -> None:
    pytest.importorskip("torchrl")
    import torch
    from torchrl.envs.utils import check_env_specs

    from formation_env.envs.torchrl_env import FormationTorchRLEnv

    for mode in MODES:
        e = FormationTorchRLEnv(4, "cooperative", mode, max_cycles=25)
        check_env_specs(e, seed=0)
        td = e.rollout(60, break_when_any_done=False)
        assert td["next", "robot", "reward"].shape == (4, 60, 4, 1)
        assert td["next", "done"].sum() == 4 * 2  # every env truncated at steps 25 and 50
    # The batched env is the PettingZoo env, world for world.
    e = FormationTorchRLEnv(2, "shape", "residual")
    e.set_seed(7)
    td = e.reset()
    singles = [parallel_env(scenario="shape", action_mode="residual") for _ in range(2)]
    for i, s in enumerate(singles):
        obs, _ = s.reset(seed=7 + i)
        assert torch.equal(td["robot", "observation"][i], torch.from_numpy(np.stack(list(obs.values()))))


@pytest.mark.parametrize("device", [None, "cpu", "cpu:0"])
def test_torchrl_outputs_carry_the_env_s_device(device: str | None) -> None:
    """Reset and step outputs, nested ones included, are on the env's own device (None
    stays None), so the step keeps restarting finished worlds in its native call."""
    pytest.importorskip("torchrl")
    import torch

    from formation_env.envs.torchrl_env import FormationTorchRLEnv

    e = FormationTorchRLEnv(3, "shape", "acceleration", max_cycles=4, device=device)
    td = e.reset()
    for _ in range(4):
        td.set(("robot", "action"), torch.zeros(3, e.n_robots, 2))
        assert e._restarts_in_step(td)
        out, td = e.step_and_maybe_reset(td)
        for x in (out, out["next"], out["next", "robot"], out["next", "episode_metrics"], td, td["robot"]):
            assert x.device == e.device, (device, x.device, e.device)
    assert out["next", "truncated"].all() and not td["truncated"].any()  # restarted at step 4


def test_torchrl_rollout_keeps_final_observations_across_resets() -> None:
    """Each step's tensors are the native call's own (no shared buffers): a rollout across
    a truncation holds the final observation under "next" and the new episode's first at
    the root, world for world equal to PettingZoo envs stepped alone, states included."""
    pytest.importorskip("torchrl")
    import torch

    from formation_env.envs.torchrl_env import FormationTorchRLEnv

    steps, cycles = 14, 6
    e = FormationTorchRLEnv(2, "shape", "residual", max_cycles=cycles)
    e.set_seed(3)

    def zero(td):
        return td.set(("robot", "action"), torch.zeros(2, e.n_robots, 2))

    td = e.rollout(steps, zero, break_when_any_done=False)
    for i in range(2):
        s = parallel_env(scenario="shape", action_mode="residual", max_cycles=cycles)
        obs, _ = s.reset(seed=3 + i)
        for t in range(steps):
            assert torch.equal(td["robot", "observation"][i, t], torch.from_numpy(np.stack(list(obs.values())))), (i, t)
            obs, *_ = s.step({a: np.zeros(2, np.float32) for a in s.agents})
            assert torch.equal(td["next", "robot", "observation"][i, t], torch.from_numpy(np.stack(list(obs.values())))), (i, t)
            assert torch.equal(td["next", "state"][i, t], torch.from_numpy(s.state())), (i, t)
            if not s.agents:
                obs, _ = s.reset()
    assert td["next", "truncated"].sum() == 2 * (steps // cycles)


def test_torchrl_step_and_maybe_reset_is_torchrl_s_generic_path(desync_text: str) -> None:
    """`step_and_maybe_reset` restarts finished worlds in the step's native call; its two
    tensordicts equal TorchRL's generic step + maybe_reset (a separate partial reset merged
    by torch.where) key for key and bit for bit, over worlds that end at different steps
    (successes and truncations), with broken robots and an extra key a policy wrote."""
    pytest.importorskip("torchrl")
    import torch
    from torchrl.envs import EnvBase

    from formation_env.envs.torchrl_env import FormationTorchRLEnv

    sc = fe.Scenario.from_toml(desync_text)
    b = 6
    fused, generic = FormationTorchRLEnv(b, sc, "residual"), FormationTorchRLEnv(b, sc, "residual")
    fused.set_seed(2)
    generic.set_seed(2)
    td_f, td_g = fused.reset(), generic.reset()
    rng = torch.Generator().manual_seed(0)
    partial = dead = 0

    def equal(x, y, where) -> None:
        kx, ky = set(x.keys(True, True)), set(y.keys(True, True))
        assert kx == ky, (where, kx ^ ky)
        for k in kx:
            assert same(x[k].numpy(), y[k].numpy()), (where, k)

    for t in range(300):
        act = 0.3 * torch.randn(b, fused.n_robots, 2, generator=rng).clamp(-1, 1)
        for td in (td_f, td_g):
            td.set(("robot", "action"), act.clone())
            td.set("logits", torch.full((b, 3), float(t)))
        out_f, td_f = fused.step_and_maybe_reset(td_f)
        out_g, td_g = EnvBase._step_and_maybe_reset(generic, td_g)
        equal(out_f, out_g, ("step", t))
        equal(td_f, td_g, ("next root", t))
        done = out_f["next", "done"].squeeze(-1)
        partial += bool(done.any() and not done.all())
        dead += bool((~out_f["next", "robot", "mask"]).any())
    assert partial >= 10 and dead >= 100, (partial, dead)


def test_torchrl_bad_actions_name_the_argument_and_leave_the_env_usable() -> None:
    """A NaN action in `step_and_maybe_reset` (the fused path) raises an error naming the
    world, and no world moved: the next good step equals a fresh env's."""
    pytest.importorskip("torchrl")
    import torch

    from formation_env.envs.torchrl_env import FormationTorchRLEnv

    e, ref = FormationTorchRLEnv(3, "shape"), FormationTorchRLEnv(3, "shape")
    for x in (e, ref):
        x.set_seed(5)
    td, td_ref = e.reset(), ref.reset()
    bad = torch.zeros(3, e.n_robots, 2)
    bad[1, 4, 0] = float("nan")
    with pytest.raises(fe.ActionError, match=r"action\[1\].*NaN"):
        e.step_and_maybe_reset(td.set(("robot", "action"), bad))
    good = torch.full((3, e.n_robots, 2), 0.5)
    out, _ = e.step_and_maybe_reset(td.exclude("next").set(("robot", "action"), good))
    out_ref, _ = ref.step_and_maybe_reset(td_ref.set(("robot", "action"), good.clone()))
    assert torch.equal(out["next", "robot", "observation"], out_ref["next", "robot", "observation"])
