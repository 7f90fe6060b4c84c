//! Stable-baselines3's per-env info dicts of a batched step, built natively: a Python
//! loop over 4096 envs cost more than the step itself.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use formation_core::reward::TERM_NAMES;
use formation_core::task::Task;

use crate::task::episode_dict;

/// The keys, interned once per batch.
pub struct Sb3Keys {
    /// Every env's dict starts as a copy of one of these (the keys every step has), which
    /// is cheaper than inserting the keys one by one: the two flags, or the reward terms
    /// and the flags.
    flags: Py<PyDict>,
    with_terms: Py<PyDict>,
    keys: [Py<PyString>; 7],
    terminal_observation: Py<PyString>,
    episode_metrics: Py<PyString>,
}

impl Sb3Keys {
    pub fn new(py: Python<'_>) -> PyResult<Self> {
        let name = |s: &str| PyString::intern(py, s).unbind();
        let [a, b, c, d, e] = TERM_NAMES.map(|t| name(&format!("reward_{t}")));
        let keys = [a, b, c, d, e, name("is_success"), name("TimeLimit.truncated")];
        let template = |keys: &[Py<PyString>]| -> PyResult<Py<PyDict>> {
            let d = PyDict::new(py);
            for k in keys {
                d.set_item(k.bind(py), py.None())?;
            }
            Ok(d.unbind())
        };
        Ok(Self {
            flags: template(&keys[5..])?,
            with_terms: template(&keys)?,
            keys,
            terminal_observation: name("terminal_observation"),
            episode_metrics: name("episode_metrics"),
        })
    }
}

/// The step's outputs the infos are made of (B worlds, `od` observation values each).
pub struct Outputs<'a> {
    pub terms: &'a [f64],
    pub success: &'a [bool],
    pub terminated: &'a [bool],
    pub truncated: &'a [bool],
    /// Reset in the step (autoreset): `final_obs` holds their last observations.
    pub reset: &'a [bool],
    pub final_obs: &'a [f32],
    pub od: usize,
}

/// One dict per env: `is_success` and `TimeLimit.truncated` on every step (with
/// `terms`, the five `reward_<term>` first, as a `DummyVecEnv` of the single env gives
/// them), and where an episode ended its `terminal_observation` (flat) and, with metrics
/// on, `episode_metrics`.
pub fn sb3_infos<'py>(py: Python<'py>, keys: &Sb3Keys, tasks: &[Task], o: Outputs<'_>, terms: bool) -> PyResult<Bound<'py, PyList>> {
    let template = if terms { keys.with_terms.bind(py) } else { keys.flags.bind(py) };
    let list = PyList::empty(py);
    for (i, t) in tasks.iter().enumerate() {
        let d = template.copy()?;
        if terms {
            for (k, v) in keys.keys[..5].iter().zip(&o.terms[5 * i..5 * i + 5]) {
                d.set_item(k.bind(py), *v)?;
            }
        }
        d.set_item(keys.keys[5].bind(py), o.success[i])?;
        d.set_item(keys.keys[6].bind(py), o.truncated[i] && !o.terminated[i])?;
        if o.reset[i] {
            d.set_item(keys.terminal_observation.bind(py), PyArray1::from_slice(py, &o.final_obs[i * o.od..(i + 1) * o.od]))?;
            if let Some(e) = t.episode.as_ref().filter(|_| t.sim.metrics_enabled()) {
                d.set_item(keys.episode_metrics.bind(py), episode_dict(py, e)?)?;
            }
        }
        list.append(d)?;
    }
    Ok(list)
}
