//! The single-robot controller of chapter 2: `u_r = u_r^t + u_r^o` (2.10), target
//! tracking (2.11)–(2.12) plus obstacle avoidance (2.17) with the repulsive (2.20) and
//! rotational (2.21)–(2.29) fields. Every robot of the world runs it on its own
//! against the first present target; robots do not see each other (chapter 2).
//!
//! (2.12) is read from the source as `f^t = −k_rp^t (p − p_t)/r_τ` inside r_τ and
//! `−k_rp^t n(p ← p_t)` outside (far-field magnitude k_rp^t = 3), not the spec's
//! `−k_rp^t r_τ n`: only this scale fits the rest of §2.4 — it balances the
//! repulsion (2.20) near r_β instead of 0.7 m from the wall, gives the λ_o = 2 of
//! Algorithm 2.1 a visible effect, and the reported catch-up after ~400 s (Fig. 2.10)
//! and robot speeds of about 2 m/s (Fig. 2.11) follow from k_rp^t / k_rv^t.

use serde::{Deserialize, Serialize};

use super::avoid_obstacles::{AvoidParams, avoid_obstacles_turning, obstacle_within};
use super::escape::{EscapeTracker, TRAP_RANGE, TrapParams};
use super::gains::RobotGains;
use super::target_view::TargetView;
use super::{Diagnostics, Law, Role};
use crate::error::Result;
use crate::field::attract_target::{capped_linear_unit, track};
use crate::field::rotate_around_obstacle::{RotationParams, direction_by_rule};
use crate::gains;
use crate::math::Vec2;
use crate::scenario::{RotationRule, Rules, ScenarioConfig};
use crate::world::World;

gains! {
    /// Chapter-2 gains, §2.4 (α_d is the spec's [choice]).
    pub struct SingleGains {
        target_radius: 100.0, "r_τ", Param, "radius inside which the target attraction (2.12) falls off linearly to 0 at the target; constant magnitude k_rp^t outside, m";
        obstacle_range: 20.0, "r_β", Param, "obstacle detection range (2.18): obstacles closer than this repel and rotate the robot, m";
        target_attraction: 3.0, "k_rp^t", Gain, "magnitude of the target attraction (2.12) beyond r_τ, m/s²";
        target_damping: 2.1, "k_rv^t", Gain, "damping on the velocity relative to the target (2.11), 1/s";
        obstacle_repulsion_inverse: 80.0, "k_r1^o", Gain, "inverse-distance term of the obstacle repulsion (2.20)";
        obstacle_repulsion_linear: 6.0, "k_r2^o", Gain, "linear term of the obstacle repulsion (2.20), 1/s²";
        obstacle_damping: 1.6, "k_rv^o", Gain, "damping on the velocity relative to each obstacle in range (2.17), 1/s";
        rotation_scale_aligned: 0.7, "c_1", Gain, "c_k of the Algorithm 2.1 fallback when the angle between f^top and n^or is below π/2 (2.27)";
        rotation_scale_opposed: 3.8, "c_2", Gain, "c_k of the Algorithm 2.1 fallback when that angle is π/2 or more (2.27)";
        rotation_offset: 2.0, "λ_o", Gain, "rotational magnitude added in the Algorithm 2.1 fallback, frees a robot at a balance point (Fig. 2.3), m/s²";
        rotation_angle: 1.0471975511965976, "α_d", Param, "desired angle between the total force and the obstacle normal n^op in Algorithm 2.1 (2.25), rad";
    }
}

impl SingleGains {
    /// The obstacle-avoidance parameters of (2.17) under the scenario's options.
    pub fn avoid(&self, o: &RotationOptions) -> AvoidParams {
        AvoidParams {
            r_beta: self.obstacle_range,
            k1: self.obstacle_repulsion_inverse,
            k2: self.obstacle_repulsion_linear,
            k_v: self.obstacle_damping,
            rotation: o.enabled.then_some(RotationParams {
                alpha_d: self.rotation_angle,
                c1: self.rotation_scale_aligned,
                c2: self.rotation_scale_opposed,
                lambda_o: self.rotation_offset,
                balance_eps: RotationParams::CHAPTER_2.balance_eps,
            }),
            rule: o.rule,
            trap_speed: o.trap.speed,
            escape_reach: o.escape_reach,
            give_way: o.rules.give_way,
        }
    }
}

