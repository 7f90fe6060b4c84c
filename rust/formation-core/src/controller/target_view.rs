//! What the analytic controllers see of a target: the sensed position and velocity, the
//! true acceleration (no sensor measures it; it is the feed-forward `a_t` of (2.11),
//! (3.44)) and the point C of Table 2.1, shifted by the same sensing error.

use crate::math::Vec2;
use crate::world::World;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetView {
    pub index: usize,
    pub pos: Vec2,
    pub vel: Vec2,
    pub acc: Vec2,
    /// Where the target will be `horizon` seconds from now (Table 2.1, point C).
    pub future: Vec2,
}

impl TargetView {
    /// The first present target as sensed now, if any.
    pub fn first(world: &World, horizon: f64) -> Option<Self> {
        let k = world.first_present_target()?;
        let truth = world.targets[k];
        let pos = world.est_target_pos[k];
        // With no horizon the prediction is the current true state (computed by the same call).
        let ahead = if horizon == 0.0 { truth.pos } else { world.spec.targets[k].predicted(world.t, horizon) };
        let future = ahead - truth.pos + pos;
        Some(Self { index: k, pos, vel: world.est_target_vel[k], acc: truth.acc, future })
    }
}
