"""The single-agent Gymnasium env: API conformance on every id and action mode,
seeding, pickling, and clear errors for bad actions."""

from __future__ import annotations

import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.error import ResetNeeded
from gymnasium.utils.env_checker import check_env, data_equivalence

import formation_env as fe
from conftest import same
from formation_env.envs.spec import TERM_KEYS

IDS = fe.env_ids()
MODES = ["acceleration", "residual", "gains"]


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("env_id", IDS)
def test_check_env_warnings_as_errors(env_id: str, mode: str) -> None:
    env = gym.make(env_id, action_mode=mode, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


@pytest.mark.parametrize("env_id", IDS)
def test_passive_checker_is_clean(env_id: str) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id)
        obs, info = env.reset(seed=0)
        assert obs in env.observation_space and info == {}
        for _ in range(5):
            obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
            assert isinstance(reward, float) and obs in env.observation_space
            assert set(info) == {*TERM_KEYS, "is_success"}
        env.close()


def test_registry_time_limits_match_the_families() -> None:
    for env_id, family in fe.envs.FAMILY_IDS.items():
        spec = gym.spec(env_id)
        assert spec.kwargs == {"scenario": family}
        assert spec.max_episode_steps == fe._core.family_info(family)[3]
        assert spec.vector_entry_point.endswith("FormationVectorEnv")


def test_reset_needed_before_reset() -> None:
    env = gym.make("formation_env/UTrapEscape-v0")
    with pytest.raises(ResetNeeded):
        env.step(env.action_space.sample())
    raw = fe.FormationEnv("u_trap")
    with pytest.raises(ResetNeeded, match="reset"):
        raw.step(raw.action_space.sample())


def rollout(env: gym.Env, seed: int, steps: int, action_seed: int = 0) -> list:
    rng = np.random.default_rng(action_seed)
    out = [env.reset(seed=seed)]
    for _ in range(steps):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        step = env.step(a)
        out.append(step)
        if step[2] or step[3]:
            out.append(env.reset())
    return out


@pytest.mark.parametrize("env_id", ["formation_env/ShapeFormation-v0", "formation_env/SensorNetwork-v0"])
def test_reset_seed_determinism_over_50_steps(env_id: str) -> None:
    a = rollout(gym.make(env_id), seed=7, steps=50)
    b = rollout(gym.make(env_id), seed=7, steps=50)
    assert same(a, b)
    c = rollout(gym.make(env_id), seed=8, steps=50)
    assert not data_equivalence(a[0], c[0])


def test_unseeded_resets_continue_the_seeded_stream() -> None:
    env = fe.FormationEnv("shape")
    first = env.reset(seed=3)[0]
    second = env.reset()[0]
    assert not np.array_equal(first, second)
    again = fe.FormationEnv("shape")
    assert np.array_equal(again.reset(seed=3)[0], first)
    assert np.array_equal(again.reset()[0], second)


def test_train_and_eval_splits_differ() -> None:
    train = fe.FormationEnv("shape", split="train")
    evalu = fe.FormationEnv("shape", split="eval")
    train.reset(seed=0)
    evalu.reset(seed=0)
    assert train.task.scenario.text != evalu.task.scenario.text


def test_pickle_continues_bit_identically() -> None:
    env = fe.FormationEnv("cooperative", "residual")
    env.reset(seed=11)
    rng = np.random.default_rng(1)
    for _ in range(20):
        env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
    clone = pickle.loads(pickle.dumps(env))
    actions = rng.uniform(-1, 1, (50, *env.action_space.shape)).astype(np.float32)
    a = [env.step(x) for x in actions]
    b = [clone.step(x) for x in actions]
    assert same(a, b)
    assert same(env.reset(), clone.reset())


def test_close_twice() -> None:
    env = gym.make("formation_env/UTrapEscape-v0", render_mode="rgb_array")
    env.reset(seed=0)
    env.close()
    env.close()


@pytest.mark.parametrize("mode", MODES)
def test_bad_actions_raise_clear_errors_and_leave_the_env_usable(mode: str) -> None:
    env = fe.FormationEnv("shape", mode)
    ref = fe.FormationEnv("shape", mode)
    env.reset(seed=5)
    ref.reset(seed=5)
    shape = env.action_space.shape
    good = np.full(shape, 0.25, np.float32)
    env.step(good)
    ref.step(good)
    bad_shape = np.zeros((shape[0] + 1, *shape[1:]), np.float32)
    with pytest.raises(fe.ActionError, match=r"action: expected a float32 array of shape .* got shape"):
        env.step(bad_shape)
    for value in (np.nan, np.inf, -np.inf):
        bad = good.copy()
        bad.flat[1] = value
        with pytest.raises(fe.ActionError, match=r"must be a finite number in \[-1, 1\]"):
            env.step(bad)
    with pytest.raises(fe.ActionError, match="got dtype int64"):
        env.step(np.zeros(shape, np.int64))
    with pytest.raises(fe.ActionError, match=r"got shape \(\)"):
        env.step("left")
    assert same(env.step(good), ref.step(good))


def test_float64_actions_are_accepted_like_float32() -> None:
    a, b = fe.FormationEnv("u_trap"), fe.FormationEnv("u_trap")
    a.reset(seed=1)
    b.reset(seed=1)
    x = np.array([[0.5, -0.25]])
    assert same(a.step(x), b.step(x.astype(np.float32)))


def test_bad_arguments_name_the_argument() -> None:
    with pytest.raises(ValueError, match="action_mode = 'torque'"):
        fe.FormationEnv("shape", "torque")
    with pytest.raises(ValueError, match="neighbours = -1"):
        fe.FormationEnv("shape", neighbours=-1)
    with pytest.raises(ValueError, match="unknown reward weight \"speed\""):
        fe.FormationEnv("shape", reward_weights={"speed": 1.0})
    with pytest.raises(ValueError, match="sensing_radius = 0"):
        fe.FormationEnv("shape", sensing_radius=0.0)
    with pytest.raises(ValueError, match="split"):
        fe.FormationEnv("shape", split="test")
    with pytest.raises(FileNotFoundError, match="unknown scenario"):
        fe.FormationEnv("no_such_family_or_preset")


def test_observation_layout_and_reward_terms() -> None:
    env = fe.FormationEnv("shape", neighbours=3, obstacles=2, include_avf=True)
    flat, _ = env.reset(seed=2)
    assert flat.shape == (9 * (19 + 5 * 3 + 3 * 2 + 2),)
    obs = flat.reshape(9, -1)
    assert np.all(obs[:, 16] == 1.0)  # alive
    assert np.all(obs[:, 6] == 1.0)  # target present
    assert np.all(obs[:, 13] + obs[:, 14] + obs[:, 15] == 1.0)  # exactly one role
    assert obs[:, 13].sum() == 1.0  # one leader
    mask = obs[:, 19 + 4 : 19 + 15 : 5]
    assert set(np.unique(mask)) <= {0.0, 1.0}
    avf = env.task.avf_action()
    np.testing.assert_allclose(obs[:, -2:], avf, atol=1e-6)
    _, reward, _, _, info = env.step(np.zeros((9, 2), np.float32))
    assert reward == pytest.approx(sum(info[k] for k in TERM_KEYS))
    assert all(info[k] <= 0.0 for k in TERM_KEYS)
