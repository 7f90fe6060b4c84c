//! Leader selection and hand-over, Algorithm 3.2: at t = 0 the robot nearest the
//! target leads; it keeps the role until it is broken or hindered, then the role
//! passes to the nearest-to-target robot that is neither, and the old leader becomes
//! a free robot.
//!
//! "Hindered": an obstacle within r_β of the leader, as the algorithm prints, and — with
//! `rules.hand_over_on_stall` (`stall_progress > 0`) — less than `stall_progress` of
//! progress towards its goal over the last `stall_window` seconds.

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
    /// Goal error, target position and time at the start of the current stall window.
    e_ref: f64,
    #[serde(default)]
    q_ref: Vec2,
    t_ref: f64,
    /// The leader's progress condition held at the last check.
    stalled: bool,
    /// Hand-overs for hindrance since a leader last got past where the lead was last
    /// handed on; each doubles the next leader's window.
    #[serde(default)]
    streak: u32,
    /// Last time the leader had an obstacle in range.
    #[serde(default)]
    t_near: f64,
    /// Where the target was, and the deposed leader's goal error, at the last hand-over
    /// for hindrance.
    #[serde(default)]
    held: Option<(Vec2, f64)>,
}

/// `rules.hand_over_on_stall`: the stall window grows at most this many doublings.
const MAX_STREAK: u32 = 4;

impl Default for LeaderState {
    fn default() -> Self {
        Self { leader: None, e_ref: f64::INFINITY, q_ref: Vec2::zeros(), t_ref: 0.0, stalled: false, streak: 0, t_near: f64::NEG_INFINITY, held: None }
    }
}

impl LeaderState {
    /// Time 0: the robot nearest the target among the alive ones.
    pub fn select_initial(&mut self, pos: &[Vec2], alive: &[bool], p_t: Vec2, t: f64) {
        self.leader = nearest_to_target(pos, p_t, |i| alive[i]);
        self.restart(f64::INFINITY, p_t, t);
    }

    fn restart(&mut self, e: f64, q: Vec2, t: f64) {
        self.e_ref = e;
        self.q_ref = q;
        self.t_ref = t;
        self.stalled = false;
    }

    /// Where the target was at the last hand-over for hindrance (None: none since the
    /// streak was last reset).
    pub fn held_target(&self) -> Option<Vec2> {
        self.held.map(|(q, _)| q)
    }

    /// Advances the stall window of the current leader and reports whether it is
    /// hindered now. `error(q)` is the leader's goal error were the target at `q`; `p_t`
    /// is where the target is; `near`: an obstacle is in r_β.
    ///
    /// `rules.hand_over_on_stall`: progress over a window is measured towards where the target was when
    /// the window began (the goal held still, as in the escape's leave rule): a target
    /// moving away as fast as a leader gets round an obstacle is not the leader's stall.
    /// A leader within `progress` of its goal is tracking it, never hindered.
    ///
    /// `rules.hand_over_on_stall`: each hand-over for hindrance doubles the next leader's window (up to
    /// `MAX_STREAK` times) until a leader is `progress` closer to the target held at the
    /// last hand-over than the deposed leader was, or has had no obstacle in range for
    /// the longest window: when the new leader meets the same obstacle (a wall in the
    /// whole swarm's way), handing on after one window only passes the lead round the
    /// swarm, and a longer one lets it get round with the rotational field (its trap
    /// escape starts after `trap_window`).
    pub fn hindered(&mut self, error: impl Fn(Vec2) -> f64, p_t: Vec2, near: bool, t: f64, p: &StallParams) -> bool {
        let e = error(p_t);
        let past = self.held.is_some_and(|(q, e0)| error(q) < e0 - p.progress);
        if near {
            self.t_near = t;
        }
        if past || t - self.t_near >= p.window * f64::from(1u32 << MAX_STREAK) {
            self.streak = 0;
            self.held = None;
        }
        if !near {
            self.restart(e, p_t, t);
            return false;
        }
        if p.progress <= 0.0 {
            return true;
        }
        if !self.e_ref.is_finite() {
            self.restart(e, p_t, t);
        }
        if t - self.t_ref >= p.window * f64::from(1u32 << self.streak.min(MAX_STREAK)) {
            self.stalled = self.e_ref - error(self.q_ref) < p.progress && e > p.progress;
            (self.e_ref, self.q_ref, self.t_ref) = (e, p_t, t);
        }
        self.stalled
    }

