"""formation_env: fast robot-swarm formation simulator with the AVF controller of
A. D. Dang (2017), as Gymnasium and PettingZoo environments.
"""

from formation_env._core import (
    ActionError,
    InternalError,
    Scenario,
    ScenarioError,
    Simulator,
    StateError,
    __version__,
    default_gains,
)
from formation_env.scenario import PRESET_DIR, load_scenario, preset_names, presets
from formation_env.envs import FormationEnv, FormationParallelEnv, FormationVectorEnv, env_ids, register_envs
from formation_env.memory import keep_freed_memory
from formation_env.policies import AVFPolicy

from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the SB3 adapter needs the `train` extra: imported on first use below
    from formation_env.envs.sb3_vec_env import FormationSB3VecEnv

register_envs()


def __getattr__(name: str) -> object:
    # The SB3 adapter needs the `train` extra, so it is imported on first use.
    if name == "FormationSB3VecEnv":
        from formation_env.envs.sb3_vec_env import FormationSB3VecEnv

        return FormationSB3VecEnv
    raise AttributeError(f"module 'formation_env' has no attribute {name!r}")


__all__ = [
    "AVFPolicy",
    "ActionError",
    "FormationEnv",
    "FormationParallelEnv",
    "FormationSB3VecEnv",
    "FormationVectorEnv",
    "InternalError",
    "PRESET_DIR",
    "Scenario",
    "ScenarioError",
    "Simulator",
    "StateError",
    "__version__",
    "default_gains",
    "env_ids",
    "keep_freed_memory",
    "load_scenario",
    "preset_names",
    "presets",
    "register_envs",
]
