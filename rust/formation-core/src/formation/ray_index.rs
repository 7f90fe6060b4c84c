//! Nearest-node queries on a line or V formation in O(1) per robot without a tree: its
//! nodes lie evenly spaced on one or two rays from node 0 (§3.3, `nodes::arm_ranges`),
//! so the nearest indexed node of a ray is one of the few next to the query point's
//! projection on it, found through a rank table of the indexed nodes (all of them, or a
//! subset such as the free nodes of case 4). The rays are fitted to
//! the placed nodes and checked against every node; a query whose answer the bound
//! below cannot guarantee to equal a full scan's (bit for bit, ties to the lower index)
//! returns None, and the caller scans. Buffers are reused: refitting never allocates
//! once they have grown.

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::node_index::offer;
use crate::math::{Vec2, cross};

/// Indexed nodes offered on each side of the projection.
const WINDOW: usize = 2;
/// A fitted ray is used only if every node lies this close (relative to the spacing)
/// to its ideal position: placement rounding is ~1e-16 of the coordinates.
const FIT_TOLERANCE: f64 = 1e-6;
/// Relative slack for the rounding of the distances compared (thousands of ulps).
const ROUNDING: f64 = 1e-12;

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Ray {
    /// Nodes `first..first + len` at ideal positions `origin + step · k`, k = 1..=len.
    first: usize,
    len: usize,
    step: Vec2,
    spacing: f64,
    /// The indexed k, ascending.
    members: Vec<u32>,
    /// `below[m]`: how many members are <= m (m = 0..=len), so the query needs no
    /// binary search; left empty when every node is indexed (`dense`, below[m] = m).
    below: Vec<u32>,
    dense: bool,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Rays {
    origin: Vec2,
    /// Node 0 is indexed.
    with_origin: bool,
    rays: [Ray; 2],
    count: usize,
    /// Largest distance of a node from its ideal position.
    deviation: f64,
    /// Largest coordinate magnitude of a node (for the rounding bound).
    extent: f64,
}

impl Rays {
    /// Fits the rays `arms` (node index ranges, node 0 the common origin) and indexes
    /// the nodes `j` with `keep(j)`; false (nothing usable) unless the arms cover every
    /// node and each lies within `FIT_TOLERANCE` spacings of its ideal position.
    pub fn refit(&mut self, nodes: &[Vec2], arms: &[Range<usize>], keep: impl Fn(usize) -> bool) -> bool {
        self.count = 0;
        let Some(&origin) = nodes.first() else { return false };
        self.origin = origin;
        self.with_origin = keep(0);
        self.deviation = 0.0;
        self.extent = origin.abs().max();
        let mut covered = 1;
        for r in arms.iter().filter(|r| !r.is_empty()) {
            if r.end > nodes.len() || self.count == self.rays.len() {
                return false;
            }
            let len = r.len();
            let step = (nodes[r.end - 1] - origin) / len as f64;
            let spacing = step.norm();
            if !(spacing > 0.0 && spacing.is_finite()) {
                return false;
            }
            for (k, j) in r.clone().enumerate() {
                let dev = (nodes[j] - (origin + step * (k + 1) as f64)).norm();
                // `!(a <= b)`: a NaN deviation rejects the fit.
                if !(dev <= FIT_TOLERANCE * spacing) {
                    return false;
                }
                self.deviation = self.deviation.max(dev);
                self.extent = self.extent.max(nodes[j].abs().max());
            }
            let ray = &mut self.rays[self.count];
            (ray.first, ray.len, ray.step, ray.spacing) = (r.start, len, step, spacing);
            ray.members.clear();
            ray.members.extend((1..=len as u32).filter(|&k| keep(r.start + k as usize - 1)));
            ray.dense = ray.members.len() == len;
            ray.below.clear();
            if !ray.dense {
                let mut count = 0;
                ray.below.push(0);
                for k in 1..=len as u32 {
                    count += u32::from(ray.members.get(count as usize) == Some(&k));
                    ray.below.push(count);
                }
            }
            self.count += 1;
            covered += len;
        }
        covered == nodes.len()
    }

    /// The nearest indexed and allowed node to `p` and its distance (as
    /// `NodeIndex::nearest`); None when this cannot be guaranteed here.
    pub fn nearest(&self, nodes: &[Vec2], p: Vec2, allowed: impl Fn(usize) -> bool) -> Option<Option<(usize, f64)>> {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return None;
        }
        let mut best: Option<(usize, f64)> = None;
        // Offers node j (the tie rule of every query); false if `allowed` refuses it.
        let mut offer = |j: usize| -> bool {
            let ok = allowed(j);
            if ok {
                offer(nodes, p, j, &|_| true, &mut best);
            }
            ok
        };
        if self.with_origin {
            offer(0);
        }
        let rel = p - self.origin;
        let rays = &self.rays[..self.count];
        // Per ray: the projection t (in spacings) and the window `members[start..end]`.
        let mut seen = [(0.0, 0usize, 0usize); 2];
        for (r, s) in rays.iter().zip(&mut seen) {
            let t = rel.dot(&r.step) / (r.spacing * r.spacing);
            let m = count_below(t, r.len);
            let at = if r.dense { m } else { r.below[m] as usize };
            let (start, end) = (at.saturating_sub(WINDOW), (at + WINDOW).min(r.members.len()));
            *s = (t, start, end);
            for &k in &r.members[start..end] {
                // A refused node inside the window: its neighbours may be the answer.
                if !offer(r.first + k as usize - 1) {
                    return None;
                }
            }
        }
        let Some((_, d_best)) = best else {
            return Some(None); // nothing indexed and allowed
        };
        // An indexed node outside a ray's window is at least `gap` spacings from the
        // projection along the ray; it must be provably farther than the best.
        for (r, &(t, start, end)) in rays.iter().zip(&seen) {
            let below = if start > 0 { t - r.members[start - 1] as f64 } else { f64::INFINITY };
            let above = if end < r.members.len() { r.members[end] as f64 - t } else { f64::INFINITY };
            let gap = below.min(above);
            if gap == f64::INFINITY {
                continue; // the window held every indexed node of the ray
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
        Some(best)
    }
}

/// The number of k in 1..=len with k < t, without libm `ceil`.
#[inline]
fn count_below(t: f64, len: usize) -> usize {
    if !(t > 1.0) {
        return 0;
    }
    let c = t as usize; // floor(t) >= 1 (saturating for huge t)
    (if (c as f64) < t { c } else { c - 1 }).min(len)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formation::nodes::{NodeShape, arm_ranges, place};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn scan(nodes: &[Vec2], p: Vec2, allowed: impl Fn(usize) -> bool) -> Option<(usize, f64)> {
        let mut best: Option<(usize, f64)> = None;
        for (j, q) in nodes.iter().enumerate() {
            let d = (p - q).norm();
            if allowed(j) && best.is_none_or(|(_, bd)| d < bd) {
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
                let mut rays = Rays::default();
                let mut free = Rays::default();
                let arms = arm_ranges(shape, n).expect("line or V");
                assert!(rays.refit(&nodes, &arms, |_| true), "placed nodes fit");
                assert!(free.refit(&nodes, &arms, |j| j != 0 && j % 3 != 1), "placed nodes fit");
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
                    for filter in [false, true] {
                        let allowed = |j: usize| !filter || j != 0;
                        queries += 1;
                        if let Some(got) = rays.nearest(&nodes, p, allowed) {
                            answered += 1;
                            assert_eq!(got, scan(&nodes, p, allowed), "{shape:?} n={n} p={p:?} filter={filter}");
                        }
                    }
                    queries += 1;
                    if let Some(got) = free.nearest(&nodes, p, |_| true) {
                        answered += 1;
                        assert_eq!(got, scan(&nodes, p, |j| j != 0 && j % 3 != 1), "subset {shape:?} n={n} p={p:?}");
                    }
                }
            }
        }
        assert!(answered * 100 >= queries * 99, "only {answered} of {queries} queries answered in O(1)");
    }

    #[test]
    fn count_below_equals_partition_point() {
        let ks: Vec<u32> = (1..=7).collect();
        for t in [-3.0, 0.0, 0.5, 1.0, 1.0000001, 2.5, 3.0, 6.999, 7.0, 7.5, 1e30, f64::INFINITY] {
            assert_eq!(count_below(t, 7), ks.partition_point(|&k| (k as f64) < t), "t={t}");
        }
    }

    #[test]
    fn nodes_off_their_rays_are_not_fitted() {
        let n = 9;
        let shape = NodeShape::V { phi: 2.0 };
        let mut nodes = vec![Vec2::zeros(); n];
        place(shape, Vec2::zeros(), Vec2::new(100.0, 0.0), Vec2::new(1.0, 0.0), 60.0, &mut nodes);
        let (mut r, arms) = (Rays::default(), arm_ranges(shape, n).unwrap());
        assert!(r.refit(&nodes, &arms, |_| true));
        nodes[3].x += 1.0;
        assert!(!r.refit(&nodes, &arms, |_| true));
        nodes[3].x = f64::NAN;
        assert!(!r.refit(&nodes, &arms, |_| true));
        assert!(!r.refit(&nodes[..8], &arms, |_| true), "arms beyond the nodes");
    }
}