/// The rotational-field options of a scenario (`[options]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RotationOptions {
    pub enabled: bool,
    pub rule: RotationRule,
    pub horizon: f64,
    pub trap: TrapParams,
    pub escape_reach: f64,
    /// The engineered rules in force (`options.profile`, `[options.rules]`).
    pub rules: Rules,
}

impl RotationOptions {
    pub fn from_config(cfg: &ScenarioConfig) -> Self {
        let o = &cfg.options;
        Self {
            enabled: o.rotational_field,
            rule: o.rotation_rule,
            horizon: o.prediction_horizon,
            trap: TrapParams::from_options(o),
            escape_reach: o.escape_reach,
            rules: o.rules(),
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SingleLaw {
    options: RotationOptions,
    reach_tolerance: f64,
    escape: EscapeTracker,
}

impl SingleLaw {
    /// Robot i is escaping a trap now (`escape.rs`).
    pub fn escaping(&self, i: usize) -> bool {
        self.escape.escaping(i)
    }
}

impl Law for SingleLaw {
    type Gains = SingleGains;

    fn prefetch(&self) {
        self.escape.prefetch();
    }

    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        Ok(Self { options: RotationOptions::from_config(cfg), reach_tolerance: cfg.options.reach_tolerance, escape: EscapeTracker::new(world.n_robots()) })
    }

    fn reset(&mut self, world: &World, gains: RobotGains<'_, SingleGains>, diag: &mut Diagnostics) {
        self.escape.reset();
        self.update(world, gains, diag);
    }

    fn control(&mut self, world: &World, gains: RobotGains<'_, SingleGains>, diag: &mut Diagnostics, u: &mut [Vec2]) {
        let m = world.spec.obstacles.len();
        let Some(tv) = TargetView::first(world, self.options.horizon) else {
            u.fill(Vec2::zeros());
            return;
        };
        for i in 0..world.n_robots() {
            let (dir, mag) = (&mut diag.rot_dir[i * m..(i + 1) * m], &mut diag.rot_mag[i * m..(i + 1) * m]);
            if !world.alive[i] {
                u[i] = Vec2::zeros();
                dir.fill(0);
                mag.fill(0.0);
                continue;
            }
            let g = &gains[i];
            let (p, v) = (world.est_pos[i], world.est_vel[i]);
            // (2.12) read as printed, −k (p − p_t)/r_τ inside r_τ and −k n outside (see
            // the module doc); (2.11).
            let f_t = capped_linear_unit(p, tv.pos, g.target_attraction, g.target_radius);
            // (2.17)
            let c = self.escape.direction(i).unwrap_or_else(|| direction_by_rule(self.options.rule, p, tv.pos, tv.future));
            let o = avoid_obstacles_turning(world, p, v, f_t, c, &g.avoid(&self.options), self.escape.escaping(i), dir, mag);
            u[i] = track(o.f_goal, v, tv.vel, tv.acc, g.target_damping) + o.u;
        }
    }

    fn update(&mut self, world: &World, gains: RobotGains<'_, SingleGains>, diag: &mut Diagnostics) {
        if let Some(tv) = TargetView::first(world, self.options.horizon) {
            for i in (0..world.n_robots()).filter(|&i| world.alive[i]) {
                let p = world.est_pos[i];
                // An escaping robot follows its obstacle out to escape_reach · r_β.
                let reach = if self.escape.escaping(i) { self.options.escape_reach } else { TRAP_RANGE };
                let near = obstacle_within(world, p, gains[i].obstacle_range * reach);
                let c = direction_by_rule(self.options.rule, p, tv.pos, tv.future);
                self.escape.observe_goal_from(i, world.t, p, tv.pos, |g| (p - g).norm(), world.est_vel[i].norm(), near, &self.options.trap, c);
            }
        }
        for (r, a) in diag.role.iter_mut().zip(&world.alive) {
            *r = if *a { Role::Leader } else { Role::Broken };
        }
        let first = world.alive.iter().position(|a| *a);
        diag.leader = first.map_or(-1, |i| i as i32);
        diag.formation_error = f64::NAN;
        match (first, world.first_present_target()) {
            (Some(i), Some(k)) => {
                diag.tracking_point = world.pos[i];
                diag.tracking_error = (world.pos[i] - world.targets[k].pos).norm();
                diag.reached = diag.tracking_error < self.reach_tolerance;
            }
            _ => {
                diag.tracking_error = f64::NAN;
                diag.reached = false;
            }
        }
    }
}
