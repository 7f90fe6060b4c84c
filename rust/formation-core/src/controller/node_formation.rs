//! The machinery shared by the formation controllers of chapter 3 (`shape`,
//! `collinear`): the leader (Algorithm 3.2), the virtual nodes (§3.3), node reaching
//! (Algorithm 3.1), robot–robot repulsion (3.37)–(3.40) and obstacle avoidance (3.41).
//! Only the leader's own target law differs between the two; it is passed in.
//! The same code runs on the sensed estimates, which makes it the noisy variant
//! (3.32), (3.53) when the scenario has noise.

use std::cell::Cell;

use serde::{Deserialize, Serialize};

use super::avoid_obstacles::{AvoidParams, avoid_obstacles_turning, obstacle_within};
use super::escape::EscapeTracker;
use super::gains::RobotGains;
use super::single::RotationOptions;
use super::target_view::TargetView;
use super::{Diagnostics, Role};
use crate::field::repel::repel;
use crate::field::rotate_around_obstacle::{direction_by_rule, magnitude, tangent};
use crate::formation::assign::{Contest, Goal, UNCLAIMED, active_nodes, claim_nodes, free_index, goal, settled_free_nodes, spread_case_4};
use crate::formation::leader::{LeaderState, StallParams};
use crate::formation::node_index::NodeIndex;
use crate::formation::nodes::{NodeShape, circle_min_radius, formation_angle, heading, phi_min, place, velocities};
use crate::math::{Vec2, unit_from, unit_from_or, vec2};
use crate::scenario::{FormationShape, ScenarioConfig};
use crate::world::World;
use crate::world::grid::{BRUTE_FORCE_MAX, scan, use_brute};
use crate::world::neighbours::Neighbours;

/// λ of Fig. 3.3, `d = r_r + λ` ([choice] 15 m → d = 60 m with Table 3.1).
pub const SPACING_MARGIN: f64 = 15.0;

/// What the formation machinery needs from a gains struct, for one robot.
pub trait NodeGains {
    fn follower(&self) -> FollowerGains;
    fn avoid(&self, o: &RotationOptions) -> AvoidParams;
    /// `k_lv^t`: the leader's damping relative to the target.
    fn leader_damping(&self) -> f64;
    /// r_β, `avoid(..).r_beta` without building the rest.
    fn obstacle_range(&self) -> f64;
    /// r_t: the leader switches the V/line to the circle inside it (None: never).
    fn approach_radius(&self) -> Option<f64>;
    /// The leader's goal distance from the target (r_τ for `shape`, 0 for `collinear`).
    fn goal_distance(&self) -> f64;
}

/// Algorithm 3.1 with (3.26), and (3.38)–(3.40), for one robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FollowerGains {
    /// k_ipd^j, ε2 of (3.26): `k_ip1^j = k_ipd^j + ε2 |v_j|`.
    pub hold: f64,
    pub hold_speed: f64,
    /// k_ip2^j, k_ip3^j, k_iv^j.
    pub move_up: f64,
    pub pull: f64,
    pub node_damping: f64,
    /// r_a, the active radius of a node (Def. 3.4).
    pub active_radius: f64,
    /// r_r and k_i1^k, k_i2^k, k_iv^k of (3.38)–(3.40).
    pub collision_radius: f64,
    pub repel_inverse: f64,
    pub repel_linear: f64,
    pub repel_damping: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NodeFormation {
    shape: FormationShape,
    angle: f64,
    spacing: f64,
    schedule: Vec<[f64; 2]>,
    encircle: bool,
    /// ε1 of (3.14).
    angle_scale: f64,
    options: RotationOptions,
    stall: StallParams,
    reach_tolerance: f64,
    /// The leader's speed cap (`rules.cap_leader_speed`): `options.leader_speed_fraction
    /// × robots.max_speed`, else none (∞; the world still saturates at `max_speed`).
    leader_speed: f64,
    leader: LeaderState,
    /// Last well-defined heading n(p_t ← p_l), kept while the leader sits on the target.
    heading: Vec2,
    current: Option<NodeShape>,
    prev_key: Option<(usize, usize, bool)>,
    goals: Vec<Goal>,
    /// When each robot last lost the leadership for being hindered (−∞: never).
    deposed_at: Vec<f64>,
    escape: EscapeTracker,
    /// The robot's escape began walled off by robots (case 4, no obstacle in range).
    #[serde(default)]
    walled: Vec<bool>,
    /// The robot that last walled each robot off (case 4) and when (`BLOCKER_HOLD`).
    #[serde(default)]
    blocker_seen: Vec<(u32, f64)>,
}

/// `rules.escape_traps`: a robot walled off in case 4 counts as blocked for this long (s) after the
/// blocking robot was last within r_r: two robots stand off at about r_r, and sensing
/// noise moved the blocker in and out of r_r from step to step, restarting the trap
/// window each time (`ch3_noise_angle` with 5 robots kept one 110 m from its node for
/// good in 8 of 8 seeds; 2 of 8 with the hold). A second or more also changed runs
/// without noise (more escapes); 0.3 s left the obstacle sweep as it was.
const BLOCKER_HOLD: f64 = 0.3;

