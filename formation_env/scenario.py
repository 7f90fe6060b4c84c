"""Scenario loading: preset names resolve to the TOML files shipped in ``scenarios/``."""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from formation_env._core import Scenario

PRESET_DIR = Path(__file__).resolve().parent / "scenarios"


@dataclass(frozen=True)
class PresetInfo:
    """A shipped preset: its name, the path of its TOML file and its description."""

    name: str
    path: Path
    description: str


def preset_names() -> list[str]:
    """Names of the shipped presets, sorted."""
    return sorted(p.stem for p in PRESET_DIR.glob("*.toml"))


def presets() -> list[PresetInfo]:
    """The shipped presets with their descriptions."""
    out = []
    for name in preset_names():
        path = PRESET_DIR / f"{name}.toml"
        out.append(PresetInfo(name, path, load_scenario(path).description))
    return out


def resolve(name_or_path: str | os.PathLike[str]) -> Path:
    """The file a preset name or a path refers to; a clear error if neither exists."""
    p = Path(name_or_path)
    if p.suffix == ".toml" or p.exists():
        if not p.is_file():
            raise FileNotFoundError(f"scenario file not found: {p}")
        return p
    preset = PRESET_DIR / f"{name_or_path}.toml"
    if preset.is_file():
        return preset
    known = ", ".join(preset_names()) or "(none installed)"
    raise FileNotFoundError(f"unknown scenario {str(name_or_path)!r}: not a file and not a preset; presets: {known}")


def _override_pairs(overrides: Mapping[str, object] | Iterable[str] | None) -> list[tuple[str, str]]:
    if overrides is None:
        return []
    if isinstance(overrides, Mapping):
        return [(str(k), _toml_literal(v)) for k, v in overrides.items()]
    pairs = []
    for item in overrides:
        key, sep, value = str(item).partition("=")
        if not sep or not key.strip():
            raise ValueError(f"override {item!r}: expected KEY=VALUE, e.g. gains.target_attraction=4")
        pairs.append((key.strip(), value.strip()))
    return pairs


def _toml_literal(v: object) -> str:
    """A Python value as TOML: numbers (numpy's too), strings, booleans, lists, tables."""
    import numbers

    import numpy as np

    if isinstance(v, (bool, np.bool_)):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, numbers.Integral):
        return str(int(v))
    if isinstance(v, numbers.Real):
        x = float(v)
        if not math.isfinite(x):
            return "nan" if math.isnan(x) else ("inf" if x > 0 else "-inf")
        return repr(x)
    if isinstance(v, np.ndarray):
        return _toml_literal(v.tolist())
    if isinstance(v, Mapping):
        return "{ " + ", ".join(f"{_toml_key(k)} = {_toml_literal(x)}" for k, x in v.items()) + " }"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_literal(x) for x in v) + "]"
    raise ValueError(f"override value {v!r}: {type(v).__name__} has no TOML form; use a number, string, bool, list or dict")


def _toml_key(k: object) -> str:
    k = str(k)
    return k if k.replace("_", "").replace("-", "").isalnum() else json.dumps(k)


def load_scenario(
    name_or_path: str | os.PathLike[str] | Scenario | Mapping[str, str],
    overrides: Mapping[str, object] | Iterable[str] | None = None,
) -> Scenario:
    """Loads a preset by name (``"ch2_trap_rotational"``) or a TOML file by path.

    ``overrides`` set scenario fields by dotted key, as a mapping
    (``{"gains.target_attraction": 4}``) or ``"KEY=VALUE"`` strings (``"options.rotational_field=false"``);
    values may be numbers (numpy's too), strings, booleans, lists and dicts (tables).
    Errors are :class:`ScenarioError` (a ``ValueError``) naming the field and its line.
    """
    if isinstance(name_or_path, Scenario):
        if overrides is None:
            return name_or_path
        return Scenario.from_toml(name_or_path.text, name_or_path.source, _override_pairs(overrides))
    if isinstance(name_or_path, Mapping):
        # The JSON-able form of a Scenario in an env spec: {"toml": text, "source": name}.
        if "toml" not in name_or_path:
            raise ValueError(f"scenario = {dict(name_or_path)!r}: a mapping must give the scenario's TOML text as 'toml'")
        return Scenario.from_toml(str(name_or_path["toml"]), str(name_or_path.get("source", "<spec>")), _override_pairs(overrides))
    path = resolve(name_or_path)
    text = path.read_text(encoding="utf-8")
    return Scenario.from_toml(text, str(path), _override_pairs(overrides))
