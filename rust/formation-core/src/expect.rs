//! Expectations: what the dissertation reports for an experiment, declared in the
//! scenario's `[[expect]]` tables and checked on a run — one mechanism for the tests,
//! the CLI's `reproduce` report and users' own scenarios.
//!
//! The tolerance rule: a claim holds when its statistic is within
//! `max(floor, 10 % of |reported|)` of the reported number, the floor being 10 s for
//! times, 2 m for distances, 0.1 m/s for speeds and 0.05 rad for angles; counts (robots,
//! groups, collisions, hand-overs) hold exactly. `compare` says which side counts.

use serde::{Deserialize, Serialize};

use crate::controller::{Diagnostics, Role};
use crate::field::hold_heading::heading_error;
use crate::math::{Vec2, cross};
use crate::metrics::Metrics;
use crate::scenario::{Compare, ExpectConfig, Quantity, Stat};
use crate::world::World;

/// The unit of an expectation's statistic, which picks its tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    Seconds,
    Metres,
    MetresPerSecond,
    Radians,
    Count,
}

impl Unit {
    /// The absolute floor of the tolerance.
    pub fn floor(self) -> f64 {
        match self {
            Unit::Seconds => 10.0,
            Unit::Metres => 2.0,
            Unit::MetresPerSecond => 0.1,
            Unit::Radians => 0.05,
            Unit::Count => 0.0,
        }
    }

    /// The tolerance relative to the reported number.
    pub fn relative(self) -> f64 {
        if self == Unit::Count { 0.0 } else { 0.1 }
    }

    pub fn symbol(self) -> &'static str {
        match self {
            Unit::Seconds => "s",
            Unit::Metres => "m",
            Unit::MetresPerSecond => "m/s",
            Unit::Radians => "rad",
            Unit::Count => "",
        }
    }
}

/// The unit of `e`'s statistic: seconds for the time statistics, a count for `changes`,
/// else the quantity's own.
pub fn unit(e: &ExpectConfig) -> Unit {
    use Quantity as Q;
    match e.stat {
        Stat::FirstTimeBelow | Stat::FirstTimeAbove | Stat::LastTimeAbove | Stat::LastTimeBelow | Stat::FirstChange => return Unit::Seconds,
        Stat::Changes => return Unit::Count,
        _ => {}
    }
    match e.quantity {
        Q::MaxSpeed | Q::RobotSpeed | Q::TargetRelativeSpeed => Unit::MetresPerSecond,
        Q::HeadingError | Q::LineAngle => Unit::Radians,
        Q::Leader
        | Q::GroupSize
        | Q::Groups
        | Q::FreeRobots
        | Q::Member
        | Q::RotationDirection
        | Q::Collisions
        | Q::Penetrations
        | Q::NodeAssignment
        | Q::Reached
        | Q::LinkComponents => Unit::Count,
        _ => Unit::Metres,
    }
}

/// The tolerance of a reported number `x` in `unit`: `max(floor, 10 % |x|)` (0 for counts).
pub fn tolerance(x: f64, unit: Unit) -> f64 {
    unit.floor().max(unit.relative() * x.abs())
}

/// The bounds `e` sets on its statistic: from `reported` by the tolerance rule, else its
/// explicit `min` / `max`.
pub fn bounds(e: &ExpectConfig) -> (Option<f64>, Option<f64>) {
    match e.reported {
        Some(x) => {
            let t = tolerance(x, unit(e));
            match e.compare {
                Compare::About => (Some(x - t), Some(x + t)),
                Compare::AtMost => (None, Some(x + t)),
                Compare::AtLeast => (Some(x - t), None),
            }
        }
        None => (e.min, e.max),
    }
}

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
    /// The source's number, how it is compared, and its tolerance (None for a claim
    /// bounded by explicit `min` / `max`).
    pub reported: Option<f64>,
    pub compare: Compare,
    pub tolerance: Option<f64>,
    pub unit: Unit,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The tolerance the claim would need to hold on this run (None: it holds, or the
    /// statistic is undefined, or there is no reported number).
    pub needed: Option<f64>,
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
    let (min, max) = bounds(e);
    let pass = measured.is_some_and(|m| min.is_none_or(|lo| m >= lo) && max.is_none_or(|hi| m <= hi));
    let u = unit(e);
    let needed = match (e.reported, measured) {
        (Some(x), Some(m)) if !pass => Some(match e.compare {
            Compare::About => (m - x).abs(),
            Compare::AtMost => m - x,
            Compare::AtLeast => x - m,
        }),
        _ => None,
    };
    Outcome {
        claim: e.claim.clone(),
        source: e.source.clone(),
        note: e.note.clone(),
        measure: describe(e),
        measured,
        reported: e.reported,
        compare: e.compare,
        tolerance: e.reported.map(|x| tolerance(x, u)),
        unit: u,
        min,
        max,
        needed,
        pass,
    }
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
        Quantity::MinRobotDistance => pair_distances(e, w).fold(f64::NAN, f64::min),
        Quantity::MaxRobotDistance => pair_distances(e, w).fold(f64::NAN, f64::max),
        Quantity::LinkComponents => link_components(w, d),
        Quantity::Reached => f64::from(u8::from(d.reached)),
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

/// The distances between every two alive robots of the subset.
fn pair_distances<'a>(e: &'a ExpectConfig, w: &'a World) -> impl Iterator<Item = f64> + 'a {
    subset(e, w).enumerate().flat_map(move |(k, i)| subset(e, w).skip(k + 1).map(move |j| (w.pos[i] - w.pos[j]).norm()))
}

/// Connected parts of the link graph over the alive robots (NaN without link sets).
fn link_components(w: &World, d: &Diagnostics) -> f64 {
    let n = w.n_robots();
    if d.neighbour_start.len() != n + 1 {
        return f64::NAN;
    }
    // Union-find over the robots (the checker runs beside the step, not in it).
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    for i in (0..n).filter(|&i| w.alive[i]) {
        for &j in &d.neighbours[d.neighbour_start[i] as usize..d.neighbour_start[i + 1] as usize] {
            let (a, b) = (root(&mut parent, i), root(&mut parent, j as usize));
            if a != b && w.alive[j as usize] {
                parent[a] = b;
            }
        }
    }
    (0..n).filter(|&i| w.alive[i] && root(&mut parent, i) == i).count() as f64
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
