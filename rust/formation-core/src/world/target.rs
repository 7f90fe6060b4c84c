//! Targets: fixed, linear, linear + sine, or waypoints at constant speed, each with an
//! optional appearance window. Position, velocity and acceleration are analytic.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sine {
    pub amplitude: Vec2,
    pub omega: f64,
    pub phase: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Motion {
    /// `p(τ) = start + velocity τ + amplitude sin(ω τ + phase)`, τ = t − appear_at.
    Linear { start: Vec2, velocity: Vec2, sine: Option<Sine> },
    /// Piecewise-linear path through `points` at constant `speed`; stops at the last one.
    Waypoints { points: Vec<Vec2>, speed: f64, cumulative: Vec<f64> },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    pub motion: Motion,
    pub appear_at: f64,
    pub disappear_at: Option<f64>,
}

/// Position, velocity and acceleration of a target at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TargetState {
    pub pos: Vec2,
    pub vel: Vec2,
    pub acc: Vec2,
    pub present: bool,
}

impl Motion {
    pub fn waypoints(points: Vec<Vec2>, speed: f64) -> Self {
        let mut cumulative = Vec::with_capacity(points.len());
        let mut s = 0.0;
        for (i, p) in points.iter().enumerate() {
            if i > 0 {
                s += (p - points[i - 1]).norm();
            }
            cumulative.push(s);
        }
        Motion::Waypoints { points, speed, cumulative }
    }
}

impl Target {
    pub fn fixed(p: Vec2) -> Self {
        Self { motion: Motion::Linear { start: p, velocity: Vec2::zeros(), sine: None }, appear_at: 0.0, disappear_at: None }
    }

    pub fn is_present(&self, t: f64) -> bool {
        t >= self.appear_at && self.disappear_at.is_none_or(|d| t < d)
    }

    /// Analytic state at time `t` (before it appears, the state at its appearance).
    pub fn state(&self, t: f64) -> TargetState {
        let tau = (t - self.appear_at).max(0.0);
        let (pos, vel, acc) = match &self.motion {
            Motion::Linear { start, velocity, sine } => {
                let mut p = start + velocity * tau;
                let mut v = *velocity;
                let mut a = Vec2::zeros();
                if let Some(s) = sine {
                    let (sn, cs) = (s.omega * tau + s.phase).sin_cos();
                    p += s.amplitude * sn;
                    v += s.amplitude * (s.omega * cs);
                    a -= s.amplitude * (s.omega * s.omega * sn);
                }
                (p, v, a)
            }
            Motion::Waypoints { points, speed, cumulative } => waypoint_state(points, cumulative, *speed, tau),
        };
        TargetState { pos, vel, acc, present: self.is_present(t) }
    }

    pub fn position(&self, t: f64) -> Vec2 {
        self.state(t).pos
    }

    /// The point C of Table 2.1: where the target will be `horizon` seconds from now.
    pub fn predicted(&self, t: f64, horizon: f64) -> Vec2 {
        self.state(t + horizon).pos
    }
}

fn waypoint_state(points: &[Vec2], cumulative: &[f64], speed: f64, tau: f64) -> (Vec2, Vec2, Vec2) {
    let total = *cumulative.last().unwrap_or(&0.0);
    let s = speed * tau;
    if points.len() < 2 || s >= total {
        return (*points.last().unwrap_or(&Vec2::zeros()), Vec2::zeros(), Vec2::zeros());
    }
    // The segment k with cumulative[k] <= s < cumulative[k+1].
    let k = cumulative.partition_point(|&c| c <= s).saturating_sub(1).min(points.len() - 2);
    let seg = points[k + 1] - points[k];
    let len = cumulative[k + 1] - cumulative[k];
    let dir = if len > 0.0 { seg / len } else { Vec2::zeros() };
    (points[k] + dir * (s - cumulative[k]), dir * speed, Vec2::zeros())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    fn sine_target() -> Target {
        Target {
            motion: Motion::Linear {
                start: vec2(640.0, 250.0),
                velocity: vec2(0.9, 0.0),
                sine: Some(Sine { amplitude: vec2(0.0, 160.0), omega: 0.01, phase: 0.0 }),
            },
            appear_at: 0.0,
            disappear_at: None,
        }
    }

    #[test]
    fn velocity_and_acceleration_match_finite_differences() {
        let tg = sine_target();
        let h = 1e-4;
        for k in 0..50 {
            let t = 1.0 + k as f64 * 13.7;
            let s = tg.state(t);
            let fd_v = (tg.position(t + h) - tg.position(t - h)) / (2.0 * h);
            let fd_a = (tg.position(t + h) - 2.0 * tg.position(t) + tg.position(t - h)) / (h * h);
            assert!((s.vel - fd_v).norm() < 1e-6, "velocity at t={t}");
            assert!((s.acc - fd_a).norm() < 1e-3, "acceleration at t={t}");
        }
    }

    #[test]
    fn waypoints_walk_at_speed_and_stop() {
        let tg = Target { motion: Motion::waypoints(vec![vec2(0.0, 0.0), vec2(10.0, 0.0), vec2(10.0, 10.0)], 2.0), appear_at: 0.0, disappear_at: None };
        assert!((tg.position(2.5) - vec2(5.0, 0.0)).norm() < 1e-12);
        assert!((tg.position(7.5) - vec2(10.0, 5.0)).norm() < 1e-12);
        assert!((tg.state(7.5).vel - vec2(0.0, 2.0)).norm() < 1e-12);
        assert!((tg.position(100.0) - vec2(10.0, 10.0)).norm() < 1e-12);
        assert_eq!(tg.state(100.0).vel, Vec2::zeros());
    }

    #[test]
    fn appearance_window() {
        let mut tg = Target::fixed(vec2(1.0, 2.0));
        tg.appear_at = 25.0;
        tg.disappear_at = Some(95.0);
        assert!(!tg.is_present(10.0));
        assert!(tg.is_present(25.0));
        assert!(!tg.is_present(95.0));
    }
}
