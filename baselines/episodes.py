"""Running one evaluation episode and reading its metrics, plus the fingerprint of
its initial conditions that proves two policies were given the same episode."""

from __future__ import annotations

import hashlib
import json
import math
from typing import Any

import numpy as np

from baselines.eval_policies import EvalPolicy

#: Per-episode metrics, in table order: key → (column title, digits).
METRICS = {
    "return": ("return", 0),
    "success": ("success rate", 2),
    "time_to_target": ("time to target (s)", 1),
    "collisions": ("collisions", 2),
    "min_clearance": ("min clearance (m)", 1),
    "formation_error": ("formation error (m)", 2),
    "control_effort": ("control effort", 0),
}


def fingerprint(env: Any) -> str:
    """SHA-256 of the episode's generated scenario (course, targets' paths, spawn box,
    seed; not the analytic controller's profile) and its true initial robot and target
    states."""
    task = env.unwrapped.task if hasattr(env, "unwrapped") else env.task
    sim = task.simulator()
    h = hashlib.sha256()
    scenario = json.loads(task.scenario.to_json())
    # The controller's profile and rules are the policy, not the episode.
    for key in ("profile", "rules"):
        scenario["options"].pop(key, None)
    h.update(json.dumps(scenario, sort_keys=True).encode())
    for a in (sim.positions, sim.velocities, sim.target_positions, sim.target_velocities):
        h.update(np.ascontiguousarray(a, np.float64).tobytes())
    return h.hexdigest()


def run_episode(policy: EvalPolicy, env: Any, seed: int) -> dict[str, Any]:
    """One held-out episode of ``seed`` under ``policy``; metrics from the simulator's
    own run metrics (true state, not the noisy estimates)."""
    policy.begin(env)
    steps = 0
    total = 0.0
    if policy.kind == "parallel":
        obs, _ = env.reset(seed=seed)
        fp = fingerprint(env)
        while env.agents:
            obs, rewards, _, _, _ = env.step(policy.act(env, obs))
            # The robots' mean reward is the single-agent env's reward (team terms + mean individual terms).
            total += float(np.mean(list(rewards.values())))
            steps += 1
        task = env.task
    else:
        obs, _ = env.reset(seed=seed)
        fp = fingerprint(env)
        done = False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(policy.act(env, obs))
            total += float(reward)
            done = terminated or truncated
            steps += 1
        task = env.unwrapped.task
    m = task.simulator().metrics()
    reached = bool(m["reached"])
    return {
        "policy": policy.name,
        "seed": seed,
        "fingerprint": fp,
        "steps": steps,
        "return": total,
        "success": float(reached),
        "time_to_target": float(m["time_to_reach"]) if reached else math.nan,
        "collisions": float(m["robot_collisions"] + m["obstacle_penetrations"]),
        "min_clearance": math.nan if m["min_obstacle_clearance"] is None else float(m["min_obstacle_clearance"]),
        "formation_error": math.nan if m["mean_formation_error"] is None else float(m["mean_formation_error"]),
        "control_effort": float(m["control_effort"]),
    }
