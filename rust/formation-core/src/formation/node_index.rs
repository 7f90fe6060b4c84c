//! Nearest-node queries for Algorithm 3.1 in O(log N) per robot for formations of
//! thousands of nodes: an implicit k-d tree (node indices in tree order, each subtree
//! split at its median on its wider axis, with its bounding box), rebuilt each step into
//! reused buffers. The formations are long thin shapes (a V of 10 000 nodes spans
//! hundreds of kilometres) that a uniform grid covers badly; subtrees are pruned by
//! their boxes, not their splitting lines, because a splitting line alone prunes almost
//! nothing along a diagonal arm. Small formations are scanned directly. Ties go to the
//! lowest node index either way, so every path gives the same answer.
//!
//! A second index over a subset (`rebuild_subset`, the free nodes of case 4) keeps the
//! filtered query fast when most nearby nodes are taken. Lines and V's skip the tree:
//! `rebuild_for_shape` answers through the formation's rays (`ray_index`) instead.

use serde::{Deserialize, Serialize};

use super::nodes::{NodeShape, arm_ranges};
use super::ray_index::Rays;
use crate::math::Vec2;
use crate::world::grid::use_brute;

/// Formations up to this many nodes are scanned directly.
pub const BRUTE_FORCE_MAX: usize = 64;
/// A subtree is pruned only when its splitting line is farther than the best distance
/// by this relative margin: `norm()` may round one ulp below a coordinate difference.
const PRUNE_MARGIN: f64 = 1e-12;

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NodeIndex {
    /// Node indices in tree order: the subtree of `order[lo..hi]` is split at
    /// `mid = lo + (hi - lo) / 2`, on axis `axis[mid]` (0: x, 1: y).
    order: Vec<u32>,
    axis: Vec<u8>,
    /// `[min, max]` corners of the subtree rooted at each slot.
    bounds: Vec<[Vec2; 2]>,
    brute: bool,
    /// A line or V answered through its rays (`ray_index`) when `on_rays`; `order` then
    /// lists the indexed nodes for the scan of a query the rays cannot guarantee.
    #[serde(default)]
    rays: Rays,
    #[serde(default)]
    on_rays: bool,
}

impl NodeIndex {
    /// Rebuilds over all `nodes`. (`cell`, the node spacing, is only checked: a NaN or
    /// non-positive one forces the direct scan, as in the other spatial indices.)
    pub fn rebuild(&mut self, nodes: &[Vec2], cell: f64) {
        let finite = cell > 0.0 && cell.is_finite();
        self.rebuild_where(nodes, |_| true, !finite);
    }

    /// Rebuilds over the nodes `j` with `keep(j)` of `shape` as placed by `nodes::place`.
    /// A line or V is indexed by its rays from node 0 (`nodes::arm_ranges`): queries then
    /// need no tree, only a table lookup per ray. Other shapes, and nodes that do not fit
    /// the rays, get the tree (`rebuild_subset`).
    pub fn rebuild_for_shape(&mut self, shape: NodeShape, nodes: &[Vec2], keep: impl Fn(usize) -> bool) {
        let fits = match arm_ranges(shape, nodes.len()) {
            Some(arms) if !use_brute(nodes.len(), BRUTE_FORCE_MAX) => self.rays.refit(nodes, &arms, &keep),
            _ => false,
        };
        if fits {
            self.on_rays = true;
            self.order.clear();
            self.order.extend((0..nodes.len() as u32).filter(|&j| keep(j as usize)));
            self.brute = true;
        } else {
            self.rebuild_where(nodes, keep, false);
        }
    }

    /// Rebuilds over the nodes `j` with `keep(j)`; queries then see only those.
    pub fn rebuild_subset(&mut self, nodes: &[Vec2], keep: impl Fn(usize) -> bool) {
        self.rebuild_where(nodes, keep, false);
    }

    fn rebuild_where(&mut self, nodes: &[Vec2], keep: impl Fn(usize) -> bool, force_brute: bool) {
        self.on_rays = false;
        self.order.clear();
        self.order.extend((0..nodes.len() as u32).filter(|&j| keep(j as usize)));
        self.brute = force_brute
            || use_brute(self.order.len(), BRUTE_FORCE_MAX)
            || self.order.iter().any(|&j| !(nodes[j as usize].x.is_finite() && nodes[j as usize].y.is_finite()));
        if self.brute {
            return;
        }
        let n = self.order.len();
        self.axis.clear();
        self.axis.resize(n, 0);
        self.bounds.clear();
        self.bounds.resize(n, [Vec2::zeros(); 2]);
        build(nodes, &mut self.order, &mut self.axis, &mut self.bounds, 0, n);
    }

