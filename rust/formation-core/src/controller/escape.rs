//! Trap detection and escape, `rules.escape_traps` (engineered: the dissertation has
//! no escape mode): a robot is trapped when it is inside r_β of an obstacle, away from
//! its goal, and either slow (`trap_speed`) or has not come `trap_progress` closer to
//! its goal over `trap_window` seconds (a robot circling in a U at full speed is as
//! stuck as one at rest). It then escapes (boundary following, see `avoid_obstacles.rs`) until it is
//! `trap_progress` closer to its goal, or to where its goal was then, than where it was
//! trapped — the leave rule of the Bug2 family — or has had no obstacle in range for
//! `trap_window` seconds, or has not moved `trap_progress` in that long. State per
//! robot, advanced only in `Law::update`.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;
use crate::scenario::OptionsConfig;

/// The single-robot law's trap detection counts obstacles out to this multiple
/// of r_β: the rotational field starts at r_β with a finite magnitude, so a robot pulled
/// straight at an opening 2 r_β wide (both wall ends at r_β) is turned back out of range
/// each time it enters and chatters there, never inside r_β for a whole window. (The
/// formation laws keep r_β: a follower near an obstacle whose node recedes makes no
/// progress without being trapped, and the wider range set such followers escaping.)
pub const TRAP_RANGE: f64 = 1.1;

/// The thresholds of trap detection (`[options]`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrapParams {
    /// `rules.escape_traps`: false never starts an escape.
    pub escape: bool,
    pub speed: f64,
    pub progress: f64,
    pub window: f64,
    /// A robot within this goal error is at its goal, never trapped, m.
    pub goal_tolerance: f64,
    /// An escape that goes nowhere for a window ends (`rules.end_stalled_escapes`).
    pub stall: bool,
}

impl TrapParams {
    pub fn from_options(o: &OptionsConfig) -> Self {
        let r = o.rules();
        Self {
            escape: r.escape_traps,
            speed: o.trap_speed,
            progress: o.trap_progress,
            window: o.trap_window,
            goal_tolerance: o.reach_tolerance,
            stall: r.end_stalled_escapes,
        }
    }
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct EscapeTracker {
    escaping: Vec<bool>,
    /// Goal error and time at the start of the current progress window.
    e_ref: Vec<f64>,
    t_ref: Vec<f64>,
    /// Goal error when the robot was found trapped.
    e_onset: Vec<f64>,
    /// Last time an obstacle was within r_β.
    t_near: Vec<f64>,
    /// Rotational direction c^or latched when the robot was found trapped (NaN: none),
    /// so that a boundary-following robot never turns back half-way.
    dir: Vec<f64>,
    /// The goal's position when the robot was found trapped (see `observe_goal`).
    #[serde(default)]
    goal0: Vec<Vec2>,
    /// Where the robot was when it was found trapped (see `observe_goal_from`).
    #[serde(default)]
    p0: Vec<Vec2>,
    /// While escaping: where the robot was at `t_ref`, the start of the current window.
    #[serde(default)]
    q_ref: Vec<Vec2>,
}

impl EscapeTracker {
    pub(crate) fn prefetch(&self) {
        crate::prefetch::slices!(self.escaping, self.e_ref, self.t_ref, self.e_onset, self.t_near, self.dir, self.goal0, self.p0, self.q_ref);
    }

    pub fn new(n: usize) -> Self {
        Self {
            escaping: vec![false; n],
            e_ref: vec![f64::INFINITY; n],
            t_ref: vec![0.0; n],
            e_onset: vec![f64::INFINITY; n],
            t_near: vec![f64::NEG_INFINITY; n],
            dir: vec![f64::NAN; n],
            goal0: vec![Vec2::zeros(); n],
            p0: vec![Vec2::zeros(); n],
            q_ref: vec![Vec2::zeros(); n],
        }
    }

    pub fn reset(&mut self) {
        self.escaping.fill(false);
        self.e_ref.fill(f64::INFINITY);
        self.t_ref.fill(0.0);
        self.e_onset.fill(f64::INFINITY);
        self.t_near.fill(f64::NEG_INFINITY);
        self.dir.fill(f64::NAN);
        self.goal0.fill(Vec2::zeros());
        self.p0.fill(Vec2::zeros());
        self.q_ref.fill(Vec2::zeros());
    }

    #[inline]
    pub fn escaping(&self, i: usize) -> bool {
        self.escaping[i]
    }

