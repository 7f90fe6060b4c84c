//! `Task`: one learning episode driver (the native side of `FormationEnv` and
//! `FormationParallelEnv`). One call per step; conversion only.

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use formation_core::CoreError;
use formation_core::render::Renderer;
use formation_core::task::Task;

use crate::agents::{self, AgentStep, InfoKeys};
use crate::error::{guard, to_py};
use crate::read_action::read_f32;
use crate::task_spec::PyTaskSpec;

/// One learning episode driver on a `TaskSpec` (the native side of `FormationEnv` and
/// `FormationParallelEnv`): one native call per step.
#[pyclass(name = "Task", module = "formation_env._core")]
pub struct PyTask {
    pub task: Task,
    buf: Vec<f32>,
    /// One agent's action row (PettingZoo steps).
    row: Vec<f32>,
    rewards: Vec<f32>,
    keys: Option<InfoKeys>,
    renderer: Option<Renderer>,
}

pub type StepOut<'py> = (Bound<'py, PyArray2<f32>>, f64, bool, bool, [f64; 5], bool);
pub type GymStepOut<'py> = (Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>);

impl PyTask {
    fn obs<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let a = PyArray2::<f32>::zeros(py, [self.task.n_robots(), self.task.obs_dim()], false);
        // SAFETY: the array was just created here and nothing else references it.
        self.task.observe(unsafe { a.as_slice_mut() }.expect("fresh arrays are contiguous"));
        a
    }

    fn with_task(task: Task) -> Self {
        Self { task, buf: Vec::new(), row: Vec::new(), rewards: Vec::new(), keys: None, renderer: None }
    }

    fn keys(&mut self, py: Python<'_>) -> &InfoKeys {
        self.keys.get_or_insert_with(|| InfoKeys::new(py))
    }

    fn action_dims(&self) -> Vec<usize> {
        let (r, c) = self.task.action_shape();
        if self.task.cfg.action.mode == formation_core::task::ActionMode::Gains && !self.task.cfg.action.per_robot_gains { vec![c] } else { vec![r, c] }
    }

    fn do_step(&mut self, action: &Bound<'_, PyAny>) -> PyResult<formation_core::task::StepResult> {
        let dims = self.action_dims();
        read_f32("action", action, &dims, &mut self.buf)?;
        self.task.step(&self.buf).map_err(to_py)
    }
}

#[pymethods]
impl PyTask {
    #[new]
    fn new(spec: &PyTaskSpec) -> PyResult<Self> {
        guard(|| Ok(Self::with_task(Task::new(spec.cfg.clone()).map_err(to_py)?)))
    }

    /// Seeds the stream of episode seeds; the next `reset` starts its first episode.
    fn seed(&mut self, stream: u64) {
        self.task.seed(stream);
    }