/// `blocker_seen` when no robot has walled the robot off.
const NO_BLOCKER: (u32, f64) = (u32::MAX, f64::NEG_INFINITY);

/// What `refresh` and `control` rebuild from nothing on every call. It lives per
/// thread, not per task: the tasks of a batch then share buffers that stay in cache,
/// where each task's own copies missed the cache on every step.
#[derive(Default)]
struct Scratch {
    /// Each robot's neighbours within its r_r (kept from `refresh` to `control` while
    /// the state is the same, see `Neighbours::update`; a small swarm's `control` scans
    /// directly).
    neighbours: Neighbours,
    /// Robots with an obstacle within r_β.
    blocked: Vec<bool>,
    /// Robots that may not take the leadership now (hindered or recently deposed).
    bar: Vec<bool>,
    index: NodeIndex,
    /// Each robot's nearest node other than node 0 (`assign::active_nodes`).
    nearest: Vec<Option<(usize, f64)>>,
    /// The nodes left free once every holder has moved up (`assign::settled_free_nodes`).
    settled: Vec<bool>,
    /// The free nodes of case 4 (Algorithm 3.1).
    free: NodeIndex,
    /// Per node on the circle: the claims of `assign::claim_nodes`, then the scratch space
    /// of `assign::spread_case_4`.
    claim: Vec<u32>,
    /// The node velocities being computed (`place_nodes`).
    node_vel: Vec<Vec2>,
}

thread_local! {
    static SCRATCH: crate::scratch::Slot<Scratch> = const { Cell::new(None) };
}

impl NodeFormation {
    pub(crate) fn prefetch(&self) {
        crate::prefetch::slices!(self.schedule, self.goals, self.deposed_at, self.walled, self.blocker_seen);
        self.escape.prefetch();
    }

    pub fn new(cfg: &ScenarioConfig, world: &World, angle_scale: f64, collision_radius: f64) -> Self {
        let f = cfg.formation.clone().unwrap_or_else(|| toml::from_str("").expect("formation defaults"));
        let default_angle = if f.shape == FormationShape::V { 2.0 * std::f64::consts::FRAC_PI_3 } else { std::f64::consts::FRAC_PI_2 };
        let n = world.n_robots();
        let rules = cfg.options.rules();
        Self {
            shape: f.shape,
            angle: f.angle.unwrap_or(default_angle),
            spacing: f.spacing.unwrap_or(collision_radius + SPACING_MARGIN),
            schedule: f.angle_schedule.clone(),
            encircle: f.encircle,
            angle_scale,
            options: RotationOptions::from_config(cfg),
            // Algorithm 3.2 as printed: an obstacle in r_β alone hinders (progress 0).
            stall: StallParams { progress: if rules.hand_over_on_stall { cfg.options.stall_progress } else { 0.0 }, window: cfg.options.stall_window },
            reach_tolerance: cfg.options.reach_tolerance,
            leader_speed: if rules.cap_leader_speed { cfg.options.leader_speed_fraction * cfg.robots.max_speed } else { f64::INFINITY },
            leader: LeaderState::default(),
            heading: vec2(1.0, 0.0),
            current: None,
            prev_key: None,
            goals: vec![Goal::None; n],
            deposed_at: vec![f64::NEG_INFINITY; n],
            escape: EscapeTracker::new(n),
            walled: vec![false; n],
            blocker_seen: vec![NO_BLOCKER; n],
        }
    }

    /// `rules.crowd_at_target` applies: a V or line whose leader's goal is the target
    /// itself (not on the circle).
    fn at_target<G: NodeGains>(&self, leader: &G) -> bool {
        !matches!(self.current, Some(NodeShape::Circle { .. })) && self.options.rules.crowd_at_target && leader.goal_distance() == 0.0
    }

    pub fn leader(&self) -> Option<usize> {
        self.leader.leader
    }

    /// The lead was last handed on for hindrance (Algorithm 3.2) and no leader has yet
    /// got `stall_progress` past where it was handed on (`LeaderState::held_target`).
    pub fn hindrance_pending(&self) -> bool {
        self.leader.held_target().is_some()
    }

    /// Which robots are escaping a trap now (`escape.rs`).
    pub fn escaping(&self) -> &[bool] {
        self.escape.escaping_all()
    }

    /// What Algorithm 3.1 tells robot i to do now.
    pub fn goal(&self, i: usize) -> Goal {
        self.goals[i]
    }

    pub fn shape(&self) -> Option<NodeShape> {
        self.current
    }

