//! Rewards for learning agents: a weighted sum of five terms, each reported on its own.
//! Team terms (shared by all robots) come from the controller's diagnostics; individual
//! terms from each robot's own state. All use the true state, never the estimates.
//!
//! | term       | kind       | per step                                                          |
//! |------------|------------|-------------------------------------------------------------------|
//! | tracking   | team       | −w_tracking · min(tracking_error / L, 10)                         |
//! | formation  | team       | −w_formation · min(formation_error / L, 10) (0 where undefined)   |
//! | collision  | individual | −w_collision · (alive robots closer than 2 · radius to this one)  |
//! | clearance  | individual | −w_clearance · Σ_o clamp(1 − (clearance_o − radius) / margin, 0, 2) |
//! | effort     | individual | −w_effort · \|u_applied\|² / max_accel²                           |
//!
//! L is the observation's `position_scale`. A robot's reward is the team terms plus its
//! individual terms; the single-agent reward is the team terms plus the mean of the
//! individual terms over the robots alive at the start of the step.

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use crate::controller::Diagnostics;
use crate::math::sqrt_below;
use crate::world::World;
use crate::world::grid::{BRUTE_FORCE_MAX, Grid, use_brute};
use crate::world::lists::each_robot;

pub const TERM_NAMES: [&str; 5] = ["tracking", "formation", "collision", "clearance", "effort"];
pub const N_TEAM: usize = 2;
pub const N_INDIVIDUAL: usize = 3;
/// Error terms are capped at this many length scales so one bad state cannot dominate.
const ERROR_CAP: f64 = 10.0;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RewardConfig {
    pub tracking: f64,
    pub formation: f64,
    pub collision: f64,
    pub clearance: f64,
    pub effort: f64,
    /// Obstacle clearance (beyond the body radius) below which the clearance term starts, m.
    pub safety_margin: f64,
    /// L, m (set from the observation's position scale).
    pub length_scale: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self { tracking: 1.0, formation: 0.5, collision: 10.0, clearance: 1.0, effort: 0.01, safety_margin: 5.0, length_scale: 100.0 }
    }
}

impl RewardConfig {
    /// Sets a weight by term name; an unknown name is an error listing the allowed ones.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), String> {
        let slot = match name {
            "tracking" => &mut self.tracking,
            "formation" => &mut self.formation,
            "collision" => &mut self.collision,
            "clearance" => &mut self.clearance,
            "effort" => &mut self.effort,
            "safety_margin" => &mut self.safety_margin,
            _ => return Err(format!("unknown reward weight {name:?}; allowed: {}, safety_margin", TERM_NAMES.join(", "))),
        };
        if !value.is_finite() || value < 0.0 || (name == "safety_margin" && value == 0.0) {
            return Err(format!("reward weight {name} = {value}: must be a finite number >= 0 (> 0 for safety_margin)"));
        }
        *slot = value;
        Ok(())
    }
}

/// One step's rewards: team terms, and individual terms per robot (N × 3).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Rewards {
    pub team: [f64; N_TEAM],
    pub individual: Vec<[f64; N_INDIVIDUAL]>,
    /// Mean of the individual terms over the robots alive at the start of the step.
    pub individual_mean: [f64; N_INDIVIDUAL],
}

/// `compute`'s buffers, rebuilt on every call: per thread, not per task, so that a
/// batch's tasks share buffers that stay in cache.
#[derive(Default)]
struct ContactScratch {
    grid: Grid,
    /// Per robot: alive robots closer than the contact distance.
    hits: Vec<u32>,
}

thread_local! {
    static CONTACTS: crate::scratch::Slot<ContactScratch> = const { Cell::new(None) };
}

impl Rewards {
    pub fn new(n: usize) -> Self {
        Self { individual: vec![[0.0; N_INDIVIDUAL]; n], ..Default::default() }
    }

    /// The five terms of the single-agent reward, in `TERM_NAMES` order.
    pub fn terms(&self) -> [f64; 5] {
        let (t, m) = (self.team, self.individual_mean);
        [t[0], t[1], m[0], m[1], m[2]]
    }

