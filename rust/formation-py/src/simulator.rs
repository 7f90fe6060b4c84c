//! `Simulator`: one world with its analytic controller. Conversion only; all logic is in
//! formation-core.

use numpy::ndarray::Array3;
use numpy::{AllowTypeChange, IntoPyArray, PyArray2, PyArrayLike1, PyArrayLike2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};

use formation_core::expect::Checker;
use formation_core::math::{Vec2, flat};
use formation_core::record::Trajectory;
use formation_core::world::Shape;
use formation_core::{Action, Sim};

use crate::convert::{arr1, arr2, arr2_flat, read_vec2s};
use crate::error::{guard, to_py};
use crate::scenario::PyScenario;

/// One world of a scenario, stepped by its analytic controller or by external
/// accelerations; `seed` defaults to the scenario's.
#[pyclass(name = "Simulator", module = "formation_env._core")]
pub struct PySimulator {
    pub sim: Sim,
    buf: Vec<Vec2>,
}

impl PySimulator {
    pub fn from_sim(sim: Sim) -> Self {
        let n = sim.n_robots();
        Self { sim, buf: Vec::with_capacity(n) }
    }
}

#[pymethods]
impl PySimulator {
    /// A world built from `scenario`, reset with `seed` (default: the scenario's seed).
    #[new]
    #[pyo3(signature = (scenario, seed = None))]
    fn new(scenario: &PyScenario, seed: Option<u64>) -> PyResult<Self> {
        guard(|| Ok(Self::from_sim(Sim::new(scenario.cfg.clone(), seed).map_err(to_py)?)))
    }

    /// Back to t = 0; `seed` draws random starts and noise (default: the last seed).
    #[pyo3(signature = (seed = None))]
    fn reset(&mut self, seed: Option<u64>) -> PyResult<()> {
        guard(|| self.sim.reset(seed.unwrap_or(self.sim.seed)).map_err(to_py))
    }

    /// One step under external accelerations `u` of shape (N, 2), m/s².
    fn step(&mut self, u: PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<()> {
        guard(|| {
            read_vec2s("u", &u, self.sim.n_robots(), &mut self.buf)?;
            self.sim.step(Action::Accel(&self.buf)).map_err(to_py)
        })
    }

    /// One step under the analytic AVF controller.
    fn step_avf(&mut self) -> PyResult<()> {
        guard(|| self.sim.step(Action::Avf).map_err(to_py))
    }

    /// One step under `u_AVF + a`, `a` of shape (N, 2).
    fn step_residual(&mut self, a: PyArrayLike2<'_, f64, AllowTypeChange>) -> PyResult<()> {
        guard(|| {
            read_vec2s("a", &a, self.sim.n_robots(), &mut self.buf)?;
            self.sim.step(Action::Residual(&self.buf)).map_err(to_py)
        })
    }

    /// The controller's `u` (N, 2) at the current state, without stepping.
    fn avf_control<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        guard(|| Ok(arr2(py, self.sim.avf())))
    }

