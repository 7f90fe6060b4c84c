//! Swarm bookkeeping shared by the link-based controllers of chapters 4 and 5: neighbour
//! sets N_i^α (4.2), (5.2) from the spatial grid in CSR form, centroids, and the
//! neighbour-spacing formation error. Buffers are sized once and reused every step.

use serde::{Deserialize, Serialize};

use super::Diagnostics;
use super::gains::RobotGains;
use crate::math::Vec2;
use crate::world::grid::Grid;
use crate::world::lists::ParLists;

/// Neighbour sets `{ j ≠ i alive : |p_i − p_j| ≤ r }` of every alive robot, ascending,
/// optionally thinned to the Gabriel graph beyond a spacing (`build_links`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Neighbourhood {
    grid: Grid,
    scratch: Vec<u32>,
    start: Vec<u32>,
    items: Vec<u32>,
    #[serde(skip)]
    par: ParLists,
    /// The inputs of the sets held now, bit for bit (`control` after `update` asks for
    /// the same sets again; they are then reused).
    #[serde(skip)]
    key: Option<SetsKey>,
}

/// What a `Neighbourhood`'s sets were built from, bit for bit.
#[derive(Clone, Debug, Default)]
struct SetsKey {
    r: u64,
    thin: Option<u64>,
    pos: Vec<u64>,
    alive: Vec<bool>,
}

impl Neighbourhood {
    pub(crate) fn prefetch(&self) {
        crate::prefetch::slices!(self.start, self.items);
    }

    pub fn with_capacity(n: usize) -> Self {
        Self {
            grid: Grid::default(),
            scratch: Vec::with_capacity(n),
            start: Vec::with_capacity(n + 1),
            items: Vec::with_capacity(n * 8),
            par: ParLists::default(),
            key: None,
        }
    }

    /// Recomputes the sets for radius `r` (linear in N through the grid); a call with
    /// the same positions, alive flags and radius (bit for bit) as the last keeps them.
    pub fn build(&mut self, pos: &[Vec2], alive: &[bool], r: f64) {
        self.build_links(pos, alive, r, None);
    }

    /// As `build`; with `thin = Some(r0)`, a j farther than r0 from i stays in i's set
    /// only if no robot lies strictly inside the circle on the diameter p_i p_j
    /// (`shadowed`): the Gabriel graph beyond r0, every robot within it. Symmetric.
    pub fn build_links(&mut self, pos: &[Vec2], alive: &[bool], r: f64, thin: Option<f64>) {
        let (r_bits, thin_bits) = (r.to_bits(), thin.map(f64::to_bits));
        let bits: &[u64] = bytemuck::cast_slice(pos);
        if let Some(k) = &self.key
            && k.r == r_bits
            && k.thin == thin_bits
            && k.pos.as_slice() == bits
            && k.alive.as_slice() == alive
        {
            return;
        }
        let mut key = self.key.take().unwrap_or_default();
        key.r = r_bits;
        key.thin = thin_bits;
        key.pos.clear();
        key.pos.extend_from_slice(bits);
        key.alive.clear();
        key.alive.extend_from_slice(alive);
        self.key = Some(key);
        self.grid.rebuild(pos, alive, r);
        self.start.clear();
        self.items.clear();
        self.start.push(0);
        let grid = &self.grid;
        let list = |i: usize, scratch: &mut Vec<u32>, out: &mut Vec<u32>| {
            if alive[i] {
                grid.within(pos, alive, i, r, scratch);
                if let Some(r0) = thin {
                    let r0_2 = r0 * r0;
                    out.extend(scratch.iter().copied().filter(|&j| !shadowed(pos, i, j as usize, scratch, r0_2)));
                } else {
                    out.extend_from_slice(scratch);
                }
            }
        };
        if ParLists::worth(pos.len()) {
            let (start, items) = (&mut self.start, &mut self.items);
            self.par.build(pos.len(), list, |_, l| {
                items.extend_from_slice(l);
                start.push(items.len() as u32);
            });
        } else {
            for i in 0..pos.len() {
                list(i, &mut self.scratch, &mut self.items);
                self.start.push(self.items.len() as u32);
            }
        }
    }

    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.items[self.start[i] as usize..self.start[i + 1] as usize]
    }

    /// Writes the sets, restricted to the pairs `keep` accepts, as the diagnostics' CSR.
    pub fn write(&self, diag: &mut Diagnostics, keep: impl Fn(usize, usize) -> bool) {
        diag.neighbours.clear();
        diag.neighbour_start.clear();
        diag.neighbour_start.push(0);
        for i in 0..self.start.len().saturating_sub(1) {
            diag.neighbours.extend(self.of(i).iter().copied().filter(|&j| keep(i, j as usize)));
            diag.neighbour_start.push(diag.neighbours.len() as u32);
        }
    }
}

