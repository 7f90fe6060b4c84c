//! The one mapping from core errors (and caught panics) to Python exceptions.

use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use formation_core::CoreError;

create_exception!(
    _core,
    ScenarioError,
    PyValueError,
    "A scenario file or field is invalid; the message names the field, its value, the allowed range and the line."
);
create_exception!(_core, ActionError, PyValueError, "An action or control array has the wrong shape, dtype or non-finite values.");
create_exception!(_core, StateError, PyRuntimeError, "The call is not allowed in the current state (e.g. step before reset).");
create_exception!(_core, InternalError, PyRuntimeError, "A bug inside formation_env: please report it. The object must be reset before further use.");

pub fn to_py(e: CoreError) -> PyErr {
    let msg = e.to_string();
    match e {
        CoreError::Config { .. } | CoreError::Parse(_) => ScenarioError::new_err(msg),
        CoreError::Action { .. } => ActionError::new_err(msg),
        CoreError::State(_) => StateError::new_err(msg),
        CoreError::Io(_) => PyOSError::new_err(msg),
    }
}

/// Runs `f`, turning a Rust panic into `InternalError` so no panic crosses into Python.
pub fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(InternalError::new_err(format!("internal error: {what}")))
        }
    }
}

pub fn value_error(msg: impl Into<String>) -> PyErr {
    PyValueError::new_err(msg.into())
}
