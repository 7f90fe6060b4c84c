//! Nearest-node queries on a line or V formation in O(1) per robot: its nodes lie evenly
//! spaced on one or two rays from node 0 (§3.3, `nodes::arm_ranges`), so a ray's nearest
//! node is one of the few next to the query point's projection on it. The rays are fitted
//! to the placed nodes and checked against every node; a query whose answer the bound
//! below cannot guarantee to equal a full scan's (bit for bit, ties to the lower index)
//! returns None, and the caller scans.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use crate::math::{Vec2, cross};

/// Nodes offered on each side of the projection.
const WINDOW: usize = 2;
/// A fitted ray is used only if every node lies this close (relative to the spacing)
/// to its ideal position: placement rounding is ~1e-16 of the coordinates.
const FIT_TOLERANCE: f64 = 1e-6;
/// Relative slack for the rounding of the distances compared (thousands of ulps).
const ROUNDING: f64 = 1e-12;

#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
struct Ray {
    /// Nodes `first..first + len` at ideal positions `origin + step · k`, k = 1..=len.
    first: usize,
    len: usize,
    step: Vec2,
    spacing: f64,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Rays {
    origin: Vec2,
    rays: [Ray; 2],
    count: usize,
    /// Largest distance of a node from its ideal position.
    deviation: f64,
    /// Largest coordinate magnitude of a node (for the rounding bound).
    extent: f64,
}

impl Rays {
    /// Fits the rays `arms` (node index ranges, node 0 the common origin); None unless
    /// every node is within `FIT_TOLERANCE` spacings of its ideal position.
    pub fn fit(nodes: &[Vec2], arms: &[Range<usize>]) -> Option<Self> {
        let origin = *nodes.first()?;
        let mut out = Rays { origin, ..Rays::default() };
        let mut covered = 1;
        for r in arms.iter().filter(|r| !r.is_empty()) {
            if r.end > nodes.len() || out.count == out.rays.len() {
                return None;
            }
            let len = r.len();
            let step = (nodes[r.end - 1] - origin) / len as f64;
            let spacing = step.norm();
            if !(spacing > 0.0 && spacing.is_finite()) {
                return None;
            }
            for (k, j) in r.clone().enumerate() {
                let dev = (nodes[j] - (origin + step * (k + 1) as f64)).norm();
                // `!(a <= b)`: a NaN deviation rejects the fit.
                if !(dev <= FIT_TOLERANCE * spacing) {
                    return None;
                }
                out.deviation = out.deviation.max(dev);
                out.extent = out.extent.max(nodes[j].abs().max());
            }
            out.rays[out.count] = Ray { first: r.start, len, step, spacing };
            out.count += 1;
            covered += len;
        }
        out.extent = out.extent.max(origin.abs().max());
        (covered == nodes.len()).then_some(out)
    }

    /// The nearest allowed node to `p` and its distance if that is below `limit` (as
    /// `NodeIndex::nearest_below`); None when this cannot be guaranteed here.
    pub fn nearest_below(&self, nodes: &[Vec2], p: Vec2, limit: f64, allowed: impl Fn(usize) -> bool) -> Option<Option<(usize, f64)>> {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return None;
        }
        let mut best: Option<(usize, f64)> = None;
        let mut offer = |j: usize| -> bool {
            if !allowed(j) {
                return false;
            }
            let d = (p - nodes[j]).norm();
            if best.is_none_or(|(bj, bd)| d < bd || (d == bd && j < bj)) {
                best = Some((j, d));
            }
            true
        };
        offer(0);
        let rel = p - self.origin;
        // Per ray: the projection t (in spacings) and the window lo..=hi offered.
        let mut seen = [(0.0, 0usize, 0usize); 2];
        for (r, s) in self.rays[..self.count].iter().zip(&mut seen) {
            let t = rel.dot(&r.step) / (r.spacing * r.spacing);
            let k0 = t.round().clamp(1.0, r.len as f64) as usize;
            let (lo, hi) = (k0.saturating_sub(WINDOW).max(1), (k0 + WINDOW).min(r.len));
            *s = (t, lo, hi);
            for k in lo..=hi {
                // A refused node inside the window: its neighbours may be the answer.
                if !offer(r.first + k - 1) {
                    return None;
                }
            }
        }
        let (_, d_best) = best?;
        // A node outside a ray's window is at least `gap` spacings from the projection
        // along the ray; it must be provably farther than the best.
        for (r, &(t, lo, hi)) in self.rays[..self.count].iter().zip(&seen) {
            let below = if lo > 1 { t - (lo - 1) as f64 } else { f64::INFINITY };
            let above = if hi < r.len { (hi + 1) as f64 - t } else { f64::INFINITY };
            let gap = below.min(above);
            if gap == f64::INFINITY {
                continue; // the window held every node of the ray
            }
            let h = cross(rel, r.step).abs() / r.spacing;
            // 1e-3 spacings for the rounding of t (far below a spacing).
            let along = (gap - 1e-3).max(0.0) * r.spacing;
            let out_lo = (h * h + along * along).sqrt();
            let slack = self.deviation + ROUNDING * (p.abs().max() + self.extent + out_lo);
            if !(out_lo * (1.0 - ROUNDING) - slack > d_best) {
                return None;
            }
        }
        Some(best.filter(|(_, d)| *d < limit))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::nodes::{NodeShape, arm_ranges, place};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn scan(nodes: &[Vec2], p: Vec2, limit: f64, allowed: impl Fn(usize) -> bool) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (j, q) in nodes.iter().enumerate() {
            let d = (p - q).norm();
            if allowed(j) && d < limit && best.is_none_or(|(_, bd)| d < bd) {
                best = Some((j, d));
            }
        }
        best
    }

