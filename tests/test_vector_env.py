"""The native VectorEnv: equal to gymnasium's SyncVectorEnv, autoreset semantics,
reset_mask handling, and bit-identical to single envs."""

from __future__ import annotations

import pickle

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import data_equivalence
from gymnasium.vector import AutoresetMode

import formation_env as fe
from conftest import same


def run_vec(envs: gym.vector.VectorEnv, steps: int, seed: int) -> list:
    rng = np.random.default_rng(seed)
    out = [envs.reset(seed=seed)]
    for _ in range(steps):
        a = rng.uniform(-1, 1, envs.action_space.shape).astype(np.float32)
        out.append(envs.step(a))
    return out


@pytest.mark.parametrize(
    "env_id,mode",
    [
        ("formation_env/ShapeFormation-v0", "acceleration"),
        ("formation_env/CooperativeFormation-v0", "residual"),
        ("formation_env/SensorNetwork-v0", "gains"),
        ("formation_env/UTrapEscape-v0", "acceleration"),
    ],
)
def test_make_vec_equals_sync_over_200_steps(env_id: str, mode: str) -> None:
    # A short time limit so that autoresets happen inside the 200 steps. The sync envs'
    # limit is a TimeLimit wrapper, whose cut the single env does not see: it reports no
    # episode statistics there (the next test compares those under the env's own limit).
    native = gym.make_vec(env_id, 3, action_mode=mode, max_episode_steps=60)
    assert isinstance(native.unwrapped, fe.FormationVectorEnv)
    sync = gym.make_vec(env_id, 3, vectorization_mode="sync", action_mode=mode, max_episode_steps=60,
                        vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP})
    a, b = run_vec(native, 200, seed=21), run_vec(sync, 200, seed=21)
    assert sum("final_obs" in step[4] for step in a[1:]) >= 3
    for k, (x, y) in enumerate(zip(a, b)):
        if k and "final_info" in x[4]:
            assert "episode_metrics" in x[4]["final_info"], "the native limit ends the episode in the env"
            x[4]["final_info"].pop("episode_metrics"), x[4]["final_info"].pop("_episode_metrics")
        assert same(x, y), f"step {k} differs"
    native.close()
    native.close()
    sync.close()


def test_same_step_autoreset_semantics() -> None:
    venv = fe.FormationVectorEnv(2, "shape", max_episode_steps=5)
    single = fe.FormationEnv("shape", max_steps=5)
    venv.reset(seed=4)
    single.reset(seed=4)
    zero = np.zeros(venv.action_space.shape, np.float32)
    for k in range(5):
        obs, rew, term, trunc, info = venv.step(zero)
        s_obs, s_rew, s_term, s_trunc, s_info = single.step(zero[0])
    assert trunc.all() and not term.any()
    assert np.array_equal(info["_final_obs"], [True, True])
    assert np.array_equal(info["final_obs"][0], s_obs)
    assert info["final_info"]["reward_tracking"][0] == s_info["reward_tracking"]
    assert "reward_tracking" not in info  # every env restarted: no live step infos
    assert np.array_equal(obs[0], single.reset()[0])  # the next episode's first observation
    assert obs.shape == (2, venv.n_robots * venv.obs_dim)
    obs2, *_ = venv.step(zero)
    assert np.array_equal(obs2[0], single.step(zero[0])[0])


def test_disabled_mode_and_reset_mask() -> None:
    venv = fe.FormationVectorEnv(3, "u_trap", max_episode_steps=3, autoreset_mode=AutoresetMode.DISABLED)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.DISABLED
    venv.reset(seed=0)
    zero = np.zeros(venv.action_space.shape, np.float32)
    for _ in range(3):
        obs, _, _, trunc, info = venv.step(zero)
    assert trunc.all() and "final_obs" not in info
    with pytest.raises(fe.StateError, match="env 0: step\\(\\) after the episode truncated"):
        venv.step(zero)
    with pytest.raises(TypeError, match="must be a numpy array"):
        venv.reset(options={"reset_mask": [True, False, True]})
    with pytest.raises(ValueError, match=r"must have shape `\(3,\)`"):
        venv.reset(options={"reset_mask": np.ones(2, np.bool_)})
    with pytest.raises(TypeError, match="dtype=np.bool_"):
        venv.reset(options={"reset_mask": np.ones(3, np.int64)})
    with pytest.raises(ValueError, match="at least one True"):
        venv.reset(options={"reset_mask": np.zeros(3, np.bool_)})
    before = obs.copy()
    obs, _ = venv.reset(options={"reset_mask": np.array([True, False, True])})
    assert np.array_equal(obs[1], before[1]) and not np.array_equal(obs[0], before[0])
    with pytest.raises(fe.StateError, match="env 1"):
        venv.step(zero)
    venv.reset(options={"reset_mask": np.array([False, True, False])})
    venv.step(zero)


def test_unsupported_autoreset_mode_is_rejected() -> None:
    with pytest.raises(ValueError, match="autoreset_mode"):
        fe.FormationVectorEnv(2, "shape", autoreset_mode=AutoresetMode.NEXT_STEP)


