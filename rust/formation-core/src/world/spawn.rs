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
                for i in 0..*count {
                    let mut placed = false;
                    for _ in 0..MAX_TRIES_PER_ROBOT {
                        let p = Vec2::new(rng.random_range(min.x..=max.x), rng.random_range(min.y..=max.y));
                        let clear_of_robots = out[..i].iter().all(|q| (p - q).norm() >= *min_separation);
                        let clear_of_obstacles = obstacles.iter().all(|o| o.clearance(p, 0.0) >= *min_separation * 0.5);
                        if clear_of_robots && clear_of_obstacles {
                            out[i] = p;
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
