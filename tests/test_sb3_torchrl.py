"""Training libraries: SB3's env checker, the SB3 VecEnv adapter against DummyVecEnv,
and TorchRL's GymWrapper."""

from __future__ import annotations

import numpy as np
import pytest

import formation_env as fe
from conftest import same

sb3 = pytest.importorskip("stable_baselines3")
from stable_baselines3.common.env_checker import check_env as sb3_check_env  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecCheckNan  # noqa: E402


@pytest.mark.parametrize("mode", ["acceleration", "residual", "gains"])
def test_sb3_check_env(mode: str) -> None:
    sb3_check_env(fe.FormationEnv("shape", mode), warn=True)


@pytest.mark.parametrize("scenario,mode", [("sensor_network", "acceleration"), ("u_trap", "residual"), ("cooperative", "gains")])
def test_sb3_adapter_equals_dummy_vec_env(scenario: str, mode: str) -> None:
    n = 3
    ours = VecCheckNan(fe.FormationSB3VecEnv(n, scenario, mode, max_episode_steps=40, info_reward_terms=True), raise_exception=True)
    lean = fe.FormationSB3VecEnv(n, scenario, mode, max_episode_steps=40)
    ref = DummyVecEnv([lambda: fe.FormationEnv(scenario, mode, max_steps=40) for _ in range(n)])
    ours.seed(9)
    ref.seed(9)
    lean.seed(9)
    assert np.array_equal(ours.reset(), ref.reset())
    lean.reset()
    rng = np.random.default_rng(0)
    dones_seen = 0
    for _ in range(100):
        a = rng.uniform(-1, 1, (n, *ours.action_space.shape)).astype(np.float32)
        o1, r1, d1, i1 = ours.step(a)
        o2, r2, d2, i2 = ref.step(a)
        o3, r3, d3, i3 = lean.step(a)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2) and np.array_equal(d1, d2)
        assert np.array_equal(o1, o3) and np.array_equal(r1, r3) and np.array_equal(d1, d3)
        # Without info_reward_terms: the same infos less the terms, which are in reward_terms.
        for x, y in zip(i2, i3):
            assert y.keys() == x.keys() - set(fe.envs.spec.TERM_KEYS)
            assert all(same(x[k], y[k]) for k in y)
        assert np.array_equal(lean.reward_terms, [[x[k] for k in fe.envs.spec.TERM_KEYS] for x in i2])
        assert r1.dtype == r2.dtype
        for x, y in zip(i1, i2):
            assert x.keys() == y.keys()
            for k in x:
                assert same(x[k], y[k]), k
        dones_seen += int(d1.sum())
    assert dones_seen >= n


def test_sb3_ppo_learns_a_few_steps_on_the_adapter() -> None:
    from stable_baselines3 import PPO

    venv = fe.FormationSB3VecEnv(4, "u_trap", "residual", max_episode_steps=64)
    model = PPO("MlpPolicy", venv, n_steps=32, batch_size=64, n_epochs=1, verbose=0, seed=0, device="cpu")
    model.learn(total_timesteps=256)
    action, _ = model.predict(venv.reset(), deterministic=True)
    assert action.shape == (4, 1, 2)
    venv.close()


def test_torchrl_gym_wrapper_specs() -> None:
    pytest.importorskip("torchrl")
    from torchrl.envs import GymWrapper
    from torchrl.envs.utils import check_env_specs

    env = GymWrapper(fe.FormationEnv("shape", "residual"))
    check_env_specs(env, seed=0)
    td = env.rollout(20)
    assert td["next", "reward"].shape == (20, 1)


def test_torchrl_reports_episode_metrics_where_episodes_end() -> None:
    pytest.importorskip("torchrl")
    import torch
    from torchrl.envs.utils import check_env_specs

    from formation_env.envs.torchrl_env import EPISODE_KEYS, FormationTorchRLEnv

    env = FormationTorchRLEnv(3, "u_trap", "residual", max_cycles=25)
    check_env_specs(env)
    td = env.rollout(25, break_when_any_done=False)
    m = td["next", "episode_metrics"]
    assert set(m.keys()) == set(EPISODE_KEYS)
    assert torch.isnan(m["length"][:, :-1]).all(), "NaN until an episode ends"
    assert m["length"][:, -1].tolist() == [25.0, 25.0, 25.0] and (m["collisions"][:, -1] == 0).all()
    quick = FormationTorchRLEnv(3, "u_trap", "residual", max_cycles=25, episode_metrics=False)
    check_env_specs(quick)
    assert "episode_metrics" not in quick.observation_spec.keys()


def test_sb3_infos_need_autoreset_and_outputs_are_checked() -> None:
    from gymnasium.vector import AutoresetMode

    from formation_env.envs import FormationVectorEnv

    v = FormationVectorEnv(2, "shape", "acceleration", autoreset_mode=AutoresetMode.DISABLED, copy=False)
    v.reset(seed=0)
    a = np.zeros(v.action_space.shape, np.float32)
    with pytest.raises(ValueError, match="sb3_infos"):
        v._step_native(a, sb3_infos=True)
    b = v.batch
    bufs = (v._obs, v._final_obs, v._reward, v._agent_reward, v._alive, v._terms, v._terminated, v._truncated, v._success, v._reset)
    with pytest.raises(Exception, match="state"):
        b.step(a, False, *bufs, state=np.zeros((2, 3), np.float32))
    # The env is still usable, and the optional outputs equal the separate calls.
    state = np.zeros((2, b.state_dim), np.float32)
    episodes = np.zeros((2, len(fe._core.episode_keys())), np.float32)
    assert b.step(a, False, *bufs, state=state, episodes=episodes) is None
    assert np.array_equal(state, b.states()) and np.isnan(episodes).all()
    with pytest.raises(Exception, match="final_state"):
        b.step(a, False, *bufs, final_state=np.zeros((2, 3), np.float32))
    n = bufs[4].shape[1]
    flags = (np.zeros((2, n), bool), np.zeros((2, n), bool), np.zeros((2, n + 1), bool), np.zeros(2, bool))
    before = b.states()
    with pytest.raises(Exception, match=r"agent_done\[2\]"):
        b.step(a, False, *bufs, agent_done=flags)
    assert np.array_equal(b.states(), before), "a bad output buffer is found before the step"
    with pytest.raises(Exception, match="obs: must be a C-contiguous"):
        b.step(a, False, np.asfortranarray(np.zeros(bufs[0].shape, np.float32)), *bufs[1:])
    lean = fe.FormationSB3VecEnv(2, "shape", "acceleration")
    lean.reset()
    lean.step(a)
    with pytest.raises(ValueError):
        lean.reward_terms[0, 0] = 1.0
    with pytest.raises(TypeError, match="info_reward_terms"):
        fe.FormationSB3VecEnv(2, "shape", info_reward_terms="yes")