    /// Runs the analytic controller for `steps` (default: the rest of the duration) with
    /// the GIL released, returning the trajectory sampled every `record_every` steps.
    /// With `check=True` the scenario's `[[expect]]` tables are evaluated on every step
    /// and returned under `"expectations"`.
    #[pyo3(signature = (steps = None, record_every = 1, check = false))]
    fn run<'py>(&mut self, py: Python<'py>, steps: Option<u64>, record_every: u64, check: bool) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let steps = steps.unwrap_or_else(|| self.sim.steps_in_duration().saturating_sub(self.sim.world.steps));
            let mut checker = check.then(|| Checker::new(&self.sim.config.expect));
            let sim = &mut self.sim;
            let tr = py.detach(|| sim.run_recorded(steps, record_every, checker.as_mut())).map_err(to_py)?;
            let d = trajectory_dict(py, &tr)?;
            if let Some(c) = checker {
                let out = PyList::empty(py);
                for o in c.outcomes() {
                    let e = PyDict::new(py);
                    e.set_item("claim", o.claim)?;
                    e.set_item("source", o.source)?;
                    e.set_item("note", o.note)?;
                    e.set_item("measure", o.measure)?;
                    e.set_item("measured", o.measured)?;
                    e.set_item("reported", o.reported)?;
                    e.set_item("compare", o.compare.name())?;
                    e.set_item("tolerance", o.tolerance)?;
                    e.set_item("unit", o.unit.symbol())?;
                    e.set_item("min", o.min)?;
                    e.set_item("max", o.max)?;
                    e.set_item("needed", o.needed)?;
                    e.set_item("pass", o.pass)?;
                    out.append(e)?;
                }
                d.set_item("expectations", out)?;
            }
            Ok(d)
        })
    }

    /// True robot positions (N, 2), m.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, &self.sim.world.pos)
    }
    /// True robot velocities (N, 2), m/s.
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, &self.sim.world.vel)
    }
    /// The noisy estimates the controller sees.
    #[getter]
    fn estimated_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, &self.sim.world.est_pos)
    }
    /// The noisy velocity estimates the controller sees (N, 2), m/s.
    #[getter]
    fn estimated_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, &self.sim.world.est_vel)
    }
    /// The acceleration applied in the last step, after saturation (N, 2), m/s².
    #[getter]
    fn applied_control<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        arr2(py, &self.sim.world.applied_u)
    }
    /// Which robots are still working (N,) bool; broken robots are False.
    #[getter]
    fn alive<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<bool>> {
        arr1(py, &self.sim.world.alive)
    }
    /// Simulated time since the reset, s.
    #[getter]
    fn time(&self) -> f64 {
        self.sim.world.t
    }
    /// Steps taken since the reset.
    #[getter]
    fn steps(&self) -> u64 {
        self.sim.world.steps
    }
    /// The seed of the current run (random starts and sensing noise).
    #[getter]
    fn seed(&self) -> u64 {
        self.sim.seed
    }
    /// Number of robots N.
    #[getter]
    fn n_robots(&self) -> usize {
        self.sim.n_robots()
    }
    /// The time step, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.sim.world.spec.dt
    }
    /// The scenario's duration has been simulated.
    #[getter]
    fn finished(&self) -> bool {
        self.sim.finished()
    }
    /// Target positions (T, 2), m.
    #[getter]
    fn target_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let p: Vec<Vec2> = self.sim.world.targets.iter().map(|s| s.pos).collect();
        arr2(py, &p)
    }
    /// Target velocities (T, 2), m/s.
    #[getter]
    fn target_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let v: Vec<Vec2> = self.sim.world.targets.iter().map(|s| s.vel).collect();
        arr2(py, &v)
    }
    /// Which targets are present now (T,) bool.
    #[getter]
    fn target_present<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<bool>> {
        let p: Vec<bool> = self.sim.world.targets.iter().map(|s| s.present).collect();
        arr1(py, &p)
    }
    /// The scenario being run (its `text` is empty; `source` is `"<simulator>"`).
    #[getter]
    fn scenario(&self) -> PyScenario {
        PyScenario { cfg: self.sim.config.clone(), text: String::new(), source: "<simulator>".into() }
    }

    /// Primitive obstacles at the current time, as dicts with `kind` and geometry.
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        let t = self.sim.world.t;
        for o in &self.sim.world.spec.obstacles {
            let d = PyDict::new(py);
            let s = o.velocity * t;
            match &o.shape {
                Shape::Circle { center, radius } => {
                    d.set_item("kind", "circle")?;
                    d.set_item("center", [center.x + s.x, center.y + s.y])?;
                    d.set_item("radius", *radius)?;
                }
                Shape::Rectangle { min, max } => {
                    d.set_item("kind", "rectangle")?;
                    d.set_item("min", [min.x + s.x, min.y + s.y])?;
                    d.set_item("max", [max.x + s.x, max.y + s.y])?;
                }
                Shape::Segment { a, b } => {
                    d.set_item("kind", "segment")?;
                    d.set_item("a", [a.x + s.x, a.y + s.y])?;
                    d.set_item("b", [b.x + s.x, b.y + s.y])?;
                }
                Shape::Polygon { points } => {
                    d.set_item("kind", "polygon")?;
                    let pts: Vec<[f64; 2]> = points.iter().map(|p| [p.x + s.x, p.y + s.y]).collect();
                    d.set_item("points", pts)?;
                }
            }
            d.set_item("velocity", [o.velocity.x, o.velocity.y])?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Run metrics so far (`docs/scenario-format.md` defines each).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = &self.sim.metrics;
        let d = PyDict::new(py);
        let opt = |x: f64| if x.is_finite() { Some(x) } else { None };
        d.set_item("steps", m.steps)?;
        d.set_item("time", m.time)?;
        d.set_item("reached", m.reached)?;
        d.set_item("time_to_reach", m.time_to_reach)?;
        d.set_item("final_reached", m.final_reached)?;
        d.set_item("time_to_formation", m.time_to_formation)?;
        d.set_item("final_tracking_error", opt(m.final_tracking_error))?;
        d.set_item("min_robot_distance", opt(m.min_robot_distance))?;
        d.set_item("robot_collisions", m.robot_collisions)?;
        d.set_item("min_obstacle_clearance", opt(m.min_obstacle_clearance))?;
        d.set_item("obstacle_penetrations", m.obstacle_penetrations)?;
        d.set_item("mean_formation_error", opt(m.mean_formation_error))?;
        d.set_item("final_formation_error", opt(m.final_formation_error))?;
        d.set_item("path_length", m.path_length.clone())?;
        d.set_item("control_effort", m.control_effort)?;
        let groups = PyList::empty(py);
        for (t, s) in &m.group_sizes {
            groups.append((*t, s.clone()))?;
        }
        d.set_item("group_sizes", groups)?;
        Ok(d)
    }

    /// Controller diagnostics at the current state.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = &self.sim.diag;
        let n = self.sim.n_robots();
        let m = self.sim.world.spec.obstacles.len();
        let d = PyDict::new(py);
        let roles: Vec<u8> = g.role.iter().map(|r| *r as u8).collect();
        d.set_item("role", arr1(py, &roles))?;
        d.set_item("node", arr1(py, &g.node))?;
        d.set_item("nodes", arr2(py, &g.nodes))?;
        d.set_item("node_velocities", arr2(py, &g.node_vel))?;
        d.set_item("node_active", arr1(py, &g.node_active))?;
        d.set_item("leader", g.leader)?;
        d.set_item("group", arr1(py, &g.group))?;
        d.set_item("group_leader", arr1(py, &g.group_leader))?;
        d.set_item("energy_level", arr1(py, &g.energy_level))?;
        let rot: Vec<f64> = g.rot_dir.iter().map(|c| *c as f64).collect();
        d.set_item("rot_dir", arr2_flat(py, &rot, n, m))?;
        d.set_item("rot_mag", arr2_flat(py, &g.rot_mag, n, m))?;
        d.set_item("neighbour_start", arr1(py, &g.neighbour_start))?;
        d.set_item("neighbours", arr1(py, &g.neighbours))?;
        d.set_item("r_alpha_k", g.r_alpha_k)?;
        d.set_item("r_alpha", g.r_alpha)?;
        d.set_item("tracking_point", [g.tracking_point.x, g.tracking_point.y])?;
        d.set_item("tracking_error", g.tracking_error)?;
        d.set_item("formation_error", g.formation_error)?;
        d.set_item("reached", g.reached)?;
        Ok(d)
    }

    /// The controller's gains: name, dissertation symbol, meaning, default, value, tunable.
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        gain_list(py, &self.sim.controller.gains())
    }

    /// Names of the gains `set_gain_multipliers` scales, in order.
    fn tunable_gains(&self) -> Vec<&'static str> {
        self.sim.controller.tunable_gains()
    }

    /// Scales the tunable gains: shape (G,) for all robots or (N, G) per robot.
    fn set_gain_multipliers(&mut self, multipliers: &Bound<'_, PyAny>) -> PyResult<()> {
        guard(|| {
            if let Ok(a) = multipliers.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
                let v = a.as_array().to_vec();
                return self.sim.controller.set_gain_multipliers(&v, false).map_err(to_py);
            }
            let a: PyArrayLike2<'_, f64, AllowTypeChange> = multipliers.extract()?;
            let v: Vec<f64> = a.as_array().iter().copied().collect();
            let rows = a.as_array().shape()[0];
            if rows != self.sim.n_robots() {
                return Err(to_py(formation_core::CoreError::action(
                    "multipliers",
                    format!("expected {} rows (one per robot), got {rows}", self.sim.n_robots()),
                )));
            }
            self.sim.controller.set_gain_multipliers(&v, true).map_err(to_py)
        })
    }

    /// Resets every gain multiplier to 1 (the scenario's gains).
    fn clear_gain_multipliers(&mut self) {
        self.sim.controller.clear_gain_multipliers();
    }

    /// The whole state as bytes; `Simulator.from_state` continues bit-identically.
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyBytes> {
        PyBytes::new(py, &self.sim.snapshot())
    }

    /// A simulator restored from `Simulator.state()` bytes.
    #[staticmethod]
    fn from_state(state: &[u8]) -> PyResult<Self> {
        guard(|| Ok(Self::from_sim(Sim::restore(state).map_err(to_py)?)))
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Py<PyAny>, (Bound<'py, PyBytes>,))> {
        let ctor = py.get_type::<PySimulator>().getattr("from_state")?.unbind();
        Ok((ctor, (self.state(py),)))
    }

    fn __repr__(&self) -> String {
        format!("Simulator(scenario={:?}, robots={}, t={:.2})", self.sim.config.name, self.sim.n_robots(), self.sim.world.t)
    }
}