    #[test]
    fn rays_equal_a_full_scan() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mut answered = 0;
        let mut queries = 0;
        for n in [2usize, 3, 9, 65, 300, 5000] {
            for shape in [NodeShape::V { phi: 2.1 }, NodeShape::V { phi: 0.4 }, NodeShape::LineEnd { delta: 0.3 }, NodeShape::LineCentered { delta: -1.2 }] {
                let p_l = Vec2::new(rng.random_range(-1e4..1e4), rng.random_range(-1e4..1e4));
                let e = crate::math::rotate(Vec2::new(1.0, 0.0), rng.random_range(-3.2..3.2));
                let mut nodes = vec![Vec2::zeros(); n];
                place(shape, p_l, p_l + e * 500.0, e, 60.0, &mut nodes);
                let rays = Rays::fit(&nodes, &arm_ranges(shape, n).expect("line or V")).expect("placed nodes fit");
                for q in 0..400 {
                    // Near and far points, points on the V's axis (mirrored ties) and on nodes.
                    let scale = [30.0, 300.0, 3e3, 1e5, 1e7][q % 5];
                    let mut p = p_l + Vec2::new(rng.random_range(-scale..scale), rng.random_range(-scale..scale));
                    if q % 7 == 0 {
                        p = p_l - e * rng.random_range(0.0..scale);
                    }
                    if q % 11 == 0 {
                        p = nodes[rng.random_range(0..n)];
                    }
                    for (limit, filter) in [(f64::INFINITY, false), (f64::INFINITY, true), (25.0, false)] {
                        let allowed = |j: usize| !filter || j != 0;
                        queries += 1;
                        if let Some(got) = rays.nearest_below(&nodes, p, limit, allowed) {
                            answered += 1;
                            assert_eq!(got, scan(&nodes, p, limit, allowed), "{shape:?} n={n} p={p:?} limit={limit} filter={filter}");
                        }
                    }
                }
            }
        }
        assert!(answered * 100 >= queries * 99, "only {answered} of {queries} queries answered in O(1)");
    }

    #[test]
    fn nodes_off_their_rays_are_not_fitted() {
        let n = 9;
        let shape = NodeShape::V { phi: 2.0 };
        let mut nodes = vec![Vec2::zeros(); n];
        place(shape, Vec2::zeros(), Vec2::new(100.0, 0.0), Vec2::new(1.0, 0.0), 60.0, &mut nodes);
        assert!(Rays::fit(&nodes, &arm_ranges(shape, n).unwrap()).is_some());
        nodes[3].x += 1.0;
        assert!(Rays::fit(&nodes, &arm_ranges(shape, n).unwrap()).is_none());
        nodes[3].x = f64::NAN;
        assert!(Rays::fit(&nodes, &arm_ranges(shape, n).unwrap()).is_none());
    }
}
