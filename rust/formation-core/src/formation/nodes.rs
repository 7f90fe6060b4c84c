//! Virtual nodes of the desired shapes, §3.3: row (3.7), centred line (3.9), V-shape
//! (3.10)–(3.13) with the formation angle φ(t) (3.14), circle round the target through
//! the leader (3.15)–(3.17); their velocities (3.27)–(3.31) and predecessors
//! (Definition 3.6).
//! Indices are 0-based: node 0 is node 1 of the source, the leader's own position.

use serde::{Deserialize, Serialize};

use crate::math::{EPS, Vec2, cross, rotate, unit_from};

/// A shape as placed around the leader (lines, V) or the target (circle).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum NodeShape {
    /// (3.7): a line from the leader, at δ_d to the leader→target direction.
    LineEnd { delta: f64 },
    /// (3.9): a line through the leader, half the nodes on each side.
    LineCentered { delta: f64 },
    /// (3.10)–(3.13): two arms at ±φ/2 behind the leader.
    V { phi: f64 },
    /// (3.15)–(3.17): N equal arcs on a circle of `radius` round the target, node 0 on
    /// the leader's bearing; `through_leader` (`rules.ring_through_leader`) moves a ring
    /// held at its floor so that it passes through the leader (`ring_centre`).
    Circle {
        radius: f64,
        #[serde(default)]
        through_leader: bool,
    },
}

/// The unit heading `e = n(p_t ← p_l)`, or None when the leader sits on the target.
#[inline]
pub fn heading(p_l: Vec2, p_t: Vec2) -> Option<Vec2> {
    let e = unit_from(p_t, p_l);
    (e != Vec2::zeros()).then_some(e)
}

/// Smallest V angle with the first nodes of both arms `r_r` apart (§3.3.2):
/// `φ_min = arccos(1 − r_r²/(2 d²))`.
pub fn phi_min(r_r: f64, d: f64) -> f64 {
    (1.0 - r_r * r_r / (2.0 * d * d)).clamp(-1.0, 1.0).acos()
}

/// Smallest circle radius with neighbouring nodes `r_r` apart (§3.3.3 [choice, the
/// source is garbled]): `r_τ^min = r_r / (2 sin(π/N))`.
pub fn circle_min_radius(r_r: f64, n: usize) -> f64 {
    if n < 2 { 0.0 } else { r_r / (2.0 * (std::f64::consts::PI / n as f64).sin()) }
}

/// Number of nodes on the first arm (right arm of the V, first half of the centred
/// line): nodes 1..=arm_len. The rest, arm_len+1..N−1, form the second arm.
#[inline]
fn arm_len(n: usize) -> usize {
    n / 2
}

/// The node ranges of the rays from node 0 of a line or V (the nodes at k = 1, 2, …
/// along each arm, see `arm_of`); None for the circle.
pub fn arm_ranges(shape: NodeShape, n: usize) -> Option<[std::ops::Range<usize>; 2]> {
    let (first, mid) = (1.min(n), (arm_len(n) + 1).min(n));
    match shape {
        NodeShape::LineEnd { .. } => Some([first..n, n..n]),
        NodeShape::LineCentered { .. } | NodeShape::V { .. } => Some([first..mid, mid..n]),
        NodeShape::Circle { .. } => None,
    }
}

/// For node j of a line or V: (arm side σ_j ∈ {−1, +1}, signed multiple k_j of d)
/// so that `q_j = p_l + k_j d R(σ_j δ)(−e)`, R counter-clockwise: the right arm
/// (nodes 1..=⌊N/2⌋, source nodes 2..⌊N/2⌋+1) is `a_R = R(δ)(−e)`, the left arm
/// `a_L = R(−δ)(−e)`; (3.10)–(3.13) with the source's clockwise R of (3.5).
fn arm_of(shape: NodeShape, n: usize, j: usize) -> (f64, f64) {
    let h = arm_len(n);
    match shape {
        NodeShape::LineEnd { .. } => (1.0, j as f64),
        NodeShape::LineCentered { .. } => {
            if j <= h {
                (1.0, j as f64)
            } else {
                (1.0, -((j - h) as f64))
            }
        }
        // Right arm first: −e turned by +δ (counter-clockwise) lies to the right of e.
        NodeShape::V { .. } => {
            if j <= h {
                (1.0, j as f64)
            } else {
                (-1.0, (j - h) as f64)
            }
        }
        NodeShape::Circle { .. } => (0.0, 0.0),
    }
}

