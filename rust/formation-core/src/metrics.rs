//! Run metrics (the list at the end of `shared/spec/scenarios.md`), accumulated each
//! step into buffers sized at reset. Metrics use the true state, never the estimates.

use serde::{Deserialize, Serialize};

use crate::controller::Diagnostics;
use crate::world::World;
use crate::world::grid::{BRUTE_FORCE_MAX, Grid, use_brute};
use crate::world::lists::{ParLists, each_robot};

/// Swarms up to this size get the exact minimum pair distance (through the grid, with a
/// full scan in a step where no pair is within `MIN_DISTANCE_RANGE`); larger ones only
/// consider pairs within `MIN_DISTANCE_RANGE` (documented in `docs/scenario-format.md`).
const EXACT_MIN_DISTANCE_MAX: usize = 400;
const MIN_DISTANCE_RANGE: f64 = 50.0;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Metrics {
    pub steps: u64,
    pub time: f64,
    /// The controller's success criterion held at least once.
    pub reached: bool,
    pub time_to_reach: Option<f64>,
    /// It holds at the last step.
    pub final_reached: bool,
    /// First time the formation error fell below the formation tolerance.
    pub time_to_formation: Option<f64>,
    pub final_tracking_error: f64,
    pub mean_formation_error: f64,
    pub final_formation_error: f64,
    /// Smallest distance between two alive robots over the run (∞: never measured).
    pub min_robot_distance: f64,
    /// Number of times a pair came closer than the collision distance (2 × radius).
    pub robot_collisions: u64,
    /// Smallest centre-to-obstacle clearance of an alive robot over the run.
    pub min_obstacle_clearance: f64,
    /// Number of times a robot's clearance fell below its radius.
    pub obstacle_penetrations: u64,
    pub path_length: Vec<f64>,
    /// ∫ Σ_i |u_i|² dt over the run, with the applied (saturated) control.
    pub control_effort: f64,
    /// `(t, sizes)` each time the group sizes change (chapter 5; one group elsewhere).
    pub group_sizes: Vec<(f64, Vec<usize>)>,
    formation_sum: f64,
    formation_samples: u64,
    formation_tolerance: f64,
    last_pos: Vec<crate::math::Vec2>,
    colliding: Vec<(u32, u32)>,
    colliding_prev: Vec<(u32, u32)>,
    penetrating: Vec<bool>,
    sizes_now: Vec<usize>,
    near: Vec<u32>,
    grid: Grid,
    /// Jobs of a large world's pair scan.
    #[serde(skip)]
    par: ParLists,
    /// A large world's per-robot obstacle clearances, computed in parallel jobs.
    #[serde(skip)]
    clearance: Vec<f64>,
    /// The last step's closest pair (∞: none seen), to size the next step's query.
    #[serde(default = "infinite")]
    step_min: f64,
}

fn infinite() -> f64 {
    f64::INFINITY
}

impl Metrics {
    pub fn new(world: &World, formation_tolerance: f64) -> Self {
        let n = world.n_robots();
        Self {
            steps: 0,
            time: 0.0,
            reached: false,
            time_to_reach: None,
            final_reached: false,
            time_to_formation: None,
            final_tracking_error: f64::NAN,
            mean_formation_error: f64::NAN,
            final_formation_error: f64::NAN,
            min_robot_distance: f64::INFINITY,
            robot_collisions: 0,
            min_obstacle_clearance: f64::INFINITY,
            obstacle_penetrations: 0,
            path_length: vec![0.0; n],
            control_effort: 0.0,
            group_sizes: Vec::new(),
            formation_sum: 0.0,
            formation_samples: 0,
            formation_tolerance,
            last_pos: world.pos.clone(),
            colliding: Vec::new(),
            colliding_prev: Vec::new(),
            penetrating: vec![false; n],
            sizes_now: Vec::new(),
            near: Vec::new(),
            grid: Grid::default(),
            par: ParLists::default(),
            clearance: Vec::new(),
            step_min: f64::INFINITY,
        }
    }

    /// Starts over from the world's current (initial) state.
    pub fn reset(&mut self, world: &World, diag: &Diagnostics) {
        let tol = self.formation_tolerance;
        let (mut grid, mut near) = (std::mem::take(&mut self.grid), std::mem::take(&mut self.near));
        *self = Metrics::new(world, tol);
        grid.rebuild(&[], &[], 1.0);
        near.clear();
        self.grid = grid;
        self.near = near;
        self.observe(world, diag);
    }

