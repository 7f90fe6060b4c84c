//! Every alive robot's neighbours within its own radius, computed once per state. The
//! formation controllers need them when they update (after a step) and again when they
//! act (before the next step), at the same sensed positions: the second call finds the
//! same positions, alive flags and radii (compared bit for bit) and does nothing.

use serde::{Deserialize, Serialize};

use super::grid::Grid;
use crate::math::{Vec2, flat};

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Neighbours {
    grid: Grid,
    /// `items[starts[i]..starts[i + 1]]`: robot i's neighbours, ascending.
    starts: Vec<u32>,
    items: Vec<u32>,
    scratch: Vec<u32>,
    /// The state the lists belong to.
    key_pos: Vec<Vec2>,
    key_alive: Vec<bool>,
    key_radius: Vec<f64>,
}

impl Neighbours {
    /// Makes the lists those of the alive robots `j != i` with `|pos_i - pos_j| <= radius(i)`
    /// (ascending), unless they already are.
    pub fn update(&mut self, pos: &[Vec2], alive: &[bool], radius: impl Fn(usize) -> f64) {
        let n = pos.len();
        let same = self.key_pos.len() == n
            && bits_equal(flat(&self.key_pos), flat(pos))
            && self.key_alive == alive
            && (0..n).all(|i| self.key_radius[i].to_bits() == radius(i).to_bits());
        if same {
            return;
        }
        self.key_pos.clear();
        self.key_pos.extend_from_slice(pos);
        self.key_alive.clear();
        self.key_alive.extend_from_slice(alive);
        self.key_radius.clear();
        self.key_radius.extend((0..n).map(&radius));
        let cell = self.key_radius.iter().copied().fold(0.0, f64::max);
        self.grid.rebuild(pos, alive, cell);
        self.starts.clear();
        self.items.clear();
        self.starts.push(0);
        for i in 0..n {
            if alive[i] {
                self.grid.within(pos, alive, i, self.key_radius[i], &mut self.scratch);
                self.items.extend_from_slice(&self.scratch);
            }
            self.starts.push(self.items.len() as u32);
        }
    }

    /// Robot i's neighbours at the last `update`, ascending.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.items[self.starts[i] as usize..self.starts[i + 1] as usize]
    }
}

/// Bitwise equality (NaN equals itself, -0 differs from +0).
fn bits_equal(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::grid::Grid;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn lists_equal_grid_queries_and_follow_changes() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let n = 400;
        let mut pos: Vec<Vec2> = (0..n).map(|_| Vec2::new(rng.random_range(0.0..300.0), rng.random_range(0.0..300.0))).collect();
        let mut alive: Vec<bool> = (0..n).map(|i| i % 13 != 0).collect();
        let radius = |i: usize| if i % 2 == 0 { 20.0 } else { 35.0 };
        let mut nb = Neighbours::default();
        let mut brute = Grid::default();
        let mut want = Vec::new();
        for round in 0..3 {
            nb.update(&pos, &alive, radius);
            brute.rebuild(&pos, &alive, f64::NAN);
            for i in 0..n {
                if alive[i] {
                    brute.within(&pos, &alive, i, radius(i), &mut want);
                    assert_eq!(nb.of(i), &want[..], "round {round} robot {i}");
                } else {
                    assert!(nb.of(i).is_empty());
                }
            }
            // A moved robot and a failure must be seen by the next update.
            pos[5].x += 17.0;
            alive[7] = false;
        }
    }
}
