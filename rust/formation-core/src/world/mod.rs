//! The world: robots, targets, obstacles, sensing and scheduled failures, as plain arrays.
//! `World::step` integrates one `dt` from a control array; it never allocates.

pub mod dynamics;
pub mod grid;
pub mod lists;
pub mod neighbours;
pub mod noise;
pub mod obstacle;
pub mod spawn;
pub mod target;

use serde::{Deserialize, Serialize};

use crate::error::CoreError;
use crate::math::Vec2;
pub use dynamics::Limits;
pub use noise::{NoiseParams, Sensor, sub_seed};
pub use obstacle::{Contact, Obstacle, Shape};
pub use spawn::Start;
pub use target::{Motion, Sine, Target, TargetState};

/// A scheduled failure: robot `robot` stops at time `at` and leaves the swarm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Break {
    pub robot: usize,
    pub at: f64,
}

/// Everything that defines a world before the seed is chosen.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WorldSpec {
    pub dt: f64,
    pub limits: Limits,
    /// Physical radius of a robot: two robots collide below `2 radius`, a robot
    /// penetrates an obstacle below `radius` clearance.
    pub robot_radius: f64,
    pub start: Start,
    pub breaks: Vec<Break>,
    pub targets: Vec<Target>,
    pub obstacles: Vec<Obstacle>,
    pub noise: NoiseParams,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct World {
    pub spec: WorldSpec,
    pub t: f64,
    pub steps: u64,
    pub pos: Vec<Vec2>,
    pub vel: Vec<Vec2>,
    pub alive: Vec<bool>,
    /// Control applied in the last step, after saturation.
    pub applied_u: Vec<Vec2>,
    /// Robots that broke during the last step.
    pub broke_last_step: Vec<bool>,
    pub targets: Vec<TargetState>,
    /// Sensed estimates the controller uses (equal to the truth without noise).
    pub est_pos: Vec<Vec2>,
    pub est_vel: Vec<Vec2>,
    pub est_target_pos: Vec<Vec2>,
    pub est_target_vel: Vec<Vec2>,
    /// Each obstacle's bounding box now, for the cheap skip test of [`World::beyond`].
    boxes: Vec<ObstacleBox>,
    sensor: Sensor,
    target_sensor: Sensor,
}

impl World {
    /// Prefetches the state a step reads ([`crate::prefetch`]).
    pub(crate) fn prefetch(&self) {
        crate::prefetch::slices!(
            self.pos,
            self.vel,
            self.alive,
            self.applied_u,
            self.broke_last_step,
            self.targets,
            self.est_pos,
            self.est_vel,
            self.est_target_pos,
            self.est_target_vel,
            self.boxes,
            self.spec.targets,
            self.spec.obstacles,
            self.spec.breaks
        );
    }

    pub fn new(spec: WorldSpec, seed: u64) -> Result<Self, CoreError> {
        let n = spec.start.count();
        let m = spec.targets.len();
        let z = Vec2::zeros();
        let mut w = World {
            t: 0.0,
            steps: 0,
            pos: vec![z; n],
            vel: vec![z; n],
            alive: vec![true; n],
            applied_u: vec![z; n],
            broke_last_step: vec![false; n],
            targets: vec![TargetState::default(); m],
            est_pos: vec![z; n],
            est_vel: vec![z; n],
            est_target_pos: vec![z; m],
            est_target_vel: vec![z; m],
            boxes: Vec::with_capacity(spec.obstacles.len()),
            sensor: Sensor::new(spec.noise, 0),
            target_sensor: Sensor::new(spec.noise, 0),
            spec,
        };
        w.reset(seed)?;
        Ok(w)
    }

    pub fn n_robots(&self) -> usize {
        self.pos.len()
    }

    pub fn n_alive(&self) -> usize {
        self.alive.iter().filter(|a| **a).count()
    }

    /// Back to t = 0 with the start positions drawn from `seed` (if random) and the
    /// noise streams seeded from it.
    pub fn reset(&mut self, seed: u64) -> Result<(), CoreError> {
        self.spec.start.fill(&mut self.pos, sub_seed(seed, 1), &self.spec.obstacles)?;
        self.vel.fill(Vec2::zeros());
        self.alive.fill(true);
        self.applied_u.fill(Vec2::zeros());
        self.broke_last_step.fill(false);
        self.t = 0.0;
        self.steps = 0;
        self.sensor.reseed(sub_seed(seed, 2));
        self.target_sensor.reseed(sub_seed(seed, 3));
        self.apply_breaks();
        self.refresh_obstacles();
        self.refresh();
        Ok(())
    }

    /// One step of `dt` under control `u` (one entry per robot; broken robots ignore it).
    pub fn step(&mut self, u: &[Vec2]) {
        let dt = self.spec.dt;
        let lim = self.spec.limits;
        for i in 0..self.pos.len() {
            if self.alive[i] {
                self.applied_u[i] = dynamics::integrate(&mut self.pos[i], &mut self.vel[i], u[i], dt, lim);
            } else {
                self.applied_u[i] = Vec2::zeros();
            }
        }
        self.steps += 1;
        self.t = self.steps as f64 * dt;
        self.apply_breaks();
        self.refresh();
    }