    pub fn reset<G: NodeGains>(&mut self, world: &World, gains: RobotGains<'_, G>, diag: &mut Diagnostics) {
        self.escape.reset();
        self.walled.fill(false);
        self.blocker_seen.fill(NO_BLOCKER);
        self.deposed_at.fill(f64::NEG_INFINITY);
        self.prev_key = None;
        self.current = None;
        self.heading = vec2(1.0, 0.0);
        self.leader = LeaderState::default();
        if let Some(tv) = TargetView::first(world, 0.0) {
            self.leader.select_initial(&world.est_pos, &world.alive, tv.pos, world.t);
        }
        self.refresh(world, gains, diag, false);
    }

    pub fn update<G: NodeGains>(&mut self, world: &World, gains: RobotGains<'_, G>, diag: &mut Diagnostics) {
        self.refresh(world, gains, diag, true);
    }

    /// Leader hand-over, nodes, goals, escapes and errors at the current state.
    fn refresh<G: NodeGains>(&mut self, world: &World, gains: RobotGains<'_, G>, diag: &mut Diagnostics, advance: bool) {
        crate::scratch::with(&SCRATCH, |s| self.refresh_in(s, world, gains, diag, advance));
    }

    fn refresh_in<G: NodeGains>(&mut self, s: &mut Scratch, world: &World, gains: RobotGains<'_, G>, diag: &mut Diagnostics, advance: bool) {
        let n = world.n_robots();
        let Some(tv) = TargetView::first(world, 0.0) else {
            self.no_target(world, diag);
            return;
        };
        let tv_future = TargetView::first(world, self.options.horizon).expect("present");
        s.blocked.clear();
        s.blocked.extend((0..n).map(|i| world.alive[i] && obstacle_within(world, world.est_pos[i], gains[i].obstacle_range())));
        if advance {
            let (hindered, e) = match self.leader.leader {
                Some(l) if world.alive[l] => {
                    let error = |q: Vec2| ((world.est_pos[l] - q).norm() - gains[l].goal_distance()).abs();
                    // `rules.hand_over_on_stall`: after a hand-over for hindrance, a leader
                    // escaping the obstacle (following its boundary away from the target) is
                    // getting round it, not hindered: deposing it sent the lead back to a
                    // robot outside a U.
                    let patient = self.options.rules.hand_over_on_stall;
                    (
                        self.leader.hindered(
                            error,
                            tv.pos,
                            s.blocked[l] && !(patient && self.escape.escaping(l) && self.leader.held_target().is_some()),
                            world.t,
                            &self.stall,
                        ),
                        error(tv.pos),
                    )
                }
                _ => (false, f64::INFINITY),
            };
            // `rules.hand_over_on_stall`: a leader deposed for being hindered is not
            // re-elected within `stall_window` seconds, so the role does not bounce.
            let wait = if self.options.rules.hand_over_on_stall { self.stall.window } else { 0.0 };
            s.bar.clear();
            s.bar.extend(s.blocked.iter().zip(&self.deposed_at).map(|(&b, &t)| b || world.t - t < wait));
            if let Some(old) = self.leader.hand_over(&world.est_pos, &world.alive, &s.bar, tv.pos, hindered, e, world.t) {
                self.escape.clear(old, world.t);
                if hindered {
                    self.deposed_at[old] = world.t;
                }
            }
        }
        let Some(l) = self.leader.leader.filter(|&l| world.alive[l]) else {
            self.no_target(world, diag);
            return;
        };
        self.place_nodes(world, &gains[l], &tv, l, diag, &mut s.node_vel);
        let fg = gains[l].follower();
        let shape = self.current.expect("placed");
        s.index.rebuild_for_shape(shape, &diag.nodes, |_| true);
        active_nodes(&s.index, &diag.nodes, &world.est_pos, &world.alive, fg.active_radius, &mut diag.node_active, &mut s.nearest);
        let ring = matches!(shape, NodeShape::Circle { .. });
        // `rules.ring_contention`: on the circle the held nodes are a closed wall round the
        // target (its centre), and the formation is at rest about its goal: two robots that
        // contend for one node there stay put for good, so one of them is sent on
        // (`assign::claim_nodes`, `spread_case_4`), and case 4 goes to the ring's last free
        // nodes (`settled_free_nodes`).
        let ring_rules = ring && self.options.rules.ring_contention;
        settled_free_nodes(shape, &diag.node_active, &mut s.settled);
        if !ring_rules {
            s.settled.fill(false);
        }
        // `rules.crowd_at_target`: so is the collinear formation (§3.5), whose leader sits
        // on the target and which travels with it for good: two holders of one node are
        // sent apart there too, and a robot walled off goes round the robot most in its way.
        let at_target = self.at_target(&gains[l]);
        let contend = ring_rules || at_target;
        if contend {
            s.claim.clear();
            s.claim.resize(diag.nodes.len(), UNCLAIMED);
            claim_nodes(&s.nearest, l, fg.collision_radius, &mut s.claim);
        }
        free_index(shape, &diag.nodes, &diag.node_active, &s.settled, &mut s.free);
        s.neighbours.update(&world.est_pos, &world.alive, |i| gains[i].follower().collision_radius);
        let mut err_sum = 0.0;
        let mut err_n = 0usize;
        let centre = diag.nodes.iter().fold(Vec2::zeros(), |a, q| a + q) / diag.nodes.len().max(1) as f64;
        self.walled.resize(n, false);
        self.blocker_seen.resize(n, NO_BLOCKER);
        for i in 0..n {
            self.goals[i] = if !world.alive[i] || i == l {
                Goal::None
            } else {
                let fg = gains[i].follower();
                let contest = contend.then_some(Contest { claim: &s.claim, r_r: fg.collision_radius, ring });
                goal(shape, s.nearest[i], &s.free, &diag.nodes, &diag.node_active, &world.est_pos, i, fg.active_radius, contest)
            };
        }
        if contend && ring {
            spread_case_4(&mut self.goals, &world.est_pos, &diag.nodes, &s.free, &mut s.claim);
        }
        for i in 0..n {
            let g = self.goals[i];
            diag.node[i] = if i == l { 0 } else { g.node().map_or(-1, |j| j as i32) };
            diag.role[i] = if !world.alive[i] {
                Role::Broken
            } else if i == l {
                Role::Leader
            } else if matches!(g, Goal::Hold(_)) {
                Role::Active
            } else {
                Role::Free
            };
            let Some(j) = g.node() else { continue };
            err_sum += (world.pos[i] - diag.nodes[j]).norm();
            err_n += 1;
            if advance {
                let e = (world.est_pos[i] - diag.nodes[j]).norm();
                // `rules.escape_traps`: a robot pulled to a far free node (case 4) that other
                // robots wall off is stuck as behind an obstacle: it escapes round them.
                let p = world.est_pos[i];
                let blocker = if matches!(g, Goal::PullFree(_)) {
                    s.neighbours.of(i).iter().map(|&k| k as usize).filter(|&k| !self.escape.escaping(k)).min_by(|&a, &b| {
                        let key = |k: usize| if at_target { in_way_rank(p, world.est_pos[k], diag.nodes[j]) } else { (world.est_pos[k] - p).norm() };
                        key(a).total_cmp(&key(b))
                    })
                } else {
                    None
                };
                // The blocker of the last `BLOCKER_HOLD` seconds while still in case 4.
                if let Some(k) = blocker {
                    self.blocker_seen[i] = (k as u32, world.t);
                }
                let (k_seen, t_seen) = self.blocker_seen[i];
                let blocker = blocker.or_else(|| {
                    (matches!(g, Goal::PullFree(_))
                        && world.t - t_seen <= BLOCKER_HOLD
                        && world.alive[k_seen as usize]
                        && !self.escape.escaping(k_seen as usize))
                    .then_some(k_seen as usize)
                });
                let near = s.blocked[i] || blocker.is_some();
                let c = match blocker.filter(|_| !s.blocked[i]) {
                    // Round a blocking robot on the side where the node lies; on
                    // the circle, in the sense that takes the robot round the centre the
                    // short way to its node (the near robot's side may be the long way).
                    Some(k) => {
                        let around = tangent(unit_from_or(p, world.est_pos[k], vec2(1.0, 0.0)), 1.0);
                        // `rules.crowd_at_target`: at the target, not the sense that runs into another robot
                        // within r_r: from the pocket between the leader and its neighbour on
                        // the formation the node's side can be the neighbour's.
                        let others = s.neighbours.of(i);
                        let into = |c: f64| others.iter().any(|&m| m as usize != k && (world.est_pos[m as usize] - p).dot(&(around * c)) > 0.0);
                        let (r, s) = (p - centre, diag.nodes[j] - centre);
                        let sense = r.x * s.y - r.y * s.x;
                        let way = if ring && sense.abs() > 1e-9 { vec2(-r.y, r.x) * sense } else { diag.nodes[j] - p };
                        let c = if around.dot(&way) >= 0.0 { 1.0 } else { -1.0 };
                        if at_target && into(c) && !into(-c) { -c } else { c }
                    }
                    None => self.turn(i, p, diag.nodes[j], diag.node_vel[j]),
                };
                // `rules.escape_traps`: a robot walled off by the ring leaves its escape when it is no
                // longer in case 4 (it found its node) or, `trap_progress` closer, when no
                // robot within r_r lies towards its node: under noise a few metres of
                // progress come and go within a second, and the ring is longer than that.
                // An obstacle in range makes it an obstacle escape (the Bug2 leave rule).
                if s.blocked[i] {
                    self.walled[i] = false;
                }
                if self.walled[i] && self.escape.escaping(i) && !matches!(g, Goal::PullFree(_)) {
                    self.escape.clear(i, world.t);
                }
                if self.walled[i] && self.escape.escaping(i) {
                    let ahead = s
                        .neighbours
                        .of(i)
                        .iter()
                        .map(|&k| k as usize)
                        .any(|k| !self.escape.escaping(k) && (world.est_pos[k] - p).dot(&(diag.nodes[j] - p)) > 0.0);
                    let e = if blocker.is_some() && ahead { f64::INFINITY } else { e };
                    self.escape.observe_toward(i, world.t, p, e, world.est_vel[i].norm(), near, &self.options.trap, c);
                } else {
                    let walled = ring && blocker.is_some() && !s.blocked[i];
                    self.escape.observe_goal(i, world.t, p, diag.nodes[j], |q| (p - q).norm(), world.est_vel[i].norm(), near, &self.options.trap, c);
                    self.walled[i] = walled && self.escape.escaping(i);
                }
            }
        }
        if advance {
            let (p, r) = (world.est_pos[l], gains[l].goal_distance());
            let c = direction_by_rule(self.options.rule, p, tv_future.pos, tv_future.future);
            self.escape.observe_goal(l, world.t, p, tv.pos, |q| ((p - q).norm() - r).abs(), world.est_vel[l].norm(), s.blocked[l], &self.options.trap, c);
        }
        diag.leader = l as i32;
        diag.tracking_point = world.pos[l];
        let truth = world.targets[tv.index].pos;
        diag.tracking_error = ((world.pos[l] - truth).norm() - gains[l].goal_distance()).abs();
        diag.formation_error = if err_n > 0 { err_sum / err_n as f64 } else { 0.0 };
        diag.reached = diag.tracking_error < self.reach_tolerance;
    }

