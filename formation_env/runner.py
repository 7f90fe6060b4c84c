"""Running the analytic controller on a scenario: the shared core of `formation-env run`
and `formation-env reproduce`."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

from formation_env._core import Scenario, Simulator
from formation_env.scenario import load_scenario


@dataclass
class RunResult:
    """One run of `run_scenario`: its seed, steps, duration (s), metrics, trajectory,
    obstacles and evaluated ``[[expect]]`` tables."""

    scenario: Scenario
    seed: int
    steps: int
    duration: float
    metrics: dict
    trajectory: dict
    obstacles: list[dict]
    expectations: list[dict] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Every evaluated expectation passed (True when there are none)."""
        return all(e["pass"] for e in self.expectations)

    def summary(self) -> dict:
        """The JSON document of scenario-format.md."""
        out: dict[str, Any] = {
            "scenario": self.scenario.name,
            "seed": self.seed,
            "steps": self.steps,
            "duration": self.duration,
            "metrics": _jsonable(self.metrics),
        }
        if self.expectations:
            out["expectations"] = _jsonable(self.expectations)
        return out

    def write_json(self, path: str | Path) -> Path:
        """Writes `summary()` as JSON to `path` (parent folders made); returns the path."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(self.summary(), indent=2) + "\n", encoding="utf-8")
        return path

    def write_plot(self, path: str | Path, title_extra: str | None = None) -> Path:
        """Saves the trajectory figure (the scenario's ``[figure]`` snapshots and limits) to `path`; returns it."""
        from formation_env.figures import save_figure

        snapshots, xlim, ylim = self.scenario.figure
        extra = f", {title_extra}" if title_extra else f", {self.scenario.profile} profile"
        title = f"{self.scenario.name} (seed {self.seed}, {self.duration:g} s{extra})"
        cfg = json.loads(self.scenario.to_json())
        return save_figure(path, self.trajectory, self.obstacles, title, snapshots=snapshots, xlim=xlim, ylim=ylim,
                           collision_distance=2.0 * cfg["robots"]["radius"])


def _jsonable(x: Any) -> Any:
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if isinstance(x, Mapping):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    return x


def run_scenario(
    name_or_path: str | Path | Scenario,
    seed: int | None = None,
    duration: float | None = None,
    overrides: Mapping[str, object] | Iterable[str] | None = None,
    record_every: int | None = None,
    check: bool = True,
) -> RunResult:
    """Runs the analytic controller for the scenario's duration (or `duration`), recording
    about 4000 samples and evaluating the scenario's `[[expect]]` tables."""
    sc = load_scenario(name_or_path, overrides)
    if duration is not None:
        if not (duration > 0 and math.isfinite(duration)):
            raise ValueError(f"duration = {duration}: must be a finite number > 0 (seconds)")
        sc = load_scenario(sc, {"duration": float(duration)})
    sim = Simulator(sc, seed=seed)
    steps = int(round(sc.duration / sc.dt))
    every = record_every or max(1, steps // 4000)
    tr = sim.run(steps=steps, record_every=every, check=check)
    expectations = tr.pop("expectations", [])
    return RunResult(sc, sim.seed, sim.steps, sim.time, sim.metrics(), tr, sim.obstacles(), expectations)


def format_metrics(m: Mapping[str, Any]) -> str:
    """A short human summary of the metrics."""
    def f(x: Any, unit: str = "", digits: int = 2) -> str:
        if x is None:
            return "n/a"
        if isinstance(x, float):
            return f"{x:.{digits}f}{unit}"
        return f"{x}{unit}"

    lines = [
        f"  reached              {m['reached']}" + (f" at t={m['time_to_reach']:.1f} s" if m["time_to_reach"] is not None else ""),
        f"  final tracking error {f(m['final_tracking_error'], ' m')}",
        f"  formation error      mean {f(m['mean_formation_error'], ' m')}, final {f(m['final_formation_error'], ' m')}"
        + (f", formed at t={m['time_to_formation']:.1f} s" if m["time_to_formation"] is not None else ""),
        f"  min robot distance   {f(m['min_robot_distance'], ' m')}  (collisions: {m['robot_collisions']})",
        f"  min obstacle clear.  {f(m['min_obstacle_clearance'], ' m')}  (penetrations: {m['obstacle_penetrations']})",
        f"  path length          {f(sum(m['path_length']), ' m', 1)} total",
        f"  control effort       {f(m['control_effort'], '', 1)}",
    ]
    if len(m["group_sizes"]) > 1 or len(m["group_sizes"][0][1]) > 1:
        changes = ", ".join(f"t={t:.0f}s: {s}" for t, s in m["group_sizes"][:8])
        lines.append(f"  group sizes          {changes}")
    return "\n".join(lines)
