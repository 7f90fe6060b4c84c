//! `Scenario`: a parsed, validated scenario file.

use pyo3::prelude::*;

use formation_core::scenario::{self, ScenarioConfig};

use crate::error::{ScenarioError, guard, to_py};

/// A parsed, validated scenario (robots, targets, obstacles, controller, timing);
/// made by `Scenario.from_toml` or `formation_env.load_scenario`.
#[pyclass(name = "Scenario", module = "formation_env._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyScenario {
    pub cfg: ScenarioConfig,
    /// The TOML text after overrides.
    pub text: String,
    pub source: String,
}

#[pymethods]
impl PyScenario {
    /// Parses TOML text; `overrides` are `(dotted.key, toml_value)` pairs as for `--set`.
    #[staticmethod]
    #[pyo3(signature = (text, source = None, overrides = None))]
    fn from_toml(text: &str, source: Option<String>, overrides: Option<Vec<(String, String)>>) -> PyResult<Self> {
        guard(|| {
            let source = source.unwrap_or_else(|| "<string>".into());
            let prefix = |e: PyErr| -> PyErr { Python::attach(|py| ScenarioError::new_err(format!("{source}: {}", e.value(py)))) };
            let overrides = overrides.unwrap_or_default();
            let cfg = scenario::parse_with_overrides(text, &overrides).map_err(to_py).map_err(prefix)?;
            let text = if overrides.is_empty() { text.to_string() } else { scenario::apply_overrides(text, &overrides).map_err(to_py).map_err(prefix)? };
            Ok(Self { cfg, text, source })
        })
    }

    /// The scenario's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.cfg.name
    }
    /// The scenario's `description` (empty if none).
    #[getter]
    fn description(&self) -> &str {
        &self.cfg.description
    }
    /// The time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.cfg.dt
    }
    /// The simulated duration of a run, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.cfg.duration
    }
    /// The default seed of random starts and sensing noise.
    #[getter]
    fn seed(&self) -> u64 {
        self.cfg.seed
    }
    /// The controller kind: `"single"`, `"shape"`, `"collinear"`, `"cooperative"`, `"adaptive"`, `"sensor_network"` or `"none"`.
    #[getter]
    fn controller(&self) -> &'static str {
        self.cfg.controller.name()
    }
    /// The controller profile, `"dissertation"` or `"robust"` (`options.profile`).
    #[getter]
    fn profile(&self) -> &'static str {
        self.cfg.options.profile.name()
    }
    /// Every engineered rule with whether it is on, after `[options.rules]`.
    #[getter]
    fn rules(&self) -> Vec<(&'static str, bool)> {
        let r = self.cfg.options.rules();
        scenario::Rules::NAMES.iter().map(|n| (*n, r.get(n).expect("a rule's own name"))).collect()
    }
    /// Per `[[expect]]` claim: the unit of its statistic ("s", "m", "m/s", "rad" or "" for
    /// a count) and the tolerance of its reported number (None for explicit bounds).
    #[getter]
    fn claim_tolerances(&self) -> Vec<(&'static str, Option<f64>)> {
        use formation_core::expect::{tolerance, unit};
        self.cfg.expect.iter().map(|e| (unit(e).symbol(), e.reported.map(|x| tolerance(x, unit(e))))).collect()
    }
    /// The run depends on the seed: random starts (`robots.spawn`) or sensing noise.
    #[getter]
    fn seed_dependent(&self) -> bool {
        let n = &self.cfg.noise;
        self.cfg.robots.spawn.is_some() || n.position_std > 0.0 || n.velocity_std > 0.0
    }
    /// Where the scenario came from: its file path, or a label such as `"<string>"`.
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }
    /// The TOML text after overrides (empty for `Simulator.scenario`).
    #[getter]
    fn text(&self) -> &str {
        &self.text
    }
    /// Number of robots N (explicit positions or `robots.spawn.count`).
    #[getter]
    fn n_robots(&self) -> usize {
        scenario::world_spec(&self.cfg).start.count()
    }
    /// Number of targets.
    #[getter]
    fn n_targets(&self) -> usize {
        self.cfg.targets.len()
    }
    /// Number of primitive obstacles after expanding u_shape / wall helpers.
    #[getter]
    fn n_obstacles(&self) -> usize {
        scenario::world_spec(&self.cfg).obstacles.len()
    }
    /// Simulated seconds needed to decide every `[[expect]]` (shortened CI runs).
    #[getter]
    fn expectation_horizon(&self) -> f64 {
        formation_core::expect::Checker::horizon(&self.cfg.expect, self.cfg.duration)
    }
    /// Number of `[[expect]]` tables.
    #[getter]
    fn n_expectations(&self) -> usize {
        self.cfg.expect.len()
    }
    /// Snapshot times and axis limits of the scenario's `[figure]` table.
    #[getter]
    fn figure(&self) -> (Vec<f64>, Option<[f64; 2]>, Option<[f64; 2]>) {
        let f = &self.cfg.figure;
        (f.snapshots.clone(), f.xlim, f.ylim)
    }

    /// The validated configuration (defaults filled in) as a JSON string.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.cfg).map_err(|e| crate::error::value_error(e.to_string()))
    }

    fn __repr__(&self) -> String {
        format!("Scenario(name={:?}, controller={:?}, source={:?})", self.cfg.name, self.cfg.controller.name(), self.source)
    }

    fn __reduce__(&self, py: Python<'_>) -> PyResult<(Py<PyAny>, (String, String))> {
        let ctor = py.get_type::<PyScenario>().getattr("from_toml")?.unbind();
        Ok((ctor, (self.text.clone(), self.source.clone())))
    }
}