    fn no_target(&mut self, world: &World, diag: &mut Diagnostics) {
        self.goals.fill(Goal::None);
        self.prev_key = None;
        diag.nodes.clear();
        diag.node_vel.clear();
        diag.node_acc.clear();
        diag.node_active.clear();
        diag.node.fill(-1);
        for (r, a) in diag.role.iter_mut().zip(&world.alive) {
            *r = if *a { Role::Free } else { Role::Broken };
        }
        diag.leader = self.leader.leader.map_or(-1, |l| l as i32);
        diag.tracking_error = f64::NAN;
        diag.formation_error = f64::NAN;
        diag.reached = false;
    }

    /// §3.3 with leader `l`: one node per alive robot, node 0 at the leader.
    /// `vel` is scratch space for the new node velocities.
    fn place_nodes<G: NodeGains>(&mut self, world: &World, g: &G, tv: &TargetView, l: usize, diag: &mut Diagnostics, vel: &mut Vec<Vec2>) {
        let (p_l, v_l) = (world.est_pos[l], world.est_vel[l]);
        // Reading: the heading is held while the leader is within one spacing of the
        // target (the collinear leader settles on it, where n(p_t ← p_l) is undefined and
        // sensing noise would spin the whole line).
        if let Some(e) = heading(p_l, tv.pos).filter(|_| (p_l - tv.pos).norm() > self.spacing || self.current.is_none()) {
            self.heading = e;
        }
        let e = self.heading;
        let n = world.n_alive();
        let fg = g.follower();
        let d_lt = (p_l - tv.pos).norm();
        // `shape = "circle"` encircles from the start; the others switch inside r_t.
        let circle = self.shape == FormationShape::Circle || (self.encircle && g.approach_radius().is_some_and(|r_t| d_lt <= r_t));
        let (shape, rate) = if circle {
            (NodeShape::Circle { radius: d_lt.max(circle_min_radius(fg.collision_radius, n)), through_leader: self.options.rules.ring_through_leader }, 0.0)
        } else {
            match self.shape {
                FormationShape::V | FormationShape::Circle => {
                    let lo = phi_min(fg.collision_radius, self.spacing);
                    let (phi, phi_rate) = formation_angle(self.angle, self.angle_scale, &self.schedule, world.t, lo);
                    (NodeShape::V { phi }, phi_rate / 2.0)
                }
                FormationShape::LineEnd | FormationShape::LineCentered => {
                    let (delta, rate) = formation_angle(self.angle, self.angle_scale, &self.schedule, world.t, f64::NEG_INFINITY);
                    let s = if self.shape == FormationShape::LineEnd { NodeShape::LineEnd { delta } } else { NodeShape::LineCentered { delta } };
                    (s, rate)
                }
            }
        };
        self.current = Some(shape);
        diag.nodes.resize(n, Vec2::zeros());
        diag.node_acc.resize(n, Vec2::zeros());
        place(shape, p_l, tv.pos, e, self.spacing, &mut diag.nodes);
        let turning = (p_l - tv.pos).norm() > self.spacing;
        vel.clear();
        vel.resize(n, Vec2::zeros());
        velocities(shape, p_l, v_l, tv.pos, tv.vel, e, self.spacing, rate, turning, vel);
        // Reading (the source gives no a_j): node accelerations by finite differences of the node velocities (the
        // last ones are still in `diag.node_vel`), restarted whenever the nodes change
        // meaning (new leader, count or shape).
        let key = (l, n, circle);
        if self.prev_key == Some(key) && diag.node_vel.len() == n {
            let dt = world.spec.dt;
            for j in 0..n {
                diag.node_acc[j] = (vel[j] - diag.node_vel[j]) / dt;
            }
        } else {
            diag.node_acc.fill(Vec2::zeros());
        }
        self.prev_key = Some(key);
        diag.node_vel.clear();
        diag.node_vel.extend_from_slice(vel);
    }

