//! Observations for learning agents: a fixed-size egocentric vector per robot and a
//! global state vector for centralized critics, written into caller-provided `f32`
//! buffers without allocating. Robots observe what the analytic controller senses: the
//! noisy estimates `p̂`, `v̂` of themselves, their neighbours and their target.
//!
//! Per-robot layout (`D = 19 + 5k + 3m (+ 2)`), lengths scaled by `position_scale`,
//! speeds by the scenario's `max_speed`, accelerations by `max_accel`:
//!
//! | index            | meaning                                                        |
//! |------------------|----------------------------------------------------------------|
//! | 0..2             | own velocity                                                   |
//! | 2..4             | own target − own position (the group's target in ch. 5)        |
//! | 4..6             | own target velocity − own velocity                             |
//! | 6                | target present (1) or none (0)                                 |
//! | 7..9             | assigned virtual node − own position (ch. 3)                   |
//! | 9                | node mask                                                      |
//! | 10..12           | leader (formation or group leader) − own position              |
//! | 12               | leader mask                                                    |
//! | 13, 14, 15       | role flags: leader, active (at a node / group member), free    |
//! | 16               | alive                                                          |
//! | 17               | group id (target index; -1 when broken)                        |
//! | 18               | episode time elapsed / scenario duration                       |
//! | 19 + 5j ..       | neighbour j (nearest first): rel. position (2), rel. velocity (2), mask |
//! | 19 + 5k + 3l ..  | obstacle point l (nearest first): closest point − own position (2), mask |
//! | last 2 (option)  | the analytic controller's `u`, saturated, / max_accel          |
//!
//! Neighbours are the k nearest alive robots within `sensing_radius`; obstacle points
//! are the closest points of the m nearest primitives within `obstacle_radius`. Padding
//! slots are zero with mask 0. A broken robot's row is all zeros. Entries are clamped to
//! ±`OBS_LIMIT`.

use std::cell::{Cell, RefCell};

use serde::{Deserialize, Serialize};

use crate::controller::{Diagnostics, Role};
use crate::math::Vec2;
use crate::world::World;
use crate::world::grid::Grid;
use crate::world::lists::{ParLists, jobs};

/// Every entry is clamped to ±this, so the observation space is a finite box.
pub const OBS_LIMIT: f32 = 1000.0;

#[inline]
fn f(x: f64) -> f32 {
    (x as f32).clamp(-OBS_LIMIT, OBS_LIMIT)
}

/// Fixed part of the per-robot vector (before neighbours and obstacles).
pub const BASE_DIM: usize = 19;
pub const NEIGHBOUR_DIM: usize = 5;
pub const OBSTACLE_DIM: usize = 3;
/// Per robot in the global state: position, velocity, alive, leader, active, group.
pub const STATE_ROBOT_DIM: usize = 8;
/// Per target in the global state: position, velocity, present.
pub const STATE_TARGET_DIM: usize = 5;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObsConfig {
    /// k: neighbours observed.
    pub neighbours: usize,
    /// m: obstacle points observed.
    pub obstacles: usize,
    /// Neighbours farther than this are not seen, m.
    pub sensing_radius: f64,
    /// Obstacles farther than this are not seen, m.
    pub obstacle_radius: f64,
    /// Lengths are divided by this, m.
    pub position_scale: f64,
    /// Append the analytic controller's `u`.
    pub include_avf: bool,
}

impl Default for ObsConfig {
    fn default() -> Self {
        Self { neighbours: 6, obstacles: 4, sensing_radius: 150.0, obstacle_radius: 60.0, position_scale: 100.0, include_avf: false }
    }
}

impl ObsConfig {
    pub fn dim(&self) -> usize {
        BASE_DIM + NEIGHBOUR_DIM * self.neighbours + OBSTACLE_DIM * self.obstacles + if self.include_avf { 2 } else { 0 }
    }

    pub fn state_dim(n_robots: usize, n_targets: usize) -> usize {
        STATE_ROBOT_DIM * n_robots + STATE_TARGET_DIM * n_targets + 1
    }
}

/// Reusable scratch space for building observations.
#[derive(Clone, Debug, Default)]
pub struct Observer {
    grid: Grid,
    rows: RowScratch,
}

/// What building one robot's row needs besides the world: reset or grown before use.
#[derive(Clone, Debug, Default)]
struct RowScratch {
    best: Nearest,
    /// A direct scan's candidates, ascending by index: squared distance and index.
    cand_d2: Vec<f64>,
    cand: Vec<u32>,
    /// Each obstacle's closest point to the robot being observed (candidates only).
    points: Vec<Vec2>,
}