    /// Accumulates one step (called after the world and the controller's update).
    pub fn record(&mut self, world: &World, diag: &Diagnostics) {
        self.steps = world.steps;
        self.time = world.t;
        let dt = world.spec.dt;
        for i in 0..world.n_robots() {
            self.path_length[i] += (world.pos[i] - self.last_pos[i]).norm();
            self.control_effort += world.applied_u[i].norm_squared() * dt;
        }
        self.last_pos.copy_from_slice(&world.pos);
        self.observe(world, diag);
    }

    fn observe(&mut self, world: &World, diag: &Diagnostics) {
        let t = world.t;
        self.final_tracking_error = diag.tracking_error;
        self.final_reached = diag.reached;
        if diag.reached && !self.reached {
            self.reached = true;
            self.time_to_reach = Some(t);
        }
        self.final_formation_error = diag.formation_error;
        if diag.formation_error.is_finite() {
            self.formation_sum += diag.formation_error;
            self.formation_samples += 1;
            self.mean_formation_error = self.formation_sum / self.formation_samples as f64;
            if self.time_to_formation.is_none() && diag.formation_error < self.formation_tolerance {
                self.time_to_formation = Some(t);
            }
        }
        self.pairs(world);
        self.obstacles(world);
        diag.group_sizes(&world.alive, &mut self.sizes_now);
        if self.group_sizes.last().is_none_or(|(_, s)| *s != self.sizes_now) {
            self.group_sizes.push((t, self.sizes_now.clone()));
        }
    }

    fn pairs(&mut self, world: &World) {
        let n = world.n_robots();
        let contact = 2.0 * world.spec.robot_radius;
        std::mem::swap(&mut self.colliding, &mut self.colliding_prev);
        self.colliding.clear();
        let exact = n <= EXACT_MIN_DISTANCE_MAX;
        let range = MIN_DISTANCE_RANGE.max(contact);
        if exact && use_brute(n, BRUTE_FORCE_MAX) {
            self.min_robot_distance = self.min_robot_distance.min(self.scan_pairs(world, contact, true));
        } else {
            // The pairs within `range` through the grid. Asked first within just above
            // the last step's closest distance (pairs move little in a step): if any pair
            // is that close, the closest pair and every collision (closer than contact <=
            // that radius) are among them, as within `range`; else `range` is queried. In
            // a swarm small enough for the exact minimum, a step with no pair within
            // `range` takes the minimum from a full scan instead.
            let first = (self.step_min * 1.1 + 1.0).clamp(contact, range);
            let mut local2 = self.pairs_within(world, first, contact);
            if local2 == f64::INFINITY && first < range {
                local2 = self.pairs_within(world, range, contact);
            }
            let mut local = local2.sqrt();
            self.step_min = local;
            if exact && local == f64::INFINITY {
                local = self.scan_pairs(world, contact, false);
            }
            self.min_robot_distance = self.min_robot_distance.min(local);
        }
        // Count onsets: pairs colliding now that were not colliding the step before.
        let mut k = 0;
        for p in &self.colliding {
            while k < self.colliding_prev.len() && self.colliding_prev[k] < *p {
                k += 1;
            }
            if k >= self.colliding_prev.len() || self.colliding_prev[k] != *p {
                self.robot_collisions += 1;
            }
        }
    }

    /// Pairs of alive robots within `r` through the grid, in the order of the full scan
    /// (i ascending, then j): the pairs closer than `contact` (<= r) go to `colliding`;
    /// returns the smallest squared distance (∞: no pair within r).
    fn pairs_within(&mut self, world: &World, r: f64, contact: f64) -> f64 {
        self.grid.rebuild(&world.pos, &world.alive, r);
        // Squared distances, one sqrt at the end (as in `scan_pairs`): |p_i - p_j| is
        // sqrt(|p_j - p_i|²) bit for bit (nalgebra's norm), and sqrt is monotonic.
        if ParLists::worth(world.n_robots()) {
            // Each robot's pairs in a parallel job, joined in robot order: the same list.
            let (grid, pos, alive, colliding) = (&self.grid, &world.pos, &world.alive, &mut self.colliding);
            let robot = |i: usize, _: &mut Vec<u32>, near: &mut Vec<u32>| {
                let mut m = f64::INFINITY;
                if alive[i] {
                    let start = near.len();
                    grid.visit(pos, alive, i, r, |j, d2| {
                        if j > i {
                            m = m.min(d2);
                            if crate::math::sqrt_below(d2, contact) {
                                near.push(j as u32);
                            }
                        }
                    });
                    near[start..].sort_unstable();
                }
                m
            };
            return self.par.build_min(world.n_robots(), robot, |i, near| colliding.extend(near.iter().map(|&j| (i as u32, j))));
        }
        let mut local2 = f64::INFINITY;
        let (grid, near) = (&self.grid, &mut self.near);
        for i in 0..world.n_robots() {
            if !world.alive[i] {
                continue;
            }
            near.clear();
            grid.visit(&world.pos, &world.alive, i, r, |j, d2| {
                if j > i {
                    local2 = local2.min(d2);
                    if crate::math::sqrt_below(d2, contact) {
                        near.push(j as u32);
                    }
                }
            });
            near.sort_unstable();
            self.colliding.extend(near.iter().map(|&j| (i as u32, j)));
        }
        local2
    }

