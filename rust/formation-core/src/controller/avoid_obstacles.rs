//! Obstacle avoidance of one robot, (2.17) / (3.41):
//! `u^o = Σ_{o∈N^β} [ f^op + f^or − k_v^o (v − v_o) ]`, with `N^β` of (2.18) / (3.42),
//! plus the escape mode of `escape.rs` for a robot found trapped. Shared by the
//! single-robot and the formation controllers.

use crate::field::repel::repulsion_magnitude;
use crate::field::rotate_around_obstacle::{RotationParams, direction_by_rule, magnitude, obstacle_term, tangent};
use crate::math::Vec2;
use crate::scenario::RotationRule;
use crate::world::World;

use super::target_view::TargetView;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvoidParams {
    /// r_β, the obstacle detection range.
    pub r_beta: f64,
    /// k_1^o, k_2^o of the repulsion (2.20).
    pub k1: f64,
    pub k2: f64,
    /// k_v^o, damping relative to the obstacle.
    pub k_v: f64,
    /// None: plain potential fields (`options.rotational_field = false`).
    pub rotation: Option<RotationParams>,
    pub rule: RotationRule,
    /// Below this speed a robot inside r_β counts as trapped (Algorithm 2.1 fallback).
    pub trap_speed: f64,
    /// How far (× r_β) an escaping robot keeps hold of the obstacle it follows.
    pub escape_reach: f64,
}

/// The obstacle part of one robot's control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Avoidance {
    /// `u^o`.
    pub u: Vec2,
    /// The goal attraction to use in the tracking term: `f_goal` itself, or while
    /// escaping `f_goal` without its component pulling off the followed obstacle.
    pub f_goal: Vec2,
    /// Some obstacle is within r_β.
    pub near: bool,
    /// The rotational part of `u` (the `f^or` terms), already summed into it.
    pub rotate: Vec2,
}

/// `u^o` of a robot at sensed state `(p, v)` whose goal attraction is `f_goal` (`f^t`
/// of (2.12) for a single robot, (3.45) for a leader, the node attraction for a
/// follower). Writes `c^or` and `w` per obstacle into the robot's rows `rot_dir`,
/// `rot_mag` (length M).
///
/// While `escaping` ([choice], see `escape.rs`): every obstacle in range uses the
/// Algorithm 2.1 fallback magnitude; the nearest obstacle is followed up to
/// `escape_reach · r_β` — beyond r_β the (2.20) shape turns attractive and holds the
/// robot near the boundary — and the part of `f_goal` pulling the robot off it is
/// dropped, so the robot slides round the obstacle instead of falling back into the
/// trap. This is boundary following with the chapter-2 fields.
#[allow(clippy::too_many_arguments)]
pub fn avoid_obstacles(
    world: &World,
    p: Vec2,
    v: Vec2,
    f_goal: Vec2,
    target: &TargetView,
    a: &AvoidParams,
    escaping: bool,
    rot_dir: &mut [i8],
    rot_mag: &mut [f64],
) -> Avoidance {
    let c = direction_by_rule(a.rule, p, target.pos, target.future);
    avoid_obstacles_turning(world, p, v, f_goal, c, a, escaping, rot_dir, rot_mag)
}

/// [`avoid_obstacles`] with the rotational direction `c` given (Table 2.1 evaluated by
/// the caller for the robot's own goal, or the direction latched by its escape).
#[allow(clippy::too_many_arguments)]
pub fn avoid_obstacles_turning(
    world: &World,
    p: Vec2,
    v: Vec2,
    f_goal: Vec2,
    c: f64,
    a: &AvoidParams,
    escaping: bool,
    rot_dir: &mut [i8],
    rot_mag: &mut [f64],
) -> Avoidance {
    let escaping = escaping && a.rotation.is_some();
    let trapped = escaping || v.norm() < a.trap_speed;
    let mut f_goal = f_goal;
    let mut follow = None;
    if escaping {
        follow = nearest_within(world, p, a.escape_reach * a.r_beta).map(|(o, _)| o);
        if let Some(o) = follow {
            let n = world.contact(o, p).normal;
            f_goal -= n * f_goal.dot(&n).max(0.0);
        }
    }
    let mut u = Vec2::zeros();
    let mut rotate = Vec2::zeros();
    let mut near = false;
    rot_dir.fill(0);
    rot_mag.fill(0.0);
    // Only obstacles within r_β (or the followed one) contribute; the bounding test of
    // `obstacles_near` skips the others in the same ascending order.
    let reach = if follow.is_some() { a.r_beta.max(a.escape_reach * a.r_beta) } else { a.r_beta };
    for o in world.obstacles_near(p, reach) {
        let obstacle = &world.spec.obstacles[o];
        let contact = world.contact(o, p);
        if contact.clearance <= a.r_beta {
            near = true;
            let term = obstacle_term(&contact, f_goal, c, a.r_beta, a.k1, a.k2, a.rotation.as_ref(), trapped);
            u += term.repel + term.rotate - (v - obstacle.velocity) * a.k_v;
            rotate += term.rotate;
            rot_mag[o] = term.magnitude;
        } else if follow == Some(o) {
            let rp = a.rotation.as_ref().expect("escaping implies a rotational field");
            let f_op = contact.normal * repulsion_magnitude(contact.clearance, a.r_beta, a.k1, a.k2);
            let n_or = tangent(contact.normal, c);
            let w = magnitude(f_goal + f_op, contact.normal, n_or, rp, true);
            u += f_op + n_or * w - (v - obstacle.velocity) * a.k_v;
            rotate += n_or * w;
            rot_mag[o] = w;
        } else {
            continue;
        }
        if a.rotation.is_some() {
            rot_dir[o] = c as i8;
        }
    }
    Avoidance { u, f_goal, near, rotate }
}

/// The obstacle with the smallest clearance from `p`, with that clearance.
pub fn nearest(world: &World, p: Vec2) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for o in 0..world.spec.obstacles.len() {
        if best.is_some_and(|(_, b)| world.beyond(o, p, b)) {
            continue; // cannot beat the best (bounding test)
        }
        let rho = world.contact(o, p).clearance;
        if best.is_none_or(|(_, b)| rho < b) {
            best = Some((o, rho));
        }
    }
    best
}

/// `nearest(world, p)` if its clearance is at most `reach`, else None (the same answer,
/// looking only at the obstacles that may lie within `reach`).
pub fn nearest_within(world: &World, p: Vec2, reach: f64) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for o in world.obstacles_near(p, reach) {
        let rho = world.contact(o, p).clearance;
        if best.is_none_or(|(_, b)| rho < b) {
            best = Some((o, rho));
        }
    }
    best.filter(|(_, rho)| *rho <= reach)
}

/// True if some obstacle is within `r_beta` of `p` (the set N^β of (2.18) is not empty).
pub fn obstacle_within(world: &World, p: Vec2, r_beta: f64) -> bool {
    world.obstacles_near(p, r_beta).any(|o| world.contact(o, p).clearance <= r_beta)
}
