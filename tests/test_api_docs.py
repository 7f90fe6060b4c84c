"""Every public class, function, method and property of the package's API has a
docstring, so ``help()`` on each says what it is.

The walk: the names in ``__all__`` of the public modules (every public name of a module
without ``__all__``), the native classes of ``formation_env._core`` and the optional
TorchRL / SB3 adapters; for each class, the public methods and properties in its own
``__dict__`` (and in those of its formation_env base classes), never those inherited from
gymnasium, PettingZoo, TorchRL or SB3. Names starting with ``_`` are private. Objects
defined outside formation_env (re-exported third-party names) are not checked.
"""

from __future__ import annotations

import importlib
import importlib.util
import inspect
import types
from typing import Any, Iterator

import formation_env._core as _core

MODULES = [
    "formation_env",
    "formation_env.envs",
    "formation_env.pettingzoo",
    "formation_env.policies",
    "formation_env.scenario",
    "formation_env.runner",
]
CORE_CLASSES = ["Scenario", "Simulator", "TaskSpec", "Task", "Batch"]
OPTIONAL_CLASSES = [
    ("torchrl", "formation_env.envs.torchrl_env", "FormationTorchRLEnv"),
    ("stable_baselines3", "formation_env.envs.sb3_vec_env", "FormationSB3VecEnv"),
]


def _ours(obj: Any) -> bool:
    """Defined by formation_env (the native exceptions report the module ``_core``)."""
    module = getattr(obj, "__module__", None) or ""
    if module.startswith("formation_env"):
        return True
    name = getattr(obj, "__name__", "")
    return bool(name) and getattr(_core, name, None) is obj


def _public_names(module: types.ModuleType) -> list[str]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    return [n for n in names if not n.startswith("_")]


def _members(cls: type) -> Iterator[tuple[str, Any]]:
    """The public methods and properties `cls` (or a formation_env base) defines itself."""
    for owner in cls.__mro__:
        if owner is object or not _ours(owner):
            continue
        for name, attr in vars(owner).items():
            if name.startswith("_"):
                continue
            if isinstance(attr, (staticmethod, classmethod)):
                attr = attr.__func__
            if isinstance(attr, (property, types.GetSetDescriptorType, types.MemberDescriptorType)):
                yield f"{owner.__qualname__}.{name}", attr
            elif inspect.isfunction(attr) or inspect.isroutine(attr):
                yield f"{owner.__qualname__}.{name}", attr
            elif hasattr(attr, "__set_name__") and hasattr(attr, "__get__") and hasattr(attr, "func"):
                yield f"{owner.__qualname__}.{name}", attr  # functools.cached_property


def api_objects() -> dict[str, Any]:
    """Qualified name → object, for every checked class, function, method and property."""
    found: dict[str, Any] = {}
    seen: set[int] = set()

    def add(label: str, obj: Any) -> None:
        if id(obj) in seen:
            return
        seen.add(id(obj))
        found[label] = obj
        if inspect.isclass(obj):
            for member_label, member in _members(obj):
                if id(member) not in seen:
                    seen.add(id(member))
                    found[f"{obj.__module__}.{member_label}"] = member

    def walk(module: types.ModuleType) -> None:
        for name in _public_names(module):
            obj = getattr(module, name)
            if isinstance(obj, types.ModuleType):
                if obj.__name__.startswith(module.__name__ + "."):
                    walk(obj)
                continue
            if (inspect.isclass(obj) or inspect.isroutine(obj)) and _ours(obj):
                add(f"{module.__name__}.{name}", obj)

    for name in MODULES:
        walk(importlib.import_module(name))
    for name in CORE_CLASSES:
        add(f"formation_env._core.{name}", getattr(_core, name))
    for dependency, module_name, name in OPTIONAL_CLASSES:
        if importlib.util.find_spec(dependency) is not None:
            add(f"{module_name}.{name}", getattr(importlib.import_module(module_name), name))
    return found


def _doc(obj: Any) -> str:
    doc = getattr(obj, "__doc__", None)
    return doc.strip() if isinstance(doc, str) else ""


def test_every_public_object_has_a_docstring() -> None:
    objects = api_objects()
    missing = sorted(label for label, obj in objects.items() if not _doc(obj))
    assert not missing, f"{len(missing)} of {len(objects)} public objects lack a docstring:\n  " + "\n  ".join(missing)


def test_the_walk_reaches_the_api() -> None:
    objects = api_objects()
    # A walk that finds nothing would pass vacuously: spot-check that it reaches each kind.
    for label in [
        "formation_env.FormationEnv",
        "formation_env.envs.formation_env.FormationEnv.step",
        "formation_env._core.Scenario.from_toml",
        "formation_env._core.Simulator.positions",
        "formation_env._core.Batch.step",
        "formation_env.pettingzoo.shape_v0.parallel_env",
        "formation_env.runner.run_scenario",
        "formation_env.policies.AVFPolicy.predict",
    ]:
        assert label in objects, label
    assert len(objects) > 150, len(objects)
