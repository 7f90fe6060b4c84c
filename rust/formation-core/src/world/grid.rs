//! Uniform spatial grid over the alive robots, rebuilt each step by counting sort into
//! reused buffers, so neighbour queries cost O(N) per step instead of O(N²).
//! Queries return indices in ascending order, so sums over neighbours add up in the
//! same order as a brute-force scan and results are bit-identical with or without it.

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

/// Swarms at most this large are scanned directly; the grid pays off above it.
pub const BRUTE_FORCE_MAX: usize = 48;
/// Upper bound on the number of cells (the cell size grows when a swarm is spread out).
const MAX_CELLS: usize = 1 << 20;

/// At most this many cells per point (at least `MIN_CELLS`): a spread-out swarm gets
/// larger cells instead of a mostly empty array that would be cleared every step.
pub const CELLS_PER_POINT: usize = 4;
pub const MIN_CELLS: usize = 64;

/// The cell budget for `n` points.
#[inline]
pub fn cell_budget(n: usize) -> usize {
    n.saturating_mul(CELLS_PER_POINT).clamp(MIN_CELLS, MAX_CELLS)
}

/// How spatial queries are answered: by size (`Auto`, the default), always by a full
/// scan, or always through the index. Every mode gives bit-identical results; the
/// override exists so tests can check that (it is per thread).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum QueryMode {
    #[default]
    Auto,
    Brute,
    Indexed,
}

thread_local! {
    static MODE: Cell<QueryMode> = const { Cell::new(QueryMode::Auto) };
}

/// Sets this thread's query mode and returns the previous one (for tests).
pub fn set_query_mode(mode: QueryMode) -> QueryMode {
    MODE.with(|m| m.replace(mode))
}

/// This thread's query mode.
#[inline]
pub fn query_mode() -> QueryMode {
    MODE.with(|m| m.get())
}

/// Whether `n` points are scanned directly given the size threshold `max_brute`.
#[inline]
pub fn use_brute(n: usize, max_brute: usize) -> bool {
    match query_mode() {
        QueryMode::Auto => n <= max_brute,
        QueryMode::Brute => true,
        QueryMode::Indexed => false,
    }
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Grid {
    cell: f64,
    origin: Vec2,
    nx: usize,
    ny: usize,
    /// `starts[c]..starts[c + 1]` indexes `items` for cell c.
    starts: Vec<u32>,
    items: Vec<u32>,
    /// The position of each entry of `items`, so a query reads memory in cell order.
    item_pos: Vec<Vec2>,
    cell_of: Vec<u32>,
    cursor: Vec<u32>,
    brute: bool,
    n: usize,
}

impl Grid {
    /// Rebuilds over the alive robots with cells of side `cell` (a query of radius r
    /// visits the cells of the box p ± r).
    pub fn rebuild(&mut self, pos: &[Vec2], alive: &[bool], cell: f64) {
        self.n = pos.len();
        self.brute = use_brute(pos.len(), BRUTE_FORCE_MAX) || !(cell > 0.0 && cell.is_finite());
        if self.brute {
            return;
        }
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        for (p, a) in pos.iter().zip(alive) {
            if *a && p.x.is_finite() && p.y.is_finite() {
                lo = lo.inf(p);
                hi = hi.sup(p);
            }
        }
        if lo.x > hi.x {
            lo = Vec2::zeros();
            hi = Vec2::zeros();
        }
        let mut c = cell;
        let extent = hi - lo;
        let budget = cell_budget(pos.len());
        while ((extent.x / c).floor() as usize + 1).saturating_mul((extent.y / c).floor() as usize + 1) > budget {
            c *= 2.0;
        }
        self.cell = c;
        self.origin = lo;
        self.nx = (extent.x / c).floor() as usize + 1;
        self.ny = (extent.y / c).floor() as usize + 1;
        let cells = self.nx * self.ny;
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        self.cell_of.clear();
        self.cell_of.resize(pos.len(), u32::MAX);
        for (i, (p, a)) in pos.iter().zip(alive).enumerate() {
            if *a && p.x.is_finite() && p.y.is_finite() {
                let k = self.cell_index(*p);
                self.cell_of[i] = k as u32;
                self.starts[k + 1] += 1;
            }
        }
        for k in 0..cells {
            self.starts[k + 1] += self.starts[k];
        }
        let total = self.starts[cells] as usize;
        self.items.clear();
        self.items.resize(total, 0);
        self.item_pos.clear();
        self.item_pos.resize(total, Vec2::zeros());
        // Place robots in ascending index order inside each cell (stable counting sort).
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.starts[..cells]);
        for (i, k) in self.cell_of.iter().enumerate() {
            if *k != u32::MAX {
                let slot = &mut self.cursor[*k as usize];
                self.items[*slot as usize] = i as u32;
                self.item_pos[*slot as usize] = pos[i];
                *slot += 1;
            }
        }
    }

    /// Queries scan every robot (a small swarm, or a radius the grid cannot use).
    pub fn is_brute(&self) -> bool {
        self.brute
    }

    /// The cell of `p`, clamped to the grid. `x as usize` is `floor(x).clamp(0, ..)` for
    /// every x (it truncates, saturates below 0 and maps NaN to 0) without the libm
    /// call `floor` is on baseline x86-64.
    #[inline]
    fn cell_xy(&self, p: Vec2) -> (usize, usize) {
        let gx = (((p.x - self.origin.x) / self.cell) as usize).min(self.nx - 1);
        let gy = (((p.y - self.origin.y) / self.cell) as usize).min(self.ny - 1);
        (gx, gy)
    }

    fn cell_index(&self, p: Vec2) -> usize {
        let (gx, gy) = self.cell_xy(p);
        gy * self.nx + gx
    }

    /// Alive robots `j != i` with `|p_i - p_j| <= r`, ascending, written into `out`.
    pub fn within(&self, pos: &[Vec2], alive: &[bool], i: usize, r: f64, out: &mut Vec<u32>) {
        out.clear();
        self.visit(pos, alive, i, r, |j, _| out.push(j as u32));
        if !self.brute {
            out.sort_unstable();
        }
    }

    /// Calls `f(j, |p_i - p_j|²)` for every alive robot `j != i` with
    /// `|p_i - p_j|² <= r²`, in no particular order (ascending when scanning directly).
    #[inline]
    pub fn visit(&self, pos: &[Vec2], alive: &[bool], i: usize, r: f64, mut f: impl FnMut(usize, f64)) {
        if self.brute {
            return scan(pos, alive, i, r, f);
        }
        let p = pos[i];
        let r2 = r * r;
        // The cells of the box p ± r, r padded by a relative 1e-9 (far above the rounding
        // of `|q - p|² <= r²`): `cell_xy` is monotonic in each coordinate, so every
        // robot that passes the test lies in them, whatever the ratio of r to the cell.
        let pad = Vec2::repeat(r.abs() * (1.0 + 1e-9));
        let ((x0, y0), (x1, y1)) = (self.cell_xy(p - pad), self.cell_xy(p + pad));
        for gy in y0..=y1 {
            // Cells x0..=x1 of a row are contiguous in `items`.
            let row = gy * self.nx;
            let (a, b) = (self.starts[row + x0] as usize, self.starts[row + x1 + 1] as usize);
            for (&j, q) in self.items[a..b].iter().zip(&self.item_pos[a..b]) {
                // `q - p` as `pos[j] - p`: the same bits as the direct scan.
                let d2 = (q - p).norm_squared();
                if d2 <= r2 && j as usize != i {
                    f(j as usize, d2);
                }
            }
        }
    }
}

