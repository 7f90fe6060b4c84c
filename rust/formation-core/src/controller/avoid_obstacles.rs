//! Obstacle avoidance of one robot, (2.17) / (3.41):
//! `u^o = Σ_{o∈N^β} [ f^op + f^or − k_v^o (v − v_o) ]`, with `N^β` of (2.18) / (3.42),
//! plus the escape mode of `escape.rs` for a robot found trapped. Shared by the
//! single-robot and the formation controllers.

use crate::field::repel::repulsion_magnitude;
use crate::field::rotate_around_obstacle::{RotationParams, direction_by_rule, magnitude, obstacle_term, tangent};
use crate::math::Vec2;
use crate::scenario::RotationRule;
use crate::world::{Contact, World};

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
    /// False (`rules.give_way` off): every rotational term is summed, as (2.17) prints.
    pub give_way: bool,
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
            let mut term = obstacle_term(&contact, f_goal, c, a.r_beta, a.k1, a.k2, a.rotation.as_ref(), trapped);
            if a.give_way && rotates_into_another(world, p, o, &contact, term.rotate, a) {
                term.rotate = Vec2::zeros();
                term.magnitude = 0.0;
            }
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

/// [choice] At a concave corner the turn round one obstacle points into the other: true
/// if `rotate`, the term of obstacle `o` (contact `c_o`), points within α_d of the
/// direction to another obstacle in r_β no farther than `o`. That term is dropped and
/// the other's, with the same sense, leads out of the corner; summed, the turns at a U's
/// inner corner outweighed the walls' repulsion and an escaping robot touched a wall
/// (`docs/controller.md`, `give_way`).
fn rotates_into_another(world: &World, p: Vec2, o: usize, c_o: &Contact, rotate: Vec2, a: &AvoidParams) -> bool {
    let Some(rp) = a.rotation.as_ref().filter(|_| rotate != Vec2::zeros()) else {
        return false;
    };
    let within = rp.alpha_d.cos() * rotate.norm();
    world.obstacles_near(p, a.r_beta).any(|q| {
        let c_q = world.contact(q, p);
        q != o && c_q.clearance <= a.r_beta && c_q.clearance <= c_o.clearance && -rotate.dot(&c_q.normal) > within
    })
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Sim;
    use crate::field::rotate_around_obstacle::RotationParams;
    use crate::math::vec2;

    /// A robot in the corner of two walls (A along y = 0, B along x = 0, both 10 m thick)
    /// turning clockwise: round B the turn points down into A, round A along A out of the
    /// corner. Only A's turn is kept; summed (`give_way = false`) both are.
    #[test]
    fn at_a_concave_corner_the_turn_into_the_other_wall_is_dropped() {
        let text = "name = \"corner\"\nduration = 10.0\ncontroller = \"single\"\n[robots]\npositions = [[20.0, 18.0]]\n\
                    [[targets]]\nstart = [-300.0, -300.0]\n[[obstacles]]\nwall = { a = [0.0, 0.0], b = [200.0, 0.0], thickness = 10.0 }\n\
                    [[obstacles]]\nwall = { a = [0.0, 0.0], b = [0.0, 200.0], thickness = 10.0 }\n";
        let sim = Sim::from_toml(text, None).expect("scenario");
        let w = &sim.world;
        let (p, f_goal) = (vec2(20.0, 18.0), vec2(-6.0, -6.0));
        let mut a = AvoidParams {
            r_beta: 30.0,
            k1: 90.0,
            k2: 15.0,
            k_v: 1.4,
            rotation: Some(RotationParams::CHAPTER_2),
            rule: RotationRule::Clockwise,
            trap_speed: 0.5,
            escape_reach: 1.5,
            give_way: true,
        };
        let (mut dir, mut mag) = ([0i8; 2], [0.0; 2]);
        let kept = avoid_obstacles_turning(w, p, Vec2::zeros(), f_goal, 1.0, &a, true, &mut dir, &mut mag);
        assert!(mag[0] > 0.0 && mag[1] == 0.0, "A's turn kept, B's dropped: {mag:?}");
        assert!(kept.rotate.x > 0.0 && kept.rotate.y.abs() < 1e-9, "out of the corner along A: {:?}", kept.rotate);
        a.give_way = false;
        let summed = avoid_obstacles_turning(w, p, Vec2::zeros(), f_goal, 1.0, &a, true, &mut dir, &mut mag);
        assert!(mag[0] > 0.0 && mag[1] > 0.0, "both turns summed: {mag:?}");
        assert!(summed.rotate.y < 0.0, "down into A: {:?}", summed.rotate);
        assert!(((kept.u - kept.rotate) - (summed.u - summed.rotate)).norm() < 1e-9, "the repulsion is the same");
    }
}