    /// Table 2.1 for follower i heading to node j: B = q_j, C = q_j + v_j Δt (the
    /// follower's own target is its node); the latched direction while it escapes.
    fn turn(&self, i: usize, p: Vec2, q: Vec2, v_q: Vec2) -> f64 {
        self.escape.direction(i).unwrap_or_else(|| direction_by_rule(self.options.rule, p, q, q + v_q * self.options.horizon))
    }

    /// `u` for every robot; `leader_force(g, p_l, v_l, target, heading)` is the leader's
    /// goal force (the `f` of `u = f − k_lv^t (v_l − v_t) + a_t`).
    pub fn control<G: NodeGains>(
        &mut self,
        world: &World,
        gains: RobotGains<'_, G>,
        diag: &mut Diagnostics,
        u: &mut [Vec2],
        leader_force: impl Fn(&G, Vec2, &TargetView) -> Vec2,
    ) {
        crate::scratch::with(&SCRATCH, |s| self.control_in(&mut s.neighbours, world, gains, diag, u, leader_force));
    }

    fn control_in<G: NodeGains>(
        &mut self,
        neighbours: &mut Neighbours,
        world: &World,
        gains: RobotGains<'_, G>,
        diag: &mut Diagnostics,
        u: &mut [Vec2],
        leader_force: impl Fn(&G, Vec2, &TargetView) -> Vec2,
    ) {
        let n = world.n_robots();
        let m = world.spec.obstacles.len();
        let leader = self.leader.leader.filter(|&l| world.alive[l]);
        let Some(tv) = TargetView::first(world, self.options.horizon).filter(|_| leader.is_some()) else {
            u.fill(Vec2::zeros());
            return;
        };
        let l = leader.expect("checked");
        let at_target = self.at_target(&gains[l]);
        // A small swarm scans for each robot's neighbours directly (the same robots in
        // the same order as the lists): in a batch, the lists kept from `refresh` are
        // gone by the time a task acts again.
        let direct = use_brute(n, BRUTE_FORCE_MAX);
        if !direct {
            neighbours.update(&world.est_pos, &world.alive, |i| gains[i].follower().collision_radius);
        }
        for i in 0..n {
            if !world.alive[i] {
                u[i] = Vec2::zeros();
                diag.rot_dir[i * m..(i + 1) * m].fill(0);
                diag.rot_mag[i * m..(i + 1) * m].fill(0.0);
                continue;
            }
            let g = &gains[i];
            let (p, v) = (world.est_pos[i], world.est_vel[i]);
            let avoid = g.avoid(&self.options);
            if i == l {
                // (3.2) leader: u_l = u_l^t + u_l^o, with (3.44) / (3.58).
                let f = leader_force(g, p, &tv);
                let c = self.escape.direction(i).unwrap_or_else(|| direction_by_rule(avoid.rule, p, tv.pos, tv.future));
                let (dir, mag) = (&mut diag.rot_dir[i * m..(i + 1) * m], &mut diag.rot_mag[i * m..(i + 1) * m]);
                let o = avoid_obstacles_turning(world, p, v, f, c, &avoid, self.escape.escaping(i), dir, mag);
                let r_y = g.follower().collision_radius * YIELD_FRACTION;
                let give = self.options.rules.give_way
                    && gives_way(o.rotate, p, v, |f| each_near(neighbours, direct, world, i, r_y, |k| f(world.est_pos[k], world.est_vel[k])));
                let u_o = if give { o.u - o.rotate } else { o.u };
                let ul = o.f_goal - (v - tv.vel) * g.leader_damping() + tv.acc + u_o;
                u[i] = cap_speed(ul, v, self.leader_speed, world.spec.dt);
                continue;
            }
            // (3.2) follower: u_i = u_i^j + u_i^o + u_i^k.
            let fg = g.follower();
            let (f, v_q, a_q) = match self.goals[i] {
                Goal::Hold(j) => {
                    let k = fg.hold + fg.hold_speed * diag.node_vel[j].norm();
                    (-(p - diag.nodes[j]) * k, diag.node_vel[j], diag.node_acc[j])
                }
                Goal::MoveUp(j) => (-(p - diag.nodes[j]) * fg.move_up, diag.node_vel[j], diag.node_acc[j]),
                Goal::Pull(j) | Goal::PullFree(j) => (-unit_from(p, diag.nodes[j]) * fg.pull, diag.node_vel[j], diag.node_acc[j]),
                Goal::None => (Vec2::zeros(), tv.vel, Vec2::zeros()),
            };
            let c = match self.goals[i].node() {
                Some(j) => self.turn(i, p, diag.nodes[j], diag.node_vel[j]),
                None => direction_by_rule(avoid.rule, p, tv.pos, tv.future),
            };
            let (dir, mag) = (&mut diag.rot_dir[i * m..(i + 1) * m], &mut diag.rot_mag[i * m..(i + 1) * m]);
            let o = avoid_obstacles_turning(world, p, v, f, c, &avoid, self.escape.escaping(i), dir, mag);
            let mut uk = Vec2::zeros();
            // The robot to circle when walled off: the nearest; at the target the most in the way.
            let in_way = self.goals[i].node().filter(|_| at_target).map(|j| diag.nodes[j]);
            let mut closest: Option<(f64, Vec2, Vec2)> = None;
            let repel_from = |k: usize| {
                let q = world.est_pos[k];
                // Robots on top of each other separate along a fixed, index-ordered axis.
                let away = unit_from_or(p, q, if i < k { vec2(-1.0, 0.0) } else { vec2(1.0, 0.0) });
                let dist = (p - q).norm();
                let f_k = repel(dist, away, fg.collision_radius, fg.repel_inverse, fg.repel_linear);
                uk += f_k - (v - world.est_vel[k]) * fg.repel_damping;
                // Two escaping robots never circle each other (they would drift off together).
                let rank = in_way.map_or(dist, |goal| in_way_rank(p, q, goal));
                if !self.escape.escaping(k) && closest.is_none_or(|(d, _, _)| rank < d) {
                    closest = Some((rank, away, f_k));
                }
            };
            each_near(neighbours, direct, world, i, fg.collision_radius, repel_from);
            // `rules.escape_traps`: escaping in case 4 with no obstacle in range: circle the nearest
            // robot with the Algorithm 2.1 fallback, as round an obstacle.
            let walled = matches!(self.goals[i], Goal::PullFree(_)) && self.escape.escaping(i) && !o.near;
            let circle = match (walled, avoid.rotation.as_ref(), closest) {
                (true, Some(rp), Some((_, away, f_k))) => {
                    let n_or = tangent(away, c);
                    Some(n_or * magnitude(o.f_goal + f_k, away, n_or, rp, true))
                }
                _ => None,
            };
            let r_y = fg.collision_radius * YIELD_FRACTION;
            let push = o.rotate + circle.unwrap_or_else(Vec2::zeros);
            let give = self.options.rules.give_way
                && gives_way(push, p, v, |f| each_near(neighbours, direct, world, i, r_y, |k| f(world.est_pos[k], world.est_vel[k])));
            let (u_o, uk) = if give { (o.u - o.rotate, uk) } else { (o.u, circle.map_or(uk, |w| uk + w)) };
            u[i] = o.f_goal - (v - v_q) * fg.node_damping + a_q + u_o + uk;
        }
    }
}

