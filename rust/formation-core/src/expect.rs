//! Expectations: what the dissertation reports for an experiment, declared in the
//! scenario's `[[expect]]` tables and checked on a run — one mechanism for the tests,
//! the CLI's `reproduce` report and users' own scenarios.

use serde::{Deserialize, Serialize};

use crate::controller::{Diagnostics, Role};
use crate::field::hold_heading::heading_error;
use crate::math::{Vec2, cross};
use crate::metrics::Metrics;
use crate::scenario::{ExpectConfig, Quantity, Stat};
use crate::world::World;

/// The result of one expectation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    pub claim: String,
    pub source: String,
    pub note: String,
    /// e.g. "max of tracking_error over [320, 400] s".
    pub measure: String,
    /// None when the statistic is undefined (e.g. the level was never crossed).
    pub measured: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub pass: bool,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct Acc {
    n: u64,
    sum: f64,
    min: f64,
    max: f64,
    last: Option<f64>,
    first: Option<f64>,
    changes: u64,
    first_change: Option<f64>,
    first_below: Option<f64>,
    first_above: Option<f64>,
    last_above: Option<f64>,
    last_below: Option<f64>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checker {
    specs: Vec<ExpectConfig>,
    accs: Vec<Acc>,
}

impl Checker {
    pub fn new(specs: &[ExpectConfig]) -> Self {
        let accs = specs.iter().map(|_| Acc { min: f64::INFINITY, max: f64::NEG_INFINITY, ..Acc::default() }).collect();
        Self { specs: specs.to_vec(), accs }
    }

    /// Simulated time needed to decide every expectation (the latest window end; the
    /// full `duration` if a window is open-ended).
    pub fn horizon(specs: &[ExpectConfig], duration: f64) -> f64 {
        specs.iter().map(|e| e.window.map_or(duration, |w| w[1].min(duration))).fold(0.0, f64::max)
    }

    /// Feeds the state after a step (or the initial state).
    pub fn observe(&mut self, world: &World, diag: &Diagnostics, metrics: &Metrics) {
        let t = world.t;
        for (e, acc) in self.specs.iter().zip(self.accs.iter_mut()) {
            if let Some([a, b]) = e.window
                && (t < a - 1e-9 || t > b + 1e-9)
            {
                continue;
            }
            let q = quantity(e, world, diag, metrics);
            if !q.is_finite() {
                continue;
            }
            acc.n += 1;
            acc.sum += q;
            acc.min = acc.min.min(q);
            acc.max = acc.max.max(q);
            if acc.first.is_none() {
                acc.first = Some(q);
            }
            if let Some(prev) = acc.last
                && prev != q
            {
                acc.changes += 1;
                acc.first_change.get_or_insert(t);
            }
            acc.last = Some(q);
            if let Some(l) = e.level {
                if q < l {
                    acc.first_below.get_or_insert(t);
                    acc.last_below = Some(t);
                }
                if q > l {
                    acc.first_above.get_or_insert(t);
                    acc.last_above = Some(t);
                }
            }
        }
    }

    pub fn outcomes(&self) -> Vec<Outcome> {
        self.specs.iter().zip(&self.accs).map(|(e, a)| outcome(e, a)).collect()
    }
}

fn outcome(e: &ExpectConfig, a: &Acc) -> Outcome {
    let has = a.n > 0;
    let measured = match e.stat {
        Stat::Max => has.then_some(a.max),
        Stat::Min => has.then_some(a.min),
        Stat::Mean => has.then(|| a.sum / a.n as f64),
        Stat::Final => a.last,
        Stat::FirstTimeBelow => a.first_below,
        Stat::FirstTimeAbove => a.first_above,
        Stat::LastTimeAbove => a.last_above,
        Stat::LastTimeBelow => a.last_below,
        Stat::Changes => has.then_some(a.changes as f64),
        Stat::FirstChange => a.first_change,
    };
    let pass = measured.is_some_and(|m| e.min.is_none_or(|lo| m >= lo) && e.max.is_none_or(|hi| m <= hi));
    Outcome { claim: e.claim.clone(), source: e.source.clone(), note: e.note.clone(), measure: describe(e), measured, min: e.min, max: e.max, pass }
}

fn describe(e: &ExpectConfig) -> String {
    let stat = serde_plain(&e.stat);
    let mut q = serde_plain(&e.quantity);
    if let Some(r) = e.robot {
        q.push_str(&format!("[robot {r}]"));
    }
    if let Some(set) = &e.robots {
        q.push_str(&format!("[robots {set:?}]"));
    }
    if let Some(g) = e.group {
        q.push_str(&format!("[group {g}]"));
    }
    if let Some(s) = e.spacing {
        q.push_str(&format!("[from {s} m]"));
    }
    if let Some(a) = e.angle {
        q.push_str(&format!("[from {a:.4} rad]"));
    }
    let level = e.level.map(|l| format!(" {l}")).unwrap_or_default();
    let window = e.window.map(|[a, b]| format!(" over [{a}, {b}] s")).unwrap_or_default();
    format!("{stat}{level} of {q}{window}")
}

fn serde_plain<T: Serialize>(v: &T) -> String {
    serde_json::to_value(v).ok().and_then(|j| j.as_str().map(str::to_string)).unwrap_or_default()
}

fn target_of(world: &World, diag: &Diagnostics, robot: usize) -> Option<usize> {
    let g = diag.group.get(robot).copied().unwrap_or(0);
    if g >= 0 && (g as usize) < world.targets.len() && world.targets[g as usize].present { Some(g as usize) } else { world.first_present_target() }
}

/// The per-step value of an expectation's quantity (NaN when undefined now).
fn quantity(e: &ExpectConfig, w: &World, d: &Diagnostics, m: &Metrics) -> f64 {
    let r = e.robot.unwrap_or(0);
    let alive = |i: usize| w.alive[i];
    match e.quantity {
        Quantity::TrackingError => d.tracking_error,
        Quantity::FormationError => d.formation_error,
        Quantity::TargetDistance => match w.first_present_target() {
            Some(k) => (d.tracking_point - w.targets[k].pos).norm(),
            None => f64::NAN,
        },
        Quantity::RobotTargetDistance => match target_of(w, d, r) {
            Some(k) if alive(r) => (w.pos[r] - w.targets[k].pos).norm(),
            _ => f64::NAN,
        },
        Quantity::MaxSpeed => (0..w.n_robots()).filter(|&i| alive(i)).map(|i| w.vel[i].norm()).fold(f64::NAN, f64::max),
        Quantity::RobotSpeed => {
            if alive(r) {
                w.vel[r].norm()
            } else {
                f64::NAN
            }
        }
        Quantity::MinRobotDistance => {
            let n = w.n_robots();
            let mut best = f64::NAN;
            for i in 0..n {
                for j in i + 1..n {
                    if alive(i) && alive(j) {
                        best = best.min((w.pos[i] - w.pos[j]).norm());
                    }
                }
            }
            best
        }
        Quantity::MaxRobotDistance => {
            let n = w.n_robots();
            (0..n)
                .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
                .filter(|&(i, j)| alive(i) && alive(j))
                .map(|(i, j)| (w.pos[i] - w.pos[j]).norm())
                .fold(f64::NAN, f64::max)
        }
        Quantity::MinObstacleClearance => (0..w.n_robots())
            .filter(|&i| alive(i))
            .flat_map(|i| w.spec.obstacles.iter().map(move |o| (i, o)))
            .map(|(i, o)| o.clearance(w.pos[i], w.t))
            .fold(f64::NAN, f64::min),
        Quantity::Leader => {
            let l = match e.group {
                Some(g) => d.group_leader.get(g).copied().unwrap_or(-1),
                None => d.leader,
            };
            if l >= 0 { l as f64 } else { f64::NAN }
        }
        Quantity::GroupSize => {
            let g = e.group.unwrap_or(0) as i32;
            (0..w.n_robots()).filter(|&i| alive(i) && d.group[i] == g).count() as f64
        }
        Quantity::Groups => {
            let mut seen = 0u64;
            for i in 0..w.n_robots() {
                if alive(i) && (0..64).contains(&d.group[i]) {
                    seen |= 1 << d.group[i];
                }
            }
            seen.count_ones() as f64
        }
        Quantity::FreeRobots => (0..w.n_robots()).filter(|&i| alive(i) && d.role[i] == Role::Free).count() as f64,
        Quantity::Member => {
            if alive(r) {
                f64::from(u8::from(d.role[r] != Role::Free))
            } else {
                f64::NAN
            }
        }
        Quantity::RAlphaK => d.r_alpha_k,
        Quantity::RotationDirection => d.rot_dir.iter().map(|c| *c as f64).sum(),
        Quantity::Collisions => m.robot_collisions as f64,
        Quantity::Penetrations => m.obstacle_penetrations as f64,
        Quantity::CentroidX => centroid(e, w).map_or(f64::NAN, |c| c.x),
        Quantity::CentroidY => centroid(e, w).map_or(f64::NAN, |c| c.y),
        Quantity::SpacingDeviation => {
            let s = e.spacing.unwrap_or(0.0);
            subset(e, w).map(|i| (nearest(e, w, i) - s).abs()).fold(f64::NAN, f64::max)
        }
        Quantity::NeighbourDistance => {
            if alive(r) {
                nearest(e, w, r)
            } else {
                f64::NAN
            }
        }
        Quantity::TargetRelativeSpeed => match target_of(w, d, r) {
            Some(k) if alive(r) => (w.vel[r] - w.targets[k].vel).norm(),
            _ => f64::NAN,
        },
        Quantity::HeadingError => match usize::try_from(d.leader).ok().and_then(|l| Some((l, target_of(w, d, l)?))) {
            Some((l, k)) if l < w.n_robots() && alive(l) => heading_error(w.pos[l], w.targets[k].pos, e.angle.unwrap_or(0.0)),
            _ => f64::NAN,
        },
        Quantity::LineAngle => match node_line(d) {
            Some((_, u)) => {
                let a = (u.y.atan2(u.x) - e.angle.unwrap_or(0.0)).rem_euclid(std::f64::consts::PI);
                a.min(std::f64::consts::PI - a)
            }
            None => f64::NAN,
        },
        Quantity::LineDeviation => match node_line(d) {
            Some((p0, u)) => (0..w.n_robots()).filter(|&i| alive(i)).map(|i| cross(u, w.pos[i] - p0).abs()).fold(f64::NAN, f64::max),
            None => f64::NAN,
        },
        Quantity::NodeAssignment => {
            // FNV-1a over (robot, node) of the alive robots, kept to f64's 53 exact bits.
            let mut h: u64 = 0xcbf2_9ce4_8422_2325;
            for (i, node) in d.node.iter().enumerate().filter(|&(i, _)| alive(i)) {
                for v in [i as u64, *node as u64] {
                    h = (h ^ v).wrapping_mul(0x0100_0000_01b3);
                }
            }
            (h >> 11) as f64
        }
    }
}

/// The alive robots of `robots` (every robot when not given), without allocating.
fn subset<'a>(e: &'a ExpectConfig, w: &'a World) -> impl Iterator<Item = usize> + 'a {
    let (list, all) = match &e.robots {
        Some(r) => (r.as_slice(), 0),
        None => (&[][..], w.n_robots()),
    };
    list.iter().copied().chain(0..all).filter(move |&i| w.alive[i])
}

fn centroid(e: &ExpectConfig, w: &World) -> Option<Vec2> {
    let (sum, k) = subset(e, w).fold((Vec2::zeros(), 0usize), |(s, k), i| (s + w.pos[i], k + 1));
    (k > 0).then(|| sum / k as f64)
}

/// Distance from robot `i` to its nearest other robot of the subset (NaN if none).
fn nearest(e: &ExpectConfig, w: &World, i: usize) -> f64 {
    subset(e, w).filter(|&j| j != i).map(|j| (w.pos[i] - w.pos[j]).norm()).fold(f64::NAN, f64::min)
}

/// Node 0 and the unit direction from node 1 to node 0, if the nodes are distinct.
fn node_line(d: &Diagnostics) -> Option<(Vec2, Vec2)> {
    let (p0, p1) = (*d.nodes.first()?, *d.nodes.get(1)?);
    let h = p0 - p1;
    let len = h.norm();
    (len > 1e-9 && len.is_finite()).then(|| (p0, h / len))
}

#[cfg(test)]
mod tests {
    use crate::{Action, Sim, scenario};

    const BASE: &str = r#"
name = "q"
duration = 1.0
controller = "none"
[robots]
positions = [[0.0, 0.0], [20.0, 0.0], [0.0, 30.0]]
[[targets]]
start = [100.0, 0.0]
velocity = [1.0, 0.0]
"#;

    /// Measured values at t = 0 of `[[expect]]` tables (quantity and extra keys).
    fn measure(tables: &[&str]) -> Vec<Option<f64>> {
        let mut text = BASE.to_string();
        for t in tables {
            text.push_str(&format!("[[expect]]\nclaim = \"c\"\nstat = \"max\"\nwindow = [0.0, 0.0]\nmin = -1e9\n{t}\n"));
        }
        let mut sim = Sim::from_toml(&text, None).unwrap();
        let mut c = super::Checker::new(&sim.config.expect);
        c.observe(&sim.world, &sim.diag, &sim.metrics);
        sim.step(Action::Avf).unwrap();
        c.observe(&sim.world, &sim.diag, &sim.metrics);
        c.outcomes().into_iter().map(|o| o.measured).collect()
    }

    #[test]
    fn geometric_quantities_on_a_known_triangle() {
        let got = measure(&[
            "quantity = \"centroid_x\"",
            "quantity = \"centroid_y\"",
            "quantity = \"centroid_x\"\nrobots = [0, 1]",
            "quantity = \"spacing_deviation\"\nspacing = 20.0",
            "quantity = \"spacing_deviation\"\nspacing = 20.0\nrobots = [0, 1]",
            "quantity = \"neighbour_distance\"\nrobot = 2",
            "quantity = \"neighbour_distance\"\nrobot = 2\nrobots = [1, 2]",
            "quantity = \"max_robot_distance\"",
            "quantity = \"target_relative_speed\"\nrobot = 0",
        ]);
        let hyp = (20.0f64 * 20.0 + 30.0 * 30.0).sqrt();
        let want = [20.0 / 3.0, 10.0, 10.0, 10.0, 0.0, 30.0, hyp, hyp, 1.0];
        for (k, (g, w)) in got.iter().zip(want).enumerate() {
            assert!((g.unwrap() - w).abs() < 1e-9, "table {k}: {g:?} != {w}");
        }
        // No controller, no nodes: the line quantities are undefined, so they fail.
        assert_eq!(measure(&["quantity = \"line_angle\"\nangle = 0.0"]), vec![None]);
    }

    #[test]
    fn parameters_are_checked() {
        for (table, error) in [
            ("quantity = \"spacing_deviation\"", "expect[0].spacing: required"),
            ("quantity = \"centroid_x\"\nrobots = [0, 7]", "expect[0].robots"),
            ("quantity = \"tracking_error\"\nrobots = [0, 1]", "expect[0].robots: only allowed"),
            ("quantity = \"neighbour_distance\"\nrobot = 1\nrobots = [1]", "at least 1 robot(s) other than"),
            ("quantity = \"heading_error\"", "expect[0].angle: required"),
            ("quantity = \"max_speed\"\nangle = 1.0", "expect[0].angle: only allowed"),
            ("quantity = \"node_assignment\"", "expect[0].stat: node_assignment is a fingerprint"),
            ("quantity = \"leader\"\ngroup = 3", "expect[0].group"),
        ] {
            let text = format!("{BASE}[[expect]]\nclaim = \"c\"\nmax = 1.0\n{table}\n");
            let e = scenario::parse(&text).expect_err(table).to_string();
            assert!(e.contains(error), "{table}: {e}");
        }
    }
}