    /// Queries scan every one of the `n` nodes in index order (a small formation).
    pub fn scans_all(&self, n: usize) -> bool {
        self.brute && !self.on_rays && self.order.len() == n
    }

    /// The node nearest to `p` among those indexed and `allowed`, with its distance.
    pub fn nearest(&self, nodes: &[Vec2], p: Vec2, allowed: impl Fn(usize) -> bool) -> Option<(usize, f64)> {
        if self.on_rays
            && let Some(answer) = self.rays.nearest(nodes, p, &allowed)
        {
            return answer;
        }
        if self.brute {
            return scan(nodes, &self.order, p, &allowed);
        }
        let mut best: Option<(usize, f64)> = None;
        self.search(nodes, p, &allowed, 0, self.order.len(), &mut best);
        best
    }

    fn search(&self, nodes: &[Vec2], p: Vec2, allowed: &impl Fn(usize) -> bool, lo: usize, hi: usize, best: &mut Option<(usize, f64)>) {
        if lo >= hi {
            return;
        }
        let mid = lo + (hi - lo) / 2;
        if let Some((_, d)) = *best {
            let [a, b] = self.bounds[mid];
            let gap = Vec2::new((a.x - p.x).max(p.x - b.x).max(0.0), (a.y - p.y).max(p.y - b.y).max(0.0));
            let bound = d * (1.0 + PRUNE_MARGIN);
            // `a > b²`: a NaN never prunes.
            if gap.norm_squared() > bound * bound {
                return;
            }
        }
        let j = self.order[mid] as usize;
        offer(nodes, p, j, allowed, best);
        let diff = if self.axis[mid] == 0 { p.x - nodes[j].x } else { p.y - nodes[j].y };
        let (near, far) = if diff < 0.0 { ((lo, mid), (mid + 1, hi)) } else { ((mid + 1, hi), (lo, mid)) };
        self.search(nodes, p, allowed, near.0, near.1, best);
        self.search(nodes, p, allowed, far.0, far.1, best);
    }
}

/// `offer` over `order` (ascending node indices), taking a square root only for a node
/// nearer in squared distance than the best: a later node never wins a tie, and
/// sqrt is monotonic, so `d2 >= best d2` cannot win.
fn scan(nodes: &[Vec2], order: &[u32], p: Vec2, allowed: &impl Fn(usize) -> bool) -> Option<(usize, f64)> {
    nearest_of(nodes, order.iter().map(|&j| j as usize).filter(|&j| allowed(j)), p)
}

/// `scan` over nodes `from..` of a formation indexed in full, without the index
/// indirection or a filter.
pub(super) fn scan_from(nodes: &[Vec2], from: usize, p: Vec2) -> Option<(usize, f64)> {
    nearest_of(nodes, from..nodes.len(), p)
}

/// The nearest of the nodes `js` (ascending) to `p`, as `offer` keeps it: the first one
/// even at a NaN distance, then only a strictly nearer one. Every squared distance is
/// taken and the best kept by selects, not branches (which node is nearer is a coin
/// toss); one square root at the end.
#[inline]
fn nearest_of(nodes: &[Vec2], mut js: impl Iterator<Item = usize>, p: Vec2) -> Option<(usize, f64)> {
    let first = js.next()?;
    let (mut bj, mut bd) = (first, (p - nodes[first]).norm_squared());
    for j in js {
        let d = (p - nodes[j]).norm_squared();
        let nearer = d < bd;
        bj = if nearer { j } else { bj };
        bd = if nearer { d } else { bd };
    }
    Some((bj, bd.sqrt()))
}

/// Offers node j: kept if allowed and nearer than the best so far (ties to the lower index).
#[inline]
pub(super) fn offer(nodes: &[Vec2], p: Vec2, j: usize, allowed: &impl Fn(usize) -> bool, best: &mut Option<(usize, f64)>) {
    if allowed(j) {
        let d = (p - nodes[j]).norm();
        if best.is_none_or(|(bj, bd)| d < bd || (d == bd && j < bj)) {
            *best = Some((j, d));
        }
    }
}

