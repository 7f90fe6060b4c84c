//! Cooperative formation control with shared obstacle information, §4.5 (4.29)–(4.33):
//! neighbour links (4.7) within r_α, the repulsive + rotational obstacle terms that
//! every robot senses applied by all robots (4.30), and target tracking with the gain
//! reduced while the robot itself sees an obstacle (4.31)–(4.32). Each robot's obstacle
//! terms are those of chapter 2 (`avoid_obstacles`), including its trap escape.

use serde::{Deserialize, Serialize};

use super::adaptive::track_centroid;
use super::avoid_obstacles::{AvoidParams, avoid_obstacles, obstacle_within};
use super::escape::EscapeTracker;
use super::gains::RobotGains;
use super::single::RotationOptions;
use super::swarm::{Neighbourhood, first_alive, spacing_error};
use super::target_view::TargetView;
use super::{Diagnostics, GainSet, Law, Role};
use crate::error::{CoreError, Result};
use crate::field::attract_target::{capped_linear_unit, track};
use crate::field::link_neighbours::{away_from, damped, link};
use crate::field::rotate_around_obstacle::RotationParams;
use crate::gains;
use crate::math::Vec2;
use crate::scenario::{ObstacleSharing, ScenarioConfig};
use crate::world::World;
use crate::world::lists::per_robot;

gains! {
    /// Table 4.1 with the rotational-field constants of §2.3 and the open gains of §4.5.
    pub struct CooperativeGains {
        r_alpha0: 20.0, "r_α0", Param, "desired distance between neighbours, where the link force vanishes (4.7)";
        r_alpha: 30.0, "r_α", Param, "neighbourhood radius of the links (4.2); not in Table 4.1, [choice] 1.5 r_α0 as (4.24) gives with no obstacle: below the √3 r_α0 of the second neighbours in the desired swarm of Fig. 4.1, so a lattice at r_α0 is an equilibrium";
        r_beta: 30.0, "r_β", Param, "obstacle detection range (4.3)";
        r_tau: 50.0, "r_τ", Param, "distance of approach to the target: linear attraction inside, constant outside (4.31)";
        target_attraction_free: 3.6, "k_ξ1^t", Gain, "target attraction while the robot sees no obstacle (4.32); [choice] k_ip^t of Table 4.1";
        target_attraction_near: 1.8, "k_ξ2^t", Gain, "reduced target attraction while the robot sees an obstacle, k_ξ2^t < k_ξ1^t (4.32); [choice] k_ξ1^t / 2";
        target_damping: 1.3, "k_iv^t", Gain, "damping relative to the target velocity (4.33)";
        link_damping: 1.5, "k_iv^j", Gain, "damping relative to the neighbours' velocities (4.33)";
        link_repulsion: 80.0, "k_ip^1j", Gain, "inverse-square term of the neighbour link (4.7)";
        link_attraction: 6.0, "k_ip^2j", Gain, "linear term of the neighbour link (4.7)";
        obstacle_repulsion: 95.0, "k_ip^o", Gain, "inverse-cube obstacle repulsion f^op (2.20)";
        obstacle_repulsion_linear: 7.0, "k_ip^δ", Gain, "linear obstacle repulsion f^op (2.20)";
        obstacle_damping: 1.6, "k_kv^o", Gain, "damping relative to the obstacle velocity (4.30); not in Table 4.1, [choice] the chapter-2 value k_rv^o";
        rotation_c1: 0.6, "c1", Gain, "fallback rotational magnitude factor when f^top and n^or make an acute angle (2.27)";
        rotation_c2: 3.5, "c2", Gain, "fallback rotational magnitude factor when they make an obtuse angle (2.27)";
        rotation_lambda: 2.0, "λ_o", Gain, "fallback rotational magnitude at a balance point, Algorithm 2.1; not in Table 4.1, [choice] the chapter-2 value";
        rotation_angle: 1.0471975511965976, "α_d", Param, "desired angle between the total obstacle force and n^op (2.25); [choice] π/3";
    }
}

