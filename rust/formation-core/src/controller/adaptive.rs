//! The adaptive formation controller, §4.4 (4.14)–(4.28):
//! `u_i = u_i^o + u_i^j + u_i^t` with obstacle repulsion (4.15)–(4.17), adaptive links
//! (4.19)–(4.21) balanced at the swarm-wide spacing r_αk (4.23)–(4.25), and target
//! tracking (4.26)–(4.27) with the size-scaled gain (4.28). Below r_α1 the links break
//! and the robots pass as free robots, re-linking once the repulsion fades.

use serde::{Deserialize, Serialize};

use super::gains::RobotGains;
use super::swarm::{Neighbourhood, centroid, first_alive, spacing_error};
use super::{Diagnostics, GainSet, Law, Role};
use crate::error::{CoreError, Result};
use crate::field::adaptive_link::{Adaptation, AdaptiveParams, adapt, adaptive_link, desired_spacing};
use crate::field::attract_target::{capped_linear_unit, track};
use crate::field::link_neighbours::{away_from, damped};
use crate::field::pass_gap::repel_obstacles;
use crate::field::repel::repel;
use crate::gains;
use crate::math::Vec2;
use crate::scenario::ScenarioConfig;
use crate::world::World;
use crate::world::lists::per_robot;

gains! {
    /// Table 4.1 with the adaptive-size constants of §4.4.
    pub struct AdaptiveGains {
        r_alpha1: 10.0, "r_α1", Param, "minimum desired distance between neighbours; below it the links break (4.24)-(4.25)";
        r_alpha0: 20.0, "r_α0", Param, "maximum desired distance between neighbours, kept with no obstacle in sight (4.23)";
        r_beta: 30.0, "r_β", Param, "obstacle detection range (4.3), (4.17)";
        r_tau: 50.0, "r_τ", Param, "distance of approach to the target: linear attraction inside, constant outside (4.27)";
        target_attraction: 3.6, "k_ip^t", Gain, "target attraction before the size scaling k^t = k_ip^t r_α0/r_αk (4.28)";
        target_damping: 1.3, "k_iv^t", Gain, "damping relative to the target velocity (4.26)";
        link_damping: 1.5, "k_iv^j", Gain, "damping relative to the neighbours' velocities (4.19)";
        link_repulsion: 80.0, "k_ip^1j", Gain, "inverse-square term of the neighbour link (4.21)";
        link_attraction: 6.0, "k_ip^2j", Gain, "linear term of the neighbour link (4.21)";
        obstacle_repulsion: 95.0, "k_ip^o", Gain, "inverse-cube obstacle repulsion (4.17)";
        obstacle_repulsion_linear: 7.0, "k_ip^δ", Gain, "linear obstacle repulsion (4.17)";
        obstacle_damping: 1.6, "k_iv^o", Gain, "damping relative to the obstacle velocity (4.15); not in Table 4.1, [choice] the chapter-2 value k_rv^o";
        shrink_rate: 1.0, "k_c", Param, "metres of desired spacing lost per unit of mean obstacle repulsion (4.23); the source gives no value, [choice] 1: r_αk reaches r_α1 at a mean repulsion of 10, about three times the pull k_ip^t of a robot, i.e. when obstacles hold the swarm back harder than its robots pull";
        range_factor: 1.5, "3/2", Param, "neighbourhood radius over desired spacing while linked, r_α = 1.5 r_αk (4.24)";
    }
}

impl AdaptiveGains {
    pub fn params(&self) -> AdaptiveParams {
        AdaptiveParams {
            r_alpha1: self.r_alpha1,
            r_alpha0: self.r_alpha0,
            k1: self.link_repulsion,
            k2: self.link_attraction,
            k_c: self.shrink_rate,
            range_factor: self.range_factor,
            k_target: self.target_attraction,
        }
    }

    /// Range checks the `[gains]` table cannot express (positive radii, r_α1 ≤ r_α0).
    pub fn check(&self) -> Result<()> {
        for (name, v) in
            [("r_alpha1", self.r_alpha1), ("r_alpha0", self.r_alpha0), ("r_beta", self.r_beta), ("r_tau", self.r_tau), ("range_factor", self.range_factor)]
        {
            if !(v > 0.0) {
                return Err(CoreError::bad_value(format!("gains.{name}"), v, "must be > 0"));
            }
        }
        if self.r_alpha1 > self.r_alpha0 {
            return Err(CoreError::bad_value("gains.r_alpha1", self.r_alpha1, format!("must be <= r_alpha0 = {}", self.r_alpha0)));
        }
        Ok(())
    }
}

