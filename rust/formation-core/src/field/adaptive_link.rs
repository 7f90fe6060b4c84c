//! Adaptive formation size, §4.4 B–C: the adaptive link (4.21) whose balance point is
//! moved to the swarm-wide desired spacing r_αk (4.23) by the adaptive element k_d
//! (4.25), the neighbourhood radius (4.24) and the target gain scaling (4.28).

use crate::math::{MIN_RANGE, Vec2};

/// The constants the adaptation depends on (Table 4.1 names in the adaptive gains).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveParams {
    /// r_α1: the smallest desired spacing; below it the links break (4.24)–(4.25).
    pub r_alpha1: f64,
    /// r_α0: the spacing with no obstacle in sight.
    pub r_alpha0: f64,
    /// k_ip^1j, k_ip^2j of (4.21).
    pub k1: f64,
    pub k2: f64,
    /// k_c of (4.23): metres of spacing lost per unit of mean obstacle repulsion.
    pub k_c: f64,
    /// The factor 3/2 of (4.24): r_α = 1.5 r_αk while linked.
    pub range_factor: f64,
    /// k_ip^t of (4.28).
    pub k_target: f64,
}

/// The swarm-wide quantities of one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Adaptation {
    pub r_alpha_k: f64,
    pub r_alpha: f64,
    pub k_d: f64,
    /// k^t of (4.28).
    pub k_target: f64,
    /// r_α1 ≤ r_αk: the links hold (otherwise only repulsion is left).
    pub linked: bool,
}

/// (4.23): `r_αk = r_α0 − k_c · mean |f_i^o|`, the mean over all detected robot–obstacle
/// pairs of the swarm (0 when none is detected, so r_αk = r_α0), floored at 0: a spacing
/// cannot be negative (below r_α1 only its being below matters, (4.24)–(4.25)).
#[inline]
pub fn desired_spacing(r_alpha0: f64, k_c: f64, mean_repulsion: f64) -> f64 {
    (r_alpha0 - k_c * mean_repulsion).max(0.0)
}

/// (4.24), (4.25), (4.28) for a given r_αk.
pub fn adapt(r_alpha_k: f64, p: &AdaptiveParams) -> Adaptation {
    let (r1, r0) = (p.r_alpha1, p.r_alpha0);
    if r_alpha_k >= r1 {
        // r_αk ≤ r_α0 always: the mean repulsion is non-negative.
        let r = r_alpha_k.min(r0);
        Adaptation {
            r_alpha_k,
            r_alpha: p.range_factor * r,
            // (4.25), chosen so that (4.21) vanishes exactly at d = r_αk.
            k_d: (p.k1 - p.k2 * r * r * (r - r1)) / (p.k1 * r),
            k_target: p.k_target * r0 / r,
            linked: true,
        }
    } else {
        // Below r_α1: k_d = 1/r_α1 leaves only repulsion inside r_α = r_α1.
        Adaptation { r_alpha_k, r_alpha: r1, k_d: 1.0 / r1, k_target: p.k_target * r0 / r1, linked: false }
    }
}

/// Signed magnitude of (4.21): `k^1j/d² − k_d k^1j/d − k^2j (d − r_α1)`, positive
/// pushing robot i away from j. `d` is floored at `MIN_RANGE`.
#[inline]
pub fn adaptive_link_magnitude(d: f64, k1: f64, k2: f64, k_d: f64, r_alpha1: f64) -> f64 {
    let d = d.max(MIN_RANGE);
    k1 / (d * d) - k_d * k1 / d - k2 * (d - r_alpha1)
}

