//! `TaskSpec`: the validated settings of a learning task (scenario or family, action
//! mode, observation and reward options), shared by `Task` and `Batch`.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use formation_core::CoreError;
use formation_core::observe::ObsConfig;
use formation_core::reward::{RewardConfig, TERM_NAMES};
use formation_core::scenario::random::{Family, Split};
use formation_core::scenario::{Profile, Rules, RulesConfig};
use formation_core::task::{ActionConfig, ActionMode, Source, TaskConfig};

use crate::error::{guard, to_py};
use crate::scenario::PyScenario;

/// The validated settings of a learning task: exactly one of `scenario` and `family`,
/// plus action mode, observation, reward and episode options (shared by `Task` and `Batch`).
#[pyclass(name = "TaskSpec", module = "formation_env._core", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyTaskSpec {
    pub cfg: TaskConfig,
}

fn family_names() -> String {
    Family::ALL.iter().map(|f| format!("{:?}", f.name())).collect::<Vec<_>>().join(", ")
}

#[pymethods]
impl PyTaskSpec {
    #[new]
    #[pyo3(signature = (
        scenario = None, family = None, robots = None, split = "train", action_mode = "acceleration",
        residual_scale = 0.5, gain_range = 4.0, per_robot_gains = false, neighbours = 6, obstacles = 4,
        sensing_radius = 150.0, obstacle_radius = 60.0, position_scale = 100.0, include_avf = false,
        reward = None, max_steps = None, terminate_on_success = None, trail_len = 0, profile = None, rules = None,
        episode_metrics = true
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        scenario: Option<PyScenario>,
        family: Option<&str>,
        robots: Option<usize>,
        split: &str,
        action_mode: &str,
        residual_scale: f64,
        gain_range: f64,
        per_robot_gains: bool,
        neighbours: usize,
        obstacles: usize,
        sensing_radius: f64,
        obstacle_radius: f64,
        position_scale: f64,
        include_avf: bool,
        reward: Option<&Bound<'_, PyDict>>,
        max_steps: Option<u64>,
        terminate_on_success: Option<bool>,
        trail_len: usize,
        profile: Option<&str>,
        rules: Option<&Bound<'_, PyDict>>,
        episode_metrics: bool,
    ) -> PyResult<Self> {
        guard(|| {
            let profile = match profile {
                None => None,
                Some(name) => Some(
                    Profile::ALL
                        .into_iter()
                        .find(|p| p.name() == name)
                        .ok_or_else(|| to_py(CoreError::bad_value("profile", format!("{name:?}"), "must be \"dissertation\" or \"robust\"")))?,
                ),
            };
            let mut rule_set = RulesConfig::default();
            if let Some(d) = rules {
                for (k, v) in d.iter() {
                    let name: String = k.extract().map_err(|_| to_py(CoreError::config("rules", "keys must be rule names")))?;
                    let on: bool = v.extract().map_err(|_| to_py(CoreError::config(format!("rules[{name:?}]"), "must be True or False")))?;
                    if !rule_set.set(&name, on) {
                        return Err(to_py(CoreError::bad_value(
                            format!("rules[{name:?}]"),
                            format!("{name:?}"),
                            format!("not a rule; the rules are {}", Rules::NAMES.join(", ")),
                        )));
                    }
                }
            }
            let split =
                Split::from_name(split).ok_or_else(|| to_py(CoreError::bad_value("split", format!("{split:?}"), "must be \"train\", \"eval\" or \"hard\"")))?;
            let source = match (scenario, family) {
                (Some(s), None) => {
                    if robots.is_some() {
                        return Err(to_py(CoreError::config("robots", "only for a randomized family; set [robots] in the scenario instead")));
                    }
                    let mut cfg = s.cfg;
                    if let Some(p) = profile {
                        cfg.options.profile = p;
                    }
                    if rules.is_some() {
                        cfg.options.rules = rule_set;
                    }
                    Source::Fixed(Box::new(cfg))
                }
                (None, Some(name)) => {
                    let family = Family::from_name(name)
                        .ok_or_else(|| to_py(CoreError::bad_value("family", format!("{name:?}"), format!("must be one of {}", family_names()))))?;
                    let robots = robots.unwrap_or(family.default_robots());
                    if robots == 0 {
                        return Err(to_py(CoreError::bad_value("robots", 0, "must be >= 1")));
                    }
                    Source::Family { family, robots, split, profile: profile.unwrap_or_default(), rules: rule_set }
                }
                _ => return Err(to_py(CoreError::config("scenario", "give exactly one of a scenario or a family"))),
            };
            if max_steps == Some(0) {
                return Err(to_py(CoreError::bad_value("max_episode_steps", 0, "must be >= 1")));
            }
            let action = ActionConfig { mode: ActionMode::from_name(action_mode).map_err(to_py)?, residual_scale, gain_range, per_robot_gains };
            let obs = ObsConfig { neighbours, obstacles, sensing_radius, obstacle_radius, position_scale, include_avf };
            let mut rw = RewardConfig::default();
            if let Some(d) = reward {
                for (k, v) in d.iter() {
                    let name: String = k.extract()?;
                    let value: f64 = v.extract().map_err(|_| to_py(CoreError::config(format!("reward[{name:?}]"), "must be a number")))?;
                    rw.set(&name, value).map_err(|m| to_py(CoreError::config(format!("reward[{name:?}]"), m)))?;
                }
            }
            Ok(Self { cfg: TaskConfig { source, action, obs, reward: rw, max_steps, terminate_on_success, trail_len, episode_metrics } })
        })
    }

    /// The action mode: `"acceleration"`, `"residual"` or `"gains"`.
    #[getter]
    fn action_mode(&self) -> &'static str {
        self.cfg.action.mode.name()
    }
    /// The controller profile the task's scenarios run.
    #[getter]
    fn profile(&self) -> &'static str {
        match &self.cfg.source {
            Source::Family { profile, .. } => profile.name(),
            Source::Fixed(c) => c.options.profile.name(),
        }
    }
    /// The randomized task family, or None for a fixed scenario.
    #[getter]
    fn family(&self) -> Option<&'static str> {
        match &self.cfg.source {
            Source::Family { family, .. } => Some(family.name()),
            Source::Fixed(_) => None,
        }
    }
    /// The reward weights in effect, by term name (plus `safety_margin`).
    #[getter]
    fn reward_weights(&self) -> Vec<(&'static str, f64)> {
        let r = &self.cfg.reward;
        vec![
            ("tracking", r.tracking),
            ("formation", r.formation),
            ("collision", r.collision),
            ("clearance", r.clearance),
            ("effort", r.effort),
            ("safety_margin", r.safety_margin),
        ]
    }

    fn __repr__(&self) -> String {
        format!("TaskSpec({:?})", self.cfg)
    }
}

/// Names of the reward terms, in the order `Task.step` reports them.
#[pyfunction]
pub fn reward_terms() -> Vec<&'static str> {
    TERM_NAMES.to_vec()
}

/// Names of the randomized task families.
#[pyfunction]
pub fn families() -> Vec<&'static str> {
    Family::ALL.iter().map(|f| f.name()).collect()
}

/// A family's controller, default robot count, step `dt` and time limit in steps.
#[pyfunction]
pub fn family_info(name: &str) -> PyResult<(&'static str, usize, f64, u64)> {
    let f = Family::from_name(name).ok_or_else(|| to_py(CoreError::bad_value("family", format!("{name:?}"), format!("must be one of {}", family_names()))))?;
    let c = f.generate(0, Split::Train, f.default_robots()).map_err(to_py)?;
    Ok((f.controller().name(), f.default_robots(), c.dt, (c.duration / c.dt).round() as u64))
}
