//! Leader selection and hand-over, Algorithm 3.2: at t = 0 the robot nearest the
//! target leads; it keeps the role until it is broken or hindered, then the role
//! passes to the nearest-to-target robot that is neither, and the old leader becomes
//! a free robot.
//!
//! "Hindered" ([choice], spec §2.4): an obstacle within r_β of the leader, and — when
//! `stall_progress > 0` — less than `stall_progress` of progress towards its goal over
//! the last `stall_window` seconds.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

/// Algorithm 3.2, first branch: the alive robot nearest `p_t` among `eligible` ones
/// (ties: lowest index).
pub fn nearest_to_target(pos: &[Vec2], p_t: Vec2, eligible: impl Fn(usize) -> bool) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, p) in pos.iter().enumerate() {
        if eligible(i) {
            let d = (p - p_t).norm_squared();
            if best.is_none_or(|(_, b)| d < b) {
                best = Some((i, d));
            }
        }
    }
    best.map(|(i, _)| i)
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StallParams {
    /// m over `window`; 0: an obstacle in range alone hinders.
    pub progress: f64,
    pub window: f64,
}

/// The leader and its stall window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LeaderState {
    pub leader: Option<usize>,
    /// Goal error and time at the start of the current stall window.
    e_ref: f64,
    t_ref: f64,
    /// The leader's progress condition held at the last check.
    stalled: bool,
    /// Hand-overs for hindrance since a leader last had no obstacle in range for a
    /// whole window; each doubles the next leader's window.
    #[serde(default)]
    streak: u32,
    /// Last time the leader had an obstacle in range.
    #[serde(default)]
    t_near: f64,
}

/// [choice] The stall window grows at most this many doublings.
const MAX_STREAK: u32 = 4;

impl Default for LeaderState {
    fn default() -> Self {
        Self { leader: None, e_ref: f64::INFINITY, t_ref: 0.0, stalled: false, streak: 0, t_near: f64::NEG_INFINITY }
    }
}

impl LeaderState {
    /// Time 0: the robot nearest the target among the alive ones.
    pub fn select_initial(&mut self, pos: &[Vec2], alive: &[bool], p_t: Vec2, t: f64) {
        self.leader = nearest_to_target(pos, p_t, |i| alive[i]);
        self.restart(f64::INFINITY, t);
    }

    fn restart(&mut self, e: f64, t: f64) {
        self.e_ref = e;
        self.t_ref = t;
        self.stalled = false;
    }

    /// Advances the stall window of the current leader (goal error `e`, obstacle in
    /// range `near`) and reports whether it is hindered now.
    ///
    /// [choice] Each hand-over for hindrance doubles the next leader's window (up to
    /// `MAX_STREAK` times) until a leader has had no obstacle in range for a whole
    /// window: when the new leader meets the same obstacle (a wall in the whole swarm's
    /// way), handing on after one window only passes the lead round the swarm, and a
    /// longer one lets it get round with the rotational field.
    pub fn hindered(&mut self, e: f64, near: bool, t: f64, p: &StallParams) -> bool {
        if near {
            self.t_near = t;
        } else if t - self.t_near >= p.window {
            self.streak = 0;
        }
        if !near {
            self.restart(e, t);
            return false;
        }
        if p.progress <= 0.0 {
            return true;
        }
        if !self.e_ref.is_finite() {
            self.restart(e, t);
        }
        if t - self.t_ref >= p.window * f64::from(1u32 << self.streak.min(MAX_STREAK)) {
            self.stalled = self.e_ref - e < p.progress;
            self.e_ref = e;
            self.t_ref = t;
        }
        self.stalled
    }