    /// Algorithm 3.2, second branch: if the leader is broken or hindered, hand the
    /// role to the nearest-to-target alive robot that is not hindered (`blocked`).
    /// `e` is the leader's goal error. Returns the old leader when the role changed.
    #[allow(clippy::too_many_arguments)]
    pub fn hand_over(&mut self, pos: &[Vec2], alive: &[bool], blocked: &[bool], p_t: Vec2, leader_hindered: bool, e: f64, t: f64) -> Option<usize> {
        let old = self.leader;
        let broken = old.is_none_or(|l| !alive[l]);
        if !broken && !leader_hindered {
            return None;
        }
        let next = nearest_to_target(pos, p_t, |i| alive[i] && !blocked[i] && Some(i) != old);
        match next {
            Some(n) => {
                self.leader = Some(n);
                self.restart(f64::INFINITY, p_t, t);
                if leader_hindered && !broken {
                    self.streak = (self.streak + 1).min(MAX_STREAK);
                    self.held = Some((p_t, e));
                }
                old
            }
            None if broken => {
                // Everyone is hindered: the nearest alive robot leads all the same.
                self.leader = nearest_to_target(pos, p_t, |i| alive[i]);
                self.restart(f64::INFINITY, p_t, t);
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
        let old = s.hand_over(&pos, &[true, false, true], &[false; 3], vec2(100.0, 0.0), false, 10.0, 1.0);
        assert_eq!((old, s.leader), (Some(1), Some(2)));
    }

    #[test]
    fn hindered_leader_hands_over_to_unhindered_robot() {
        let pos = [vec2(0.0, 0.0), vec2(90.0, 0.0), vec2(50.0, 0.0)];
        let mut s = LeaderState { leader: Some(1), ..Default::default() };
        let p = StallParams { progress: 0.0, window: 10.0 };
        assert!(s.hindered(|_| 10.0, vec2(100.0, 0.0), true, 1.0, &p));
        let old = s.hand_over(&pos, &[true; 3], &[false, true, true], vec2(100.0, 0.0), true, 10.0, 1.0);
        assert_eq!((old, s.leader), (Some(1), Some(0)), "robot 2 is hindered too");
    }

    /// The time (s, steps of 0.1 s from `t0`) until a leader at a wall, its goal error
    /// `e` (also against the held target), making no progress is hindered.
    fn time_to_hindrance(s: &mut LeaderState, t0: f64, e: f64, p: &StallParams) -> f64 {
        let mut t = t0;
        while !s.hindered(|_| e, Vec2::zeros(), true, t, p) {
            t += 0.1;
        }
        t - t0
    }

    /// Six hand-overs at the same wall, each leader 100 m from the target (placed at the
    /// next leader, so that it is the nearest).
    fn streak_of_six(s: &mut LeaderState, p: &StallParams) -> (f64, Vec<f64>) {
        let pos = [vec2(0.0, 0.0), vec2(10.0, 0.0), vec2(20.0, 0.0)];
        let mut t = 0.0;
        let mut windows = Vec::new();
        for k in 0..6 {
            let w = time_to_hindrance(s, t, 100.0, p);
            windows.push(w.round());
            t += w;
            let next = (k + 1) % 3;
            s.hand_over(&pos, &[true; 3], &[false; 3], pos[next], true, 100.0, t);
            assert_eq!(s.leader, Some(next));
        }
        (t, windows)
    }

    #[test]
    fn each_hand_over_at_the_same_wall_doubles_the_next_window_until_past_it() {
        let p = StallParams { progress: 5.0, window: 10.0 };
        let mut s = LeaderState { leader: Some(0), ..Default::default() };
        let (t, windows) = streak_of_six(&mut s, &p);
        assert_eq!(windows, [10.0, 20.0, 40.0, 80.0, 160.0, 160.0], "doubling, capped at 2^4");
        assert_eq!(s.held_target(), Some(vec2(0.0, 0.0)), "the target at the last hand-over");
        // 3 m closer to the held target than the deposed leader was is not past it ...
        s.hindered(|_| 97.0, Vec2::zeros(), false, t + 1.0, &p);
        assert_eq!(time_to_hindrance(&mut s, t + 1.0, 97.0, &p).round(), 160.0);
        // ... 6 m is: the next leader gets one window again.
        s.hindered(|_| 94.0, Vec2::zeros(), false, t + 200.0, &p);
        assert_eq!(s.held_target(), None);
        assert_eq!(time_to_hindrance(&mut s, t + 200.0, 94.0, &p).round(), 10.0);
    }

    #[test]
    fn a_long_stretch_clear_of_obstacles_also_ends_the_streak() {
        let p = StallParams { progress: 5.0, window: 10.0 };
        let mut s = LeaderState { leader: Some(0), ..Default::default() };
        let (t, _) = streak_of_six(&mut s, &p);
        // Clear of obstacles, no progress, for less than the longest window: kept.
        for k in 0..1500 {
            s.hindered(|_| 100.0, Vec2::zeros(), false, t + k as f64 * 0.1, &p);
        }
        assert!(s.held_target().is_some());
        for k in 1500..=1600 {
            s.hindered(|_| 100.0, Vec2::zeros(), false, t + k as f64 * 0.1, &p);
        }
        assert_eq!(s.held_target(), None, "160 s clear");
        assert_eq!(time_to_hindrance(&mut s, t + 160.0, 100.0, &p).round(), 10.0);
    }

    #[test]
    fn stall_condition_needs_a_full_window_without_progress_towards_the_held_target() {
        let p = StallParams { progress: 5.0, window: 10.0 };
        // The leader at (x, 0); its goal error is its distance to the target.
        let at = |x: f64| move |q: Vec2| (q - vec2(x, 0.0)).norm();
        let q = vec2(100.0, 0.0);
        let mut s = LeaderState { leader: Some(0), ..Default::default() };
        assert!(!s.hindered(at(0.0), q, true, 0.0, &p));
        assert!(!s.hindered(at(10.0), q, true, 10.0, &p), "10 m of progress");
        assert!(!s.hindered(at(12.0), q, true, 15.0, &p));
        assert!(s.hindered(at(13.0), q, true, 20.0, &p), "3 m in 10 s");
        assert!(!s.hindered(at(13.0), q, false, 21.0, &p), "no obstacle in range");
        // The target recedes 4 m per window, the leader comes 6 m closer to where it was:
        // 2 m against the moving target, and not stalled.
        let mut s = LeaderState { leader: Some(0), ..Default::default() };
        assert!(!s.hindered(at(0.0), vec2(100.0, 0.0), true, 0.0, &p));
        assert!(!s.hindered(at(6.0), vec2(104.0, 0.0), true, 10.0, &p));
        assert!(!s.hindered(at(12.0), vec2(108.0, 0.0), true, 20.0, &p));
        // Within `progress` of its goal, a leader with an obstacle in range is tracking.
        let mut s = LeaderState { leader: Some(0), ..Default::default() };
        for k in 0..=300 {
            assert!(!s.hindered(at(97.0), q, true, k as f64 * 0.1, &p), "t = {}", k as f64 * 0.1);
        }
    }
}