/// Whether i and j are farther apart than √r0_2 and a robot of `set` (i's neighbours
/// within r) lies strictly inside the circle on the diameter p_i p_j, i.e. sees p_i and
/// p_j at more than a right angle. Such a k is nearer to both than they are to each
/// other, so it is in j's set too: the test reads the same from either end, and its
/// sums are the same bits in either order.
fn shadowed(pos: &[Vec2], i: usize, j: usize, set: &[u32], r0_2: f64) -> bool {
    let d2 = (pos[i] - pos[j]).norm_squared();
    d2 > r0_2
        && set.iter().any(|&k| {
            let k = k as usize;
            k != j && (pos[i] - pos[k]).norm_squared() + (pos[j] - pos[k]).norm_squared() < d2
        })
}

/// The gains of the first alive robot (robot 0 when none is alive): the source of the
/// swarm-wide parameters (radii), which the `gains` action mode never scales.
pub fn first_alive<G: Copy>(alive: &[bool], gains: RobotGains<'_, G>) -> G {
    gains[alive.iter().position(|a| *a).unwrap_or(0)]
}

/// Centroid of the alive robots that `member` accepts (the origin when there are none).
pub fn centroid(pos: &[Vec2], alive: &[bool], member: impl Fn(usize) -> bool) -> Option<Vec2> {
    let mut s = Vec2::zeros();
    let mut n = 0usize;
    for i in 0..pos.len() {
        if alive[i] && member(i) {
            s += pos[i];
            n += 1;
        }
    }
    (n > 0).then(|| s / n as f64)
}

