"""What every per-task PettingZoo module shares: its own `metadata["name"]`, and the
`parallel_env` / `env` / `raw_env` constructors of MPE2's task modules."""

from __future__ import annotations

from typing import Any

from pettingzoo.utils.conversions import parallel_to_aec

from formation_env.envs.parallel_env import FormationParallelEnv


def task_class(family: str, name: str) -> type[FormationParallelEnv]:
    """A `FormationParallelEnv` subclass fixed to one task family, named `name`."""

    class TaskEnv(FormationParallelEnv):
        __doc__ = f"The `{family}` family as a PettingZoo ParallelEnv (`{name}`); arguments as FormationParallelEnv."
        metadata = {**FormationParallelEnv.metadata, "name": name}

        def __init__(self, action_mode: str = "acceleration", **kwargs: Any) -> None:
            if "scenario" in kwargs:
                raise ValueError(f"{name}: the task is the {family!r} family; use formation_env.envs.parallel_env(scenario=...) for another")
            super().__init__(family, action_mode, **kwargs)

    return TaskEnv


def constructors(family: str, name: str, module: str) -> tuple[type[FormationParallelEnv], Any, Any]:
    cls = task_class(family, name)
    # Found by pickle as `<module>.raw_env`.
    cls.__module__, cls.__name__, cls.__qualname__ = module, "raw_env", "raw_env"

    def parallel_env(**kwargs: Any) -> FormationParallelEnv:
        """The native parallel environment of this task."""
        return cls(**kwargs)

    def env(**kwargs: Any) -> Any:
        """The AEC form, through ``pettingzoo.utils.parallel_to_aec``."""
        return parallel_to_aec(cls(**kwargs))

    return cls, parallel_env, env
