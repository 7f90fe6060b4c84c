//! Sensing noise (3.4.1 B, 3.4.4 C): zero-mean Gaussian errors on positions and
//! velocities, drawn per robot and per target each step from a seeded portable RNG.
//! The controller sees only these estimates; metrics use the truth.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::math::Vec2;

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NoiseParams {
    pub position_std: f64,
    pub velocity_std: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sensor {
    pub params: NoiseParams,
    rng: ChaCha8Rng,
}

impl Sensor {
    pub fn new(params: NoiseParams, seed: u64) -> Self {
        Self { params, rng: ChaCha8Rng::seed_from_u64(seed) }
    }

    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    pub fn is_noisy(&self) -> bool {
        self.params.position_std > 0.0 || self.params.velocity_std > 0.0
    }

    /// Writes `est = truth + noise` for positions and velocities of equal-length slices.
    pub fn sense(&mut self, pos: &[Vec2], vel: &[Vec2], est_pos: &mut [Vec2], est_vel: &mut [Vec2]) {
        let NoiseParams { position_std: sp, velocity_std: sv } = self.params;
        if sp <= 0.0 && sv <= 0.0 {
            // No draws (as `gaussian2` decides): the same sums (`+ 0` turns -0 into +0) without a call per robot.
            for (e, p) in est_pos.iter_mut().zip(pos) {
                *e = p + Vec2::zeros();
            }
            for (e, v) in est_vel.iter_mut().zip(vel) {
                *e = v + Vec2::zeros();
            }
            return;
        }
        for i in 0..pos.len() {
            est_pos[i] = pos[i] + self.gaussian2(sp);
            est_vel[i] = vel[i] + self.gaussian2(sv);
        }
    }

    fn gaussian2(&mut self, std: f64) -> Vec2 {
        if std <= 0.0 {
            return Vec2::zeros();
        }
        let x: f64 = StandardNormal.sample(&mut self.rng);
        let y: f64 = StandardNormal.sample(&mut self.rng);
        Vec2::new(x * std, y * std)
    }
}

/// Derives independent stream seeds from one episode seed (SplitMix64 finaliser), so
/// the random start and the sensing noise never share a stream.
pub fn sub_seed(seed: u64, stream: u64) -> u64 {
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_statistics() {
        let mut s = Sensor::new(NoiseParams { position_std: 1.0, velocity_std: 0.5 }, 7);
        let n = 20_000;
        let truth = vec![Vec2::zeros(); n];
        let mut ep = vec![Vec2::zeros(); n];
        let mut ev = vec![Vec2::zeros(); n];
        s.sense(&truth, &truth, &mut ep, &mut ev);
        let var_p = ep.iter().map(|e| e.x * e.x).sum::<f64>() / n as f64;
        let var_v = ev.iter().map(|e| e.y * e.y).sum::<f64>() / n as f64;
        assert!((var_p - 1.0).abs() < 0.05, "{var_p}");
        assert!((var_v - 0.25).abs() < 0.02, "{var_v}");
    }

    #[test]
    fn sub_seeds_differ() {
        assert_ne!(sub_seed(0, 1), sub_seed(0, 2));
        assert_ne!(sub_seed(1, 1), sub_seed(0, 1));
    }
}