def test_batch_is_bit_identical_to_single_envs_under_the_analytic_policy() -> None:
    venv = fe.FormationVectorEnv(4, "collinear", "acceleration")
    singles = [fe.FormationEnv("collinear", "acceleration") for _ in range(4)]
    vobs, _ = venv.reset(seed=100)
    sobs = np.stack([e.reset(seed=100 + i)[0] for i, e in enumerate(singles)])
    assert np.array_equal(vobs, sobs)
    vpol = fe.AVFPolicy(venv)
    spol = [fe.AVFPolicy(e) for e in singles]
    for _ in range(150):
        acts = vpol(vobs)
        assert np.array_equal(acts, np.stack([p(None) for p in spol]))
        vobs, vrew, *_ = venv.step(acts)
        steps = [e.step(a) for e, a in zip(singles, acts)]
        assert np.array_equal(vobs, np.stack([s[0] for s in steps]))
        assert np.array_equal(vrew, [s[1] for s in steps])


def test_bad_batched_actions_name_the_env_and_change_nothing() -> None:
    venv = fe.FormationVectorEnv(3, "shape")
    obs, _ = venv.reset(seed=1)
    a = np.zeros(venv.action_space.shape, np.float32)
    a[2, 4, 1] = np.nan
    with pytest.raises(fe.ActionError, match=r"action\[2\]: entry \[4, 1\] is NaN"):
        venv.step(a)
    with pytest.raises(fe.ActionError, match="shape"):
        venv.step(a[:2])
    again = fe.FormationVectorEnv(3, "shape")
    again.reset(seed=1)
    a[2, 4, 1] = 0.0
    assert same(venv.step(a), again.step(a))


def test_vector_env_pickles() -> None:
    venv = fe.FormationVectorEnv(2, "adaptive", "gains")
    venv.reset(seed=3)
    clone = pickle.loads(pickle.dumps(venv))
    a = np.full(venv.action_space.shape, 0.3, np.float32)
    assert same(venv.step(a), clone.step(a))


def test_returned_observations_are_never_written_again_unless_copy_is_off() -> None:
    venv = fe.FormationVectorEnv(3, "shape", "acceleration", max_episode_steps=2)
    zero = np.zeros(venv.action_space.shape, np.float32)
    first, _ = venv.reset(seed=1)
    handed = [first, venv.step(zero)[0], venv.step(zero)[0]]  # the second step truncates and autoresets
    kept = [a.copy() for a in handed]
    venv.reset(options={"reset_mask": np.array([True, False, True])})
    handed.append(venv.step(zero)[0])
    kept.append(handed[-1].copy())
    venv.step(zero)
    assert all(np.array_equal(a, b) for a, b in zip(handed, kept))
    assert len({id(a) for a in handed}) == len(handed)
    shared = fe.FormationVectorEnv(3, "shape", "acceleration", copy=False)
    shared.reset(seed=1)
    a, b = shared.step(zero)[0], shared.step(zero)[0]
    assert a is b or np.shares_memory(a, b)


def test_episode_metrics_where_an_episode_ends() -> None:
    """On the step that ends an episode every env form reports its statistics, the same
    numbers in the vector env (final_info), the SB3 adapter, a single env and PettingZoo."""
    from formation_env.envs import parallel_env

    steps, keys = 40, {"success", "reached", "time_to_target", "length", "time", "collisions", "obstacle_contacts",
                       "min_clearance", "min_robot_distance", "path_length", "control_effort",
                       "final_tracking_error", "mean_formation_error"}
    venv = fe.FormationVectorEnv(2, "cooperative", "residual", max_episode_steps=steps)
    venv.reset(seed=5)
    zero = np.zeros(venv.action_space.shape, np.float32)
    for _ in range(steps):
        _, _, _, truncated, info = venv.step(zero)
    assert truncated.all()
    stats = info["final_info"]["episode_metrics"]
    assert set(k for k in stats if not k.startswith("_")) == keys and stats["length"].tolist() == [steps, steps]
    single = fe.FormationEnv("cooperative", "residual", max_steps=steps)
    single.reset(seed=5)
    for _ in range(steps):
        _, _, terminated, truncated, sinfo = single.step(np.zeros(single.action_space.shape, np.float32))
    assert truncated and same(sinfo["episode_metrics"], {k: stats[k][0].item() for k in keys})
    par = parallel_env(scenario="cooperative", action_mode="residual", max_cycles=steps)
    par.reset(seed=5)
    while par.agents:
        _, _, _, _, pinfo = par.step({a: np.zeros(2, np.float32) for a in par.agents})
    undefined_as_none = {k: (None if isinstance(v, float) and v != v else v) for k, v in sinfo["episode_metrics"].items()}
    assert all(same(i["episode_metrics"], undefined_as_none) for i in pinfo.values())
    quick = fe.FormationVectorEnv(2, "cooperative", "residual", max_episode_steps=steps, episode_metrics=False)
    quick.reset(seed=5)
    for _ in range(steps):
        _, _, _, _, qinfo = quick.step(zero)
    assert "episode_metrics" not in qinfo["final_info"], "off: no statistics kept"