/// `rules.give_way`: a robot's rotational push (round an obstacle, or round the robot that walls
/// it off) gives way to the robots within this fraction of r_r: it is dropped while one
/// of them lies in its direction and is closing in. The push takes the Algorithm 2.1
/// fallback magnitude, several times the (3.37) repulsion at any distance, so two robots
/// following one boundary in opposite senses drove into each other.
pub const YIELD_FRACTION: f64 = 1.0 / 3.0;

/// True if `push` at a robot at `(p, v)` points towards one of the robots `near`
/// reports (sensed position and velocity) and that robot is closing in.
fn gives_way(push: Vec2, p: Vec2, v: Vec2, near: impl FnOnce(&mut dyn FnMut(Vec2, Vec2))) -> bool {
    // Most robots have no push (no obstacle in range, not walled off): no scan.
    if push == Vec2::zeros() {
        return false;
    }
    let mut yes = false;
    near(&mut |q: Vec2, v_q: Vec2| {
        let towards = q - p;
        yes |= push.dot(&towards) > 0.0 && (v - v_q).dot(&towards) > 0.0;
    });
    yes
}

/// Calls `f(k)` for every alive robot `k` within `r` of robot `i`, ascending by index: a
/// direct scan in a small swarm, else `i`'s neighbour list (every robot within its
/// r_r ≥ r; the same squared distances, so at r = r_r the filter keeps the whole list).
fn each_near(neighbours: &mut Neighbours, direct: bool, world: &World, i: usize, r: f64, mut f: impl FnMut(usize)) {
    let p = world.est_pos[i];
    if direct {
        scan(&world.est_pos, &world.alive, i, r, |k, _| f(k));
    } else {
        for &k in neighbours.of(i) {
            if (world.est_pos[k as usize] - p).norm_squared() <= r * r {
                f(k as usize);
            }
        }
    }
}

