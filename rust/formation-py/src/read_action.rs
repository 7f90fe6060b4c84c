//! Reading actions from numpy arrays: float32 is used in place, float64 is converted;
//! any other dtype or shape is an `ActionError` that names the expected shape.

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;

use formation_core::CoreError;

use crate::error::to_py;

fn shape_str(s: &[usize]) -> String {
    match s {
        [n] => format!("({n},)"),
        _ => format!("({})", s.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")),
    }
}

fn bad(argument: &str, msg: String) -> PyErr {
    to_py(CoreError::action(argument, msg))
}

/// Copies `obj` (shape `expect`) into `buf` as f32.
pub fn read_f32(argument: &str, obj: &Bound<'_, PyAny>, expect: &[usize], buf: &mut Vec<f32>) -> PyResult<()> {
    read_f32_named(&|| argument.to_string(), obj, expect, buf)
}

/// `read_f32` with the argument's name built only for an error message.
pub fn read_f32_named(name: &dyn Fn() -> String, obj: &Bound<'_, PyAny>, expect: &[usize], buf: &mut Vec<f32>) -> PyResult<()> {
    let want = || format!("expected a float32 array of shape {} with values in [-1, 1]", shape_str(expect));
    let Ok(untyped) = obj.cast::<PyUntypedArray>() else {
        let ty = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        return Err(bad(&name(), format!("{}, got a {ty}", want())));
    };
    if untyped.shape() != expect {
        return Err(bad(&name(), format!("{}, got shape {}", want(), shape_str(untyped.shape()))));
    }
    buf.clear();
    if let Ok(a) = obj.cast::<PyArrayDyn<f32>>() {
        let ro = a.readonly();
        // `as_slice` also takes Fortran order; only C order is the logical order.
        match ro.as_slice() {
            Ok(s) if untyped.is_c_contiguous() => buf.extend_from_slice(s),
            _ => buf.extend(ro.as_array().iter().copied()),
        }
        return Ok(());
    }
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        buf.extend(a.readonly().as_array().iter().map(|x| *x as f32));
        return Ok(());
    }
    let dt = untyped.dtype().to_string();
    Err(bad(&name(), format!("{}, got dtype {dt}", want())))
}
