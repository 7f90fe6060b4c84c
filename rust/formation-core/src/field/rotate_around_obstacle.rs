//! The rotational field around an obstacle, chapter 2: the unit vector (2.21)–(2.22)
//! perpendicular to the obstacle normal, its direction by Table 2.1 (2.28)–(2.29) and
//! its magnitude by Algorithm 2.1 (2.23)–(2.27). Reused by the cooperative controller
//! of chapter 4 (4.29)–(4.33), so everything here is a pure function of its inputs.

use crate::field::repel::repel;
use crate::math::{Vec2, cross, unit_from};
use crate::scenario::RotationRule;
use crate::world::Contact;

/// The parameters of Algorithm 2.1 and of the escape fallback.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RotationParams {
    /// α_d, the desired angle between the total force and `n^op` (2.25), rad.
    pub alpha_d: f64,
    /// c1, c2 of (2.27): scaling of the fallback magnitude when the angle α between
    /// `f^top` and `n^or` is below / above π/2.
    pub c1: f64,
    pub c2: f64,
    /// λ_o of Algorithm 2.1: the fallback magnitude when `f^top` vanishes (Fig. 2.3).
    pub lambda_o: f64,
    /// `|f^top|` below this counts as a balance point (the reading of Algorithm 2.1).
    pub balance_eps: f64,
}

impl RotationParams {
    /// The chapter-2 values of §2.4 (α_d = π/3: not given, a reading).
    pub const CHAPTER_2: RotationParams = RotationParams { alpha_d: std::f64::consts::FRAC_PI_3, c1: 0.7, c2: 3.8, lambda_o: 2.0, balance_eps: 1e-6 };
}

/// Table 2.1 / (2.28)–(2.29) as one sign: A = robot, B = target now, C = target at
/// t + Δt. `+1` (clockwise) if `cross(B − A, C − B) ≥ 0`, else `−1`: the robot passes
/// the obstacle on the side the target moves to; a tie (target at rest or moving along
/// the line of sight) gives `+1` as the source allows.
#[inline]
pub fn direction(robot: Vec2, target_now: Vec2, target_future: Vec2) -> f64 {
    if cross(target_now - robot, target_future - target_now) >= 0.0 { 1.0 } else { -1.0 }
}

/// The direction with `options.rotation_rule` applied: Table 2.1 or a fixed turn.
#[inline]
pub fn direction_by_rule(rule: RotationRule, robot: Vec2, target_now: Vec2, target_future: Vec2) -> f64 {
    match rule {
        RotationRule::Target => direction(robot, target_now, target_future),
        RotationRule::Clockwise => 1.0,
        RotationRule::CounterClockwise => -1.0,
    }
}

/// (2.22): `n^or = c ((y_r − y_o)/ρ, −(x_r − x_o)/ρ)`, perpendicular to `p_r − p_o`
/// (2.23); `c = +1` turns clockwise around `p_o`. Zero when the points coincide.
#[inline]
pub fn rotation_unit(p_r: Vec2, p_o: Vec2, c: f64) -> Vec2 {
    tangent(unit_from(p_r, p_o), c)
}

/// (2.22) from the unit normal `n^op = n(p_r ← p_o)` directly (defined even when the
/// robot sits on the boundary, where the contact still carries a normal).
#[inline]
pub fn tangent(n_op: Vec2, c: f64) -> Vec2 {
    Vec2::new(n_op.y, -n_op.x) * c
}

