//! `Batch`: B tasks stepped in one native call with the GIL released (the native side
//! of `FormationVectorEnv`, the SB3 adapter and the batched PettingZoo env). Outputs go
//! into numpy buffers the caller allocates once.

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray1, PyReadwriteArray1, PyReadwriteArray2, PyReadwriteArray3, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};

use formation_core::CoreError;
use formation_core::batch::{AgentDone, Batch, BatchOut, agent_done_flags};
use formation_core::render::Renderer;
use formation_core::task::{ActionMode, EpisodeStats};

use crate::error::{guard, to_py};
use crate::read_action::read_f32;
use crate::step_infos::{self, Outputs, Sb3Keys};
use crate::task_spec::PyTaskSpec;

/// `num_envs` (B) tasks of one `TaskSpec` stepped in one native call with the GIL
/// released, writing into numpy buffers the caller allocates.
#[pyclass(name = "Batch", module = "formation_env._core")]
pub struct PyBatch {
    batch: Batch,
    buf: Vec<f32>,
    renderer: Option<Renderer>,
    sb3_keys: Option<Sb3Keys>,
}

fn slice_mut<'a, T: numpy::Element, D: numpy::ndarray::Dimension>(
    name: &str,
    a: &'a mut numpy::PyReadwriteArray<'_, T, D>,
    len: usize,
) -> PyResult<&'a mut [T]> {
    // `as_slice_mut` also takes Fortran order, which would be written in the wrong order.
    if !a.is_c_contiguous() {
        return Err(to_py(CoreError::action(name, "must be a C-contiguous array")));
    }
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
        guard(|| Ok(Self { batch: Batch::new(spec.cfg.clone(), num_envs).map_err(to_py)?, buf: Vec::new(), renderer: None, sb3_keys: None }))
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
    /// given buffers; with `autoreset`, finished envs restart in the same call. Optional
    /// outputs of the same call: `state` (B, S) the global states after the step,
    /// `final_state` (B, S) the last states of the envs reset in it (as `final_obs`),
    /// `episodes` (B, K) the statistics of the episodes that ended in this step (NaN rows
    /// for the others; K as `episode_keys()`), `agent_done` the per-robot flags of the
    /// multi-agent envs (terminated (B, N): broken or the world terminated; truncated
    /// (B, N): the world truncated and the robot not terminated; done (B, N): either; and
    /// the worlds' done (B,)), and with `sb3_infos` the list of stable-baselines3 info
    /// dicts (returned; else None), the reward terms in them with `info_terms`.
    #[pyo3(signature = (actions, autoreset, obs, final_obs, reward, agent_reward, alive, terms, terminated, truncated, success, reset, *, state = None, final_state = None, episodes = None, agent_done = None, sb3_infos = false, info_terms = true))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        autoreset: bool,
        mut obs: PyReadwriteArray3<'py, f32>,
        mut final_obs: PyReadwriteArray3<'py, f32>,
        mut reward: PyReadwriteArray1<'py, f64>,
        mut agent_reward: PyReadwriteArray2<'py, f32>,
        mut alive: PyReadwriteArray2<'py, bool>,
        mut terms: PyReadwriteArray2<'py, f64>,
        mut terminated: PyReadwriteArray1<'py, bool>,
        mut truncated: PyReadwriteArray1<'py, bool>,
        mut success: PyReadwriteArray1<'py, bool>,
        mut reset: PyReadwriteArray1<'py, bool>,
        state: Option<PyReadwriteArray2<'py, f32>>,
        final_state: Option<PyReadwriteArray2<'py, f32>>,
        episodes: Option<PyReadwriteArray2<'py, f32>>,
        agent_done: Option<AgentDoneArrays<'py>>,
        sb3_infos: bool,
        info_terms: bool,
    ) -> PyResult<Option<Bound<'py, PyList>>> {
        guard(|| {
            let (b, n, d) = (self.batch.len(), self.n_robots(), self.obs_dim());
            if sb3_infos && !autoreset {
                return Err(to_py(CoreError::bad_value("sb3_infos", true, "needs autoreset=True (stable-baselines3 resets in the same step)")));
            }
            let mut dims = vec![b];
            dims.extend(self.action_shape());
            read_f32("actions", actions, &dims, &mut self.buf)?;
            let (mut state, mut final_state, mut episodes) = (state, final_state, episodes);
            let sd = self.state_dim();
            let state = state.as_mut().map(|s| slice_mut("state", s, b * sd)).transpose()?;
            let final_state = final_state.as_mut().map(|s| slice_mut("final_state", s, b * sd)).transpose()?;
            let episodes = match episodes.as_mut() {
                Some(e) => Some(slice_mut("episodes", e, b * EpisodeStats::NAMES.len())?),
                None => None,
            };
            // Every buffer is checked before the step, so a bad one leaves the batch as it was.
            let mut agent_done = agent_done;
            let flags = match agent_done.as_mut() {
                Some((rt, rr, rd, wd)) => Some(AgentDone {
                    terminated: slice_mut("agent_done[0]", rt, b * n)?,
                    truncated: slice_mut("agent_done[1]", rr, b * n)?,
                    done: slice_mut("agent_done[2]", rd, b * n)?,
                    world_done: slice_mut("agent_done[3]", wd, b)?,
                }),
                None => None,
            };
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
                state,
                final_state,
            };
            let (batch, acts) = (&mut self.batch, &self.buf);
            py.detach(|| batch.step(acts, autoreset, out)).map_err(to_py)?;
            let (term, trunc) = (terminated.as_slice().expect("checked"), truncated.as_slice().expect("checked"));
            if let Some(e) = episodes {
                episode_rows(&self.batch, term, trunc, e);
            }
            if let Some(f) = flags {
                agent_done_flags(alive.as_slice().expect("checked"), term, trunc, n, f);
            }
            if !sb3_infos {
                return Ok(None);
            }
            if self.sb3_keys.is_none() {
                self.sb3_keys = Some(Sb3Keys::new(py)?);
            }
            let o = Outputs {
                terms: terms.as_slice().expect("checked"),
                success: success.as_slice().expect("checked"),
                terminated: term,
                truncated: trunc,
                reset: reset.as_slice().expect("checked"),
                final_obs: final_obs.as_slice().expect("checked"),
                od: n * d,
            };
            step_infos::sb3_infos(py, self.sb3_keys.as_ref().expect("set above"), &self.batch.tasks, o, info_terms).map(Some)
        })
    }

    /// Writes the global states (B, S) into `out`.
    fn states_into(&self, py: Python<'_>, mut out: PyReadwriteArray2<'_, f32>) -> PyResult<()> {
        guard(|| {
            let o = slice_mut("out", &mut out, self.batch.len() * self.state_dim())?;
            let batch = &self.batch;
            py.detach(|| batch.states(o));
            Ok(())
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
        self.batch.states(unsafe { a.as_slice_mut() }.expect("contiguous"));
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
            Ok(Self { batch, buf: Vec::new(), renderer: None, sb3_keys: None })
        })
    }
}

/// The per-robot done flags of the multi-agent envs, (B, N) each, and the worlds' done.
type AgentDoneArrays<'py> = (PyReadwriteArray2<'py, bool>, PyReadwriteArray2<'py, bool>, PyReadwriteArray2<'py, bool>, PyReadwriteArray1<'py, bool>);

/// Row i of `out` (B × K): the statistics of world i's episode if it ended in this step, NaN otherwise.
fn episode_rows(batch: &Batch, terminated: &[bool], truncated: &[bool], out: &mut [f32]) {
    let k = EpisodeStats::NAMES.len();
    for (i, (t, row)) in batch.tasks.iter().zip(out.chunks_mut(k)).enumerate() {
        match t.episode.as_ref().filter(|_| terminated[i] || truncated[i]) {
            Some(e) => row.iter_mut().zip(e.values()).for_each(|(o, v)| *o = v as f32),
            None => row.fill(f32::NAN),
        }
    }
}