/// Median split of `order[lo..hi]` on its wider axis, recursively (ties by index, so
/// the tree depends only on the node positions), recording each subtree's box.
fn build(nodes: &[Vec2], order: &mut [u32], axis: &mut [u8], bounds: &mut [[Vec2; 2]], lo: usize, hi: usize) {
    if hi <= lo {
        return;
    }
    let (mut a, mut b) = (nodes[order[lo] as usize], nodes[order[lo] as usize]);
    for &j in &order[lo..hi] {
        a = a.inf(&nodes[j as usize]);
        b = b.sup(&nodes[j as usize]);
    }
    let mid = lo + (hi - lo) / 2;
    bounds[mid] = [a, b];
    if hi - lo == 1 {
        return;
    }
    let ax = usize::from(b.y - a.y > b.x - a.x);
    order[lo..hi].select_nth_unstable_by(mid - lo, |&i, &k| nodes[i as usize][ax].total_cmp(&nodes[k as usize][ax]).then(i.cmp(&k)));
    axis[mid] = ax as u8;
    build(nodes, order, axis, bounds, lo, mid);
    build(nodes, order, axis, bounds, mid + 1, hi);
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn tree_search_equals_brute_force() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for &n in &[10usize, 100, 3000] {
            // Random nodes, and a V-like pair of lines with exactly mirrored nodes (ties).
            let mut nodes: Vec<Vec2> = (0..n).map(|_| Vec2::new(rng.random_range(-900.0..900.0), rng.random_range(0.0..400.0))).collect();
            nodes.extend((1..n / 2).flat_map(|k| [Vec2::new(-60.0 * k as f64, 30.0 * k as f64), Vec2::new(-60.0 * k as f64, -30.0 * k as f64)]));
            let mut idx = NodeIndex::default();
            idx.rebuild(&nodes, 60.0);
            let mut brute = NodeIndex::default();
            brute.rebuild(&nodes, f64::NAN);
            let mut free = NodeIndex::default();
            free.rebuild_subset(&nodes, |j| j % 7 == 3);
            for _ in 0..300 {
                let p = Vec2::new(rng.random_range(-1500.0..1500.0), rng.random_range(-600.0..1000.0));
                let p = if rng.random_range(0.0..1.0) < 0.3 { Vec2::new(p.x, 0.0) } else { p };
                let allowed = |j: usize| j % 7 != 3 && j != 0;
                assert_eq!(idx.nearest(&nodes, p, |_| true), brute.nearest(&nodes, p, |_| true), "n={n} p={p:?}");
                assert_eq!(idx.nearest(&nodes, p, allowed), brute.nearest(&nodes, p, allowed), "n={n} p={p:?} filtered");
                assert_eq!(free.nearest(&nodes, p, |_| true), brute.nearest(&nodes, p, |j| j % 7 == 3), "n={n} p={p:?} subset");
            }
            assert_eq!(idx.nearest(&nodes, Vec2::zeros(), |_| false), None);
        }
    }

    /// A V laid out as rays answers as a full scan, also when a filter refuses nodes
    /// next to the query (then it scans).
    #[test]
    fn ray_layout_equals_brute_force() {
        use crate::formation::nodes::place;
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (n, shape) = (2001, NodeShape::V { phi: 1.7 });
        let mut nodes = vec![Vec2::zeros(); n];
        place(shape, Vec2::new(50.0, -20.0), Vec2::new(400.0, 300.0), Vec2::new(0.8, 0.6), 60.0, &mut nodes);
        let mut idx = NodeIndex::default();
        idx.rebuild_for_shape(shape, &nodes, |_| true);
        assert!(idx.on_rays, "a placed V fits its rays");
        let mut free = NodeIndex::default();
        free.rebuild_for_shape(shape, &nodes, |j| j != 0 && j % 5 != 2);
        assert!(free.on_rays);
        let mut brute = NodeIndex::default();
        brute.rebuild(&nodes, f64::NAN);
        for _ in 0..2000 {
            let p = Vec2::new(rng.random_range(-4e4..4e4), rng.random_range(-4e4..4e4));
            let refuse = |j: usize| j % 7 != 3;
            assert_eq!(idx.nearest(&nodes, p, |j| j != 0), brute.nearest(&nodes, p, |j| j != 0), "p={p:?}");
            assert_eq!(idx.nearest(&nodes, p, refuse), brute.nearest(&nodes, p, refuse), "p={p:?} filtered");
            assert_eq!(idx.nearest(&nodes, p, |_| true), brute.nearest(&nodes, p, |_| true), "p={p:?}");
            assert_eq!(free.nearest(&nodes, p, |_| true), brute.nearest(&nodes, p, |j| j != 0 && j % 5 != 2), "p={p:?} subset");
        }
    }
}