    fn apply_breaks(&mut self) {
        self.broke_last_step.fill(false);
        for b in &self.spec.breaks {
            if b.robot < self.alive.len() && self.alive[b.robot] && self.t + 1e-9 >= b.at {
                self.alive[b.robot] = false;
                self.vel[b.robot] = Vec2::zeros();
                self.broke_last_step[b.robot] = true;
            }
        }
    }

    /// Target states and obstacle boxes at the current time, and the sensed estimates.
    fn refresh(&mut self) {
        self.refresh_moving_obstacles();
        for (s, tg) in self.targets.iter_mut().zip(&self.spec.targets) {
            *s = tg.state(self.t);
        }
        self.sensor.sense(&self.pos, &self.vel, &mut self.est_pos, &mut self.est_vel);
        for k in 0..self.targets.len() {
            let s = self.targets[k];
            let (p, v) = (std::slice::from_ref(&s.pos), std::slice::from_ref(&s.vel));
            self.target_sensor.sense(p, v, std::slice::from_mut(&mut self.est_target_pos[k]), std::slice::from_mut(&mut self.est_target_vel[k]));
        }
    }

    /// Contact with obstacle `o` seen from point `p` now.
    #[inline]
    pub fn contact(&self, o: usize, p: Vec2) -> Contact {
        self.spec.obstacles[o].contact(p, self.t)
    }

    /// Recomputes the obstacle boxes at the current time (done on reset, and for the
    /// moving obstacles every step; call it after changing `spec.obstacles` or `t` by hand).
    pub fn refresh_obstacles(&mut self) {
        self.boxes.clear();
        let t = self.t;
        self.boxes.extend(self.spec.obstacles.iter().map(|ob| ObstacleBox::of(ob, t)));
    }

    /// The boxes of the moving obstacles at the current time. A fixed obstacle's box is
    /// the same at every time: `v_o t` is ±0, which changes at most the sign of a zero
    /// bound, and [`World::beyond_box`] answers the same for either sign.
    fn refresh_moving_obstacles(&mut self) {
        if self.boxes.len() != self.spec.obstacles.len() {
            return self.refresh_obstacles();
        }
        let t = self.t;
        for (b, ob) in self.boxes.iter_mut().zip(&self.spec.obstacles) {
            if ob.velocity != Vec2::zeros() {
                *b = ObstacleBox::of(ob, t);
            }
        }
    }

    /// True when obstacle `o` is certainly farther than `r` from `p`: `p` lies outside
    /// its bounding box by more than `r` plus a rounding margin, so the computed
    /// `contact(o, p).clearance` exceeds `r`. Never true inside the box (a clearance may
    /// be negative there), for a NaN `p` or `r`, or under [`grid::QueryMode::Brute`].
    #[inline]
    pub fn beyond(&self, o: usize, p: Vec2, r: f64) -> bool {
        grid::query_mode() != grid::QueryMode::Brute && self.beyond_box(o, p, r)
    }

    /// [`World::beyond`] by the bounding box alone (whatever the query mode).
    #[inline]
    fn beyond_box(&self, o: usize, p: Vec2, r: f64) -> bool {
        // An obstacle without a box (added by hand, not refreshed) is never skipped.
        let Some(b) = self.boxes.get(o) else { return false };
        let dx = (b.lo.x - p.x).max(p.x - b.hi.x).max(0.0);
        let dy = (b.lo.y - p.y).max(p.y - b.hi.y).max(0.0);
        let d2 = dx * dx + dy * dy;
        // NaN coordinates give d2 = 0 (`max` drops NaN): not beyond.
        if d2 == 0.0 {
            return false;
        }
        let reach = r + b.margin + 1e-9 * (p.x.abs() + p.y.abs());
        // Squared, no sqrt: the margin dwarfs the rounding of either side.
        reach < 0.0 || d2 > reach * reach
    }

    /// The obstacles whose clearance from `p` may be at most `r`, ascending: all but
    /// those [`World::beyond`] `r`. Every obstacle with `contact(o, p).clearance <= r` is
    /// among them, so a loop over them in this order adds up exactly as a loop over
    /// all obstacles that skips the farther ones. For a NaN `p` or `r` every obstacle
    /// is returned.
    #[inline]
    pub fn obstacles_near(&self, p: Vec2, r: f64) -> impl Iterator<Item = usize> + '_ {
        // The query mode is read once per query, not once per obstacle.
        let skip = grid::query_mode() != grid::QueryMode::Brute;
        (0..self.spec.obstacles.len()).filter(move |&o| !(skip && self.beyond_box(o, p, r)))
    }

    /// Index of the first present target, if any.
    pub fn first_present_target(&self) -> Option<usize> {
        self.targets.iter().position(|s| s.present)
    }
}

/// An obstacle's axis-aligned bounding box at one time, with the rounding margin of the
/// skip test (relative to the coordinates involved).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct ObstacleBox {
    lo: Vec2,
    hi: Vec2,
    margin: f64,
}

impl ObstacleBox {
    fn of(ob: &Obstacle, t: f64) -> Self {
        let (lo, hi) = ob.bounds(t);
        let margin = 1e-9 * (1.0 + lo.x.abs() + lo.y.abs() + hi.x.abs() + hi.y.abs() + (ob.velocity * t).abs().sum());
        ObstacleBox { lo, hi, margin }
    }
}