    /// The direction latched at the onset of robot i's escape, if it is escaping and
    /// one was given to [`EscapeTracker::observe_toward`].
    #[inline]
    pub fn direction(&self, i: usize) -> Option<f64> {
        (self.escaping[i] && self.dir[i].is_finite()).then_some(self.dir[i])
    }

    pub fn escaping_all(&self) -> &[bool] {
        &self.escaping
    }

    /// Stops robot i's escape (e.g. when its goal changes with a new role).
    pub fn clear(&mut self, i: usize, t: f64) {
        self.escaping[i] = false;
        self.e_ref[i] = f64::INFINITY;
        self.t_ref[i] = t;
    }

    /// Advances robot i, at `at` at time `t`, with goal error `e`, speed `speed` and
    /// whether an obstacle is within r_β.
    #[allow(clippy::too_many_arguments)]
    pub fn observe(&mut self, i: usize, t: f64, at: Vec2, e: f64, speed: f64, near: bool, p: &TrapParams) {
        self.observe_toward(i, t, at, e, speed, near, p, f64::NAN);
    }

    /// [`EscapeTracker::observe`] that latches the rotational direction `c` (the one the
    /// robot would take now) if the robot is found trapped at this step.
    #[allow(clippy::too_many_arguments)]
    pub fn observe_toward(&mut self, i: usize, t: f64, at: Vec2, e: f64, speed: f64, near: bool, p: &TrapParams, c: f64) {
        self.fit();
        self.advance(i, t, at, e, e, self.e_onset[i], speed, near, p, c);
    }

    /// [`EscapeTracker::observe_toward`] for a goal at `goal` now, with goal error
    /// `err(q)` for a goal at q. [choice] An escape also ends once the robot is
    /// `trap_progress` closer to where its goal was when it was trapped (the Bug2 hit
    /// point rule with the goal held still): a goal that moves away as fast as the
    /// robot follows the obstacle's boundary would otherwise keep it circling for good.
    #[allow(clippy::too_many_arguments)]
    pub fn observe_goal(&mut self, i: usize, t: f64, at: Vec2, goal: Vec2, err: impl Fn(Vec2) -> f64, speed: f64, near: bool, p: &TrapParams, c: f64) {
        self.observe_goal_in(i, t, at, false, goal, err, speed, near, p, c);
    }

    /// [`EscapeTracker::observe_goal`] for a robot at `at` whose goal error `err` is a
    /// function of robot − goal. [choice] Its escape ends on the goal now only once the
    /// robot is `trap_progress` closer to it than the point where it was trapped is (the
    /// Bug2 hit-point rule with a moving goal): a target coming towards a robot waiting
    /// by a wall's end closed the distance by itself, ended each escape after a few
    /// metres, and Table 2.1, evaluated afresh, turned the robot back (the single-robot
    /// law; `docs/controller.md`, `escape_traps`).
    #[allow(clippy::too_many_arguments)]
    pub fn observe_goal_from(&mut self, i: usize, t: f64, at: Vec2, goal: Vec2, err: impl Fn(Vec2) -> f64, speed: f64, near: bool, p: &TrapParams, c: f64) {
        self.observe_goal_in(i, t, at, true, goal, err, speed, near, p, c);
    }