pub fn gain_list<'py>(py: Python<'py>, gains: &[formation_core::controller::GainInfo]) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for g in gains {
        let d = PyDict::new(py);
        d.set_item("name", g.name)?;
        d.set_item("symbol", g.symbol)?;
        d.set_item("doc", g.doc)?;
        d.set_item("default", g.default)?;
        d.set_item("value", g.value)?;
        d.set_item("tunable", g.tunable)?;
        out.append(d)?;
    }
    Ok(out)
}

fn vec3<'py>(py: Python<'py>, v: &[Vec2], t: usize, n: usize) -> PyResult<Bound<'py, PyAny>> {
    let a = Array3::from_shape_vec((t, n, 2), flat(v).to_vec()).map_err(|e| crate::error::value_error(e.to_string()))?;
    Ok(a.into_pyarray(py).into_any())
}

fn mat<'py, T: numpy::Element + Copy>(py: Python<'py>, v: &[T], t: usize, n: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(arr1(py, v).reshape([t, n])?.into_any())
}

fn trajectory_dict<'py>(py: Python<'py>, tr: &Trajectory) -> PyResult<Bound<'py, PyDict>> {
    let (t, n, m) = (tr.len(), tr.n_robots, tr.n_targets);
    let d = PyDict::new(py);
    d.set_item("t", arr1(py, &tr.t))?;
    d.set_item("positions", vec3(py, &tr.pos, t, n)?)?;
    d.set_item("velocities", vec3(py, &tr.vel, t, n)?)?;
    d.set_item("alive", mat(py, &tr.alive, t, n)?)?;
    d.set_item("role", mat(py, &tr.role, t, n)?)?;
    d.set_item("node", mat(py, &tr.node, t, n)?)?;
    d.set_item("group", mat(py, &tr.group, t, n)?)?;
    d.set_item("nodes", vec3(py, &tr.nodes, t, n)?)?;
    d.set_item("target_positions", vec3(py, &tr.target_pos, t, m)?)?;
    d.set_item("target_present", mat(py, &tr.target_present, t, m)?)?;
    d.set_item("leader", arr1(py, &tr.leader))?;
    d.set_item("tracking_error", arr1(py, &tr.tracking_error))?;
    d.set_item("formation_error", arr1(py, &tr.formation_error))?;
    d.set_item("r_alpha_k", arr1(py, &tr.r_alpha_k))?;
    d.set_item("r_alpha", arr1(py, &tr.r_alpha))?;
    Ok(d)
}