    /// Algorithm 3.2, second branch: if the leader is broken or hindered, hand the
    /// role to the nearest-to-target alive robot that is not hindered (`blocked`).
    /// Returns the old leader when the role changed.
    pub fn hand_over(&mut self, pos: &[Vec2], alive: &[bool], blocked: &[bool], p_t: Vec2, leader_hindered: bool, t: f64) -> Option<usize> {
        let old = self.leader;
        let broken = old.is_none_or(|l| !alive[l]);
        if !broken && !leader_hindered {
            return None;
        }
        let next = nearest_to_target(pos, p_t, |i| alive[i] && !blocked[i] && Some(i) != old);
        match next {
            Some(n) => {
                self.leader = Some(n);
                self.restart(f64::INFINITY, t);
                if leader_hindered && !broken {
                    self.streak = (self.streak + 1).min(MAX_STREAK);
                }
                old
            }
            None if broken => {
                // Everyone is hindered: the nearest alive robot leads all the same.
                self.leader = nearest_to_target(pos, p_t, |i| alive[i]);
                self.restart(f64::INFINITY, t);
                if self.leader != old { old } else { None }
            }
            None => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn initial_leader_is_nearest_and_broken_leader_hands_over() {
        let pos = [vec2(0.0, 0.0), vec2(90.0, 0.0), vec2(50.0, 0.0)];
        let mut s = LeaderState::default();
        s.select_initial(&pos, &[true; 3], vec2(100.0, 0.0), 0.0);
        assert_eq!(s.leader, Some(1));
        let old = s.hand_over(&pos, &[true, false, true], &[false; 3], vec2(100.0, 0.0), false, 1.0);
        assert_eq!((old, s.leader), (Some(1), Some(2)));
    }

    #[test]
    fn hindered_leader_hands_over_to_unhindered_robot() {
        let pos = [vec2(0.0, 0.0), vec2(90.0, 0.0), vec2(50.0, 0.0)];
        let mut s = LeaderState { leader: Some(1), ..Default::default() };
        let p = StallParams { progress: 0.0, window: 10.0 };
        assert!(s.hindered(10.0, true, 1.0, &p));
        let old = s.hand_over(&pos, &[true; 3], &[false, true, true], vec2(100.0, 0.0), true, 1.0);
        assert_eq!((old, s.leader), (Some(1), Some(0)), "robot 2 is hindered too");
    }

    /// The time (s, steps of 0.1 s from `t0`) until a leader at a wall making no
    /// progress is hindered.
    fn time_to_hindrance(s: &mut LeaderState, t0: f64, p: &StallParams) -> f64 {
        let mut t = t0;
        while !s.hindered(100.0, true, t, p) {
            t += 0.1;
        }
        t - t0
    }

    #[test]
    fn each_hand_over_at_the_same_wall_doubles_the_next_window_until_clear() {
        let pos = [vec2(0.0, 0.0), vec2(10.0, 0.0), vec2(20.0, 0.0)];
        let p = StallParams { progress: 5.0, window: 10.0 };
        let mut s = LeaderState { leader: Some(0), ..Default::default() };
        let mut t = 0.0;
        let mut windows = Vec::new();
        for k in 0..6 {
            let w = time_to_hindrance(&mut s, t, &p);
            windows.push(w.round());
            t += w;
            let next = (k + 1) % 3;
            s.hand_over(&pos, &[true; 3], &[false; 3], pos[next], true, t);
        }
        assert_eq!(windows, [10.0, 20.0, 40.0, 80.0, 160.0, 160.0], "doubling, capped at 2^4");
        // A full window with no obstacle in range resets it.
        for k in 0..=100 {
            s.hindered(100.0, false, t + k as f64 * 0.1, &p);
        }
        t += 10.0;
        assert_eq!(time_to_hindrance(&mut s, t, &p).round(), 10.0);
    }

    #[test]
    fn stall_condition_needs_a_full_window_without_progress() {
        let mut s = LeaderState { leader: Some(0), ..Default::default() };
        let p = StallParams { progress: 5.0, window: 10.0 };
        assert!(!s.hindered(100.0, true, 0.0, &p));
        assert!(!s.hindered(90.0, true, 10.0, &p), "10 m of progress");
        assert!(!s.hindered(88.0, true, 15.0, &p));
        assert!(s.hindered(87.0, true, 20.0, &p), "3 m in 10 s");
        assert!(!s.hindered(87.0, false, 21.0, &p), "no obstacle in range");
    }
}
