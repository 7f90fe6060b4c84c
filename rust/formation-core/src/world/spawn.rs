//! Start positions: explicit, or drawn uniformly in a box with a minimum separation
//! (rejection sampling from the episode seed, clear of obstacles).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::Obstacle;
use crate::error::CoreError;
use crate::math::Vec2;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Start {
    Explicit(Vec<Vec2>),
    Random { count: usize, min: Vec2, max: Vec2, min_separation: f64 },
}

const MAX_TRIES_PER_ROBOT: usize = 10_000;

impl Start {
    pub fn count(&self) -> usize {
        match self {
            Start::Explicit(p) => p.len(),
            Start::Random { count, .. } => *count,
        }
    }

    pub fn fill(&self, out: &mut [Vec2], seed: u64, obstacles: &[Obstacle]) -> Result<(), CoreError> {
        match self {
            Start::Explicit(p) => out.copy_from_slice(p),
            Start::Random { count, min, max, min_separation } => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                let mut placed_near = Placed::new(*count, *min, *max, *min_separation);
                for i in 0..*count {
                    let mut placed = false;
                    for _ in 0..MAX_TRIES_PER_ROBOT {
                        let p = Vec2::new(rng.random_range(min.x..=max.x), rng.random_range(min.y..=max.y));
                        let clear_of_robots = placed_near.clear(p, out);
                        let clear_of_obstacles = obstacles.iter().all(|o| o.clearance(p, 0.0) >= *min_separation * 0.5);
                        if clear_of_robots && clear_of_obstacles {
                            out[i] = p;
                            placed_near.add(i, p);
                            placed = true;
                            break;
                        }
                    }
                    if !placed {
                        return Err(CoreError::config(
                            "robots.spawn",
                            format!(
                                "cannot place {count} robots {min_separation} m apart in the box {:?}..{:?}: enlarge the box or lower min_separation",
                                [min.x, min.y],
                                [max.x, max.y]
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

/// The robots placed so far, bucketed in square cells at least `min_separation` wide, so
/// that a candidate is checked against the robots of its 3 × 3 cells (the only ones that
/// can be closer) instead of all of them: the same test, linear instead of quadratic.
/// Robots are added one at a time, which `Grid` (rebuilt from all positions) does not do.
struct Placed {
    origin: Vec2,
    cell: f64,
    nx: usize,
    ny: usize,
    sep: f64,
    /// Per cell, the last robot placed in it; per robot, the one placed before it there.
    head: Vec<u32>,
    next: Vec<u32>,
}

const NONE: u32 = u32::MAX;

impl Placed {
    fn new(count: usize, min: Vec2, max: Vec2, sep: f64) -> Self {
        let size = max - min;
        // About one robot per cell, never narrower than the separation.
        let cell = (size.x.max(0.0) * size.y.max(0.0) / count.max(1) as f64).sqrt().max(sep);
        let usable = cell.is_finite() && cell > 0.0 && sep > 0.0;
        let (nx, ny) = if usable { ((size.x / cell) as usize + 1, (size.y / cell) as usize + 1) } else { (1, 1) };
        let cell = if usable { cell } else { f64::INFINITY };
        Self { origin: min, cell, nx, ny, sep, head: vec![NONE; nx * ny], next: Vec::with_capacity(count) }
    }

    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        // A NaN or infinite offset (no grid) lands in cell 0.
        let c = |x: f64, n: usize| ((x / self.cell) as usize).min(n - 1);
        (c(p.x - self.origin.x, self.nx), c(p.y - self.origin.y, self.ny))
    }

    /// No placed robot closer than the separation to `p` (`out` holds their positions).
    fn clear(&self, p: Vec2, out: &[Vec2]) -> bool {
        if !(self.sep > 0.0) {
            return true; // every distance is >= a separation <= 0
        }
        let (cx, cy) = self.cell_of(p);
        for gy in cy.saturating_sub(1)..=(cy + 1).min(self.ny - 1) {
            for gx in cx.saturating_sub(1)..=(cx + 1).min(self.nx - 1) {
                let mut k = self.head[gy * self.nx + gx];
                while k != NONE {
                    if (p - out[k as usize]).norm() < self.sep {
                        return false;
                    }
                    k = self.next[k as usize];
                }
            }
        }
        true
    }

    fn add(&mut self, i: usize, p: Vec2) {
        let (cx, cy) = self.cell_of(p);
        let c = cy * self.nx + cx;
        debug_assert_eq!(self.next.len(), i);
        self.next.push(self.head[c]);
        self.head[c] = i as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The placement as first written: every candidate against every robot placed.
    fn brute(count: usize, min: Vec2, max: Vec2, sep: f64, seed: u64) -> Vec<Vec2> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut out: Vec<Vec2> = Vec::new();
        while out.len() < count {
            let p = Vec2::new(rng.random_range(min.x..=max.x), rng.random_range(min.y..=max.y));
            if out.iter().all(|q| (p - q).norm() >= sep) {
                out.push(p);
            }
        }
        out
    }

    #[test]
    fn bucketed_placement_equals_the_full_scan() {
        let cases = [(40, 100.0, 60.0, 8.0), (600, 400.0, 300.0, 9.0), (300, 50.0, 0.0, 0.1), (200, 80.0, 80.0, 0.0), (500, 300.0, 300.0, 9.5)];
        for (k, (count, w, h, sep)) in cases.into_iter().enumerate() {
            let (min, max) = (Vec2::new(-10.0, 5.0), Vec2::new(-10.0 + w, 5.0 + h));
            let start = Start::Random { count, min, max, min_separation: sep };
            let mut got = vec![Vec2::zeros(); count];
            start.fill(&mut got, k as u64 + 3, &[]).unwrap();
            assert_eq!(got, brute(count, min, max, sep, k as u64 + 3), "case {k}");
        }
    }
}
