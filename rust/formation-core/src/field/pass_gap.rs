//! `rules.pass_gaps` (engineered; the dissertation has no such term): a robot between
//! obstacles on opposite sides, a gap narrower than two detection ranges, is not held at
//! its mouth by the repulsion. Both walls' ends repel it back there, more than the
//! capped target pull of (4.28) can overcome (a 50 m gap stalls the swarm of Table 4.1);
//! dropping the repulsion's component against the goal, while keeping the sideways part
//! that centres the robot in the gap, lets the pull carry it through.

use crate::field::repel::repel;
use crate::math::Vec2;
use crate::world::World;

/// The obstacles in range of one robot, as far as the rule needs them: a few unit normals
/// (on the stack) and the smallest clearance.
#[derive(Clone, Copy, Debug)]
pub struct Sides {
    normals: [Vec2; Sides::MAX],
    len: usize,
    min_clearance: f64,
}

impl Default for Sides {
    fn default() -> Self {
        Self { normals: [Vec2::zeros(); Sides::MAX], len: 0, min_clearance: f64::INFINITY }
    }
}

impl Sides {
    /// Normals kept; a robot rarely has more obstacles in range, and the first ones found
    /// decide whether two lie on opposite sides.
    const MAX: usize = 8;

    /// Adds an obstacle in range: its unit normal (from the obstacle to the robot) and clearance.
    pub fn add(&mut self, normal: Vec2, clearance: f64) {
        if self.len < Self::MAX {
            self.normals[self.len] = normal;
            self.len += 1;
        }
        self.min_clearance = self.min_clearance.min(clearance);
    }

    /// Two obstacles in range on opposite sides: their normals more than a right angle apart.
    pub fn opposed(&self) -> bool {
        let n = &self.normals[..self.len];
        (0..n.len()).any(|a| (a + 1..n.len()).any(|b| n[a].dot(&n[b]) < 0.0))
    }
}

/// The summed repulsion `f` of a robot whose goal lies along `goal` (any length), with
/// its component against the goal dropped when the robot is between obstacles on
/// opposite sides and farther than `floor` from each; otherwise `f` itself.
pub fn through_gap(f: Vec2, goal: Vec2, sides: &Sides, floor: f64) -> Vec2 {
    let len = goal.norm();
    if len <= crate::math::EPS || !(sides.min_clearance > floor) || !sides.opposed() {
        return f;
    }
    let g = goal / len;
    let back = f.dot(&g);
    if back < 0.0 { f - g * back } else { f }
}

/// `rules.pass_gaps` looks for the other side of a gap this many r_β out: a robot that
/// stops in front of one wall's end at r_β has the other end just beyond r_β.
pub const GAP_LOOK: f64 = 1.5;

/// Adds to `u` the repulsion-only obstacle term of a robot at sensed `(p, v)`,
/// (4.15)–(4.17) and (5.17): `Σ_{o∈N^β} f^o(ρ) − k_v (v − v_o)` with `f^o` of (2.20)'s
/// shape (gains `k1`, `k2`, `k_v`, range `r_beta`). With `pass_gaps` and a goal at `goal`
/// (relative to p), the summed repulsion goes through [`through_gap`], outside the
/// collision distance.
#[allow(clippy::too_many_arguments)]
pub fn repel_obstacles(world: &World, p: Vec2, v: Vec2, r_beta: f64, k1: f64, k2: f64, k_v: f64, pass_gaps: bool, goal: Option<Vec2>, u: &mut Vec2) {
    let (mut f_o, mut sides) = (Vec2::zeros(), Sides::default());
    let look = if pass_gaps { GAP_LOOK * r_beta } else { r_beta };
    for o in world.obstacles_near(p, look) {
        let (obs, c) = (&world.spec.obstacles[o], world.contact(o, p));
        if c.clearance <= r_beta {
            f_o += repel(c.clearance, c.normal, r_beta, k1, k2);
            *u -= (v - obs.velocity) * k_v;
        }
        if c.clearance <= look {
            sides.add(c.normal, c.clearance);
        }
    }
    // The collision distance, two robot radii: a robot touching a wall end is pushed off it as printed.
    *u += match goal {
        Some(g) if pass_gaps => through_gap(f_o, g, &sides, 2.0 * world.spec.robot_radius),
        _ => f_o,
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    /// At the mouth of a gap along +x: both wall ends repel back and outwards; the back
    /// parts go, the sideways parts (here cancelling) stay. Off to one side of a single
    /// wall, or too close to a wall, nothing changes.
    #[test]
    fn only_the_push_against_the_goal_between_two_sides_is_dropped() {
        let (up, down) = (vec2(-0.6, 0.8), vec2(-0.6, -0.8));
        let f = up * 30.0 + down * 10.0;
        let mut both = Sides::default();
        both.add(up, 15.0);
        both.add(down, 15.0);
        assert!(both.opposed());
        let g = vec2(1.0, 0.0);
        let out = through_gap(f, g, &both, 2.0);
        assert!(out.x.abs() < 1e-12 && (out.y - f.y).abs() < 1e-12, "{out:?}");
        let mut one = Sides::default();
        one.add(up, 15.0);
        assert_eq!(through_gap(f, g, &one, 2.0), f, "one side: as printed");
        assert_eq!(through_gap(f, g, &both, 20.0), f, "closer than the floor: as printed");
        assert_eq!(through_gap(vec2(5.0, 1.0), g, &both, 2.0), vec2(5.0, 1.0), "a push along the goal stays");
    }
}