/// Neighbour-spacing formation error: the mean over alive robots of
/// `|d_nn − r_des|`, `d_nn` the distance to the nearest linked neighbour (`keep`) within
/// the neighbourhood; a robot with no linked neighbour counts as a full `r_des` off.
/// Distances from `pos` (the truth), sets from the neighbourhood the controller used.
pub fn spacing_error(pos: &[Vec2], alive: &[bool], hood: &Neighbourhood, r_des: f64, keep: impl Fn(usize, usize) -> bool) -> f64 {
    let mut sum = 0.0;
    let mut n = 0usize;
    for i in 0..pos.len() {
        if !alive[i] {
            continue;
        }
        let nearest = hood.of(i).iter().filter(|&&j| keep(i, j as usize)).map(|&j| (pos[i] - pos[j as usize]).norm()).fold(f64::INFINITY, f64::min);
        sum += if nearest.is_finite() { (nearest - r_des).abs() } else { r_des };
        n += 1;
    }
    if n > 0 { sum / n as f64 } else { f64::NAN }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn sets_are_symmetric_ascending_and_exclude_dead() {
        let pos: Vec<Vec2> = (0..80).map(|k| vec2((k % 9) as f64 * 11.0, (k / 9) as f64 * 13.0)).collect();
        let mut alive = vec![true; pos.len()];
        alive[10] = false;
        let mut h = Neighbourhood::with_capacity(pos.len());
        h.build(&pos, &alive, 20.0);
        for i in 0..pos.len() {
            let s = h.of(i);
            assert!(s.windows(2).all(|w| w[0] < w[1]));
            for &j in s {
                assert!(alive[j as usize] && alive[i]);
                assert!((pos[i] - pos[j as usize]).norm() <= 20.0);
                assert!(h.of(j as usize).contains(&(i as u32)));
            }
            let brute = (0..pos.len()).filter(|&j| j != i && alive[i] && alive[j] && (pos[i] - pos[j]).norm() <= 20.0).count();
            assert_eq!(s.len(), brute);
        }
    }

    /// A large swarm's sets, built on two threads, are those of one thread, thinned or not.
    #[test]
    fn large_swarms_build_the_same_sets_on_two_threads() {
        let n = 3000;
        let pos: Vec<Vec2> = (0..n).map(|k| vec2((k % 60) as f64 * 9.0 + (k % 7) as f64, (k / 60) as f64 * 8.0 + (k % 5) as f64)).collect();
        let alive: Vec<bool> = (0..n).map(|k| k % 13 != 4).collect();
        let pools = [1, 2].map(|t| rayon::ThreadPoolBuilder::new().num_threads(t).build().unwrap());
        for thin in [None, Some(12.0)] {
            let [one, two] = [&pools[0], &pools[1]].map(|p| {
                let mut h = Neighbourhood::with_capacity(n);
                p.install(|| h.build_links(&pos, &alive, 25.0, thin));
                (0..n).map(|i| h.of(i).to_vec()).collect::<Vec<_>>()
            });
            let links = one.iter().map(Vec::len).sum::<usize>();
            assert!(links > 3 * n, "{links} links");
            assert!(one == two, "thin {thin:?}");
        }
    }

    /// The thinned sets are the definition evaluated directly: j within r of i, and
    /// either within r0 or with no robot strictly inside the circle on p_i p_j.
    #[test]
    fn thinned_sets_are_the_gabriel_graph_beyond_r0() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for (n, side) in [(12, 60.0), (40, 90.0), (300, 250.0)] {
            let pos: Vec<Vec2> = (0..n).map(|_| vec2(rnd() * side, rnd() * side)).collect();
            let alive: Vec<bool> = (0..n).map(|k| k % 11 != 5).collect();
            let (r, r0) = (30.0, 20.0);
            let mut h = Neighbourhood::with_capacity(n);
            h.build_links(&pos, &alive, r, Some(r0));
            let (mut thinned, mut kept_far) = (0, 0);
            for i in 0..n {
                let want: Vec<u32> = (0..n)
                    .filter(|&j| {
                        let d2 = (pos[i] - pos[j]).norm_squared();
                        let inside = |k: usize| k != i && k != j && alive[k] && (pos[i] - pos[k]).norm_squared() + (pos[j] - pos[k]).norm_squared() < d2;
                        j != i && alive[i] && alive[j] && d2 <= r * r && (d2 <= r0 * r0 || !(0..n).any(inside))
                    })
                    .map(|j| j as u32)
                    .collect();
                assert_eq!(h.of(i), want.as_slice(), "robot {i} of {n}");
                for &j in h.of(i) {
                    assert!(h.of(j as usize).contains(&(i as u32)), "symmetric: {i} {j}");
                    kept_far += ((pos[i] - pos[j as usize]).norm() > r0) as usize;
                }
                let disc = (0..n).filter(|&j| j != i && alive[i] && alive[j] && (pos[i] - pos[j]).norm() <= r).count();
                thinned += disc - want.len();
            }
            assert!(thinned > 0 && kept_far > 0, "{n} robots: the test sees both cases ({thinned} thinned, {kept_far} kept beyond r0)");
        }
        // A unit square: its diagonals see the other corners at exactly a right angle,
        // which does not thin them; a corner pushed inside does.
        let sq = [vec2(0.0, 0.0), vec2(21.0, 0.0), vec2(21.0, 21.0), vec2(0.0, 21.0)];
        let mut h = Neighbourhood::with_capacity(4);
        h.build_links(&sq, &[true; 4], 30.0, Some(20.0));
        assert_eq!(h.of(0), [1, 2, 3]);
        let dent = [vec2(0.0, 0.0), vec2(21.0, 0.0), vec2(21.0, 21.0), vec2(5.0, 16.0)];
        h.build_links(&dent, &[true; 4], 30.0, Some(20.0));
        assert_eq!(h.of(0), [1, 3], "3 lies inside the circle on 0-2");
        h.build_links(&dent, &[true; 4], 30.0, None);
        assert_eq!(h.of(0), [1, 2, 3], "not thinned without r0");
    }

    #[test]
    fn spacing_error_of_a_square_lattice() {
        let pos: Vec<Vec2> = (0..16).map(|k| vec2((k % 4) as f64 * 20.0, (k / 4) as f64 * 20.0)).collect();
        let alive = vec![true; 16];
        let mut h = Neighbourhood::with_capacity(16);
        h.build(&pos, &alive, 30.0);
        assert!(spacing_error(&pos, &alive, &h, 20.0, |_, _| true).abs() < 1e-12);
        assert!((spacing_error(&pos, &alive, &h, 18.0, |_, _| true) - 2.0).abs() < 1e-12);
        assert!((spacing_error(&pos, &alive, &h, 20.0, |_, _| false) - 20.0).abs() < 1e-12);
        assert_eq!(centroid(&pos, &alive, |i| i < 4), Some(vec2(30.0, 0.0)));
    }
}
