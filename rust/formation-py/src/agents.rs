//! The per-agent side of a PettingZoo step, natively: reading one action row per agent
//! from the `actions` dict and building the five per-agent dicts, so a parallel step is
//! one call with no Python loop over robots. Messages name the agent (`actions['robot_3']`).

use numpy::PyUntypedArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use formation_core::CoreError;
use formation_core::reward::TERM_NAMES;

use crate::error::to_py;
use crate::read_action::read_f32_named;

/// The keys of a step's info dict: `reward_<term>` for the five terms, then `is_success`.
pub struct InfoKeys {
    pub terms: [Py<PyString>; 5],
    pub success: Py<PyString>,
}

impl InfoKeys {
    pub fn new(py: Python<'_>) -> Self {
        Self { terms: TERM_NAMES.map(|t| PyString::new(py, &format!("reward_{t}")).unbind()), success: PyString::new(py, "is_success").unbind() }
    }
}

fn bad(agent: &Bound<'_, PyAny>, msg: String) -> PyErr {
    to_py(CoreError::action(format!("actions[{}]", agent.repr().map(|r| r.to_string()).unwrap_or_default()), msg))
}

/// Writes the action of each agent in `agents` (robot `rows[k]`) into its row of `buf`
/// (N × A, zero for the other robots). Checks everything before the caller steps.
pub fn read_rows(
    actions: &Bound<'_, PyDict>,
    agents: &Bound<'_, PyList>,
    rows: &[usize],
    n: usize,
    a: usize,
    buf: &mut Vec<f32>,
    scratch: &mut Vec<f32>,
) -> PyResult<()> {
    buf.clear();
    buf.resize(n * a, 0.0);
    for (name, &i) in agents.iter().zip(rows) {
        if i >= n {
            return Err(to_py(CoreError::action("agents", format!("robot index {i} out of range 0..{n}"))));
        }
        let Some(obj) = actions.get_item(&name)? else {
            return Err(to_py(CoreError::action("actions", format!("missing for alive agent(s) [{}]", name.repr()?))));
        };
        let row = &mut buf[i * a..(i + 1) * a];
        read_row(&name, &obj, row, scratch)?;
        if let Some(x) = row.iter().find(|x| !x.is_finite()) {
            return Err(bad(&name, format!("every entry must be a finite number in [-1, 1], got {x} in {row:?}")));
        }
    }
    Ok(())
}

/// One agent's row, through the same reader (and messages) as a single-env action;
/// lists and other sequences go through `numpy.asarray` first, as `FormationEnv` does.
fn read_row(name: &Bound<'_, PyAny>, obj: &Bound<'_, PyAny>, row: &mut [f32], scratch: &mut Vec<f32>) -> PyResult<()> {
    // The argument's name is formatted only for an error.
    let arg = || format!("actions[{}]", name.repr().map(|r| r.to_string()).unwrap_or_default());
    if obj.cast::<PyUntypedArray>().is_ok() {
        read_f32_named(&arg, obj, &[row.len()], scratch)?;
    } else {
        let arr = obj.py().import("numpy")?.getattr("asarray")?.call1((obj,))?;
        read_f32_named(&arg, &arr, &[row.len()], scratch)?;
    }
    row.copy_from_slice(scratch);
    Ok(())
}

/// The per-agent results of one step, for the agents in `agents` (robot `rows[k]`).
pub struct AgentStep<'a> {
    pub obs: &'a Bound<'a, PyAny>,
    pub reward: &'a [f32],
    pub alive: &'a [bool],
    pub individual: &'a [[f64; 3]],
    pub team: [f64; 2],
    pub terminated: bool,
    pub truncated: bool,
}

/// (observations, rewards, terminations, truncations, infos, remaining agents or None
/// when every agent goes on), as PettingZoo's `step` returns them.
pub type Dicts<'py> = (Bound<'py, PyDict>, Bound<'py, PyDict>, Bound<'py, PyDict>, Bound<'py, PyDict>, Bound<'py, PyDict>, Option<Bound<'py, PyList>>);

pub fn dicts<'py>(py: Python<'py>, keys: &InfoKeys, agents: &Bound<'py, PyList>, rows: &[usize], s: AgentStep<'_>) -> PyResult<Dicts<'py>> {
    let (obs, rew, term, trunc, info) = (PyDict::new(py), PyDict::new(py), PyDict::new(py), PyDict::new(py), PyDict::new(py));
    let truncated = s.truncated && !s.terminated;
    let mut ended = s.truncated;
    let remaining = PyList::empty(py);
    for (name, &i) in agents.iter().zip(rows) {
        obs.set_item(&name, s.obs.get_item(i)?)?;
        rew.set_item(&name, s.reward[i] as f64)?;
        let gone = !s.alive[i] || s.terminated;
        ended |= gone;
        term.set_item(&name, gone)?;
        trunc.set_item(&name, truncated)?;
        let d = PyDict::new(py);
        let [c, k, e] = s.individual[i];
        for (key, v) in keys.terms.iter().zip([s.team[0], s.team[1], c, k, e]) {
            d.set_item(key.bind(py), v)?;
        }
        info.set_item(&name, d)?;
        if !gone && !s.truncated {
            remaining.append(&name)?;
        }
    }
    Ok((obs, rew, term, trunc, info, ended.then_some(remaining)))
}