impl RowScratch {
    /// Grown only: every entry is written before it is read.
    fn fit(&mut self, robots: usize, obstacles: usize) {
        if self.points.len() < obstacles {
            self.points.resize(obstacles, Vec2::zeros());
        }
        if self.cand.len() < robots {
            self.cand_d2.resize(robots, 0.0);
            self.cand.resize(robots, 0);
        }
    }
}

thread_local! {
    /// One per thread, not per task: a batch's tasks share buffers that stay in cache.
    static OBSERVER: crate::scratch::Slot<Observer> = const { Cell::new(None) };
    /// A pool thread's row scratch while it builds rows of a large world (no job nests in it).
    static ROWS: RefCell<RowScratch> = RefCell::default();
}

/// The read-only inputs of every row.
struct Inputs<'a> {
    cfg: &'a ObsConfig,
    world: &'a World,
    diag: &'a Diagnostics,
    u_avf: &'a [Vec2],
    time_frac: f64,
    grid: &'a Grid,
}

/// The most neighbours or obstacle points a row holds (`ObsConfig` validation).
pub const MAX_SLOTS: usize = 64;

/// The observation grid's cells are this many to the sensing radius: a robot's k nearest
/// are looked for first within one cell's side of it, which in a dense swarm holds them,
/// and only then within the whole radius.
const CELLS_PER_RADIUS: f64 = 3.0;

/// `(key, index)` order: by key, ties by index (keys are never NaN here).
#[inline]
fn before(a: (f64, u32), b: (f64, u32)) -> bool {
    a.0 < b.0 || (a.0 == b.0 && a.1 < b.1)
}

/// The `cap` smallest `(key, index)` pairs offered, ascending (ties by index), kept by
/// insertion from the end: `cap` is small and most candidates are rejected at once. A
/// fixed array, so an insertion is a few compares with no growth check.
#[derive(Clone, Debug)]
struct Nearest {
    items: [(f64, u32); MAX_SLOTS],
    len: usize,
    cap: usize,
}

impl Default for Nearest {
    fn default() -> Self {
        Self { items: [(0.0, 0); MAX_SLOTS], len: 0, cap: 0 }
    }
}

impl Nearest {
    /// Empties the list and keeps at most `cap` (≤ `MAX_SLOTS`) pairs from now on.
    fn clear(&mut self, cap: usize) {
        self.len = 0;
        self.cap = cap.min(MAX_SLOTS);
    }

    #[inline(always)]
    fn insert(&mut self, key: f64, idx: u32) {
        let (e, cap) = ((key, idx), self.cap);
        if self.len == cap && (cap == 0 || !before(e, self.items[cap - 1])) {
            return;
        }
        if self.len < cap {
            self.len += 1;
        }
        let mut k = self.len - 1;
        while k > 0 && before(e, self.items[k - 1]) {
            self.items[k] = self.items[k - 1];
            k -= 1;
        }
        self.items[k] = e;
    }

    /// Holds `cap` pairs.
    fn is_full(&self) -> bool {
        self.len == self.cap
    }

    fn as_slice(&self) -> &[(f64, u32)] {
        &self.items[..self.len]
    }
}

/// The target robot `i` pursues: its group's target if present, else the first present one.
pub fn target_of(world: &World, diag: &Diagnostics, i: usize) -> Option<usize> {
    let g = diag.group.get(i).copied().unwrap_or(-1);
    if g >= 0 && (g as usize) < world.targets.len() && world.targets[g as usize].present {
        return Some(g as usize);
    }
    world.first_present_target()
}

/// The leader robot `i` follows: its group's virtual leader, else the formation leader.
fn leader_of(diag: &Diagnostics, i: usize) -> i32 {
    let g = diag.group.get(i).copied().unwrap_or(-1);
    if g >= 0 && (g as usize) < diag.group_leader.len() && diag.group_leader[g as usize] >= 0 {
        return diag.group_leader[g as usize];
    }
    diag.leader
}

impl Observer {
    /// Runs `f` with this thread's observer, taken out for the call (`crate::scratch`): a
    /// large world's rows are built by jobs on the pool.
    pub fn with<R>(f: impl FnOnce(&mut Observer) -> R) -> R {
        crate::scratch::with(&OBSERVER, f)
    }

