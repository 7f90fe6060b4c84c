//! The collinear formation with a held heading, §3.5: the leader approaches the
//! target along the ray at the desired orientation β_d, (3.58)–(3.63); the others
//! hold the line nodes (3.7) / (3.9) by Algorithm 3.1, repel each other (3.40) and
//! avoid obstacles (3.41), as in §3.4. Gains: Table 3.1 (k_l2^t is the orientation
//! gain here).

use serde::{Deserialize, Serialize};

use super::avoid_obstacles::{AvoidParams, obstacle_within};
use super::escape::TRAP_RANGE;
use super::gains::RobotGains;
use super::node_formation::{FollowerGains, NodeFormation, NodeGains};
use super::shape::formation_node_gains;
use super::single::RotationOptions;
use super::{Diagnostics, GainSet, Law};
use crate::error::Result;
use crate::field::hold_heading::collinear_leader_force;
use crate::field::rotate_around_obstacle::RotationParams;
use crate::gains;
use crate::math::Vec2;
use crate::scenario::ScenarioConfig;
use crate::world::World;

gains! {
    /// Table 3.1 as used in §3.5 (r_β and the rotational-field constants: [choice],
    /// as for `shape`).
    pub struct CollinearGains {
        approach_radius: 60.0, "r_τ", Param, "radius inside which the leader's pull F_l decreases linearly to 0 at the target (3.59), m";
        active_radius: 25.0, "r_a", Param, "radius of the active circle around each virtual node (Def. 3.4), m";
        collision_radius: 45.0, "r_r", Param, "robot–robot repulsion radius (3.37), m";
        obstacle_range: 30.0, "r_β", Param, "obstacle detection range (3.42) [choice: not in Table 3.1], m";
        node_speed_gain: 0.5, "ε_2", Gain, "speed dependence of the hold gain, k_ip1^j = k_ipd^j + ε2 |v_j| (3.26)";
        leader_attraction: 9.0, "k_l1^t", Gain, "leader's target pull F_l beyond r_τ (3.59), m/s²";
        heading_gain: 0.6, "k_l2^t", Gain, "orientation gain pulling the leader onto the ray at β_d (3.58), 1/s²";
        leader_damping: 1.4, "k_lv^t", Gain, "leader's damping relative to the target (3.58), 1/s";
        node_hold: 3.0, "k_ipd^j", Gain, "linear pull to the held node at rest (Algorithm 3.1 case 1, (3.26)), 1/s²";
        node_move_up: 4.0, "k_ip2^j", Gain, "linear pull to the free predecessor node (Algorithm 3.1 case 2), 1/s²";
        node_pull: 9.0, "k_ip3^j", Gain, "constant pull to a free node from beyond r_a (Algorithm 3.1 cases 3–4), m/s²";
        node_damping: 1.4, "k_iv^j", Gain, "damping relative to the node's velocity (Algorithm 3.1), 1/s";
        robot_repulsion_inverse: 80.0, "k_i1^k", Gain, "inverse-distance term of the robot–robot repulsion (3.38)";
        robot_repulsion_linear: 12.0, "k_i2^k", Gain, "linear term of the robot–robot repulsion (3.38), 1/s²";
        robot_damping: 1.4, "k_iv^k", Gain, "damping relative to each neighbour within r_r (3.40), 1/s";
        obstacle_repulsion_inverse: 90.0, "k_i1^o", Gain, "inverse-distance term of the obstacle repulsion (2.20) in (3.41)";
        obstacle_repulsion_linear: 15.0, "k_i2^o", Gain, "linear term of the obstacle repulsion (2.20) in (3.41), 1/s²";
        obstacle_damping: 1.4, "k_iv^o", Gain, "damping relative to each obstacle in range (3.41) [choice], 1/s";
        rotation_scale_aligned: 0.7, "c_1", Gain, "c_k of the Algorithm 2.1 fallback for α < π/2 (2.27) [choice: chapter-2 value]";
        rotation_scale_opposed: 3.8, "c_2", Gain, "c_k of the Algorithm 2.1 fallback for α ≥ π/2 (2.27) [choice: chapter-2 value]";
        rotation_offset: 2.0, "λ_o", Gain, "rotational magnitude added in the Algorithm 2.1 fallback [choice: chapter-2 value], m/s²";
        rotation_angle: 1.0471975511965976, "α_d", Param, "desired angle between the total force and n^op in Algorithm 2.1 (2.25), rad";
    }
}

impl NodeGains for CollinearGains {
    formation_node_gains!(g);

    fn approach_radius(&self) -> Option<f64> {
        None
    }

    fn goal_distance(&self) -> f64 {
        0.0
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CollinearLaw {
    nodes: NodeFormation,
    /// β_d, `formation.heading` (default 0).
    heading: f64,
    /// `rules.release_heading`: the orientation term of (3.58) dropped near an obstacle
    /// after a hand-over there.
    release_heading: bool,
}

impl CollinearLaw {
    pub fn formation(&self) -> &NodeFormation {
        &self.nodes
    }

    pub fn heading(&self) -> f64 {
        self.heading
    }
}

impl Law for CollinearLaw {
    type Gains = CollinearGains;

    fn prefetch(&self) {
        self.nodes.prefetch();
    }

    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        let g = CollinearGains::from_table(&cfg.gains, cfg.controller.name())?;
        let heading = cfg.formation.as_ref().and_then(|f| f.heading).unwrap_or(0.0);
        Ok(Self { nodes: NodeFormation::new(cfg, world, 1.0, g.collision_radius), heading, release_heading: cfg.options.rules().release_heading })
    }

    fn reset(&mut self, world: &World, gains: RobotGains<'_, CollinearGains>, diag: &mut Diagnostics) {
        self.nodes.reset(world, gains, diag);
    }

    fn control(&mut self, world: &World, gains: RobotGains<'_, CollinearGains>, diag: &mut Diagnostics, u: &mut [Vec2]) {
        let beta = self.heading;
        // `rules.release_heading`: the orientation term, unbounded, outweighs F_l 15 m off the line through
        // the target, so an obstacle across that line holds each leader in turn behind it
        // (sweep wall case 7: 14 hand-overs). After a hand-over for hindrance, until a
        // leader is past where it was handed on (`held_target`), the leader drops the term
        // within `TRAP_RANGE` r_β of an obstacle (at r_β itself it chattered); the first
        // leader, and one passing beside the line (Fig. 3.25), keep it (`docs/controller.md`, `release_heading`).
        let drop_heading = self.release_heading && self.nodes.hindrance_pending();
        self.nodes.control(world, gains, diag, u, |g, p, tv| {
            let k_l2 = if drop_heading && obstacle_within(world, p, TRAP_RANGE * g.obstacle_range) { 0.0 } else { g.heading_gain };
            collinear_leader_force(p, tv.pos, g.leader_attraction, k_l2, g.approach_radius, beta)
        });
    }

    fn update(&mut self, world: &World, gains: RobotGains<'_, CollinearGains>, diag: &mut Diagnostics) {
        self.nodes.update(world, gains, diag);
    }
}