/// The swarm-wide adaptation at the current sensed state: the mean repulsion over all
/// detected robot–obstacle pairs (4.23), each pair with its robot's own gains, and the
/// quantities of (4.24)–(4.28) from `g` (radii and k_c are parameters, equal for all).
pub fn swarm_adaptation(world: &World, gains: RobotGains<'_, AdaptiveGains>, g: &AdaptiveGains) -> Adaptation {
    let (mut sum, mut pairs) = (0.0, 0usize);
    for i in 0..world.n_robots() {
        if !world.alive[i] {
            continue;
        }
        let gi = &gains[i];
        for o in world.obstacles_near(world.est_pos[i], gi.r_beta) {
            let c = world.contact(o, world.est_pos[i]);
            if c.clearance <= gi.r_beta {
                sum += repel(c.clearance, c.normal, gi.r_beta, gi.obstacle_repulsion, gi.obstacle_repulsion_linear).norm();
                pairs += 1;
            }
        }
    }
    let mean = if pairs > 0 { sum / pairs as f64 } else { 0.0 };
    adapt(desired_spacing(g.r_alpha0, g.shrink_rate, mean), &g.params())
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AdaptiveLaw {
    reach_tolerance: f64,
    /// `rules.gabriel_links`: link attraction only between Gabriel-graph neighbours.
    gabriel_links: bool,
    /// `rules.pass_gaps`.
    #[serde(default)]
    pass_gaps: bool,
    hood: Neighbourhood,
}

impl AdaptiveLaw {
    /// Adaptation and neighbour sets for the current estimates, written to `diag`.
    fn sense(&mut self, world: &World, gains: RobotGains<'_, AdaptiveGains>, diag: &mut Diagnostics) -> Adaptation {
        let g = first_alive(&world.alive, gains);
        let a = swarm_adaptation(world, gains, &g);
        // `rules.gabriel_links`, as the cooperative law's links: attraction (beyond the
        // link's zero, r_αk, or r_α1 once split) only between Gabriel-graph neighbours;
        // repulsion from every robot within r_α.
        let thin = self.gabriel_links.then_some(a.r_alpha_k.max(g.r_alpha1));
        self.hood.build_links(&world.est_pos, &world.alive, a.r_alpha, thin);
        self.hood.write(diag, |_, _| true);
        diag.r_alpha_k = a.r_alpha_k;
        diag.r_alpha = a.r_alpha;
        a
    }
}

impl Law for AdaptiveLaw {
    type Gains = AdaptiveGains;

    fn prefetch(&self) {
        self.hood.prefetch();
    }

    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        AdaptiveGains::from_table(&cfg.gains, cfg.controller.name())?.check()?;
        Ok(Self {
            reach_tolerance: cfg.options.reach_tolerance,
            gabriel_links: cfg.options.rules().gabriel_links,
            pass_gaps: cfg.options.rules().pass_gaps,
            hood: Neighbourhood::with_capacity(world.n_robots()),
        })
    }

    fn reset(&mut self, world: &World, gains: RobotGains<'_, AdaptiveGains>, diag: &mut Diagnostics) {
        self.update(world, gains, diag);
    }

    fn control(&mut self, world: &World, gains: RobotGains<'_, AdaptiveGains>, diag: &mut Diagnostics, u: &mut [Vec2]) {
        let a = self.sense(world, gains, diag);
        let target = world.first_present_target().map(|k| (world.est_target_pos[k], world.est_target_vel[k], world.targets[k].acc));
        let (p, v) = (&world.est_pos, &world.est_vel);
        let this = &*self;
        per_robot(&world.alive, u, |i| {
            let g = &gains[i];
            let ai = adapt(a.r_alpha_k, &g.params());
            let mut ui = Vec2::zeros();
            // (4.15)–(4.17): repulsion and damping of every obstacle within r_β.
            let goal = target.map(|(pt, _, _)| pt - p[i]);
            repel_obstacles(world, p[i], v[i], g.r_beta, g.obstacle_repulsion, g.obstacle_repulsion_linear, g.obstacle_damping, this.pass_gaps, goal, &mut ui);
            // (4.19)–(4.21): adaptive links to the neighbours within r_α.
            for &j in this.hood.of(i) {
                let j = j as usize;
                let d = (p[i] - p[j]).norm();
                ui += damped(adaptive_link(d, away_from(p[i], p[j], i, j), &ai, &g.params()), v[i], v[j], g.link_damping);
            }
            // (4.26)–(4.28): target tracking with the size-scaled gain.
            if let Some((pt, vt, at)) = target {
                ui += track(capped_linear_unit(p[i], pt, ai.k_target, g.r_tau), v[i], vt, at, g.target_damping);
            }
            ui
        });
    }

    fn update(&mut self, world: &World, gains: RobotGains<'_, AdaptiveGains>, diag: &mut Diagnostics) {
        let a = self.sense(world, gains, diag);
        for i in 0..world.n_robots() {
            let linked = a.linked && !self.hood.of(i).is_empty();
            diag.role[i] = if !world.alive[i] {
                Role::Broken
            } else if linked {
                Role::Active
            } else {
                Role::Free
            };
            diag.group[i] = if world.alive[i] { 0 } else { -1 };
        }
        let r_des = a.r_alpha_k.max(first_alive(&world.alive, gains).r_alpha1);
        diag.formation_error = spacing_error(&world.pos, &world.alive, &self.hood, r_des, |_, _| true);
        track_centroid(world, diag, self.reach_tolerance);
    }
}

/// Tracking diagnostics of a swarm that follows one target with its centroid (true
/// positions): error `|centroid − p_t|`, reached within `tolerance`.
pub fn track_centroid(world: &World, diag: &mut Diagnostics, tolerance: f64) {
    let c = centroid(&world.pos, &world.alive, |_| true).unwrap_or_default();
    diag.tracking_point = c;
    match world.first_present_target() {
        Some(k) => {
            diag.tracking_error = (c - world.targets[k].pos).norm();
            diag.reached = diag.tracking_error < tolerance;
        }
        None => {
            diag.tracking_error = f64::NAN;
            diag.reached = false;
        }
    }
}