/// The direct scan of [`Grid::visit`]: `f(j, |p_i - p_j|²)` for every alive robot
/// `j != i` with `|p_i - p_j|² <= r²`, ascending.
#[inline]
pub fn scan(pos: &[Vec2], alive: &[bool], i: usize, r: f64, mut f: impl FnMut(usize, f64)) {
    let p = pos[i];
    let r2 = r * r;
    for j in 0..pos.len() {
        if j != i && alive[j] {
            let d2 = (pos[j] - p).norm_squared();
            if d2 <= r2 {
                f(j, d2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn grid_equals_brute_force_on_random_swarms() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for &n in &[10usize, 60, 500, 3000] {
            let pos: Vec<Vec2> = (0..n).map(|_| Vec2::new(rng.random_range(0.0..400.0), rng.random_range(-50.0..900.0))).collect();
            let alive: Vec<bool> = (0..n).map(|_| rng.random_range(0.0..1.0) > 0.1).collect();
            let mut g = Grid::default();
            g.rebuild(&pos, &alive, 20.0);
            let mut brute = Grid::default();
            brute.rebuild(&pos, &alive, f64::NAN);
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for i in 0..n {
                for r in [5.0, 20.0, 45.0] {
                    g.within(&pos, &alive, i, r, &mut a);
                    brute.within(&pos, &alive, i, r, &mut b);
                    assert_eq!(a, b, "n={n} i={i} r={r}");
                }
            }
        }
    }

    /// A robot exactly r away, r a little over three cells of side fl(r/3), lies four
    /// cells over (r/cell rounds to 3.0): the query still finds it, as the scan does.
    #[test]
    fn a_query_finds_a_robot_exactly_its_radius_away_several_cells_over() {
        let (r, p, q) = (1.0f64, 0.333_333_333_333_333_26f64, 1.333_333_333_333_333_3f64);
        let cell = r / 3.0;
        assert_eq!(q - p, r);
        assert_eq!((((q / cell) as usize), (p / cell) as usize, r / cell), (4, 0, 3.0));
        // More robots than a direct scan takes, more than r from p, in few cells (the
        // grid keeps its cell).
        let mut pos = vec![Vec2::new(0.0, 0.0), Vec2::new(p, 0.0), Vec2::new(q, 0.0)];
        pos.extend((0..60).map(|k| Vec2::new(0.02 * (k % 20) as f64, 2.0 + 0.1 * (k / 20) as f64)));
        let alive = vec![true; pos.len()];
        let mut g = Grid::default();
        g.rebuild(&pos, &alive, cell);
        assert!(!g.is_brute() && g.cell == cell);
        let mut found = Vec::new();
        g.within(&pos, &alive, 1, r, &mut found);
        assert_eq!(found, [0, 2]);
    }
}
