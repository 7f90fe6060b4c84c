"""What every environment shares: turning env arguments into a native ``TaskSpec``,
the spaces, the info keys, and seeding a native episode stream from ``np_random``."""

from __future__ import annotations

import dataclasses
import os
import warnings
from typing import Any, Mapping

import numpy as np
from gymnasium import spaces
from gymnasium.envs.registration import EnvSpec

from formation_env._core import OBS_LIMIT, Scenario, TaskSpec, families, reward_terms
from formation_env.scenario import load_scenario

ACTION_MODES = ("acceleration", "residual", "gains")
TERMS = tuple(reward_terms())
#: Info keys of every step: one per reward term, then success.
TERM_KEYS = tuple(f"reward_{t}" for t in TERMS)
#: Largest stream seed drawn from ``np_random`` (the native RNG takes 64 bits).
SEED_BOUND = 2**63


def render_modes() -> list[str]:
    """The render modes this install can serve: `"human"` shows frames in a matplotlib
    window, so it is offered only where matplotlib (the `render` extra) is installed."""
    import importlib.util

    try:
        found = importlib.util.find_spec("matplotlib") is not None
    except (ImportError, ValueError):  # blocked or broken: not usable either
        found = False
    return ["rgb_array", "human"] if found else ["rgb_array"]


def check_arguments(options: Mapping[str, Any], env: str, own: tuple[str, ...], taken: tuple[str, ...] = ("trail_length",)) -> None:
    """Unknown keyword arguments are a `ValueError` naming them and every valid one:
    the env's own (`own`) and those of `task_spec` it does not set itself (`taken`)."""
    import inspect

    valid = sorted({*own, *(p for p in inspect.signature(task_spec).parameters if p not in taken)})
    unknown = sorted(k for k in options if k not in valid)
    if unknown:
        raise ValueError(f"{env}: unknown argument(s) {unknown}; the arguments are {', '.join(valid)}")


def jsonable_scenario(scenario: Any) -> Any:
    """A `Scenario` as the JSON-able `{"toml": ..., "source": ...}` that `load_scenario`
    reads back (an env spec's `to_json`); anything else unchanged."""
    if isinstance(scenario, Scenario):
        return {"toml": scenario.text, "source": scenario.source}
    return scenario


class JsonableSpec:
    """Mixin of the envs: `spec` keeps a Scenario object of its kwargs as its TOML text,
    so `spec.to_json()` works and `gym.make(spec)` rebuilds the same env."""

    _spec: EnvSpec | None = None

    @property
    def spec(self) -> EnvSpec | None:
        """The registry spec (None if made directly); a Scenario in its kwargs is kept as its TOML text."""
        return self._spec

    @spec.setter
    def spec(self, value: EnvSpec | None) -> None:
        if value is not None and isinstance(value.kwargs.get("scenario"), Scenario):
            value = dataclasses.replace(value, kwargs={**value.kwargs, "scenario": jsonable_scenario(value.kwargs["scenario"])})
        self._spec = value


