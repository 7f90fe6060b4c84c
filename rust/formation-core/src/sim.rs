//! A simulation: a world, its controller, diagnostics and metrics, stepped as explicit
//! stages — control → action → integrate → controller update → metrics.

use serde::{Deserialize, Serialize};

use crate::controller::{Controller, Diagnostics};
use crate::error::{CoreError, Result};
use crate::math::Vec2;
use crate::metrics::Metrics;
use crate::scenario::{self, ScenarioConfig};
use crate::world::World;

/// What drives the robots for one step.
#[derive(Clone, Copy, Debug)]
pub enum Action<'a> {
    /// The analytic AVF controller.
    Avf,
    /// External accelerations, one per robot.
    Accel(&'a [Vec2]),
    /// `u = u_AVF + a`, one correction per robot.
    Residual(&'a [Vec2]),
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sim {
    pub config: ScenarioConfig,
    pub world: World,
    pub controller: Controller,
    pub diag: Diagnostics,
    pub metrics: Metrics,
    pub seed: u64,
    u_avf: Vec<Vec2>,
    avf_fresh: bool,
    u: Vec<Vec2>,
    /// Accumulate `metrics` every step (the default). Learning tasks that never read
    /// them may turn this off; `metrics` then keep the values of the last reset.
    #[serde(default = "crate::yes")]
    record_metrics: bool,
}

impl Sim {
    pub fn new(config: ScenarioConfig, seed: Option<u64>) -> Result<Self> {
        let seed = seed.unwrap_or(config.seed);
        let world = World::new(scenario::world_spec(&config), seed)?;
        let controller = Controller::new(&config, &world)?;
        let n = world.n_robots();
        let diag = Diagnostics::new(n, world.spec.obstacles.len(), world.spec.targets.len());
        let metrics = Metrics::new(&world, config.options.formation_tolerance);
        let mut sim = Sim {
            config,
            world,
            controller,
            diag,
            metrics,
            seed,
            u_avf: vec![Vec2::zeros(); n],
            avf_fresh: false,
            u: vec![Vec2::zeros(); n],
            record_metrics: true,
        };
        sim.reset(seed)?;
        Ok(sim)
    }

    /// Parses scenario text and builds the simulation.
    pub fn from_toml(text: &str, seed: Option<u64>) -> Result<Self> {
        Sim::new(scenario::parse(text)?, seed)
    }

    pub fn reset(&mut self, seed: u64) -> Result<()> {
        self.seed = seed;
        self.world.reset(seed)?;
        self.controller.reset(&self.world, &mut self.diag);
        self.metrics.reset(&self.world, &self.diag);
        self.avf_fresh = false;
        Ok(())
    }

    /// Prefetches the state a step reads ([`crate::prefetch`]).
    pub(crate) fn prefetch(&self) {
        self.world.prefetch();
        self.diag.prefetch();
        self.controller.prefetch();
        crate::prefetch::slices!(self.u_avf, self.u);
    }

    pub fn n_robots(&self) -> usize {
        self.world.n_robots()
    }

    /// Turns the per-step metrics on or off (on by default). While off, `step` skips
    /// them and `metrics` keep their values; turned back on they resume from there, so
    /// they then cover only the steps they were on for.
    pub fn set_metrics_enabled(&mut self, on: bool) {
        self.record_metrics = on;
    }

    pub fn metrics_enabled(&self) -> bool {
        self.record_metrics
    }

    /// The analytic controller's `u` at the current state (computed once per step).
    pub fn avf(&mut self) -> &[Vec2] {
        if !self.avf_fresh {
            self.controller.control(&self.world, &mut self.diag, &mut self.u_avf);
            self.avf_fresh = true;
        }
        &self.u_avf
    }

    /// The `u` of the last [`Sim::avf`] call (read-only; current until the next step).
    pub fn last_avf(&self) -> &[Vec2] {
        &self.u_avf
    }

    fn check(&self, argument: &str, a: &[Vec2]) -> Result<()> {
        let n = self.n_robots();
        if a.len() != n {
            return Err(CoreError::action(argument, format!("expected {n} rows (one [ux, uy] per robot), got {}", a.len())));
        }
        if let Some(i) = a.iter().position(|v| !(v.x.is_finite() && v.y.is_finite())) {
            return Err(CoreError::action(argument, format!("row {i} is not finite: [{}, {}]", a[i].x, a[i].y)));
        }
        Ok(())
    }

    /// Advances one `dt`. Invalid actions are rejected before anything changes.
    pub fn step(&mut self, action: Action) -> Result<()> {
        // The world steps under the given or computed `u` directly; `self.u` holds only a sum.
        match action {
            Action::Avf => {
                self.avf();
                self.world.step(&self.u_avf);
            }
            Action::Accel(a) => {
                self.check("action", a)?;
                self.world.step(a);
            }
            Action::Residual(a) => {
                self.check("action", a)?;
                self.avf();
                for i in 0..self.u.len() {
                    self.u[i] = self.u_avf[i] + a[i];
                }
                self.world.step(&self.u);
            }
        }
        self.controller.update(&self.world, &mut self.diag);
        if self.record_metrics {
            self.metrics.record(&self.world, &self.diag);
        }
        self.avf_fresh = false;
        Ok(())
    }

    /// The scenario's duration has elapsed.
    pub fn finished(&self) -> bool {
        self.world.t + 1e-9 >= self.config.duration
    }

    /// The complete state (scenario, world, RNG streams, controller, metrics) as bytes,
    /// for pickling and checkpoints; `restore` continues bit-identically.
    pub fn snapshot(&self) -> Vec<u8> {
        let mut out = Vec::new();
        ciborium::into_writer(self, &mut out).expect("serialising to memory cannot fail");
        out
    }

    pub fn restore(bytes: &[u8]) -> Result<Self> {
        ciborium::from_reader(bytes).map_err(|e| CoreError::State(format!("cannot restore simulator state: {e}")))
    }

    pub fn steps_in_duration(&self) -> u64 {
        (self.config.duration / self.config.dt).round() as u64
    }
}