    /// Writes the N × D observation matrix into `out` (row-major). `u_avf` is read only
    /// when `cfg.include_avf`; `time_frac` is the elapsed fraction of the scenario duration.
    /// Rows are independent, so a large world's are built in parallel, bit for bit the same.
    pub fn observe(&mut self, cfg: &ObsConfig, world: &World, diag: &Diagnostics, u_avf: &[Vec2], time_frac: f64, out: &mut [f32]) {
        let d = cfg.dim();
        let (n, m) = (world.n_robots(), world.spec.obstacles.len());
        debug_assert_eq!(out.len(), n * d);
        self.grid.rebuild(&world.est_pos, &world.alive, cfg.sensing_radius / CELLS_PER_RADIUS);
        let inputs = Inputs { cfg, world, diag, u_avf, time_frac, grid: &self.grid };
        if ParLists::worth(n) {
            jobs(out, d, |first, rows| {
                ROWS.with_borrow_mut(|s| {
                    s.fit(n, m);
                    for (k, row) in rows.chunks_mut(d).enumerate() {
                        s.observe_robot(&inputs, first + k, row);
                    }
                })
            });
        } else {
            self.rows.fit(n, m);
            for (i, row) in out.chunks_mut(d).enumerate() {
                self.rows.observe_robot(&inputs, i, row);
            }
        }
    }
}

impl RowScratch {
    fn observe_robot(&mut self, inputs: &Inputs<'_>, i: usize, row: &mut [f32]) {
        let Inputs { cfg, world, diag, u_avf, time_frac, grid } = *inputs;
        if !world.alive[i] {
            row.fill(0.0);
            return;
        }
        let inv_l = 1.0 / cfg.position_scale;
        let inv_v = 1.0 / world.spec.limits.max_speed;
        let (p, v) = (world.est_pos[i], world.est_vel[i]);
        let pair = |x: Vec2, s: f64| [f(x.x * s), f(x.y * s)];
        // The fixed part is built on the stack and copied once; the slots start zeroed.
        let mut head = [0.0f32; BASE_DIM];
        head[0..2].copy_from_slice(&pair(v, inv_v));
        if let Some(k) = target_of(world, diag, i) {
            head[2..4].copy_from_slice(&pair(world.est_target_pos[k] - p, inv_l));
            head[4..6].copy_from_slice(&pair(world.est_target_vel[k] - v, inv_v));
            head[6] = 1.0;
        }
        let node = diag.node[i];
        if node >= 0 && (node as usize) < diag.nodes.len() {
            head[7..9].copy_from_slice(&pair(diag.nodes[node as usize] - p, inv_l));
            head[9] = 1.0;
        }
        let leader = leader_of(diag, i);
        if leader >= 0 && (leader as usize) < world.n_robots() && world.alive[leader as usize] {
            head[10..12].copy_from_slice(&pair(world.est_pos[leader as usize] - p, inv_l));
            head[12] = 1.0;
        }
        let role = diag.role[i];
        head[13] = (role == Role::Leader) as u8 as f32;
        head[14] = (role == Role::Active) as u8 as f32;
        head[15] = (role == Role::Free) as u8 as f32;
        head[16] = 1.0;
        head[17] = diag.group[i] as f32;
        head[18] = time_frac as f32;
        let (head_out, slots) = row.split_at_mut(BASE_DIM);
        head_out.copy_from_slice(&head);
        slots.fill(0.0);

        // k nearest neighbours within the sensing radius (by distance, then index).
        // The k smallest (distance², index) pairs do not depend on the visiting order.
        let best = &mut self.best;
        best.clear(cfg.neighbours);
        if grid.is_brute() {
            // A direct scan without the visitor closure (the same candidates), gathered
            // without a branch on the distance test, whose outcome is random.
            let r2 = cfg.sensing_radius * cfg.sensing_radius;
            let (d2s, idx) = (&mut self.cand_d2[..], &mut self.cand[..]);
            let mut m = 0;
            for (j, (q, a)) in world.est_pos.iter().zip(&world.alive).enumerate() {
                let d2 = (q - p).norm_squared();
                d2s[m] = d2;
                idx[m] = j as u32;
                m += ((j != i) & *a & (d2 <= r2)) as usize;
            }
            for (&d2, &j) in d2s[..m].iter().zip(&idx[..m]) {
                best.insert(d2, j);
            }
        } else {
            // k robots within one cell's radius are the k nearest of all: every robot not
            // among them is farther. Else the whole sensing radius.
            let near = cfg.sensing_radius / CELLS_PER_RADIUS;
            grid.visit(&world.est_pos, &world.alive, i, near, |j, d2| best.insert(d2, j as u32));
            if !best.is_full() {
                best.clear(cfg.neighbours);
                grid.visit(&world.est_pos, &world.alive, i, cfg.sensing_radius, |j, d2| best.insert(d2, j as u32));
            }
        }
        for (slot, &(_, j)) in slots.chunks_exact_mut(NEIGHBOUR_DIM).zip(best.as_slice()) {
            let ([x, y], [vx, vy]) = (pair(world.est_pos[j as usize] - p, inv_l), pair(world.est_vel[j as usize] - v, inv_v));
            slot.copy_from_slice(&[x, y, vx, vy, 1.0]);
        }

        // m nearest obstacle primitives within range, by clearance.
        best.clear(cfg.obstacles);
        for o in world.obstacles_near(p, cfg.obstacle_radius) {
            let c = world.contact(o, p);
            if c.clearance <= cfg.obstacle_radius {
                best.insert(c.clearance, o as u32);
                self.points[o] = c.point;
            }
        }
        let (_, slots) = slots.split_at_mut(NEIGHBOUR_DIM * cfg.neighbours);
        for (slot, &(_, o)) in slots.chunks_exact_mut(OBSTACLE_DIM).zip(best.as_slice()) {
            let [x, y] = pair(self.points[o as usize] - p, inv_l);
            slot.copy_from_slice(&[x, y, 1.0]);
        }
        if cfg.include_avf {
            let a = world.spec.limits.max_accel;
            let k = OBSTACLE_DIM * cfg.obstacles;
            slots[k..k + 2].copy_from_slice(&pair(crate::math::clamp_norm(u_avf[i], a), 1.0 / a));
        }
    }
}