/// `rules.crowd_at_target`: how a walled-off follower at `p` of the collinear formation ranks a robot at
/// `q` as the one to circle (lowest first; the others rank by distance): by the angle
/// between `q` and its node at `goal` as seen from `p`. Beside the leader its neighbour on
/// the formation is as near, and circling that one runs into the leader.
fn in_way_rank(p: Vec2, q: Vec2, goal: Vec2) -> f64 {
    -unit_from_or(q, p, vec2(1.0, 0.0)).dot(&unit_from_or(goal, p, vec2(1.0, 0.0)))
}

/// The control that keeps `|v + u dt|` at most `cap` (`rules.cap_leader_speed`).
fn cap_speed(u: Vec2, v: Vec2, cap: f64, dt: f64) -> Vec2 {
    let next = v + u * dt;
    let s = next.norm();
    if s > cap && s > 0.0 { (next * (cap / s) - v) / dt } else { u }
}

#[cfg(test)]
mod tests {
    use super::gives_way;
    use crate::controller::Role;
    use crate::math::{Vec2, vec2};
    use crate::{Action, Sim};

    /// The push gives way to a robot in its direction that is closing in, and to no other.
    #[test]
    fn a_push_gives_way_only_to_a_robot_ahead_closing_in() {
        let (p, v, push) = (vec2(0.0, 0.0), vec2(2.0, 0.0), vec2(1500.0, 0.0));
        let one = |q: Vec2, v_q: Vec2| move |f: &mut dyn FnMut(Vec2, Vec2)| f(q, v_q);
        assert!(gives_way(push, p, v, one(vec2(10.0, 3.0), vec2(-2.0, 0.0))), "head on");
        assert!(gives_way(push, p, v, one(vec2(10.0, 0.0), vec2(1.0, 0.0))), "ahead, slower");
        assert!(!gives_way(push, p, v, one(vec2(10.0, 0.0), vec2(2.5, 0.0))), "ahead, pulling away");
        assert!(!gives_way(push, p, v, one(vec2(-10.0, 0.0), vec2(2.0, 0.0))), "behind, following");
        assert!(!gives_way(-push, p, v, one(vec2(10.0, 0.0), vec2(-2.0, 0.0))), "the push points away");
        let mut asked = false;
        assert!(!gives_way(Vec2::zeros(), p, v, |_: &mut dyn FnMut(Vec2, Vec2)| asked = true));
        assert!(!asked, "no push, no scan");
    }

