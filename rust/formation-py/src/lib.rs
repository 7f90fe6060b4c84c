//! Python bindings of formation-core: argument conversion only, one error mapping.

mod agents;
mod batch;
mod convert;
mod error;
mod read_action;
mod scenario;
mod simulator;
mod step_infos;
mod task;
mod task_spec;

use pyo3::prelude::*;

/// mimalloc for every Rust allocation of the extension: a batch of thousands of tasks
/// then sits in huge pages, packed, and steps some 20 % faster than on glibc malloc
/// (`docs/performance.md`).
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The native module `formation_env._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<simulator::PySimulator>()?;
    m.add_class::<task_spec::PyTaskSpec>()?;
    m.add_class::<task::PyTask>()?;
    m.add_class::<batch::PyBatch>()?;
    m.add_function(wrap_pyfunction!(task_spec::reward_terms, m)?)?;
    m.add_function(wrap_pyfunction!(task_spec::families, m)?)?;
    m.add_function(wrap_pyfunction!(task_spec::family_info, m)?)?;
    m.add_function(wrap_pyfunction!(episode_keys, m)?)?;
    m.add("ScenarioError", py.get_type::<error::ScenarioError>())?;
    m.add("ActionError", py.get_type::<error::ActionError>())?;
    m.add("StateError", py.get_type::<error::StateError>())?;
    m.add("InternalError", py.get_type::<error::InternalError>())?;
    m.add_function(wrap_pyfunction!(default_gains, m)?)?;
    m.add_function(wrap_pyfunction!(rule_table, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_tests, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("OBS_LIMIT", formation_core::observe::OBS_LIMIT)?;
    Ok(())
}

/// The gains table of a controller kind (`single`, `shape`, …) with its defaults.
#[pyfunction]
fn default_gains<'py>(py: Python<'py>, controller: &str) -> PyResult<Bound<'py, pyo3::types::PyList>> {
    use formation_core::scenario::ControllerKind;
    let kind = ControllerKind::ALL.into_iter().find(|k| k.name() == controller).ok_or_else(|| {
        let names: Vec<_> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
        pyo3::exceptions::PyValueError::new_err(format!("controller = {controller:?}: must be one of {}", names.join(", ")))
    })?;
    simulator::gain_list(py, &formation_core::controller::default_gains(kind))
}

/// The names of the episode statistics, in the column order of `Batch.step(episodes=...)`.
#[pyfunction]
fn episode_keys() -> Vec<&'static str> {
    formation_core::task::EpisodeStats::NAMES.to_vec()
}

/// The engineered rules of the robust profile: `(name, description)` pairs, in order.
#[pyfunction]
fn rule_table() -> Vec<(&'static str, String)> {
    use formation_core::scenario::Rules;
    Rules::NAMES.iter().zip(Rules::DOCS).map(|(n, d)| (*n, d.trim().to_string())).collect()
}

/// Panics inside the binding guard, so a test can check that a Rust panic reaches Python
/// as `InternalError`, never as pyo3's `PanicException` (a `BaseException`).
#[pyfunction]
fn _panic_for_tests(message: &str) -> PyResult<()> {
    error::guard(|| panic!("{message}"))
}