    /// Smallest distance over all pairs of alive robots by a full scan; with `collide`
    /// also records the pairs closer than `contact`, in (i, j) order.
    fn scan_pairs(&mut self, world: &World, contact: f64, collide: bool) -> f64 {
        let n = world.n_robots();
        // Squared distances, one sqrt at the end: sqrt is monotonic and correctly
        // rounded, so sqrt(min d²) = min sqrt(d²) bit for bit.
        let mut min2 = f64::INFINITY;
        for i in 0..n {
            if !world.alive[i] {
                continue;
            }
            for j in i + 1..n {
                if world.alive[j] {
                    let d2 = (world.pos[i] - world.pos[j]).norm_squared();
                    min2 = min2.min(d2);
                    if collide && crate::math::sqrt_below(d2, contact) {
                        self.colliding.push((i as u32, j as u32));
                    }
                }
            }
        }
        min2.sqrt()
    }

    fn obstacles(&mut self, world: &World) {
        let r = world.spec.robot_radius;
        let n = world.n_robots();
        // A large world's clearances in parallel jobs, then taken in robot order as below.
        let parallel = ParLists::worth(n) && !world.spec.obstacles.is_empty();
        if parallel {
            self.clearance.resize(n, f64::INFINITY);
            each_robot(&mut self.clearance, |i| clearance(world, i));
        }
        for i in 0..n {
            if !world.alive[i] {
                self.penetrating[i] = false;
                continue;
            }
            let min_c = if parallel { self.clearance[i] } else { clearance(world, i) };
            self.min_obstacle_clearance = self.min_obstacle_clearance.min(min_c);
            let pen = min_c < r;
            if pen && !self.penetrating[i] {
                self.obstacle_penetrations += 1;
            }
            self.penetrating[i] = pen;
        }
    }
}

/// Robot i's smallest clearance from any obstacle (∞: none).
fn clearance(world: &World, i: usize) -> f64 {
    let mut min_c = f64::INFINITY;
    for (o, ob) in world.spec.obstacles.iter().enumerate() {
        // Exact minimum: an obstacle whose bounding box is farther than the
        // smallest clearance so far cannot lower it.
        if world.beyond(o, world.pos[i], min_c) {
            continue;
        }
        min_c = min_c.min(ob.clearance(world.pos[i], world.t));
    }
    min_c
}

#[cfg(test)]
mod tests {
    use crate::Sim;
    use crate::math::Vec2;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A swarm above the exact-minimum size: the closest pair within range and the
    /// collision onsets equal a scan of every pair, while pairs close in, spread out
    /// (no pair within the first query's radius) and collide; 500 robots in order, and
    /// 2100 on two threads (each robot's pairs in a parallel job).
    #[test]
    fn closest_pair_and_collisions_equal_a_full_scan() {
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for (n, steps) in [(500, 60), (2100, 12)] {
            assert_eq!(two.install(|| crate::world::lists::ParLists::worth(n)), n >= 2048);
            two.install(|| pairs_equal_a_full_scan(n, steps));
        }
    }