/// Algorithm 2.1: the magnitude `w` that makes `f^top + w n^or` meet `n^op` at α_d, from
/// the quadratic (2.26) with a = cos²α_d, b = 2 cos²α_d (f^top·n^or),
/// c = cos²α_d |f^top|² − (f^top·n^op)². If no positive root exists or the robot is at a
/// balance point, the fallback `w = (1 + c_k)|f^top| + λ_o` with c_k from (2.27).
///
/// The reading of both profiles (`docs/controller.md`, readings): the fallback is also
/// taken at a balance point (`|f^top| < balance_eps`, Fig. 2.3, where both roots are 0) and whenever the
/// robot is `trapped` (see `controller::escape`): there the α_d root makes the robot
/// peel off a concave wall at α_d and fall back into the trap, while the fallback's
/// `(1 + c_k)|f^top|` outweighs the attraction along `n^or`. A non-positive first root
/// outside a trap gives `w = 0` instead of the printed second root, which would reverse
/// the chosen turn ("the total force ... always has the direction in the selected
/// rotational direction", §2.3.3 A).
pub fn magnitude(f_top: Vec2, n_op: Vec2, n_or: Vec2, p: &RotationParams, trapped: bool) -> f64 {
    let fallback = || {
        // (2.27): α < π/2 ⇔ f^top·n^or > 0.
        let ck = if f_top.dot(&n_or) > 0.0 { p.c1 } else { p.c2 };
        (1.0 + ck) * f_top.norm() + p.lambda_o
    };
    if trapped || f_top.norm() < p.balance_eps {
        return fallback();
    }
    let cos2 = p.alpha_d.cos().powi(2);
    let a = cos2;
    let b = 2.0 * cos2 * f_top.dot(&n_or);
    let c = cos2 * f_top.norm_squared() - f_top.dot(&n_op).powi(2);
    let disc = b * b - 4.0 * a * c;
    if !(disc >= 0.0) || a <= 0.0 {
        return fallback();
    }
    let root = disc.sqrt();
    let w1 = (-b + root) / (2.0 * a);
    if w1 > 0.0 { w1 } else { 0.0 }
}

/// What one obstacle contributes to a robot's control (2.17) besides damping.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ObstacleTerm {
    /// `f^op` (2.20).
    pub repel: Vec2,
    /// `f^or = w n^or` (2.21); zero when the rotational field is off.
    pub rotate: Vec2,
    /// `w` of Algorithm 2.1 (0 when off).
    pub magnitude: f64,
}