/// The global state (true positions), relative to the centroid of the alive robots:
/// per robot position, velocity, alive, leader, active, group; per target position,
/// velocity, present; then the elapsed time fraction.
pub fn global_state(cfg: &ObsConfig, world: &World, diag: &Diagnostics, time_frac: f64, out: &mut [f32]) {
    let n = world.n_robots();
    let inv_l = 1.0 / cfg.position_scale;
    let inv_v = 1.0 / world.spec.limits.max_speed;
    let centre = crate::controller::none::centroid(world);
    for i in 0..n {
        let r = &mut out[i * STATE_ROBOT_DIM..(i + 1) * STATE_ROBOT_DIM];
        let q = (world.pos[i] - centre) * inv_l;
        let v = world.vel[i] * inv_v;
        r.copy_from_slice(&[
            f(q.x),
            f(q.y),
            f(v.x),
            f(v.y),
            world.alive[i] as u8 as f32,
            (diag.role[i] == Role::Leader) as u8 as f32,
            (diag.role[i] == Role::Active) as u8 as f32,
            diag.group[i] as f32,
        ]);
    }
    let base = n * STATE_ROBOT_DIM;
    for (k, s) in world.targets.iter().enumerate() {
        let q = (s.pos - centre) * inv_l;
        let v = s.vel * inv_v;
        let r = &mut out[base + k * STATE_TARGET_DIM..base + (k + 1) * STATE_TARGET_DIM];
        r.copy_from_slice(&[f(q.x), f(q.y), f(v.x), f(v.y), s.present as u8 as f32]);
    }
    out[base + world.targets.len() * STATE_TARGET_DIM] = time_frac as f32;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_keeps_smallest_in_order() {
        let mut b = Nearest::default();
        b.clear(3);
        for (k, i) in [(5.0, 0), (1.0, 1), (3.0, 2), (1.0, 3), (0.5, 4)] {
            b.insert(k, i);
        }
        assert_eq!(b.as_slice(), [(0.5, 4), (1.0, 1), (1.0, 3)]);
        b.clear(0);
        b.insert(1.0, 0);
        assert!(b.as_slice().is_empty());
    }

    #[test]
    fn nearest_equals_sort_and_truncate() {
        let mut x = 0x9E37_79B9_7F4A_7C15u64;
        let mut b = Nearest::default();
        for cap in [1, 2, 6, 17, MAX_SLOTS] {
            for len in [0, 1, 5, 40, 100] {
                // Few distinct keys, so ties are common.
                let items: Vec<(f64, u32)> = (0..len)
                    .map(|i| {
                        x ^= x << 13;
                        x ^= x >> 7;
                        x ^= x << 17;
                        ((x % 7) as f64 * 0.5, i)
                    })
                    .collect();
                b.clear(cap);
                for &(k, i) in items.iter().rev() {
                    b.insert(k, i);
                }
                let mut want = items.clone();
                want.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                want.truncate(cap);
                assert_eq!(b.as_slice(), want, "cap {cap} len {len}");
            }
        }
    }
}
