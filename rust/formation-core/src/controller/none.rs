//! The `none` controller: zero acceleration. Used for bare-world runs and as the base of
//! external control; tracks the centroid of the alive robots against the first target.

use serde::{Deserialize, Serialize};

use super::gains::RobotGains;
use super::{Diagnostics, Law, Role};
use crate::error::Result;
use crate::gains;
use crate::math::Vec2;
use crate::scenario::ScenarioConfig;
use crate::world::World;

gains! {
    /// The zero controller has no gains.
    pub struct NoGains {}
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ZeroLaw {
    reach_tolerance: f64,
}

impl Law for ZeroLaw {
    type Gains = NoGains;

    fn new(cfg: &ScenarioConfig, _world: &World) -> Result<Self> {
        Ok(Self { reach_tolerance: cfg.options.reach_tolerance })
    }

    fn reset(&mut self, world: &World, g: RobotGains<'_, NoGains>, diag: &mut Diagnostics) {
        self.update(world, g, diag);
    }

    fn control(&mut self, _world: &World, _g: RobotGains<'_, NoGains>, _diag: &mut Diagnostics, u: &mut [Vec2]) {
        u.fill(Vec2::zeros());
    }

    fn update(&mut self, world: &World, _g: RobotGains<'_, NoGains>, diag: &mut Diagnostics) {
        let c = centroid(world);
        diag.tracking_point = c;
        for (r, a) in diag.role.iter_mut().zip(&world.alive) {
            *r = if *a { Role::Free } else { Role::Broken };
        }
        match world.first_present_target() {
            Some(k) => {
                diag.tracking_error = (c - world.targets[k].pos).norm();
                diag.reached = diag.tracking_error < self.reach_tolerance;
            }
            None => {
                diag.tracking_error = f64::NAN;
                diag.reached = false;
            }
        }
    }
}

/// Centroid of the alive robots (true positions).
pub fn centroid(world: &World) -> Vec2 {
    let mut s = Vec2::zeros();
    let mut n = 0usize;
    for (p, a) in world.pos.iter().zip(&world.alive) {
        if *a {
            s += p;
            n += 1;
        }
    }
    if n > 0 { s / n as f64 } else { s }
}