    /// Snapshots of an older release lack the newer per-robot fields (`q_ref` is the
    /// newest, so one comparison on every call).
    #[inline]
    fn fit(&mut self) {
        let n = self.escaping.len();
        if self.q_ref.len() != n {
            for v in [&mut self.goal0, &mut self.p0, &mut self.q_ref] {
                v.resize(n, Vec2::zeros());
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn observe_goal_in(
        &mut self,
        i: usize,
        t: f64,
        at: Vec2,
        lead: bool,
        goal: Vec2,
        err: impl Fn(Vec2) -> f64,
        speed: f64,
        near: bool,
        p: &TrapParams,
        c: f64,
    ) {
        self.fit();
        let e = err(goal);
        let e_held = if self.escaping[i] { err(self.goal0[i]) } else { e };
        // The trap point's error for the goal now: err(goal + at − p0) = err of p0 − goal.
        let e_lead = if lead && self.escaping[i] { err(goal + (at - self.p0[i])) } else { self.e_onset[i] };
        if self.advance(i, t, at, e, e_held, e_lead, speed, near, p, c) {
            self.goal0[i] = goal;
            self.p0[i] = at;
        }
    }

    /// One step of trap detection; true when robot i is found trapped at this step. An
    /// escape ends once the goal error `e` is `trap_progress` below `e_lead` (the error
    /// at the onset, or the trap point's for the goal now), or the held goal's `e_held`
    /// that much below the onset's.
    #[allow(clippy::too_many_arguments)]
    fn advance(&mut self, i: usize, t: f64, at: Vec2, e: f64, e_held: f64, e_lead: f64, speed: f64, near: bool, p: &TrapParams, c: f64) -> bool {
        if near {
            self.t_near[i] = t;
        }
        if self.escaping[i] {
            // `rules.end_stalled_escapes`: an escape that has not taken the robot `trap_progress` from where it
            // was a window ago ends too (it starts afresh, with the sense Table 2.1 gives
            // then, if the robot is still trapped): held between two obstacles' turns at the
            // edge of r_β, a follower kept its latched sense, and its place, for good.
            let stalled = p.stall && t - self.t_ref[i] >= p.window && (at - self.q_ref[i]).norm() < p.progress;
            if e < e_lead - p.progress || e_held < self.e_onset[i] - p.progress || t - self.t_near[i] > p.window || stalled {
                self.clear(i, t);
            } else if t - self.t_ref[i] >= p.window {
                self.q_ref[i] = at;
                self.t_ref[i] = t;
            }
            return false;
        }
        if !p.escape || !near || !(e > p.goal_tolerance) {
            self.e_ref[i] = e;
            self.t_ref[i] = t;
            return false;
        }
        if !self.e_ref[i].is_finite() {
            self.e_ref[i] = e;
            self.t_ref[i] = t;
        }
        let stalled = t - self.t_ref[i] >= p.window && self.e_ref[i] - e < p.progress;
        // Start-up (speed 0 at t = 0) is not a trap: only slowness after a full window.
        let slow = speed < p.speed && t - self.t_ref[i] >= p.window.min(1.0);
        if stalled || slow {
            self.escaping[i] = true;
            self.e_onset[i] = e;
            self.dir[i] = c;
            self.q_ref[i] = at;
            self.t_ref[i] = t;
            return true;
        } else if t - self.t_ref[i] >= p.window {
            self.e_ref[i] = e;
            self.t_ref[i] = t;
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: TrapParams = TrapParams { escape: true, speed: 0.05, progress: 5.0, window: 20.0, goal_tolerance: 5.0, stall: true };

    /// Records `t` as the time `e`'s escape (begun at ~20 s in these tests) ended, once.
    fn note_end(e: &EscapeTracker, t: f64, ended: &mut Option<f64>) {
        if t > 20.5 && !e.escaping(0) && ended.is_none() {
            *ended = Some(t);
        }
    }

    #[test]
    fn circling_without_progress_is_a_trap_and_progress_ends_it() {
        let mut e = EscapeTracker::new(1);
        let mut t = 0.0;
        // Moving along the boundary at 3 m/s all the while.
        let at = |t: f64| Vec2::new(3.0 * t, 0.0);
        while t < 19.9 {
            e.observe(0, t, at(t), 450.0 + (t * 0.3).sin() * 10.0, 3.0, true, &P);
            assert!(!e.escaping(0), "t={t}");
            t += 0.1;
        }
        e.observe(0, 20.5, at(20.5), 452.0, 3.0, true, &P);
        assert!(e.escaping(0));
        e.observe(0, 30.0, at(30.0), 470.0, 3.0, true, &P);
        assert!(e.escaping(0), "farther than at onset: keep escaping");
        e.observe(0, 45.0, at(45.0), 460.0, 3.0, true, &P);
        assert!(e.escaping(0), "still farther, and moving: keep escaping");
        e.observe(0, 60.0, at(60.0), 446.0, 3.0, true, &P);
        assert!(!e.escaping(0), "5 m closer than at onset: leave");
    }

    #[test]
    fn progress_or_no_obstacle_is_no_trap() {
        let mut e = EscapeTracker::new(2);
        for k in 0..600 {
            let t = k as f64 * 0.1;
            e.observe(0, t, Vec2::new(t, 0.0), 500.0 - t, 1.0, true, &P);
            e.observe(1, t, Vec2::zeros(), 500.0, 0.0, false, &P);
        }
        assert!(!e.escaping(0) && !e.escaping(1));
    }

    #[test]
    fn slow_inside_range_is_a_trap_but_not_at_goal() {
        let mut e = EscapeTracker::new(2);
        for k in 0..30 {
            let t = k as f64 * 0.1;
            e.observe(0, t, Vec2::zeros(), 300.0, 0.0, true, &P);
            e.observe(1, t, Vec2::zeros(), 2.0, 0.0, true, &P);
        }
        assert!(e.escaping(0));
        assert!(!e.escaping(1));
    }

    /// A robot trapped at x = 0 whose goal, trapped at x = 100, recedes at 1 m/s while
    /// the robot advances at 1 m/s: the goal error never falls, so only the held goal
    /// (x = 100) ends the escape, once the robot is 5 m closer to it.
    #[test]
    fn a_receding_goal_ends_the_escape_at_the_held_goal() {
        let (mut by_error, mut by_goal) = (EscapeTracker::new(1), EscapeTracker::new(1));
        let mut left = None;
        for k in 0..600 {
            let t = k as f64 * 0.1;
            let moving = (t - 30.0).max(0.0);
            let (x, goal) = (moving, Vec2::new(100.0 + moving, 0.0));
            let at = Vec2::new(x, 0.0);
            let err = |g: Vec2| (g - at).norm();
            by_error.observe(0, t, at, err(goal), 1.0, true, &P);
            by_goal.observe_goal(0, t, at, goal, err, 1.0, true, &P, 1.0);
            note_end(&by_goal, t, &mut left);
        }
        assert!(by_error.escaping(0), "the goal error alone never ends it");
        let left = left.expect("the held goal ends it");
        assert!((35.0..=35.5).contains(&left), "left at {left} s: 5 m past x = 0 at 1 m/s from t = 30 s");
    }

    /// A robot trapped at x = 0 that stays there (sliding along the wall in y, its goal
    /// level with it) while its goal, 100 m off, comes towards it at 1 m/s from t = 30 s:
    /// the goal error falls by itself, which ends the escape 5 m later; measured from the
    /// trap point it ends once the robot itself has moved 5 m towards the goal (it sets
    /// off at 1 m/s at t = 60 s).
    #[test]
    fn an_approaching_goal_ends_the_escape_only_when_the_robot_gains_on_the_trap_point() {
        let (mut by_error, mut from) = (EscapeTracker::new(1), EscapeTracker::new(1));
        let (mut left_error, mut left_from) = (None, None);
        for k in 0..900 {
            let t = k as f64 * 0.1;
            let x = if t < 60.0 { 0.0 } else { t - 60.0 };
            let y = 0.5 * t.min(60.0);
            let goal = Vec2::new(100.0 - (t - 30.0).max(0.0), y);
            let at = Vec2::new(x, y);
            // The goal error along the wall's normal (x): sliding in y neither gains nor loses.
            let err = |g: Vec2| (at.x - g.x).abs();
            by_error.observe_goal(0, t, at, goal, err, 1.0, true, &P, 1.0);
            from.observe_goal_from(0, t, at, goal, err, 1.0, true, &P, 1.0);
            note_end(&by_error, t, &mut left_error);
            note_end(&from, t, &mut left_from);
        }
        let left_error = left_error.expect("the goal error ends it");
        assert!((35.0..=35.5).contains(&left_error), "left at {left_error} s: the goal 5 m nearer by itself");
        let left_from = left_from.expect("the robot's own progress ends it");
        assert!((65.0..=65.5).contains(&left_from), "left at {left_from} s: 5 m gained on the trap point");
    }

    /// A robot escaping that stays within `trap_progress` of where it was a window ago
    /// (chattering at the edge of r_β between two walls' turns) ends its escape, and is
    /// found trapped again a window later; one that moves keeps escaping.
    #[test]
    fn an_escape_that_goes_nowhere_ends() {
        let (mut still, mut moving) = (EscapeTracker::new(1), EscapeTracker::new(1));
        let mut ended = None;
        for k in 0..700 {
            let t = k as f64 * 0.1;
            let wobble = Vec2::new((t * 10.0).sin(), 0.0);
            let (goal, along) = (Vec2::new(300.0 + t, 0.0), Vec2::new(0.0, t));
            still.observe_goal(0, t, wobble, goal, |g| (g - wobble).norm(), 2.0, true, &P, 1.0);
            moving.observe_goal(0, t, along, goal, |g| (g - along).norm(), 2.0, true, &P, 1.0);
            note_end(&still, t, &mut ended);
        }
        let ended = ended.expect("the still robot's escape ends");
        assert!((40.0..=40.6).contains(&ended), "ended at {ended} s: a window after the onset at 20 s");
        assert!(still.escaping(0), "trapped again a window later");
        assert!(moving.escaping(0), "a robot moving along the boundary keeps escaping");
    }
}