/// The two arm directions `−e` turned by ±δ, computed once per shape instead of per
/// node (the same `rotate` calls, so the same bits).
struct ArmDirections {
    right: Vec2,
    left: Vec2,
}

impl ArmDirections {
    fn new(e: Vec2, delta: f64) -> Self {
        Self { right: rotate(-e, delta), left: rotate(-e, -delta) }
    }

    /// The direction of arm `side` (+1 right, −1 left; see `arm_of`).
    #[inline]
    fn of(&self, side: f64) -> Vec2 {
        if side > 0.0 { self.right } else { self.left }
    }
}

/// Half-angle δ of a line or V: δ_d for lines, φ/2 for the V (δ_d = φ/2, (3.13)).
fn half_angle(shape: NodeShape) -> f64 {
    match shape {
        NodeShape::LineEnd { delta } | NodeShape::LineCentered { delta } => delta,
        NodeShape::V { phi } => phi / 2.0,
        NodeShape::Circle { .. } => 0.0,
    }
}

/// Node positions `q_0..q_{N−1}` into `out` (its length is N). `e` is the heading
/// n(p_t ← p_l); `d` the spacing. For the circle `q_0` is on the leader's bearing
/// from the target at the given radius (the leader's own position when
/// radius = |p_l − p_t|).
pub fn place(shape: NodeShape, p_l: Vec2, p_t: Vec2, e: Vec2, d: f64, out: &mut [Vec2]) {
    let n = out.len();
    match shape {
        NodeShape::Circle { radius, through_leader } => {
            let theta0 = bearing(p_l, p_t, e);
            let c = if through_leader { ring_centre(p_l, p_t, radius, theta0) } else { p_t };
            for (j, q) in out.iter_mut().enumerate() {
                let th = theta0 + std::f64::consts::TAU * j as f64 / n as f64;
                *q = c + Vec2::new(th.cos(), th.sin()) * radius;
            }
        }
        _ => {
            let arm = ArmDirections::new(e, half_angle(shape));
            for (j, q) in out.iter_mut().enumerate() {
                let (side, k) = arm_of(shape, n, j);
                *q = p_l + arm.of(side) * (k * d);
            }
        }
    }
}

/// Centre of the ring of `radius` whose node 0, at bearing `theta0` (3.17), is the
/// leader: the target itself while the leader is `radius` from it (3.15);
/// `rules.ring_through_leader`: a ring held at its floor r_τ^min, wider than the
/// leader's distance, is moved along
/// that bearing so that it still passes through the leader. Centred on the target, it
/// left the leader (held at r_τ by (3.44)) inside the ring, r_τ^min − r_τ from node 0
/// (27 m with 12 robots), and the followers next to it stood off each other for good.
fn ring_centre(p_l: Vec2, p_t: Vec2, radius: f64, theta0: f64) -> Vec2 {
    if at_floor(p_l, p_t, radius) { p_l - Vec2::new(theta0.cos(), theta0.sin()) * radius } else { p_t }
}

/// The ring is wider than the leader's distance from the target (held at r_τ^min).
#[inline]
fn at_floor(p_l: Vec2, p_t: Vec2, radius: f64) -> bool {
    (p_l - p_t).norm() < radius
}

/// Bearing θ of the leader seen from the target (3.17); from the heading when they coincide.
fn bearing(p_l: Vec2, p_t: Vec2, e: Vec2) -> f64 {
    let r = p_l - p_t;
    if r.norm() > EPS { r.y.atan2(r.x) } else { (-e).y.atan2((-e).x) }
}

