//! Swarm bookkeeping shared by the link-based controllers of chapters 4 and 5: neighbour
//! sets N_i^α (4.2), (5.2) from the spatial grid in CSR form, centroids, and the
//! neighbour-spacing formation error. Buffers are sized once and reused every step.

use serde::{Deserialize, Serialize};

use super::Diagnostics;
use super::gains::RobotGains;
use crate::math::Vec2;
use crate::world::grid::Grid;

/// Neighbour sets `{ j ≠ i alive : |p_i − p_j| ≤ r }` of every alive robot, ascending.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Neighbourhood {
    grid: Grid,
    scratch: Vec<u32>,
    start: Vec<u32>,
    items: Vec<u32>,
    /// The inputs of the sets held now, bit for bit (`control` after `update` asks for
    /// the same sets again; they are then reused).
    #[serde(skip)]
    key: Option<(u64, Vec<u64>, Vec<bool>)>,
}

impl Neighbourhood {
    pub fn with_capacity(n: usize) -> Self {
        Self { grid: Grid::default(), scratch: Vec::with_capacity(n), start: Vec::with_capacity(n + 1), items: Vec::with_capacity(n * 8), key: None }
    }

    /// Recomputes the sets for radius `r` (linear in N through the grid); a call with
    /// the same positions, alive flags and radius (bit for bit) as the last keeps them.
    pub fn build(&mut self, pos: &[Vec2], alive: &[bool], r: f64) {
        let bits: &[u64] = bytemuck::cast_slice(pos);
        if let Some((kr, kp, ka)) = &self.key
            && *kr == r.to_bits()
            && kp.as_slice() == bits
            && ka.as_slice() == alive
        {
            return;
        }
        let (mut kp, mut ka) = self.key.take().map_or_else(|| (Vec::new(), Vec::new()), |(_, p, a)| (p, a));
        kp.clear();
        kp.extend_from_slice(bits);
        ka.clear();
        ka.extend_from_slice(alive);
        self.key = Some((r.to_bits(), kp, ka));
        self.grid.rebuild(pos, alive, r);
        self.start.clear();
        self.items.clear();
        self.start.push(0);
        for i in 0..pos.len() {
            if alive[i] {
                self.grid.within(pos, alive, i, r, &mut self.scratch);
                self.items.extend_from_slice(&self.scratch);
            }
            self.start.push(self.items.len() as u32);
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