    /// The single-agent reward (sum of `terms`).
    pub fn total(&self) -> f64 {
        self.terms().iter().sum()
    }

    /// Robot `i`'s reward: team terms plus its own.
    pub fn of(&self, i: usize) -> f64 {
        self.team[0] + self.team[1] + self.individual[i].iter().sum::<f64>()
    }

    /// Computes the terms after a step; `counted` marks the robots alive before it.
    pub fn compute(&mut self, cfg: &RewardConfig, world: &World, diag: &Diagnostics, counted: &[bool]) {
        crate::scratch::with(&CONTACTS, |s| self.compute_in(s, cfg, world, diag, counted));
    }

    fn compute_in(&mut self, s: &mut ContactScratch, cfg: &RewardConfig, world: &World, diag: &Diagnostics, counted: &[bool]) {
        let capped = |e: f64| if e.is_finite() { (e / cfg.length_scale).clamp(0.0, ERROR_CAP) } else { 0.0 };
        self.team = [-cfg.tracking * capped(diag.tracking_error), -cfg.formation * capped(diag.formation_error)];
        let r = world.spec.robot_radius;
        let contact = 2.0 * r;
        let inv_a2 = 1.0 / (world.spec.limits.max_accel * world.spec.limits.max_accel);
        count_contacts(s, world, contact, counted);
        let hits = &s.hits;
        let row = |i: usize| {
            if !counted[i] {
                return [0.0; N_INDIVIDUAL];
            }
            let hits = if world.alive[i] { hits[i] } else { 0 };
            let mut near_obstacles = 0.0;
            // Obstacles farther than radius + margin add exactly +0 (bounding test).
            for o in world.obstacles_near(world.pos[i], r + cfg.safety_margin) {
                let c = world.spec.obstacles[o].clearance(world.pos[i], world.t) - r;
                near_obstacles += (1.0 - c / cfg.safety_margin).clamp(0.0, 2.0);
            }
            let effort = world.applied_u[i].norm_squared() * inv_a2;
            [-cfg.collision * hits as f64, -cfg.clearance * near_obstacles, -cfg.effort * effort]
        };
        let n = world.n_robots();
        each_robot(&mut self.individual[..n], row);
        // Summed in robot order on one thread: the same bits however the rows were built.
        let mut sum = [0.0; N_INDIVIDUAL];
        let mut count = 0usize;
        for row in self.individual[..n].iter().zip(counted).filter_map(|(row, &c)| c.then_some(row)) {
            for k in 0..N_INDIVIDUAL {
                sum[k] += row[k];
            }
            count += 1;
        }
        let c = count.max(1) as f64;
        self.individual_mean = [sum[0] / c, sum[1] / c, sum[2] / c];
    }
}

/// `hits[i]`: alive robots j ≠ i with |p_j − p_i| < `contact`, for the alive robots
/// in `counted`. A small swarm tests each pair once (|p_j − p_i|² is the same bits
/// either way round); a large one queries the grid per robot.
fn count_contacts(s: &mut ContactScratch, world: &World, contact: f64, counted: &[bool]) {
    let (pos, alive, n) = (&world.pos, &world.alive, world.n_robots());
    s.hits.clear();
    s.hits.resize(n, 0);
    if !(contact > 0.0) {
        return;
    }
    let r2 = contact * contact;
    let touching = |d2: f64| d2 <= r2 && sqrt_below(d2, contact);
    if use_brute(n, BRUTE_FORCE_MAX) {
        for i in 0..n {
            if !alive[i] {
                continue;
            }
            for j in i + 1..n {
                if alive[j] && touching((pos[j] - pos[i]).norm_squared()) {
                    s.hits[i] += 1;
                    s.hits[j] += 1;
                }
            }
        }
        return;
    }
    s.grid.rebuild(pos, alive, contact);
    let grid = &s.grid;
    each_robot(&mut s.hits, |i| {
        let mut h = 0;
        if counted[i] && alive[i] {
            grid.visit(pos, alive, i, contact, |_, d2| h += touching(d2) as u32);
        }
        h
    });
}