    /// Starts the next episode and returns its first observation (N, D) float32.
    fn reset<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        guard(|| {
            self.task.reset().map_err(to_py)?;
            Ok(self.obs(py))
        })
    }

    /// Starts the episode of exactly `seed` (as `Simulator(scenario, seed)` does),
    /// outside the seeded stream; returns its first observation.
    fn reset_episode<'py>(&mut self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray2<f32>>> {
        guard(|| {
            self.task.reset_episode(seed).map_err(to_py)?;
            Ok(self.obs(py))
        })
    }

    /// One step: (obs, reward, terminated, truncated, reward terms, success).
    fn step<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<StepOut<'py>> {
        guard(|| {
            let r = self.do_step(action)?;
            Ok((self.obs(py), r.reward, r.terminated, r.truncated, self.task.rewards.terms(), r.success))
        })
    }

    /// One step as Gymnasium's `step` returns it: (obs (N·D,) float32, reward,
    /// terminated, truncated, info with `reward_<term>` and `is_success`).
    fn step_gym<'py>(&mut self, py: Python<'py>, action: &Bound<'py, PyAny>) -> PyResult<GymStepOut<'py>> {
        guard(|| {
            let r = self.do_step(action)?;
            let obs = PyArray1::<f32>::zeros(py, [self.task.n_robots() * self.task.obs_dim()], false);
            // SAFETY: the array was just created here and nothing else references it.
            self.task.observe(unsafe { obs.as_slice_mut() }.expect("fresh arrays are contiguous"));
            let info = PyDict::new(py);
            let terms = self.task.rewards.terms();
            let keys = self.keys(py);
            for (k, v) in keys.terms.iter().zip(terms) {
                info.set_item(k.bind(py), v)?;
            }
            info.set_item(keys.success.bind(py), r.success)?;
            Ok((obs, r.reward, r.terminated, r.truncated, info))
        })
    }

    /// One PettingZoo step: the action of each name in `agents` (robot `rows[k]`) from
    /// the dict `actions`, then (observations, rewards, terminations, truncations,
    /// infos) keyed by those names, and the agents left afterwards (None when all go on).
    fn step_parallel<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyDict>,
        agents: &Bound<'py, PyList>,
        rows: Vec<usize>,
    ) -> PyResult<agents::Dicts<'py>> {
        guard(|| {
            if agents.len() != rows.len() {
                return Err(to_py(CoreError::action("rows", format!("expected one row per agent ({}), got {}", agents.len(), rows.len()))));
            }
            let (n, (_, a)) = (self.task.n_robots(), self.task.action_shape());
            agents::read_rows(actions, agents, &rows, n, a, &mut self.buf, &mut self.row)?;
            let r = self.task.step(&self.buf).map_err(to_py)?;
            self.rewards.resize(n, 0.0);
            self.task.agent_rewards(&mut self.rewards);
            let obs = self.obs(py).into_any();
            self.keys(py);
            let step = AgentStep {
                obs: &obs,
                reward: &self.rewards,
                alive: &self.task.sim.world.alive,
                individual: &self.task.rewards.individual,
                team: self.task.rewards.team,
                terminated: r.terminated,
                truncated: r.truncated,
            };
            agents::dicts(py, self.keys.as_ref().expect("set above"), agents, &rows, step)
        })
    }

    /// The current observation (N, D) float32.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        self.obs(py)
    }

    /// The global state vector for centralized critics.
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let a = PyArray1::<f32>::zeros(py, [self.task.state_dim()], false);
        // SAFETY: fresh array, no other reference.
        self.task.state(unsafe { a.as_slice_mut() }.expect("contiguous"));
        a
    }

    /// The analytic controller's u as an acceleration-mode action (N, 2) in [-1, 1].
    fn avf_action<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        let a = PyArray2::<f32>::zeros(py, [self.task.n_robots(), 2], false);
        // SAFETY: fresh array, no other reference.
        self.task.avf_action(unsafe { a.as_slice_mut() }.expect("contiguous"));
        a
    }

    /// An RGB frame (height, width, 3) uint8 of the current state.
    #[pyo3(signature = (width = 512, height = 512))]
    fn render<'py>(&mut self, py: Python<'py>, width: u32, height: u32) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guard(|| {
            if !(16..=8192).contains(&width) || !(16..=8192).contains(&height) {
                return Err(to_py(CoreError::bad_value("render size", format!("{width}x{height}"), "width and height must be in 16..=8192")));
            }
            if self.renderer.as_ref().is_none_or(|r| r.width != width || r.height != height) {
                self.renderer = Renderer::new(width, height);
            }
            let a = PyArray3::<u8>::zeros(py, [height as usize, width as usize, 3], false);
            let r = self.renderer.as_mut().expect("created above");
            // SAFETY: fresh array, no other reference.
            r.render(&self.task, unsafe { a.as_slice_mut() }.expect("contiguous"));
            Ok(a)
        })
    }

    /// Number of robots N.
    #[getter]
    fn n_robots(&self) -> usize {
        self.task.n_robots()
    }
    /// The statistics of the last episode that ended (None before the first one), or
    /// with `now` of the episode so far (None when the task keeps no metrics).
    #[pyo3(signature = (now = false))]
    fn episode_stats<'py>(&self, py: Python<'py>, now: bool) -> PyResult<Option<Bound<'py, PyDict>>> {
        let e = if now { self.task.stats_now() } else { self.task.episode };
        e.as_ref().map(|e| episode_dict(py, e)).transpose()
    }
    /// The analytic controller's profile, `"dissertation"` or `"robust"`.
    #[getter]
    fn profile(&self) -> &'static str {
        self.task.sim.config.options.profile.name()
    }
    /// Number of targets T.
    #[getter]
    fn n_targets(&self) -> usize {
        self.task.n_targets()
    }
    /// Length D of one robot's observation row.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.task.obs_dim()
    }
    /// Length S of the global state vector (`state()`).
    #[getter]
    fn state_dim(&self) -> usize {
        self.task.state_dim()
    }
    /// Shape of one action: (N, 2), (N, G) or (G,).
    #[getter]
    fn action_shape(&self) -> Vec<usize> {
        self.action_dims()
    }
    /// Names of the gains the `"gains"` action mode scales, in order (G of them).
    #[getter]
    fn tunable_gains(&self) -> Vec<&'static str> {
        self.task.sim.controller.tunable_gains()
    }
    /// The controller kind of the current episode's scenario (`"shape"`, …).
    #[getter]
    fn controller(&self) -> &'static str {
        self.task.sim.config.controller.name()
    }
    /// The `name` of the current episode's scenario.
    #[getter]
    fn scenario_name(&self) -> String {
        self.task.sim.config.name.clone()
    }
    /// The time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.task.sim.world.spec.dt
    }
    /// The current episode's step limit: the spec's `max_steps`, at most the scenario's duration in steps.
    #[getter]
    fn max_steps(&self) -> u64 {
        self.task.step_limit_now()
    }
    /// Steps taken in the current episode.
    #[getter]
    fn steps(&self) -> u64 {
        self.task.sim.world.steps
    }
    /// The seed of the current episode (as for `reset_episode`).
    #[getter]
    fn episode_seed(&self) -> u64 {
        self.task.episode_seed
    }
    /// True until the first `reset` (no episode started yet).
    #[getter]
    fn needs_reset(&self) -> bool {
        self.task.needs_reset()
    }
    /// Which robots are still working (N,) bool.
    #[getter]
    fn alive<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        PyArray1::from_slice(py, &self.task.sim.world.alive)
    }
    /// Each robot's group (target index) (N,) int32; -1 when broken, 0 without groups.
    #[getter]
    fn group<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<i32>> {
        PyArray1::from_slice(py, &self.task.sim.diag.group)
    }
    /// True robot positions (N, 2), m.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        crate::convert::arr2(py, &self.task.sim.world.pos)
    }
    /// True robot velocities (N, 2), m/s.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        crate::convert::arr2(py, &self.task.sim.world.vel)
    }

    /// The current episode's scenario (for a family, the one drawn for this episode).
    #[getter]
    fn scenario(&self) -> PyResult<crate::scenario::PyScenario> {
        let cfg = self.task.sim.config.clone();
        let text = toml::to_string(&cfg).map_err(|e| to_py(CoreError::State(format!("cannot write the scenario as TOML: {e}"))))?;
        Ok(crate::scenario::PyScenario { cfg, text, source: "<task>".into() })
    }

    /// A `Simulator` holding a copy of the current episode (metrics, diagnostics).
    fn simulator(&self) -> crate::simulator::PySimulator {
        crate::simulator::PySimulator::from_sim(self.task.sim.clone())
    }

    /// The complete state as bytes (pickling); `Task.from_bytes` continues bit-identically.
    fn to_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut out = Vec::new();
        ciborium::into_writer(&self.task, &mut out).map_err(|e| to_py(CoreError::State(e.to_string())))?;
        Ok(PyBytes::new(py, &out))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Py<PyAny>, (Bound<'py, PyBytes>,))> {
        let ctor = py.get_type::<PyTask>().getattr("from_bytes")?.unbind();
        Ok((ctor, (self.to_bytes(py)?,)))
    }

    /// A task restored from `Task.to_bytes()` bytes.
    #[staticmethod]
    fn from_bytes(state: &[u8]) -> PyResult<Self> {
        guard(|| {
            let task: Task = ciborium::from_reader(state).map_err(|e| to_py(CoreError::State(format!("cannot restore task state: {e}"))))?;
            Ok(Self::with_task(task))
        })
    }
}

/// An episode's statistics as the dict the environments put in `info["episode_metrics"]`
/// (undefined values, e.g. a target never reached, are NaN: every value keeps one type,
/// so vector envs stack them into arrays as gymnasium does).
pub fn episode_dict<'py>(py: Python<'py>, e: &formation_core::task::EpisodeStats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    // Typed as they read: flags bool, counts int, the rest float (NaN where undefined).
    for (name, v) in formation_core::task::EpisodeStats::NAMES.iter().zip(e.values()) {
        match *name {
            "success" | "reached" => d.set_item(name, v != 0.0)?,
            "length" | "collisions" | "obstacle_contacts" => d.set_item(name, v as u64)?,
            _ => d.set_item(name, v)?,
        }
    }
    Ok(d)
}
