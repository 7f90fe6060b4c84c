"""Gymnasium registration of the versioned ids (done on ``import formation_env``)."""

from __future__ import annotations

import gymnasium as gym

from formation_env._core import family_info

ENTRY_POINT = "formation_env.envs.formation_env:FormationEnv"
VECTOR_ENTRY_POINT = "formation_env.envs.vector_env:FormationVectorEnv"

#: Registered id → randomized task family.
FAMILY_IDS = {
    "formation_env/ShapeFormation-v0": "shape",
    "formation_env/CollinearFormation-v0": "collinear",
    "formation_env/UTrapEscape-v0": "u_trap",
    "formation_env/CooperativeFormation-v0": "cooperative",
    "formation_env/AdaptivePassage-v0": "adaptive",
    "formation_env/SensorNetwork-v0": "sensor_network",
}
#: The configurable id: any scenario, family, preset or file (default: the shape family).
CONFIGURABLE_ID = "formation_env/Formation-v0"


def env_ids() -> list[str]:
    """The registered Gymnasium ids: the configurable one first, then one per task family."""
    return [CONFIGURABLE_ID, *FAMILY_IDS]


def register_envs() -> None:
    """Registers every id once (a second import does not re-register)."""
    if CONFIGURABLE_ID not in gym.registry:
        gym.register(id=CONFIGURABLE_ID, entry_point=ENTRY_POINT, vector_entry_point=VECTOR_ENTRY_POINT)
    for env_id, family in FAMILY_IDS.items():
        if env_id not in gym.registry:
            steps = family_info(family)[3]
            gym.register(
                id=env_id,
                entry_point=ENTRY_POINT,
                vector_entry_point=VECTOR_ENTRY_POINT,
                max_episode_steps=steps,
                kwargs={"scenario": family},
            )
