//! `Batch`: B tasks stepped in one native call with the GIL released (the native side
//! of `FormationVectorEnv`, the SB3 adapter and the batched PettingZoo env). Outputs go
//! into numpy buffers the caller allocates once.

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadwriteArray1, PyReadwriteArray2, PyReadwriteArray3};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use formation_core::CoreError;
use formation_core::batch::{Batch, BatchOut};
use formation_core::render::Renderer;
use formation_core::task::ActionMode;

use crate::error::{guard, to_py};
use crate::read_action::read_f32;
use crate::task_spec::PyTaskSpec;

/// `num_envs` (B) tasks of one `TaskSpec` stepped in one native call with the GIL
/// released, writing into numpy buffers the caller allocates.
#[pyclass(name = "Batch", module = "formation_env._core")]
pub struct PyBatch {
    batch: Batch,
    buf: Vec<f32>,
    renderer: Option<Renderer>,
}

fn slice_mut<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    name: &str,
    a: &'a mut numpy::PyReadwriteArray<'_, T, D>,
    len: usize,
) -> PyResult<&'a mut [T]> {
    let s = a.as_slice_mut().map_err(|_| to_py(CoreError::action(name, "must be a C-contiguous array")))?;
    if s.len() != len {
        return Err(to_py(CoreError::action(name, format!("expected {len} elements, got {}", s.len()))));
    }
    Ok(s)
}

#[pymethods]
impl PyBatch {
    #[new]
    fn new(spec: &PyTaskSpec, num_envs: usize) -> PyResult<Self> {
        guard(|| Ok(Self { batch: Batch::new(spec.cfg.clone(), num_envs).map_err(to_py)?, buf: Vec::new(), renderer: None }))
    }

    /// Seeds env i's episode stream with `streams[i]` (if given) and resets the envs in
    /// `mask` (all if None), writing first observations into `obs` (B, N, D).
    #[pyo3(signature = (obs, streams = None, mask = None))]
    fn reset(
        &mut self,
        py: Python<'_>,
        mut obs: PyReadwriteArray3<'_, f32>,
        streams: Option<Vec<Option<u64>>>,
        mask: Option<PyReadonlyArray1<'_, bool>>,
    ) -> PyResult<()> {
        guard(|| {
            let len = self.batch.len() * self.n_robots() * self.obs_dim();
            let o = slice_mut("obs", &mut obs, len)?;
            let m = mask
                .as_ref()
                .map(|m| m.as_slice().map(|s| s.to_vec()))
                .transpose()
                .map_err(|_| to_py(CoreError::action("reset_mask", "must be contiguous")))?;
            let batch = &mut self.batch;
            py.detach(|| batch.reset(streams.as_deref(), m.as_deref(), o)).map_err(to_py)
        })
    }

