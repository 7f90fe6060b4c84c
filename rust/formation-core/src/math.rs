//! Vector aliases over nalgebra and the few geometric helpers every law uses.
//! Nothing outside this file names nalgebra types.

pub type Vec2 = nalgebra::Vector2<f64>;

/// Distances below this are treated as zero when a direction is needed.
pub const EPS: f64 = 1e-9;

/// Shortest distance used inside `1/ρ` terms, so a robot exactly on an obstacle or on
/// another robot gets a large but finite force (the controller saturates it).
pub const MIN_RANGE: f64 = 1e-3;

#[inline]
pub fn vec2(x: f64, y: f64) -> Vec2 {
    Vec2::new(x, y)
}

/// `n(a←b)`: the unit vector from `b` to `a`; zero when the points coincide.
#[inline]
pub fn unit_from(a: Vec2, b: Vec2) -> Vec2 {
    let d = a - b;
    let n = d.norm();
    if n > EPS { d / n } else { Vec2::zeros() }
}

/// `n(a←b)` with a deterministic fallback direction when the points coincide, for
/// repulsive laws that must push even at zero distance.
#[inline]
pub fn unit_from_or(a: Vec2, b: Vec2, fallback: Vec2) -> Vec2 {
    let d = a - b;
    let n = d.norm();
    if n > EPS { d / n } else { fallback }
}

/// z-component of the 2-D cross product.
#[inline]
pub fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// `sqrt(d2) < r` exactly, taking the square root only where `d2` is near `r²` (where
/// it decides): the cheap test of pair distances against a contact distance.
#[inline]
pub fn sqrt_below(d2: f64, r: f64) -> bool {
    d2 <= r * r * (1.0 + 1e-9) && d2.sqrt() < r
}

/// Counter-clockwise rotation by `theta`.
#[inline]
pub fn rotate(v: Vec2, theta: f64) -> Vec2 {
    let (s, c) = theta.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// `v` scaled down to norm `max` if longer (saturation by norm).
#[inline]
pub fn clamp_norm(v: Vec2, max: f64) -> Vec2 {
    let n = v.norm();
    if n > max && n > 0.0 { v * (max / n) } else { v }
}

#[inline]
pub fn is_finite(v: Vec2) -> bool {
    v.x.is_finite() && v.y.is_finite()
}

/// Angle of `v` in (-π, π].
#[inline]
pub fn angle_of(v: Vec2) -> f64 {
    v.y.atan2(v.x)
}

/// Wraps an angle to (-π, π].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut x = (a + std::f64::consts::PI).rem_euclid(two_pi) - std::f64::consts::PI;
    if x <= -std::f64::consts::PI {
        x += two_pi;
    }
    x
}

/// Closest point to `p` on the segment `[a, b]`.
#[inline]
pub fn closest_on_segment(p: Vec2, a: Vec2, b: Vec2) -> Vec2 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 <= EPS * EPS {
        return a;
    }
    let s = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    a + ab * s
}

/// The coordinates of a slice of vectors as one flat `[x0, y0, x1, y1, …]` slice.
#[inline]
pub fn flat(v: &[Vec2]) -> &[f64] {
    bytemuck::cast_slice(v)
}

#[inline]
pub fn flat_mut(v: &mut [Vec2]) -> &mut [f64] {
    bytemuck::cast_slice_mut(v)
}

/// Vectors viewed from a flat `[x0, y0, …]` slice (length must be even).
#[inline]
pub fn as_vec2s(v: &[f64]) -> &[Vec2] {
    bytemuck::cast_slice(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sqrt_below_equals_the_sqrt_test() {
        for r in [0.0, 1e-6, 0.5, 1.0, 3.0, 7.3, 1e6] {
            let r2: f64 = r * r;
            // d² at and a few ulps either side of r², and far from it.
            let mut cases = vec![0.0, r2 * 0.5, r2 * 2.0 + 1.0, f64::INFINITY];
            let mut x = r2;
            for _ in 0..4 {
                cases.push(x);
                x = f64::from_bits(x.to_bits() + 1);
            }
            let mut x = r2;
            for _ in 0..4 {
                cases.push(x);
                if x > 0.0 {
                    x = f64::from_bits(x.to_bits() - 1);
                }
            }
            for d2 in cases {
                assert_eq!(sqrt_below(d2, r), d2.sqrt() < r, "d2={d2:e} r={r}");
            }
        }
    }

    #[test]
    fn unit_from_points_from_b_to_a() {
        let n = unit_from(vec2(3.0, 4.0), vec2(0.0, 0.0));
        assert!((n - vec2(0.6, 0.8)).norm() < 1e-12);
        assert_eq!(unit_from(vec2(1.0, 1.0), vec2(1.0, 1.0)), Vec2::zeros());
    }

    #[test]
    fn rotate_quarter_turn() {
        let r = rotate(vec2(1.0, 0.0), std::f64::consts::FRAC_PI_2);
        assert!((r - vec2(0.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn clamp_norm_saturates() {
        assert!((clamp_norm(vec2(30.0, 40.0), 5.0).norm() - 5.0).abs() < 1e-12);
        assert_eq!(clamp_norm(vec2(1.0, 0.0), 5.0), vec2(1.0, 0.0));
    }

    #[test]
    fn wrap_angle_range() {
        for k in -20..20 {
            let a = k as f64 * 0.77;
            let w = wrap_angle(a);
            assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI + 1e-12);
            assert!(((a - w) / std::f64::consts::TAU).fract().abs() < 1e-9 || (1.0 - ((a - w) / std::f64::consts::TAU).fract().abs()) < 1e-9);
        }
    }
}
