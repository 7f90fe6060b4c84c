#!/usr/bin/env python3
"""Renders the pictures of the docs into docs/img/: one frame of every environment family
under the analytic controller (robust profile, episode seed 0, a third of the way into the
episode) and the figure of one dissertation preset. Needs the `render` extra."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import formation_env as fe  # noqa: E402
from formation_env.runner import run_scenario  # noqa: E402

OUT = Path(__file__).resolve().parent.parent / "docs" / "img"
IDS = {
    "shape": "formation_env/ShapeFormation-v0",
    "collinear": "formation_env/CollinearFormation-v0",
    "u_trap": "formation_env/UTrapEscape-v0",
    "cooperative": "formation_env/CooperativeFormation-v0",
    "adaptive": "formation_env/AdaptivePassage-v0",
    "sensor_network": "formation_env/SensorNetwork-v0",
}


def frame(family: str) -> None:
    import gymnasium as gym

    env = gym.make(IDS[family], action_mode="residual", profile="robust", render_mode="rgb_array", render_size=(320, 320))
    policy = fe.AVFPolicy(env.unwrapped, profile="robust")
    obs, _ = env.reset(seed=0)
    for _ in range(env.unwrapped.task.max_steps // 3):
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        if terminated or truncated:
            break
    plt.imsave(OUT / f"env_{family}.png", env.render())
    env.close()


if __name__ == "__main__":
    OUT.mkdir(parents=True, exist_ok=True)
    for family in IDS:
        frame(family)
    run_scenario("ch3_leader_trap", overrides={"options.profile": "robust"}).write_plot(OUT / "ch3_leader_trap_robust.png")
    print(f"written to {OUT}")