    /// Steps all envs with `actions` (B, *action_shape) and writes the results into the
    /// given buffers; with `autoreset`, finished envs restart in the same call.
    #[pyo3(signature = (actions, autoreset, obs, final_obs, reward, agent_reward, alive, terms, terminated, truncated, success, reset))]
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: &Bound<'_, PyAny>,
        autoreset: bool,
        mut obs: PyReadwriteArray3<'_, f32>,
        mut final_obs: PyReadwriteArray3<'_, f32>,
        mut reward: PyReadwriteArray1<'_, f64>,
        mut agent_reward: PyReadwriteArray2<'_, f32>,
        mut alive: PyReadwriteArray2<'_, bool>,
        mut terms: PyReadwriteArray2<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut success: PyReadwriteArray1<'_, bool>,
        mut reset: PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        guard(|| {
            let (b, n, d) = (self.batch.len(), self.n_robots(), self.obs_dim());
            let mut dims = vec![b];
            dims.extend(self.action_shape());
            read_f32("actions", actions, &dims, &mut self.buf)?;
            let out = BatchOut {
                obs: slice_mut("obs", &mut obs, b * n * d)?,
                final_obs: slice_mut("final_obs", &mut final_obs, b * n * d)?,
                reward: slice_mut("reward", &mut reward, b)?,
                agent_reward: slice_mut("agent_reward", &mut agent_reward, b * n)?,
                alive: slice_mut("alive", &mut alive, b * n)?,
                terms: slice_mut("terms", &mut terms, b * 5)?,
                terminated: slice_mut("terminated", &mut terminated, b)?,
                truncated: slice_mut("truncated", &mut truncated, b)?,
                success: slice_mut("success", &mut success, b)?,
                reset: slice_mut("reset", &mut reset, b)?,
            };
            let (batch, acts) = (&mut self.batch, &self.buf);
            py.detach(|| batch.step(acts, autoreset, out)).map_err(to_py)
        })
    }

    /// The analytic controller's u as acceleration-mode actions (B, N, 2) in [-1, 1].
    fn avf_actions<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray3<f32>> {
        let n = self.n_robots();
        let a = PyArray3::<f32>::zeros(py, [self.batch.len(), n, 2], false);
        // SAFETY: fresh array, no other reference.
        let s = unsafe { a.as_slice_mut() }.expect("contiguous");
        for (t, o) in self.batch.tasks.iter_mut().zip(s.chunks_mut(2 * n)) {
            t.avf_action(o);
        }
        a
    }

    /// Global states (B, S).
    fn states<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let sd = self.batch.tasks[0].state_dim();
        let a = PyArray2::<f32>::zeros(py, [self.batch.len(), sd], false);
        // SAFETY: fresh array, no other reference.
        let s = unsafe { a.as_slice_mut() }.expect("contiguous");
        for (t, o) in self.batch.tasks.iter().zip(s.chunks_mut(sd)) {
            t.state(o);
        }
        a
    }

    /// An RGB frame (height, width, 3) of env `index`.
    #[pyo3(signature = (index = 0, width = 512, height = 512))]
    fn render<'py>(&mut self, py: Python<'py>, index: usize, width: u32, height: u32) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guard(|| {
            if index >= self.batch.len() {
                return Err(to_py(CoreError::bad_value("index", index, format!("must be in 0..{}", self.batch.len()))));
            }
            if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
                return Err(to_py(CoreError::bad_value("render size", format!("{width}x{height}"), "width and height must be in 16..=8192")));
            }
            if self.renderer.as_ref().is_none_or(|r| r.width != width || r.height != height) {
                self.renderer = Renderer::new(width, height);
            }
            let a = PyArray3::<u8>::zeros(py, [height as usize, width as usize, 3], false);
            // SAFETY: fresh array, no other reference.
            self.renderer.as_mut().expect("created above").render(&self.batch.tasks[index], unsafe { a.as_slice_mut() }.expect("contiguous"));
            Ok(a)
        })
    }

    /// Alive flags (B, N) now.
    fn alive<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        let n = self.n_robots();
        let v: Vec<bool> = self.batch.tasks.iter().flat_map(|t| t.sim.world.alive.iter().copied()).collect();
        PyArray1::from_vec(py, v).reshape([self.batch.len(), n]).expect("sizes match")
    }

    /// Number of worlds B.
    #[getter]
    fn num_envs(&self) -> usize {
        self.batch.len()
    }
    /// Number of robots N in each world.
    #[getter]
    fn n_robots(&self) -> usize {
        self.batch.tasks[0].n_robots()
    }
    /// The analytic controller's profile, `"dissertation"` or `"robust"`.
    #[getter]
    fn profile(&self) -> &'static str {
        self.batch.tasks[0].sim.config.options.profile.name()
    }
    /// Length D of one robot's observation row.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.batch.tasks[0].obs_dim()
    }
    /// Length S of one world's global state vector.
    #[getter]
    fn state_dim(&self) -> usize {
        self.batch.tasks[0].state_dim()
    }
    /// Shape of one world's action: (N, 2), (N, G) or (G,).
    #[getter]
    fn action_shape(&self) -> Vec<usize> {
        let t = &self.batch.tasks[0];
        let (r, c) = t.action_shape();
        if t.cfg.action.mode == ActionMode::Gains && !t.cfg.action.per_robot_gains { vec![c] } else { vec![r, c] }
    }
    /// Names of the gains the `"gains"` action mode scales, in order (G of them).
    #[getter]
    fn tunable_gains(&self) -> Vec<&'static str> {
        self.batch.tasks[0].sim.controller.tunable_gains()
    }
    /// The time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.batch.tasks[0].sim.world.spec.dt
    }
    /// The seed of each world's current episode, a list of B ints.
    #[getter]
    fn episode_seeds(&self) -> Vec<u64> {
        self.batch.tasks.iter().map(|t| t.episode_seed).collect()
    }

    /// The statistics of world `i`'s last episode that ended (None before the first).
    fn episode_stats<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Option<Bound<'py, pyo3::types::PyDict>>> {
        let t = self.batch.tasks.get(i).ok_or_else(|| to_py(CoreError::action("i", format!("world {i} of {}", self.batch.len()))))?;
        t.episode.as_ref().map(|e| crate::task::episode_dict(py, e)).transpose()
    }

    /// The complete state as bytes (pickling); `Batch.from_bytes` continues bit-identically.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut out = Vec::new();
        ciborium::into_writer(&self.batch, &mut out).map_err(|e| to_py(CoreError::State(e.to_string())))?;
        Ok(PyBytes::new(py, &out))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Py<PyAny>, (Bound<'py, PyBytes>,))> {
        let ctor = py.get_type::<PyBatch>().getattr("from_bytes")?.unbind();
        Ok((ctor, (self.to_bytes(py)?,)))
    }

    /// A batch restored from `Batch.to_bytes()` bytes.
    #[staticmethod]
    fn from_bytes(state: &[u8]) -> PyResult<Self> {
        guard(|| {
            let batch: Batch = ciborium::from_reader(state).map_err(|e| to_py(CoreError::State(format!("cannot restore batch state: {e}"))))?;
            Ok(Self { batch, buf: Vec::new(), renderer: None })
        })
    }
}