impl CooperativeGains {
    pub fn check(&self) -> Result<()> {
        for (name, v) in [("r_alpha0", self.r_alpha0), ("r_alpha", self.r_alpha), ("r_beta", self.r_beta), ("r_tau", self.r_tau)] {
            if !(v > 0.0) {
                return Err(CoreError::bad_value(format!("gains.{name}"), v, "must be > 0"));
            }
        }
        if self.r_alpha < self.r_alpha0 {
            return Err(CoreError::bad_value("gains.r_alpha", self.r_alpha, format!("must be >= r_alpha0 = {}", self.r_alpha0)));
        }
        Ok(())
    }

    /// The chapter-2 obstacle avoidance of one robot with these gains.
    fn avoid(&self, o: &RotationOptions) -> AvoidParams {
        AvoidParams {
            r_beta: self.r_beta,
            k1: self.obstacle_repulsion,
            k2: self.obstacle_repulsion_linear,
            k_v: self.obstacle_damping,
            rotation: o.enabled.then_some(RotationParams {
                alpha_d: self.rotation_angle,
                c1: self.rotation_c1,
                c2: self.rotation_c2,
                lambda_o: self.rotation_lambda,
                ..RotationParams::CHAPTER_2
            }),
            rule: o.rule,
            trap_speed: o.trap.speed,
            escape_reach: o.escape_reach,
            give_way: o.rules.give_way,
        }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CooperativeLaw {
    options: RotationOptions,
    sharing: ObstacleSharing,
    reach_tolerance: f64,
    hood: Neighbourhood,
    /// Trap detection per robot (`rules.escape_traps`, chapter 2).
    escape: EscapeTracker,
    /// Each robot's target attraction after its obstacle terms (reused buffer).
    goal: Vec<Vec2>,
    /// Each robot's own share of the summed obstacle terms (reused buffer).
    #[serde(default)]
    own: Vec<Vec2>,
}

/// `rules.give_way`: the other robots' terms never drive a robot towards a robot closing in
/// within this fraction of r_α0 (half the lattice spacing: well inside any robot's place).
pub const CLOSE_FRACTION: f64 = 0.5;

/// Drops from `others` (and `ui`, which holds it) the component towards each robot of
/// `near` within `radius` of robot i and closing in on it. Summed over a swarm of 25,
/// the others' terms reach the 400-500 of a saturated `u`, which the (4.7) repulsion,
/// 80 / d², balances only below 0.5 m: a swarm conveyed along a wall into a corner piled up.
fn give_way_to_robots(others: &mut Vec2, ui: &mut Vec2, i: usize, near: &[u32], p: &[Vec2], v: &[Vec2], radius: f64) {
    for &j in near {
        let j = j as usize;
        let d = p[j] - p[i];
        let dist = d.norm();
        if dist >= radius || dist <= crate::math::EPS || (v[j] - v[i]).dot(&d) >= 0.0 {
            continue;
        }
        let towards = d / dist;
        let into = others.dot(&towards);
        if into > 0.0 {
            *others -= towards * into;
            *ui -= towards * into;
        }
    }
}

impl CooperativeLaw {
    /// The link sets: every robot within r_α as (4.2) prints; with `rules.gabriel_links`
    /// attraction (d > r_α0) only between Gabriel-graph neighbours.
    /// With every robot in r_α attracting, a swarm squeezed below r_α0 gains neighbours
    /// (second neighbours inside r_α pull with up to k^2j (r_α − r_α0) each), so a dense
    /// swarm is stabler than the lattice and large swarms contract and stall (`docs/controller.md`, `gabriel_links`).
    fn links(&mut self, world: &World, g: &CooperativeGains) {
        let thin = self.options.rules.gabriel_links.then_some(g.r_alpha0);
        self.hood.build_links(&world.est_pos, &world.alive, g.r_alpha, thin);
    }

    /// (4.30): the obstacle terms `f_k^op + f_k^or − k_kv^o (v_k − v_o)` of all robots,
    /// summed (or averaged), each computed by robot k from its own sensing as in
    /// chapter 2; fills `goal` with each robot's target attraction (4.31)–(4.32) and
    /// the rotational diagnostics per (robot, obstacle).
    fn shared_obstacle_term(&mut self, world: &World, gains: RobotGains<'_, CooperativeGains>, tv: &TargetView, diag: &mut Diagnostics) -> Vec2 {
        let m = world.spec.obstacles.len();
        let (mut s, mut alive) = (Vec2::zeros(), 0usize);
        self.own.resize(world.n_robots(), Vec2::zeros());
        for k in 0..world.n_robots() {
            self.goal[k] = Vec2::zeros();
            self.own[k] = Vec2::zeros();
            if !world.alive[k] {
                diag.rot_dir[k * m..(k + 1) * m].fill(0);
                diag.rot_mag[k * m..(k + 1) * m].fill(0.0);
                continue;
            }
            alive += 1;
            let g = &gains[k];
            let (p, v) = (world.est_pos[k], world.est_vel[k]);
            let f_t = if world.first_present_target().is_some() { capped_linear_unit(p, tv.pos, target_gain(world, g, p), g.r_tau) } else { Vec2::zeros() };
            let av = avoid_obstacles(
                world,
                p,
                v,
                f_t,
                tv,
                &g.avoid(&self.options),
                self.escape.escaping(k),
                &mut diag.rot_dir[k * m..(k + 1) * m],
                &mut diag.rot_mag[k * m..(k + 1) * m],
            );
            s += av.u;
            self.own[k] = av.u;
            self.goal[k] = av.f_goal;
        }
        match self.sharing {
            ObstacleSharing::Mean if alive > 0 => {
                let inv = 1.0 / alive as f64;
                self.own.iter_mut().for_each(|o| *o *= inv);
                s / alive as f64
            }
            _ => s,
        }
    }
}

/// (4.32): k_ξ1^t while the robot at `p` sees no obstacle within r_β, k_ξ2^t otherwise.
fn target_gain(world: &World, g: &CooperativeGains, p: Vec2) -> f64 {
    if obstacle_within(world, p, g.r_beta) { g.target_attraction_near } else { g.target_attraction_free }
}

/// The target as the law sees it; with no target present a view at the origin (the
/// rotational direction then falls back to +1, and no robot is attracted).
fn view(world: &World, horizon: f64) -> TargetView {
    TargetView::first(world, horizon).unwrap_or(TargetView { index: 0, pos: Vec2::zeros(), vel: Vec2::zeros(), acc: Vec2::zeros(), future: Vec2::zeros() })
}

impl Law for CooperativeLaw {
    type Gains = CooperativeGains;

    fn prefetch(&self) {
        self.hood.prefetch();
        self.escape.prefetch();
        crate::prefetch::slices!(self.goal, self.own);
    }

    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        CooperativeGains::from_table(&cfg.gains, cfg.controller.name())?.check()?;
        let n = world.n_robots();
        Ok(Self {
            options: RotationOptions::from_config(cfg),
            sharing: cfg.options.share_obstacles,
            reach_tolerance: cfg.options.reach_tolerance,
            hood: Neighbourhood::with_capacity(n),
            escape: EscapeTracker::new(n),
            goal: vec![Vec2::zeros(); n],
            own: vec![Vec2::zeros(); n],
        })
    }

    fn reset(&mut self, world: &World, gains: RobotGains<'_, CooperativeGains>, diag: &mut Diagnostics) {
        self.escape.reset();
        self.update(world, gains, diag);
    }

    fn control(&mut self, world: &World, gains: RobotGains<'_, CooperativeGains>, diag: &mut Diagnostics, u: &mut [Vec2]) {
        let tv = view(world, self.options.horizon);
        let shared = self.shared_obstacle_term(world, gains, &tv, diag);
        self.links(world, &first_alive(&world.alive, gains));
        let present = world.first_present_target().is_some();
        let (p, v) = (&world.est_pos, &world.est_vel);
        let this = &*self;
        per_robot(&world.alive, u, |i| {
            let g = &gains[i];
            let mut ui = shared;
            // `rules.shield_own_obstacle`: the other robots' obstacle terms never push robot i
            // towards an obstacle it senses itself: in a concave corner one robot's turn
            // along one wall points into the other wall, and with the (2.27) fallback a turn
            // is at least as strong as the repulsion, so the sum drove robots through walls.
            let mut others = shared - this.own[i];
            if this.options.rules.shield_own_obstacle {
                for o in world.obstacles_near(p[i], g.r_beta) {
                    let c = world.contact(o, p[i]);
                    let into = others.dot(&c.normal);
                    if c.clearance <= g.r_beta && into < 0.0 {
                        others -= c.normal * into;
                        ui -= c.normal * into;
                    }
                }
            }
            if this.options.rules.give_way {
                give_way_to_robots(&mut others, &mut ui, i, this.hood.of(i), p, v, g.r_alpha0 * CLOSE_FRACTION);
            }
            for &j in this.hood.of(i) {
                let j = j as usize;
                let d = (p[i] - p[j]).norm();
                ui += damped(link(d, away_from(p[i], p[j], i, j), g.r_alpha0, g.r_alpha, g.link_repulsion, g.link_attraction), v[i], v[j], g.link_damping);
            }
            if present {
                ui += track(this.goal[i], v[i], tv.vel, tv.acc, g.target_damping);
            }
            ui
        });
    }

    fn update(&mut self, world: &World, gains: RobotGains<'_, CooperativeGains>, diag: &mut Diagnostics) {
        let g = first_alive(&world.alive, gains);
        self.links(world, &g);
        self.hood.write(diag, |_, _| true);
        let tv = TargetView::first(world, self.options.horizon);
        for i in 0..world.n_robots() {
            diag.role[i] = if !world.alive[i] {
                Role::Broken
            } else if self.hood.of(i).is_empty() {
                Role::Free
            } else {
                Role::Active
            };
            diag.group[i] = if world.alive[i] { 0 } else { -1 };
            if let (Some(tv), true) = (tv, world.alive[i]) {
                let p = world.est_pos[i];
                let near = obstacle_within(world, p, gains[i].r_beta);
                self.escape.observe_goal(i, world.t, p, tv.pos, |g| (p - g).norm(), world.est_vel[i].norm(), near, &self.options.trap, f64::NAN);
            }
        }
        diag.r_alpha_k = g.r_alpha0;
        diag.r_alpha = g.r_alpha;
        diag.formation_error = spacing_error(&world.pos, &world.alive, &self.hood, g.r_alpha0, |_, _| true);
        track_centroid(world, diag, self.reach_tolerance);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn the_others_terms_give_way_only_to_a_close_robot_closing_in() {
        // Robot 0 at the origin; 1 ahead within the radius closing in, 2 ahead receding,
        // 3 closing in but beyond the radius.
        let p = [vec2(0.0, 0.0), vec2(5.0, 0.0), vec2(0.0, 5.0), vec2(-20.0, 0.0)];
        let v = [vec2(0.0, 0.0), vec2(-1.0, 0.0), vec2(0.0, 1.0), vec2(1.0, 0.0)];
        let push = vec2(300.0, 200.0);
        let (mut others, mut ui) = (push, push + vec2(1.0, 1.0));
        give_way_to_robots(&mut others, &mut ui, 0, &[1, 2, 3], &p, &v, 10.0);
        assert_eq!(others, vec2(0.0, 200.0), "the component towards robot 1 is dropped, nothing else");
        assert_eq!(ui, vec2(1.0, 201.0), "from u too");
        // A push away from the robot closing in is kept.
        let (mut others, mut ui) = (vec2(-300.0, 0.0), vec2(-300.0, 0.0));
        give_way_to_robots(&mut others, &mut ui, 0, &[1], &p, &v, 10.0);
        assert_eq!((others, ui), (vec2(-300.0, 0.0), vec2(-300.0, 0.0)));
    }
}