    /// A large world's obstacle clearances, computed in parallel jobs on two threads, give
    /// each robot's penetration flag, the onsets and the smallest clearance of a direct
    /// computation, while robots move into and out of two obstacles and some break.
    #[test]
    fn obstacle_clearances_on_two_threads_equal_a_direct_computation() {
        let n = 2100;
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        two.install(|| {
            assert!(crate::world::lists::ParLists::worth(n));
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let start: Vec<String> = (0..n).map(|i| format!("[{}.0, {}.0]", 40 * (i % 50), 40 * (i / 50))).collect();
            let text = format!(
                "name = \"m\"\nduration = 100.0\ncontroller = \"none\"\n[robots]\nradius = 1.5\npositions = [{}]\n\
                 [[obstacles]]\ncircle = {{ center = [-300.0, 0.0], radius = 10.0 }}\n[[obstacles]]\ncircle = {{ center = [-300.0, 400.0], radius = 10.0 }}\n",
                start.join(", ")
            );
            let mut sim = Sim::from_toml(&text, None).unwrap();
            let obstacles = sim.world.spec.obstacles.clone();
            let (r, mut want_min, mut want_onsets, mut was) = (sim.world.spec.robot_radius, f64::INFINITY, 0u64, vec![false; n]);
            for step in 0..8 {
                // Robots scattered over the two circles (about a fifth of them inside).
                let pos: Vec<Vec2> = (0..n)
                    .map(|i| {
                        let c = if i % 2 == 0 { Vec2::new(-300.0, 0.0) } else { Vec2::new(-300.0, 400.0) };
                        c + Vec2::new(rng.random_range(-25.0..25.0), rng.random_range(-25.0..25.0))
                    })
                    .collect();
                sim.world.pos.copy_from_slice(&pos);
                sim.world.alive[(step * 13) % n] = step % 3 != 0;
                sim.metrics.record(&sim.world, &sim.diag);
                for i in 0..n {
                    let c = obstacles.iter().map(|o| o.clearance(pos[i], sim.world.t)).fold(f64::INFINITY, f64::min);
                    let pen = sim.world.alive[i] && c < r;
                    if sim.world.alive[i] {
                        want_min = want_min.min(c);
                    }
                    want_onsets += (pen && !was[i]) as u64;
                    was[i] = pen;
                }
                assert_eq!(sim.metrics.penetrating, was, "step {step}");
                assert_eq!(sim.metrics.obstacle_penetrations, want_onsets, "step {step}");
                assert_eq!(sim.metrics.min_obstacle_clearance.to_bits(), want_min.to_bits(), "step {step}");
            }
            assert!(want_onsets > 0, "the test should see robots inside the obstacles");
        });
    }

    fn pairs_equal_a_full_scan(n: usize, steps: usize) {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        let start: Vec<String> = (0..n).map(|i| format!("[{}.0, {}.0]", 40 * (i % 25), 40 * (i / 25))).collect();
        let text = format!("name = \"m\"\nduration = 100.0\ncontroller = \"none\"\n[robots]\nradius = 1.5\npositions = [{}]\n", start.join(", "));
        let mut sim = Sim::from_toml(&text, None).unwrap();
        let contact = 2.0 * sim.world.spec.robot_radius;
        let (mut want_min, mut want_hits, mut prev) = (f64::INFINITY, 0u64, Vec::<(usize, usize)>::new());
        for step in 0..steps {
            // Spread (spacing 40..160 m, nothing within 50 m at times) or jittered with a few close pairs.
            let spacing = [40.0, 160.0, 12.0, 4.0][step % 4];
            let pos: Vec<Vec2> = (0..n)
                .map(|i| Vec2::new(spacing * (i % 25) as f64 + rng.random_range(-2.0..2.0), spacing * (i / 25) as f64 + rng.random_range(-2.0..2.0)))
                .collect();
            sim.world.pos.copy_from_slice(&pos);
            sim.world.alive[(step * 7) % n] = step % 3 != 0;
            sim.metrics.record(&sim.world, &sim.diag);
            let mut now: Vec<(usize, usize)> = Vec::new();
            for i in 0..n {
                for j in i + 1..n {
                    if sim.world.alive[i] && sim.world.alive[j] {
                        let d = (pos[i] - pos[j]).norm();
                        if d <= super::MIN_DISTANCE_RANGE {
                            want_min = want_min.min(d);
                        }
                        if d < contact {
                            now.push((i, j));
                        }
                    }
                }
            }
            want_hits += now.iter().filter(|p| !prev.contains(p)).count() as u64;
            prev = now;
            assert_eq!(sim.metrics.min_robot_distance.to_bits(), want_min.to_bits(), "step {step}");
            assert_eq!(sim.metrics.robot_collisions, want_hits, "step {step}");
        }
        assert!(want_hits > 0, "the test should see collisions");
    }
}
