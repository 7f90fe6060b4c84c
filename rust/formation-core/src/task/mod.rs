//! A learning task: a scenario source (a fixed scenario or a randomized family), an
//! action mode, observation and reward settings, and the running episode. The Gymnasium,
//! vector and PettingZoo environments are all thin views of `Task` (or a `Batch` of them).
//!
//! Seeding: `seed(s)` seeds a portable ChaCha stream of episode seeds; each `reset`
//! draws the next one, so a seeded task replays the same sequence of episodes, single or
//! batched. Stepping never allocates.

pub mod action;
pub mod trail;

use std::cell::Cell;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub use action::{ActionConfig, ActionMode};
use trail::Trail;

use crate::error::{CoreError, Result};
use crate::math::{Vec2, clamp_norm};
use crate::observe::{MAX_SLOTS, ObsConfig, Observer, global_state};
use crate::reward::{RewardConfig, Rewards};
use crate::scenario::random::{Family, Split};
use crate::scenario::{Profile, RulesConfig, ScenarioConfig};
use crate::sim::{Action, Sim};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Source {
    Fixed(Box<ScenarioConfig>),
    /// A randomized family; every episode's scenario runs the controller profile and
    /// rules of `options` (`options.profile`, `[options.rules]`).
    Family {
        family: Family,
        robots: usize,
        split: Split,
        #[serde(default)]
        profile: Profile,
        #[serde(default)]
        rules: RulesConfig,
    },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskConfig {
    pub source: Source,
    pub action: ActionConfig,
    pub obs: ObsConfig,
    pub reward: RewardConfig,
    /// Truncate after this many steps (and always at the scenario's duration).
    pub max_steps: Option<u64>,
    /// Terminate when the controller's success criterion holds (default: the
    /// scenario's `options.stop_on_success`).
    pub terminate_on_success: Option<bool>,
    /// Trail length kept for rendering (0: no trails recorded).
    pub trail_len: usize,
    /// Keep the run metrics, and so the episode statistics (`Task::episode`); off skips
    /// them (they never change a trajectory) for about 5 % of a batched step.
    #[serde(default = "crate::yes")]
    pub episode_metrics: bool,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepResult {
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub success: bool,
}

/// What an episode came to, taken from the metrics on the step that ends it (before a
/// batch resets the task): the statistics RL tools log per episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeStats {
    /// The success criterion held on the last step.
    pub success: bool,
    /// It held at some step.
    pub reached: bool,
    pub time_to_target: Option<f64>,
    pub steps: u64,
    pub time: f64,
    pub collisions: u64,
    pub obstacle_contacts: u64,
    /// Smallest robot–obstacle clearance and robot–robot distance (∞: none measured).
    pub min_clearance: f64,
    pub min_robot_distance: f64,
    /// Summed over the robots, m.
    pub path_length: f64,
    pub control_effort: f64,
    pub final_tracking_error: f64,
    pub mean_formation_error: f64,
}

impl EpisodeStats {
    /// The statistics' names, in the order of [`EpisodeStats::values`].
    pub const NAMES: [&'static str; 13] = [
        "success",
        "reached",
        "time_to_target",
        "length",
        "time",
        "collisions",
        "obstacle_contacts",
        "min_clearance",
        "min_robot_distance",
        "path_length",
        "control_effort",
        "final_tracking_error",
        "mean_formation_error",
    ];

    /// The statistics as numbers (flags 0/1; NaN where undefined: no time to target, no
    /// clearance or distance measured), in the order of [`EpisodeStats::NAMES`].
    pub fn values(&self) -> [f64; 13] {
        let opt = |x: f64| if x.is_finite() { x } else { f64::NAN };
        [
            self.success as u8 as f64,
            self.reached as u8 as f64,
            self.time_to_target.unwrap_or(f64::NAN),
            self.steps as f64,
            self.time,
            self.collisions as f64,
            self.obstacle_contacts as f64,
            opt(self.min_clearance),
            opt(self.min_robot_distance),
            self.path_length,
            self.control_effort,
            opt(self.final_tracking_error),
            opt(self.mean_formation_error),
        ]
    }

    fn of(sim: &Sim, success: bool) -> Self {
        let m = &sim.metrics;
        Self {
            success,
            reached: m.reached,
            time_to_target: m.time_to_reach,
            steps: m.steps,
            time: m.time,
            collisions: m.robot_collisions,
            obstacle_contacts: m.obstacle_penetrations,
            min_clearance: m.min_obstacle_clearance,
            min_robot_distance: m.min_robot_distance,
            path_length: m.path_length.iter().sum(),
            control_effort: m.control_effort,
            final_tracking_error: m.final_tracking_error,
            mean_formation_error: m.mean_formation_error,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Task {
    pub cfg: TaskConfig,
    pub sim: Sim,
    pub rewards: Rewards,
    pub episode_seed: u64,
    pub last: StepResult,
    /// The statistics of the last episode that ended (None before the first one).
    #[serde(default)]
    pub episode: Option<EpisodeStats>,
    pub trail: Trail,
    seeds: ChaCha8Rng,
    needs_reset: bool,
    limit: u64,
    n_gains: usize,
}

/// A step's buffers, rebuilt on every step: per thread, not per task, so that a batch's
/// tasks share buffers that stay in cache.
#[derive(Default)]
struct StepScratch {
    /// The accelerations the action asks for.
    u: Vec<Vec2>,
    /// The gain multipliers of the `gains` mode.
    mult: Vec<f64>,
    /// Robots alive before the step (the ones the rewards count).
    counted: Vec<bool>,
}

thread_local! {
    static STEP: crate::scratch::Slot<StepScratch> = const { Cell::new(None) };
}

fn scenario_of(source: &Source, seed: u64) -> Result<ScenarioConfig> {
    match source {
        Source::Fixed(c) => Ok((**c).clone()),
        Source::Family { family, robots, split, profile, rules } => {
            let mut c = family.generate(seed, *split, *robots)?;
            c.options.profile = *profile;
            c.options.rules = *rules;
            Ok(c)
        }
    }
}

impl Task {
    /// Builds the task (its first scenario is drawn with seed 0 to fix the sizes); it
    /// must be `reset` before the first step.
    pub fn new(cfg: TaskConfig) -> Result<Self> {
        cfg.action.validate()?;
        validate_obs(&cfg.obs)?;
        let sim = Sim::new(scenario_of(&cfg.source, 0)?, Some(0))?;
        let n = sim.n_robots();
        let n_gains = sim.controller.tunable_gains().len();
        if cfg.action.mode == ActionMode::Gains && n_gains == 0 {
            return Err(CoreError::bad_value(
                "action_mode",
                "\"gains\"",
                format!("controller \"{}\" has no tunable gains; use \"acceleration\" or \"residual\"", sim.config.controller.name()),
            ));
        }
        let mut reward = cfg.reward;
        reward.length_scale = cfg.obs.position_scale;
        let trail = Trail::new(n, cfg.trail_len);
        let mut t = Task {
            cfg: TaskConfig { reward, ..cfg },
            rewards: Rewards::new(n),
            episode_seed: 0,
            last: StepResult::default(),
            episode: None,
            trail,
            seeds: ChaCha8Rng::seed_from_u64(0),
            needs_reset: true,
            limit: 0,
            n_gains,
            sim,
        };
        t.limit = t.step_limit();
        t.set_metrics_enabled(t.cfg.episode_metrics);
        Ok(t)
    }

    fn step_limit(&self) -> u64 {
        let d = self.sim.steps_in_duration().max(1);
        self.cfg.max_steps.map_or(d, |m| m.min(d))
    }

    /// Prefetches this task's state ahead of its step in a batch ([`crate::prefetch`]): a
    /// hint that changes no result (public for `examples/step_parts.rs`).
    pub fn prefetch(&self) {
        crate::prefetch::value(self);
        self.sim.prefetch();
        crate::prefetch::slice(&self.rewards.individual);
    }

    pub fn n_robots(&self) -> usize {
        self.sim.n_robots()
    }
    pub fn n_targets(&self) -> usize {
        self.sim.world.targets.len()
    }
    pub fn n_gains(&self) -> usize {
        self.n_gains
    }
    pub fn obs_dim(&self) -> usize {
        self.cfg.obs.dim()
    }
    pub fn state_dim(&self) -> usize {
        ObsConfig::state_dim(self.n_robots(), self.n_targets())
    }
    /// (rows, cols) of one action.
    pub fn action_shape(&self) -> (usize, usize) {
        self.cfg.action.shape(self.n_robots(), self.n_gains)
    }
    pub fn step_limit_now(&self) -> u64 {
        self.limit
    }
    /// The task's name for labels: its family, or its scenario's name.
    pub fn label(&self) -> &str {
        match &self.cfg.source {
            Source::Family { family, .. } => family.name(),
            Source::Fixed(c) => &c.name,
        }
    }

    /// The statistics of the episode so far (None when the metrics are off).
    pub fn stats_now(&self) -> Option<EpisodeStats> {
        self.sim.metrics_enabled().then(|| EpisodeStats::of(&self.sim, self.last.success))
    }

    pub fn needs_reset(&self) -> bool {
        self.needs_reset
    }
    /// Elapsed fraction of the scenario duration (not of a shorter time limit, which a
    /// gymnasium `TimeLimit` wrapper may impose without the task knowing).
    pub fn time_frac(&self) -> f64 {
        self.sim.world.steps as f64 / self.sim.steps_in_duration().max(1) as f64
    }

    /// Turns the run metrics on (the default) or off, from the next step on. They never
    /// change the trajectory; a `Batch`, which does not expose them, turns them off.
    pub fn set_metrics_enabled(&mut self, on: bool) {
        self.sim.set_metrics_enabled(on);
    }

    /// Seeds the stream of episode seeds (once per `reset(seed=…)` in Python).
    pub fn seed(&mut self, stream: u64) {
        self.seeds = ChaCha8Rng::seed_from_u64(stream);
    }

    /// Starts the next episode of the seeded stream.
    pub fn reset(&mut self) -> Result<()> {
        let seed = self.seeds.next_u64();
        self.reset_episode(seed)
    }

    /// Starts the episode of `seed` (its scenario, random start and noise).
    pub fn reset_episode(&mut self, seed: u64) -> Result<()> {
        match &self.cfg.source {
            Source::Fixed(_) => self.sim.reset(seed)?,
            source => {
                let mut fresh = Sim::new(scenario_of(source, seed)?, Some(seed))?;
                fresh.set_metrics_enabled(self.sim.metrics_enabled());
                if fresh.n_robots() != self.n_robots() {
                    return Err(CoreError::State("a family changed its robot count between episodes".into()));
                }
                self.sim = fresh;
            }
        }
        self.sim.controller.clear_gain_multipliers();
        self.episode_seed = seed;
        self.limit = self.step_limit();
        self.last = StepResult::default();
        self.needs_reset = false;
        self.trail.clear();
        self.trail.record(&self.sim.world.pos, &self.sim.world.alive);
        Ok(())
    }

    /// Checks an action (flat, row-major) without changing anything.
    pub fn check(&self, a: &[f32]) -> Result<()> {
        self.check_state()?;
        let (r, c) = self.action_shape();
        action::check(a, r, c)
    }

    /// The episode can take a step (it was reset and has not ended).
    pub fn check_state(&self) -> Result<()> {
        if self.needs_reset {
            return Err(CoreError::State("step() before reset(): call reset() first".into()));
        }
        if self.last.terminated || self.last.truncated {
            let why = if self.last.terminated { "terminated" } else { "truncated" };
            return Err(CoreError::State(format!("step() after the episode {why}: call reset() first")));
        }
        Ok(())
    }

    /// One step under action `a`; invalid actions change nothing.
    pub fn step(&mut self, a: &[f32]) -> Result<StepResult> {
        self.check(a)?;
        self.step_checked(a)
    }

    /// `step` for an action `check` has accepted in this state.
    pub(crate) fn step_checked(&mut self, a: &[f32]) -> Result<StepResult> {
        debug_assert!(self.check(a).is_ok());
        crate::scratch::with(&STEP, |s| self.step_in(s, a))
    }

    fn step_in(&mut self, s: &mut StepScratch, a: &[f32]) -> Result<StepResult> {
        let max_accel = self.sim.world.spec.limits.max_accel;
        let n = self.n_robots();
        s.counted.clear();
        s.counted.extend_from_slice(&self.sim.world.alive);
        s.u.resize(n, Vec2::zeros());
        match self.cfg.action.mode {
            ActionMode::Acceleration => {
                for (i, u) in s.u.iter_mut().enumerate() {
                    *u = Vec2::new(action::clip(a[2 * i]), action::clip(a[2 * i + 1])) * max_accel;
                }
                self.sim.step(Action::Accel(&s.u))?;
            }
            ActionMode::Residual => {
                let scale = self.cfg.action.residual_scale * max_accel;
                for (i, u) in s.u.iter_mut().enumerate() {
                    *u = Vec2::new(action::clip(a[2 * i]), action::clip(a[2 * i + 1])) * scale;
                }
                self.sim.step(Action::Residual(&s.u))?;
            }
            ActionMode::Gains => {
                let ln_r = self.cfg.action.gain_range.ln();
                s.mult.clear();
                s.mult.extend(a.iter().map(|x| (action::clip(*x) * ln_r).exp()));
                let sim = &mut self.sim;
                sim.controller.set_gain_multipliers(&s.mult, self.cfg.action.per_robot_gains)?;
                // The controller's u under the new gains (bypasses the cached one).
                sim.controller.control(&sim.world, &mut sim.diag, &mut s.u);
                sim.step(Action::Accel(&s.u))?;
            }
        }
        self.rewards.compute(&self.cfg.reward, &self.sim.world, &self.sim.diag, &s.counted);
        let success = self.sim.diag.reached;
        let stop = self.cfg.terminate_on_success.unwrap_or(self.sim.config.options.stop_on_success);
        let terminated = (stop && success) || self.sim.world.n_alive() == 0;
        let truncated = !terminated && self.sim.world.steps >= self.limit;
        self.last = StepResult { reward: self.rewards.total(), terminated, truncated, success };
        if (terminated || truncated) && self.sim.metrics_enabled() {
            self.episode = Some(EpisodeStats::of(&self.sim, success));
        }
        self.trail.record(&self.sim.world.pos, &self.sim.world.alive);
        Ok(self.last)
    }

    /// The N × D observation matrix, row-major.
    pub fn observe(&mut self, out: &mut [f32]) {
        let tf = self.time_frac();
        let cfg = self.cfg.obs;
        let u_avf = if cfg.include_avf {
            self.sim.avf();
            self.sim.last_avf()
        } else {
            &[]
        };
        Observer::with(|o| o.observe(&cfg, &self.sim.world, &self.sim.diag, u_avf, tf, out));
    }

    pub fn state(&self, out: &mut [f32]) {
        global_state(&self.cfg.obs, &self.sim.world, &self.sim.diag, self.time_frac(), out);
    }

    /// Per-robot rewards of the last step (team + individual terms).
    pub fn agent_rewards(&self, out: &mut [f32]) {
        for (i, r) in out.iter_mut().enumerate() {
            *r = self.rewards.of(i) as f32;
        }
    }

    /// The analytic controller's `u` as an acceleration-mode action: saturated to
    /// max_accel and divided by it, so it lies in [-1, 1]².
    pub fn avf_action(&mut self, out: &mut [f32]) {
        let a = self.sim.world.spec.limits.max_accel;
        for (i, u) in self.sim.avf().iter().enumerate() {
            let v = clamp_norm(*u, a) / a;
            out[2 * i] = (v.x as f32).clamp(-1.0, 1.0);
            out[2 * i + 1] = (v.y as f32).clamp(-1.0, 1.0);
        }
    }
}

fn validate_obs(o: &ObsConfig) -> Result<()> {
    let pos = |name: &str, x: f64| {
        if x > 0.0 && !x.is_nan() { Ok(()) } else { Err(CoreError::bad_value(name, x, "must be > 0 (inf allowed)")) }
    };
    pos("sensing_radius", o.sensing_radius)?;
    pos("obstacle_radius", o.obstacle_radius)?;
    if !(o.position_scale.is_finite() && o.position_scale > 0.0) {
        return Err(CoreError::bad_value("position_scale", o.position_scale, "must be a finite number > 0"));
    }
    if o.neighbours > MAX_SLOTS {
        return Err(CoreError::bad_value("neighbours", o.neighbours, format!("must be in 0..={MAX_SLOTS}")));
    }
    if o.obstacles > MAX_SLOTS {
        return Err(CoreError::bad_value("obstacles", o.obstacles, format!("must be in 0..={MAX_SLOTS}")));
    }
    Ok(())
}
