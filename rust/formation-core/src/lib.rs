//! formation-core: a fast 2-D simulator of robot swarms, moving targets and obstacles,
//! with the artificial-vector-field (AVF) formation controller of A. D. Dang (2017).
//! Pure Rust; the Python bindings live in `formation-py`.

// `!(a > b)` is deliberate: it holds for NaN, where `a <= b` would not.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// The laws index several per-robot arrays by the robot, as the equations do.
#![allow(clippy::needless_range_loop)]

pub mod batch;
pub mod controller;
pub mod error;
pub mod expect;
pub mod field;
pub mod formation;
pub mod math;
pub mod metrics;
pub mod observe;
mod prefetch;
pub mod record;
pub mod render;
pub mod render_text;
pub mod reward;
pub mod scenario;
mod scratch;
pub mod sim;
pub mod task;
pub mod world;

pub use error::{CoreError, Result};
pub use sim::{Action, Sim};

/// `#[serde(default = "crate::yes")]`: a flag that is on unless a snapshot or file says otherwise.
pub(crate) fn yes() -> bool {
    true
}