    /// The deadlock of ch3_noise_angle after the switch to the circle: seven robots hold
    /// nodes 0-6 of the ring of nine (r_τ^min = 65.8 m), the two others stand outside it
    /// opposite the free nodes 7 and 8, both in case 4. As printed (the dissertation
    /// profile) case 4 pulls each straight across the ring, which the ring's repulsion
    /// (3.38) balances for good; with the robust profile's settled nodes and escape round
    /// the ring both hold a node within 150 s.
    #[test]
    fn two_free_robots_outside_a_full_ring_reach_the_free_nodes_under_the_robust_profile() {
        let r = 45.0 / (2.0 * (std::f64::consts::PI / 9.0).sin());
        let at = |rho: f64, deg: f64| format!("[{:.3}, {:.3}]", rho * deg.to_radians().cos(), rho * deg.to_radians().sin());
        let mut pos = vec!["[60.0, 0.0]".to_string()];
        pos.extend((1..7).map(|k| at(r, 40.0 * k as f64)));
        pos.extend([at(110.0, 100.0), at(110.0, 140.0)]);
        for profile in ["dissertation", "robust"] {
            let text = format!(
                "name = \"ring\"\nduration = 150.0\ncontroller = \"shape\"\n[robots]\npositions = [{}]\nmax_speed = 5.0\nmax_accel = 20.0\n[[targets]]\nstart = [0.0, 0.0]\n[formation]\nshape = \"circle\"\n[options]\nprofile = \"{profile}\"\n",
                pos.join(", ")
            );
            let mut sim = Sim::from_toml(&text, None).expect("scenario");
            let crate::controller::Controller::Shape(d) = &sim.controller else { panic!("shape controller") };
            let f = d.law.formation();
            assert_eq!(f.leader(), Some(0));
            assert!(matches!(f.goal(7), crate::formation::assign::Goal::PullFree(_)), "{:?}", f.goal(7));
            assert!(matches!(f.goal(8), crate::formation::assign::Goal::PullFree(_)), "{:?}", f.goal(8));
            let mut settled_at = None;
            while !sim.finished() {
                sim.step(Action::Avf).unwrap();
                let all_held = (1..9).all(|i| sim.diag.role[i] == Role::Active);
                if all_held && sim.diag.formation_error < 5.0 {
                    settled_at.get_or_insert(sim.world.t);
                } else {
                    settled_at = None;
                }
            }
            if profile == "robust" {
                assert!(settled_at.is_some(), "robots 7 and 8 never reach nodes (formation error {:.1} m)", sim.diag.formation_error);
            } else {
                assert!(settled_at.is_none(), "as printed the two stay outside the ring (formation error {:.1} m)", sim.diag.formation_error);
            }
            assert_eq!(sim.metrics.robot_collisions, 0, "{profile}: no pair closer than the collision distance");
        }
    }
}