/// (4.21) as a vector along `away = n(p_i ← p_j)`; zero beyond the neighbourhood `r_α`.
#[inline]
pub fn adaptive_link(d: f64, away: Vec2, a: &Adaptation, p: &AdaptiveParams) -> Vec2 {
    if d > a.r_alpha { Vec2::zeros() } else { away * adaptive_link_magnitude(d, p.k1, p.k2, a.k_d, p.r_alpha1) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn desired_spacing_shrinks_with_the_repulsion_and_never_goes_negative() {
        assert_eq!(desired_spacing(20.0, 1.0, 0.0), 20.0);
        assert_eq!(desired_spacing(20.0, 1.0, 5.0), 15.0);
        assert_eq!(desired_spacing(20.0, 1.0, 500.0), 0.0, "floored at 0");
    }
    use crate::math::vec2;

    const P: AdaptiveParams = AdaptiveParams { r_alpha1: 10.0, r_alpha0: 20.0, k1: 80.0, k2: 6.0, k_c: 0.1, range_factor: 1.5, k_target: 3.6 };

    #[test]
    fn no_obstacle_keeps_r_alpha0_and_more_repulsion_shrinks() {
        assert_eq!(desired_spacing(20.0, 0.1, 0.0), 20.0);
        let mut last = 20.0;
        for m in [5.0, 20.0, 50.0, 99.0, 150.0] {
            let r = desired_spacing(20.0, 0.1, m);
            assert!(r < last, "r_αk decreases as the repulsion grows");
            last = r;
        }
        assert!((desired_spacing(20.0, 0.1, 50.0) - 15.0).abs() < 1e-12);
    }

    #[test]
    fn link_force_vanishes_at_r_alpha_k_in_range() {
        for rk in [10.0, 12.5, 15.0, 17.0, 20.0] {
            let a = adapt(rk, &P);
            assert!(a.linked);
            assert!((a.r_alpha - 1.5 * rk).abs() < 1e-12, "(4.24)");
            let at = adaptive_link_magnitude(rk, P.k1, P.k2, a.k_d, P.r_alpha1);
            assert!(at.abs() < 1e-9, "zero at r_αk = {rk}: {at}");
            assert!(adaptive_link_magnitude(rk - 1.0, P.k1, P.k2, a.k_d, P.r_alpha1) > 0.0, "repulsive below");
            assert!(adaptive_link_magnitude(rk + 1.0, P.k1, P.k2, a.k_d, P.r_alpha1) < 0.0, "attractive above");
            assert_eq!(adaptive_link(a.r_alpha + 0.01, vec2(1.0, 0.0), &a, &P), Vec2::zeros(), "none beyond r_α");
            assert!((a.k_target - 3.6 * 20.0 / rk).abs() < 1e-12, "(4.28)");
        }
        // (4.25) at r_αk = r_α0 = 20: k_d = (80 − 6·400·10)/(80·20) = −14.95.
        assert!((adapt(20.0, &P).k_d + 14.95).abs() < 1e-12);
    }

    #[test]
    fn below_r_alpha1_only_repulsion_inside_r_alpha1() {
        for rk in [9.99, 5.0, -3.0] {
            let a = adapt(rk, &P);
            assert!(!a.linked);
            assert_eq!(a.r_alpha, 10.0);
            assert!((a.k_d - 0.1).abs() < 1e-15);
            assert!((a.k_target - 7.2).abs() < 1e-12, "target gain capped at k_ip^t r_α0/r_α1");
            assert!(adaptive_link_magnitude(10.0, P.k1, P.k2, a.k_d, P.r_alpha1).abs() < 1e-12);
            for d in [1.0, 5.0, 9.9] {
                assert!(adaptive_link(d, vec2(1.0, 0.0), &a, &P).x > 0.0);
            }
            for d in [10.01, 15.0, 25.0] {
                assert_eq!(adaptive_link(d, vec2(1.0, 0.0), &a, &P), Vec2::zeros());
            }
        }
        // Switch at r_α1: just above, linked with r_α = 15; just below, r_α = r_α1.
        assert_eq!(adapt(10.0, &P).r_alpha, 15.0);
        assert_eq!(adapt(10.0 - 1e-9, &P).r_alpha, 10.0);
    }
}
