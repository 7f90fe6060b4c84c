//! The desired-shape formation controller of §3.4: the leader tracks the target by
//! (3.44)–(3.45) and, once within r_t, the V or line turns into the circle around the
//! target (3.15)–(3.17); the others reach the virtual nodes by Algorithm 3.1, repel
//! each other (3.40) and avoid obstacles (3.41). Gains: Table 3.1.

use serde::{Deserialize, Serialize};

use super::avoid_obstacles::AvoidParams;
use super::gains::RobotGains;
use super::node_formation::{FollowerGains, NodeFormation, NodeGains};
use super::single::RotationOptions;
use super::{Diagnostics, GainSet, Law};
use crate::error::Result;
use crate::field::attract_leader::leader_field;
use crate::field::rotate_around_obstacle::RotationParams;
use crate::gains;
use crate::math::Vec2;
use crate::scenario::ScenarioConfig;
use crate::world::World;

gains! {
    /// Table 3.1 (r_β and the rotational-field constants, absent there, are
    /// [choice]: r_β 30 m, c1, c2, λ_o, α_d of chapter 2).
    pub struct ShapeGains {
        circle_radius: 60.0, "r_τ", Param, "desired radius of the circular formation: the leader's equilibrium distance from the target (3.45), m";
        approach_radius: 100.0, "r_t", Param, "target approach radius: constant pull outside, circle formation inside (3.45), (3.15), m";
        active_radius: 25.0, "r_a", Param, "radius of the active circle around each virtual node (Def. 3.4), m";
        collision_radius: 45.0, "r_r", Param, "robot–robot repulsion radius (3.37); also bounds φ_min and r_τ^min, m";
        obstacle_range: 30.0, "r_β", Param, "obstacle detection range (3.42) [choice: not in Table 3.1], m";
        angle_scale: 1.0, "ε_1", Gain, "scale of the sensed formation-angle signal in φ(t) = φ_d + ε1 ϕ(t) (3.14)";
        node_speed_gain: 0.5, "ε_2", Gain, "speed dependence of the hold gain, k_ip1^j = k_ipd^j + ε2 |v_j| (3.26)";
        target_speed_gain: 0.7, "ε_3", Gain, "speed dependence of the leader pull, k_l1^t = k_l1d^t + ε3 |v_t| (3.45)";
        leader_attraction: 9.0, "k_l1d^t", Gain, "leader's target pull at rest (3.45), m/s²";
        leader_repulsion: 0.6, "k_l2^t", Gain, "leader's inverse-distance term keeping it off the target (3.45)";
        leader_damping: 1.4, "k_lv^t", Gain, "leader's damping relative to the target (3.44), 1/s";
        node_hold: 3.0, "k_ipd^j", Gain, "linear pull to the held node at rest (Algorithm 3.1 case 1, (3.26)), 1/s²";
        node_move_up: 4.0, "k_ip2^j", Gain, "linear pull to the free predecessor node (Algorithm 3.1 case 2), 1/s²";
        node_pull: 9.0, "k_ip3^j", Gain, "constant pull to a free node from beyond r_a (Algorithm 3.1 cases 3–4), m/s²";
        node_damping: 1.4, "k_iv^j", Gain, "damping relative to the node's velocity (Algorithm 3.1), 1/s";
        robot_repulsion_inverse: 80.0, "k_i1^k", Gain, "inverse-distance term of the robot–robot repulsion (3.38)";
        robot_repulsion_linear: 12.0, "k_i2^k", Gain, "linear term of the robot–robot repulsion (3.38), 1/s²";
        robot_damping: 1.4, "k_iv^k", Gain, "damping relative to each neighbour within r_r (3.40), 1/s";
        obstacle_repulsion_inverse: 90.0, "k_i1^o", Gain, "inverse-distance term of the obstacle repulsion (2.20) in (3.41)";
        obstacle_repulsion_linear: 15.0, "k_i2^o", Gain, "linear term of the obstacle repulsion (2.20) in (3.41), 1/s²";
        obstacle_damping: 1.4, "k_iv^o", Gain, "damping relative to each obstacle in range (3.41) [choice: 'all dampings 1.4'], 1/s";
        rotation_scale_aligned: 0.7, "c_1", Gain, "c_k of the Algorithm 2.1 fallback for α < π/2 (2.27) [choice: chapter-2 value]";
        rotation_scale_opposed: 3.8, "c_2", Gain, "c_k of the Algorithm 2.1 fallback for α ≥ π/2 (2.27) [choice: chapter-2 value]";
        rotation_offset: 2.0, "λ_o", Gain, "rotational magnitude added in the Algorithm 2.1 fallback [choice: chapter-2 value], m/s²";
        rotation_angle: 1.0471975511965976, "α_d", Param, "desired angle between the total force and n^op in Algorithm 2.1 (2.25), rad";
    }
}