/// Node velocities into `out`: (3.27)–(3.31) `v_j = v_l + δ̇ d_lj n̂_j`, extended by the
/// turn rate of the heading e, `ω = cross(e, v_t − v_l)/|p_t − p_l|`, which rotates the
/// whole shape; for the circle `v_j = v_t + ṙ u_j + r θ̇ u_j^⊥` with θ̇, ṙ from the
/// leader's motion about the target, and while the radius sits at its floor (the ring
/// carried by the leader, `ring_centre`) `v_j = v_l + r θ̇ (u_j^⊥ − u_0^⊥)`.
/// `delta_rate` is δ̇ (φ̇/2 for the V); `turning` false holds the heading (ω = 0).
#[allow(clippy::too_many_arguments)]
pub fn velocities(shape: NodeShape, p_l: Vec2, v_l: Vec2, p_t: Vec2, v_t: Vec2, e: Vec2, d: f64, delta_rate: f64, turning: bool, out: &mut [Vec2]) {
    let n = out.len();
    let perp = |v: Vec2| Vec2::new(-v.y, v.x);
    match shape {
        NodeShape::Circle { radius, through_leader } => {
            let r = p_l - p_t;
            let d_lt = r.norm();
            let (theta_rate, radius_rate) = if d_lt > EPS {
                let u = r / d_lt;
                let rel = v_l - v_t;
                (cross(u, rel) / d_lt, if d_lt >= radius - EPS { u.dot(&rel) } else { 0.0 })
            } else {
                (0.0, 0.0)
            };
            let theta0 = bearing(p_l, p_t, e);
            // At the floor the ring turns about its centre with the leader's bearing rate
            // and is carried by the leader (node 0 moves with it).
            let floor = through_leader && at_floor(p_l, p_t, radius);
            let u0 = Vec2::new(theta0.cos(), theta0.sin());
            for (j, v) in out.iter_mut().enumerate() {
                let th = theta0 + std::f64::consts::TAU * j as f64 / n as f64;
                let u = Vec2::new(th.cos(), th.sin());
                *v = if floor { v_l + (perp(u) - perp(u0)) * (radius * theta_rate) } else { v_t + u * radius_rate + perp(u) * (radius * theta_rate) };
            }
        }
        _ => {
            let dist = (p_t - p_l).norm();
            let omega = if turning && dist > EPS { cross(e, v_t - v_l) / dist } else { 0.0 };
            let arm = ArmDirections::new(e, half_angle(shape));
            for (j, v) in out.iter_mut().enumerate() {
                let (side, k) = arm_of(shape, n, j);
                *v = v_l + perp(arm.of(side)) * (k * d * (omega + side * delta_rate));
            }
        }
    }
}

/// Definition 3.6: the neighbouring node one step closer to the leader along its arm
/// or line (node 0 for the first node of each arm); on the circle j − 1. None for node 0.
pub fn predecessor(shape: NodeShape, n: usize, j: usize) -> Option<usize> {
    if j == 0 || j >= n {
        return None;
    }
    let h = arm_len(n);
    Some(match shape {
        NodeShape::LineEnd { .. } | NodeShape::Circle { .. } => j - 1,
        NodeShape::LineCentered { .. } | NodeShape::V { .. } => {
            if j == h + 1 {
                0
            } else {
                j - 1
            }
        }
    })
}

/// A piecewise-linear schedule `[[t, value], ...]` at time t: (value, slope). Equal
/// times make a step (slope 0 there); constant before the first and after the last.
pub fn schedule_at(schedule: &[[f64; 2]], t: f64) -> Option<(f64, f64)> {
    let first = schedule.first()?;
    if t <= first[0] {
        return Some((first[1], 0.0));
    }
    for w in schedule.windows(2) {
        let ([t0, a0], [t1, a1]) = (w[0], w[1]);
        if t < t1 {
            let span = t1 - t0;
            return Some(if span > EPS { (a0 + (a1 - a0) * (t - t0) / span, (a1 - a0) / span) } else { (a1, 0.0) });
        }
    }
    Some((schedule.last()?[1], 0.0))
}

/// (3.14): `φ(t) = φ_d + ε1 ϕ(t)`, ϕ the scheduled deviation `schedule(t) − φ_d`
/// (0 without a schedule), bounded to [φ_min, 2π − φ_min]. Returns (φ, φ̇).
pub fn formation_angle(phi_d: f64, eps1: f64, schedule: &[[f64; 2]], t: f64, phi_min: f64) -> (f64, f64) {
    let (s, rate) = schedule_at(schedule, t).unwrap_or((phi_d, 0.0));
    let phi = phi_d + eps1 * (s - phi_d);
    let hi = std::f64::consts::TAU - phi_min;
    if phi < phi_min || phi > hi { (phi.clamp(phi_min, hi), 0.0) } else { (phi, eps1 * rate) }
}
