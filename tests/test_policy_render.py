"""AVFPolicy against the simulator's own analytic run, and rendering (frames, video)."""

from __future__ import annotations

import numpy as np
import pytest

import formation_env as fe

FAMILIES = ["shape", "collinear", "u_trap", "cooperative", "adaptive", "sensor_network"]


def analytic_positions(task: fe._core.Task, steps: int) -> list[np.ndarray]:
    sim = fe.Simulator(task.scenario, seed=task.episode_seed)
    out = []
    for _ in range(steps):
        sim.step_avf()
        out.append(sim.positions)
    return out


@pytest.mark.parametrize("family", FAMILIES)
@pytest.mark.parametrize("mode", ["residual", "gains"])
def test_zero_action_is_exactly_the_analytic_episode(family: str, mode: str) -> None:
    env = fe.FormationEnv(family, mode, terminate_on_success=False)
    env.reset(seed=31)
    ref = analytic_positions(env.task, 300)
    policy = fe.AVFPolicy(env)
    for k in range(300):
        action = policy(None)
        assert not action.any()
        env.step(action)
        assert np.array_equal(env.task.positions, ref[k]), f"{family} {mode}: step {k}"


@pytest.mark.parametrize("family", FAMILIES)
def test_acceleration_policy_reproduces_the_analytic_run(family: str) -> None:
    # float32 actions round the analytic u, so positions agree to float32 precision.
    env = fe.FormationEnv(family, "acceleration", terminate_on_success=False)
    env.reset(seed=32)
    ref = analytic_positions(env.task, 200)
    policy = fe.AVFPolicy(env)
    obs = None
    for k in range(200):
        action, _ = policy.predict(obs)
        assert action in env.action_space
        obs, *_ = env.step(action)
        np.testing.assert_allclose(env.task.positions, ref[k], atol=2e-3, err_msg=f"step {k}")


def test_avf_policy_reaches_the_target_in_the_u_trap_under_the_robust_profile() -> None:
    env = fe.FormationEnv("u_trap", "residual", profile="robust")
    obs, _ = env.reset(seed=0)
    policy = fe.AVFPolicy(env, profile="robust")
    assert policy.profile == env.profile == "robust"
    for _ in range(env.task.max_steps):
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            break
    assert terminated and info["is_success"]


def test_avf_policy_names_the_profile_it_runs() -> None:
    env = fe.FormationEnv("u_trap", "residual")
    assert env.profile == "dissertation", "the dissertation's controller is the default"
    assert fe.AVFPolicy(env).profile == "dissertation"
    with pytest.raises(ValueError, match="runs the 'dissertation' controller; make the environment with profile='robust'"):
        fe.AVFPolicy(env, profile="robust")
    with pytest.raises(ValueError, match="profile = 'fast': must be 'dissertation' or 'robust'"):
        fe.AVFPolicy(env, profile="fast")
    with pytest.raises(ValueError, match='profile = "fast": must be "dissertation" or "robust"'):
        fe.FormationEnv("u_trap", "residual", profile="fast")
    with pytest.raises(ValueError, match="not a rule; the rules are escape_traps"):
        fe.FormationEnv("shape", rules={"no_such_rule": True})
    v = fe.FormationVectorEnv(2, "u_trap", "residual", profile="robust")
    assert v.profile == "robust" and fe.AVFPolicy(v, profile="robust").profile == "robust"


def test_avf_policy_rejects_other_envs() -> None:
    import gymnasium as gym

    with pytest.raises(TypeError, match="not a formation_env environment"):
        fe.AVFPolicy(gym.make("CartPole-v1"))


def test_rgb_array_frames_show_the_scene() -> None:
    env = fe.FormationEnv("shape", render_mode="rgb_array", render_size=(320, 240))
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    for _ in range(30):
        env.step(np.zeros(env.action_space.shape, np.float32))
    frame = env.render()
    assert not np.array_equal(first, frame)
    colours = {tuple(c) for c in frame.reshape(-1, 3)[:: 7]}
    assert (250, 250, 247) in colours  # background
    assert len(colours) > 20  # robots, trail, target, obstacles, anti-aliasing


def test_no_window_is_opened_at_construction() -> None:
    env = fe.FormationEnv("shape", render_mode="human")
    assert env._window is None
    env.close()


def test_record_video(tmp_path) -> None:
    pytest.importorskip("moviepy")
    import gymnasium as gym
    from gymnasium.wrappers import RecordVideo

    env = RecordVideo(gym.make("formation_env/UTrapEscape-v0", render_mode="rgb_array", max_episode_steps=30),
                      str(tmp_path), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    for _ in range(30):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            break
    env.close()
    videos = list(tmp_path.glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000