/// The obstacle part of (3.41), shared with the collinear gains.
macro_rules! formation_node_gains {
    ($g:ident) => {
        fn follower(&self) -> FollowerGains {
            let $g = self;
            FollowerGains {
                hold: $g.node_hold,
                hold_speed: $g.node_speed_gain,
                move_up: $g.node_move_up,
                pull: $g.node_pull,
                node_damping: $g.node_damping,
                active_radius: $g.active_radius,
                collision_radius: $g.collision_radius,
                repel_inverse: $g.robot_repulsion_inverse,
                repel_linear: $g.robot_repulsion_linear,
                repel_damping: $g.robot_damping,
            }
        }

        fn avoid(&self, o: &RotationOptions) -> AvoidParams {
            let $g = self;
            AvoidParams {
                r_beta: $g.obstacle_range,
                k1: $g.obstacle_repulsion_inverse,
                k2: $g.obstacle_repulsion_linear,
                k_v: $g.obstacle_damping,
                rotation: o.enabled.then_some(RotationParams {
                    alpha_d: $g.rotation_angle,
                    c1: $g.rotation_scale_aligned,
                    c2: $g.rotation_scale_opposed,
                    lambda_o: $g.rotation_offset,
                    balance_eps: RotationParams::CHAPTER_2.balance_eps,
                }),
                rule: o.rule,
                trap_speed: o.trap.speed,
                escape_reach: o.escape_reach,
                give_way: o.rules.give_way,
            }
        }

        fn leader_damping(&self) -> f64 {
            self.leader_damping
        }

        fn obstacle_range(&self) -> f64 {
            self.obstacle_range
        }
    };
}
pub(crate) use formation_node_gains;

impl NodeGains for ShapeGains {
    formation_node_gains!(g);

    fn approach_radius(&self) -> Option<f64> {
        Some(self.approach_radius)
    }

    fn goal_distance(&self) -> f64 {
        self.circle_radius
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ShapeLaw {
    nodes: NodeFormation,
}

impl ShapeLaw {
    pub fn formation(&self) -> &NodeFormation {
        &self.nodes
    }
}

impl Law for ShapeLaw {
    type Gains = ShapeGains;

    fn prefetch(&self) {
        self.nodes.prefetch();
    }

    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        let g = ShapeGains::from_table(&cfg.gains, cfg.controller.name())?;
        Ok(Self { nodes: NodeFormation::new(cfg, world, g.angle_scale, g.collision_radius) })
    }

    fn reset(&mut self, world: &World, gains: RobotGains<'_, ShapeGains>, diag: &mut Diagnostics) {
        self.nodes.reset(world, gains, diag);
    }

    fn control(&mut self, world: &World, gains: RobotGains<'_, ShapeGains>, diag: &mut Diagnostics, u: &mut [Vec2]) {
        self.nodes.control(world, gains, diag, u, |g, p, tv| {
            // (3.45) with k_l1^t = k_l1d^t + ε3 |v_t|.
            let k_l1 = g.leader_attraction + g.target_speed_gain * tv.vel.norm();
            leader_field(p, tv.pos, k_l1, g.leader_repulsion, g.circle_radius, g.approach_radius)
        });
    }

    fn update(&mut self, world: &World, gains: RobotGains<'_, ShapeGains>, diag: &mut Diagnostics) {
        self.nodes.update(world, gains, diag);
    }
}