/// Repulsion plus rotation of one obstacle within `r_beta` of the robot:
/// `f^op + f^or` of (2.17), with `f^top = f_t + f^op` (2.24) fed to Algorithm 2.1.
/// `contact` is the obstacle as seen from the robot; `f_t` the robot's target
/// attraction; `c` the direction from [`direction`]; `rotation` None turns the
/// rotational field off (plain potential fields, Fig. 2.12). Zero beyond `r_beta`.
#[allow(clippy::too_many_arguments)]
pub fn obstacle_term(contact: &Contact, f_t: Vec2, c: f64, r_beta: f64, k1: f64, k2: f64, rotation: Option<&RotationParams>, trapped: bool) -> ObstacleTerm {
    let rho = contact.clearance;
    if rho > r_beta {
        return ObstacleTerm::default();
    }
    let n_op = contact.normal;
    // Inside the obstacle (rho < 0) the repulsion is at its floor-distance maximum.
    let f_op = repel(rho, n_op, r_beta, k1, k2);
    let Some(p) = rotation else {
        return ObstacleTerm { repel: f_op, rotate: Vec2::zeros(), magnitude: 0.0 };
    };
    let n_or = tangent(n_op, c);
    let w = magnitude(f_t + f_op, n_op, n_or, p, trapped);
    ObstacleTerm { repel: f_op, rotate: n_or * w, magnitude: w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{angle_of, vec2, wrap_angle};

    const P: RotationParams = RotationParams::CHAPTER_2;

    #[test]
    fn rotation_unit_is_perpendicular_and_clockwise_for_plus_one() {
        let (pr, po) = (vec2(3.0, 4.0), vec2(1.0, 1.0));
        for c in [1.0, -1.0] {
            let n = rotation_unit(pr, po, c);
            assert!(n.dot(&(pr - po)).abs() < 1e-12);
            assert!((n.norm() - 1.0).abs() < 1e-12);
        }
        // East of the obstacle, clockwise points south.
        let n = rotation_unit(vec2(5.0, 0.0), vec2(0.0, 0.0), 1.0);
        assert!((n - vec2(0.0, -1.0)).norm() < 1e-12);
        assert!(cross(vec2(5.0, 0.0), n) < 0.0, "clockwise: negative angular momentum");
    }

    #[test]
    fn total_force_meets_normal_at_alpha_d_when_root_exists() {
        let n_op = vec2(-1.0, 0.0);
        for (fx, fy) in [(300.0, 20.0), (150.0, -80.0), (-40.0, 10.0), (5.0, 200.0)] {
            let f = vec2(fx, fy);
            for c in [1.0, -1.0] {
                let n_or = tangent(n_op, c);
                let w = magnitude(f, n_op, n_or, &P, false);
                if w > 0.0 {
                    let tot = f + n_or * w;
                    let ang = wrap_angle(angle_of(tot) - angle_of(n_op)).abs();
                    let want = if f.dot(&n_op) >= 0.0 { P.alpha_d } else { std::f64::consts::PI - P.alpha_d };
                    assert!((ang - want).abs() < 1e-9, "f={f:?} c={c}: {ang} vs {want}");
                    assert!(tot.dot(&n_or) > 0.0, "turns the chosen way");
                }
            }
        }
    }

    #[test]
    fn balance_point_gets_lambda_o() {
        let w = magnitude(Vec2::zeros(), vec2(1.0, 0.0), vec2(0.0, -1.0), &P, true);
        assert!((w - P.lambda_o).abs() < 1e-12);
        // As printed the fallback needs a negative discriminant, which (2.26) never has
        // (n^op ⟂ n^or): at the balance point both roots are 0 and the robot stays.
        let (n_op, n_or) = (vec2(1.0, 0.0), vec2(0.0, -1.0));
        for f_top in [Vec2::zeros(), vec2(3.0, 1.0), vec2(-2.0, 5.0)] {
            let cos2 = P.alpha_d.cos().powi(2);
            let (b, c) = (2.0 * cos2 * f_top.dot(&n_or), cos2 * f_top.norm_squared() - f_top.dot(&n_op).powi(2));
            assert!(b * b - 4.0 * cos2 * c >= -1e-12, "the discriminant is never negative");
        }
    }

    #[test]
    fn fallback_scales_with_c1_c2() {
        let (n_op, n_or) = (vec2(1.0, 0.0), vec2(0.0, -1.0));
        // f^top along n^or: the root is ≤ 0, trapped → fallback with c1.
        let f = vec2(0.0, -10.0);
        assert!((magnitude(f, n_op, n_or, &P, true) - ((1.0 + P.c1) * 10.0 + P.lambda_o)).abs() < 1e-9);
        assert_eq!(magnitude(f, n_op, n_or, &P, false), 0.0);
    }

    #[test]
    fn direction_follows_target_motion() {
        let a = vec2(0.0, 0.0);
        let b = vec2(100.0, 0.0);
        assert_eq!(direction(a, b, vec2(100.0, 10.0)), 1.0, "target moves left of sight line: clockwise");
        assert_eq!(direction(a, b, vec2(100.0, -10.0)), -1.0);
        assert_eq!(direction(a, b, b), 1.0, "tie");
        assert_eq!(direction_by_rule(RotationRule::CounterClockwise, a, b, vec2(100.0, 10.0)), -1.0);
    }

    #[test]
    fn term_is_zero_beyond_range_and_rotation_off() {
        let far = Contact { point: vec2(0.0, 0.0), clearance: 25.0, normal: vec2(1.0, 0.0) };
        assert_eq!(obstacle_term(&far, vec2(-3.0, 0.0), 1.0, 20.0, 80.0, 6.0, Some(&P), false), ObstacleTerm::default());
        let near = Contact { clearance: 10.0, ..far };
        let off = obstacle_term(&near, vec2(-300.0, 0.0), 1.0, 20.0, 80.0, 6.0, None, false);
        assert_eq!(off.rotate, Vec2::zeros());
        assert!(off.repel.x > 0.0);
        let on = obstacle_term(&near, vec2(-300.0, 10.0), 1.0, 20.0, 80.0, 6.0, Some(&P), false);
        assert!(on.rotate.dot(&near.normal).abs() < 1e-9 && on.magnitude > 0.0);
    }
}