def task_spec(
    scenario: str | os.PathLike[str] | Scenario | Mapping[str, str] = "shape",
    action_mode: str = "acceleration",
    *,
    robots: int | None = None,
    split: str = "train",
    overrides: Mapping[str, object] | None = None,
    neighbours: int = 6,
    obstacles: int = 4,
    sensing_radius: float = 150.0,
    obstacle_radius: float = 60.0,
    position_scale: float = 100.0,
    include_avf: bool = False,
    reward_weights: Mapping[str, float] | None = None,
    residual_scale: float = 0.5,
    gain_range: float = 4.0,
    terminate_on_success: bool | None = None,
    max_steps: int | None = None,
    per_robot_gains: bool = False,
    trail_length: int = 0,
    profile: str | None = None,
    rules: Mapping[str, bool] | None = None,
    episode_metrics: bool = True,
) -> TaskSpec:
    """The native task settings; ``scenario`` is a family name, preset name, path or
    :class:`Scenario`. ``profile`` (``"dissertation"``, the default, or ``"robust"``) and
    ``rules`` (rule name → on) choose the analytic controller the residual and gains
    modes build on and ``AVFPolicy`` runs; for a scenario file they override its
    ``options.profile`` and ``[options.rules]``. ``episode_metrics`` keeps the run metrics
    that ``info["episode_metrics"]`` reports when an episode ends (off: about 5 % faster
    batched steps, no such info). Errors name the argument and its allowed values."""
    if action_mode not in ACTION_MODES:
        raise ValueError(f"action_mode = {action_mode!r}: must be one of {', '.join(map(repr, ACTION_MODES))}")
    for name, value in (("neighbours", neighbours), ("obstacles", obstacles), ("trail_length", trail_length)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 0:
            raise ValueError(f"{name} = {value!r}: must be an integer >= 0")
    if max_steps is not None and (not isinstance(max_steps, (int, np.integer)) or max_steps < 1):
        raise ValueError(f"max_episode_steps = {max_steps!r}: must be an integer >= 1 or None")
    if robots is not None and (not isinstance(robots, (int, np.integer)) or isinstance(robots, bool) or robots < 1):
        raise ValueError(f"robots = {robots!r}: must be an integer >= 1 or None (the family's default)")
    common: dict[str, Any] = dict(
        split=split,
        action_mode=action_mode,
        residual_scale=float(residual_scale),
        gain_range=float(gain_range),
        per_robot_gains=per_robot_gains,
        neighbours=int(neighbours),
        obstacles=int(obstacles),
        sensing_radius=float(sensing_radius),
        obstacle_radius=float(obstacle_radius),
        position_scale=float(position_scale),
        include_avf=bool(include_avf),
        reward=dict(reward_weights) if reward_weights is not None else None,
        max_steps=None if max_steps is None else int(max_steps),
        terminate_on_success=terminate_on_success,
        trail_len=int(trail_length),
        profile=profile,
        rules=dict(rules) if rules is not None else None,
        episode_metrics=bool(episode_metrics),
    )
    if isinstance(scenario, str) and scenario in families():
        if overrides:
            raise ValueError(f"overrides: only for a scenario file or preset, not the randomized family {scenario!r}")
        return TaskSpec(family=scenario, robots=robots, **common)
    if robots is not None:
        raise ValueError("robots: only for a randomized family; set [robots] in the scenario file instead")
    return TaskSpec(scenario=load_scenario(scenario, overrides), **common)


def observation_space(*shape: int) -> spaces.Box:
    return spaces.Box(-OBS_LIMIT, OBS_LIMIT, shape=shape, dtype=np.float32)


def action_space(shape: list[int]) -> spaces.Box:
    return spaces.Box(-1.0, 1.0, shape=tuple(shape), dtype=np.float32)


def stream_seed(rng: np.random.Generator) -> int:
    """The native episode stream's seed, drawn once from a gymnasium ``np_random``."""
    return int(rng.integers(0, SEED_BOUND))


def as_array(action: Any) -> np.ndarray:
    """Lists and scalars become arrays; arrays pass through for the native check."""
    return action if type(action) is np.ndarray else np.asarray(action)


def check_reset_options(options: Mapping[str, Any] | None, allowed: tuple[str, ...] = (), strict: bool = True) -> None:
    """Unknown ``reset(options=...)`` keys are errors naming the key and the allowed ones;
    with ``strict=False`` a warning (PettingZoo's API test passes arbitrary options)."""
    if not options:
        return
    unknown = sorted(str(k) for k in options if k not in allowed)
    if unknown:
        takes = ", ".join(repr(a) for a in allowed) if allowed else "none"
        msg = f"reset(options=...): unknown option(s) {unknown}; this environment takes: {takes}"
        if strict:
            raise ValueError(msg)
        warnings.warn(msg + " (ignored)", UserWarning, stacklevel=3)
