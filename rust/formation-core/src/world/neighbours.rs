//! Robots' neighbours within their own radius, each list computed at most once per
//! state, on first request. The formation controllers need them when they update (after
//! a step) and again when they act (before the next step), at the same sensed
//! positions: the second `update` finds the same positions, alive flags and radii
//! (compared bit for bit) and keeps the lists.

use serde::{Deserialize, Serialize};

use super::grid::Grid;
use super::lists::ParLists;
use crate::math::{Vec2, flat};

const NOT_YET: (u32, u32) = (u32::MAX, 0);

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Neighbours {
    grid: Grid,
    /// `items[a..b]` with `(a, b) = span[i]`: robot i's neighbours, ascending
    /// (`NOT_YET` until first requested).
    span: Vec<(u32, u32)>,
    items: Vec<u32>,
    scratch: Vec<u32>,
    /// The state the lists belong to.
    key_pos: Vec<Vec2>,
    key_alive: Vec<bool>,
    key_radius: Vec<f64>,
    #[serde(skip)]
    par: ParLists,
}

impl Neighbours {
    /// Makes `of(i)` the alive robots `j != i` with `|pos_i - pos_j| <= radius(i)`
    /// (ascending) at this state; lists already computed at the same state are kept.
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
        self.span.clear();
        self.span.resize(n, NOT_YET);
        self.items.clear();
        if ParLists::worth(n) {
            // A large world: every list now, on every core (the same lists `of` builds).
            let Self { grid, span, items, key_pos, key_alive, key_radius, par, .. } = self;
            let list = |i: usize, scratch: &mut Vec<u32>, out: &mut Vec<u32>| {
                if key_alive[i] {
                    grid.within(key_pos, key_alive, i, key_radius[i], scratch);
                    out.extend_from_slice(scratch);
                }
            };
            par.build(n, list, |i, l| {
                let a = items.len() as u32;
                items.extend_from_slice(l);
                span[i] = (a, items.len() as u32);
            });
        }
    }

    /// Robot i's neighbours at the state of the last `update`, ascending (empty for a
    /// broken robot).
    #[inline]
    pub fn of(&mut self, i: usize) -> &[u32] {
        if self.span[i] == NOT_YET {
            let a = self.items.len() as u32;
            if self.key_alive[i] && self.grid.is_brute() {
                // A small swarm: scanned in ascending order straight into the lists.
                let (pos, alive, items) = (&self.key_pos, &self.key_alive, &mut self.items);
                self.grid.visit(pos, alive, i, self.key_radius[i], |j, _| items.push(j as u32));
            } else if self.key_alive[i] {
                self.grid.within(&self.key_pos, &self.key_alive, i, self.key_radius[i], &mut self.scratch);
                self.items.extend_from_slice(&self.scratch);
            }
            self.span[i] = (a, self.items.len() as u32);
        }
        let (a, b) = self.span[i];
        &self.items[a as usize..b as usize]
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

    /// Small swarms build lists on request, large ones all at once on two threads: the
    /// same lists either way.
    #[test]
    fn lists_equal_grid_queries_and_follow_changes() {
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for (n, side) in [(400, 300.0), (2500, 900.0)] {
            two.install(|| lists_follow(n, side));
        }
    }

    fn lists_follow(n: usize, side: f64) {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut pos: Vec<Vec2> = (0..n).map(|_| Vec2::new(rng.random_range(0.0..side), rng.random_range(0.0..side))).collect();
        let mut alive: Vec<bool> = (0..n).map(|i: usize| !i.is_multiple_of(13)).collect();
        let radius = |i: usize| if i.is_multiple_of(2) { 20.0 } else { 35.0 };
        let mut nb = Neighbours::default();
        let mut brute = Grid::default();
        let mut want = Vec::new();
        for round in 0..3 {
            nb.update(&pos, &alive, radius);
            brute.rebuild(&pos, &alive, f64::NAN);
            // Requested out of order, some twice (the second update keeps them).
            let _ = nb.of(n - 1).len();
            nb.update(&pos, &alive, radius);
            for i in (0..n).rev().chain(0..n) {
                if alive[i] {
                    brute.within(&pos, &alive, i, radius(i), &mut want);
                    assert_eq!(nb.of(i), &want[..], "round {round} robot {i} of {n}");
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
