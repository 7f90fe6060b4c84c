//! Range checks on a parsed scenario. Each error names the field by its path and states
//! the allowed values; `mod.rs` adds the line.

use super::config::*;
use crate::error::{CoreError, Result};
use crate::math::{Vec2, vec2};
use crate::world::grid::Grid;
use crate::world::obstacle::{is_convex_ccw, signed_area};

fn fmt_p(p: &P2) -> String {
    format!("[{}, {}]", p[0], p[1])
}

fn finite(path: &str, x: f64) -> Result<()> {
    if x.is_finite() { Ok(()) } else { Err(CoreError::bad_value(path, x, "must be a finite number")) }
}

fn positive(path: &str, x: f64) -> Result<()> {
    finite(path, x)?;
    if x > 0.0 { Ok(()) } else { Err(CoreError::bad_value(path, x, "must be > 0")) }
}

fn non_negative(path: &str, x: f64) -> Result<()> {
    finite(path, x)?;
    if x >= 0.0 { Ok(()) } else { Err(CoreError::bad_value(path, x, "must be >= 0")) }
}

/// Largest coordinate (m) or velocity component (m/s) a scenario may give: squared
/// norms and sums of such values stay finite (1e308 would overflow to inf, then NaN).
pub const MAX_MAGNITUDE: f64 = 1e12;

fn point(path: &str, p: &P2) -> Result<()> {
    if p.iter().all(|v| v.is_finite() && v.abs() <= MAX_MAGNITUDE) {
        Ok(())
    } else {
        Err(CoreError::bad_value(path, fmt_p(p), format!("both coordinates must be finite numbers in [-{MAX_MAGNITUDE:e}, {MAX_MAGNITUDE:e}]")))
    }
}

pub fn validate(c: &ScenarioConfig) -> Result<()> {
    if c.name.trim().is_empty() {
        return Err(CoreError::bad_value("name", "\"\"", "must be a non-empty string"));
    }
    positive("dt", c.dt)?;
    if c.dt > 10.0 {
        return Err(CoreError::bad_value("dt", c.dt, "must be in (0, 10] s"));
    }
    positive("duration", c.duration)?;
    let n = robots(&c.robots)?;
    if c.targets.is_empty() && c.controller != ControllerKind::None {
        return Err(CoreError::config("targets", format!("controller \"{}\" needs at least one [[targets]] table", c.controller.name())));
    }
    for (i, t) in c.targets.iter().enumerate() {
        target(&format!("targets[{i}]"), t)?;
    }
    if c.controller != ControllerKind::None && !c.targets.iter().any(|t| t.appear_at == 0.0) {
        return Err(CoreError::config("targets", "at least one target must be present at t = 0 (appear_at = 0)"));
    }
    for (i, o) in c.obstacles.iter().enumerate() {
        obstacle(&format!("obstacles[{i}]"), o)?;
    }
    if let Some(f) = &c.formation {
        formation(f)?;
    }
    non_negative("noise.position_std", c.noise.position_std)?;
    non_negative("noise.velocity_std", c.noise.velocity_std)?;
    options(&c.options, n)?;
    crate::controller::check_gains(c.controller, &c.gains)?;
    if !c.robots.allow_overlap {
        start_clear(c)?;
    }
    for (i, f) in c.figure.snapshots.iter().enumerate() {
        non_negative(&format!("figure.snapshots[{i}]"), *f)?;
    }
    for (i, e) in c.expect.iter().enumerate() {
        expect(&format!("expect[{i}]"), e, n, c.targets.len())?;
    }
    Ok(())
}

fn expect(path: &str, e: &ExpectConfig, n: usize, targets: usize) -> Result<()> {
    use Quantity as Q;
    use Stat as S;
    if let Some([a, b]) = e.window {
        non_negative(&format!("{path}.window[0]"), a)?;
        finite(&format!("{path}.window[1]"), b)?;
        if b < a {
            return Err(CoreError::bad_value(format!("{path}.window[1]"), b, format!("must be >= window[0] = {a}")));
        }
    }
    let needs_robot = matches!(e.quantity, Q::RobotTargetDistance | Q::RobotSpeed | Q::Member | Q::NeighbourDistance | Q::TargetRelativeSpeed);
    match (needs_robot, e.robot) {
        (true, None) => return Err(CoreError::config(format!("{path}.robot"), format!("required for quantity {:?} (a robot index in 0..{n})", e.quantity))),
        (true, Some(r)) if r >= n => return Err(CoreError::bad_value(format!("{path}.robot"), r, format!("must be a robot index in 0..{n}"))),
        (false, Some(_)) => {
            return Err(CoreError::config(
                format!("{path}.robot"),
                "only allowed with robot_target_distance, robot_speed, member, neighbour_distance or target_relative_speed",
            ));
        }
        _ => {}
    }
    if let Some(set) = &e.robots {
        expect_robots(path, e, set, n)?;
    }
    let group_ok = matches!(e.quantity, Q::GroupSize | Q::Leader);
    match (e.quantity == Q::GroupSize, group_ok, e.group) {
        (true, _, None) => return Err(CoreError::config(format!("{path}.group"), format!("required for group_size (a target index in 0..{targets})"))),
        (_, true, Some(g)) if g >= targets => return Err(CoreError::bad_value(format!("{path}.group"), g, format!("must be a target index in 0..{targets}"))),
        (_, false, Some(_)) => return Err(CoreError::config(format!("{path}.group"), "only allowed with group_size or leader")),
        _ => {}
    }
    match (e.quantity == Q::SpacingDeviation, e.spacing) {
        (true, None) => return Err(CoreError::config(format!("{path}.spacing"), "required for spacing_deviation (m, > 0)")),
        (true, Some(s)) => positive(&format!("{path}.spacing"), s)?,
        (false, Some(_)) => return Err(CoreError::config(format!("{path}.spacing"), "only allowed with spacing_deviation")),
        _ => {}
    }
    match (matches!(e.quantity, Q::HeadingError | Q::LineAngle), e.angle) {
        (true, None) => return Err(CoreError::config(format!("{path}.angle"), format!("required for quantity {:?} (rad from +x)", e.quantity))),
        (true, Some(a)) => finite(&format!("{path}.angle"), a)?,
        (false, Some(_)) => return Err(CoreError::config(format!("{path}.angle"), "only allowed with heading_error or line_angle")),
        _ => {}
    }
    if e.quantity == Q::NodeAssignment && !matches!(e.stat, S::Changes | S::FirstChange) {
        return Err(CoreError::config(format!("{path}.stat"), "node_assignment is a fingerprint: only `changes` or `first_change` apply"));
    }
    let needs_level = matches!(e.stat, S::FirstTimeBelow | S::FirstTimeAbove | S::LastTimeAbove | S::LastTimeBelow);
    match (needs_level, e.level) {
        (true, None) => return Err(CoreError::config(format!("{path}.level"), "required for first_time_* / last_time_* statistics")),
        (true, Some(l)) => finite(&format!("{path}.level"), l)?,
        (false, Some(_)) => return Err(CoreError::config(format!("{path}.level"), "only allowed with first_time_* / last_time_* statistics")),
        _ => {}
    }
    if let Some(x) = e.reported {
        finite(&format!("{path}.reported"), x)?;
        if e.min.is_some() || e.max.is_some() {
            return Err(CoreError::config(path, "give `reported` (the bound follows by the tolerance rule) or `min` / `max`, not both"));
        }
    } else if e.compare != Compare::About {
        return Err(CoreError::config(format!("{path}.compare"), "only allowed with `reported`"));
    } else if e.min.is_none() && e.max.is_none() {
        return Err(CoreError::config(path, "give `reported`, or `min`, `max` or both: an expectation without a bound cannot fail"));
    }
    for (k, v) in [("min", e.min), ("max", e.max)] {
        if let Some(v) = v {
            finite(&format!("{path}.{k}"), v)?;
        }
    }
    if let (Some(a), Some(b)) = (e.min, e.max)
        && b < a
    {
        return Err(CoreError::bad_value(format!("{path}.max"), b, format!("must be >= min = {a}")));
    }
    Ok(())
}

/// `robots` of a subset quantity: indices in range, enough of them for the quantity.
fn expect_robots(path: &str, e: &ExpectConfig, set: &[usize], n: usize) -> Result<()> {
    use Quantity as Q;
    if !matches!(e.quantity, Q::CentroidX | Q::CentroidY | Q::SpacingDeviation | Q::NeighbourDistance | Q::MinRobotDistance | Q::MaxRobotDistance) {
        return Err(CoreError::config(
            format!("{path}.robots"),
            "only allowed with centroid_x, centroid_y, spacing_deviation, neighbour_distance, min_robot_distance or max_robot_distance",
        ));
    }
    if let Some(r) = set.iter().find(|&&r| r >= n) {
        return Err(CoreError::bad_value(format!("{path}.robots"), r, format!("must list robot indices in 0..{n}")));
    }
    if let Some((k, r)) = set.iter().enumerate().find(|(k, r)| set[..*k].contains(r)) {
        return Err(CoreError::bad_value(format!("{path}.robots[{k}]"), r, "must list each robot once"));
    }
    let others = set.iter().filter(|&&r| Some(r) != e.robot).count();
    let need = if matches!(e.quantity, Q::SpacingDeviation | Q::MinRobotDistance | Q::MaxRobotDistance) { 2 } else { 1 };
    if others < need {
        return Err(CoreError::config(format!("{path}.robots"), format!("must list at least {need} robot(s) other than `robot`")));
    }
    Ok(())
}

fn robots(r: &RobotsConfig) -> Result<usize> {
    let n = match (&r.positions, &r.spawn) {
        (Some(_), Some(_)) | (None, None) => {
            return Err(CoreError::config("robots", "give exactly one of `positions` or `spawn`"));
        }
        (Some(p), None) => {
            if p.is_empty() {
                return Err(CoreError::bad_value("robots.positions", "[]", "must list at least one [x, y]"));
            }
            for (i, q) in p.iter().enumerate() {
                point(&format!("robots.positions[{i}]"), q)?;
            }
            p.len()
        }
        (None, Some(s)) => {
            if s.count == 0 {
                return Err(CoreError::bad_value("robots.spawn.count", 0, "must be >= 1"));
            }
            point("robots.spawn.min", &s.min)?;
            point("robots.spawn.max", &s.max)?;
            if !(s.min[0] <= s.max[0] && s.min[1] <= s.max[1]) {
                return Err(CoreError::bad_value("robots.spawn.max", fmt_p(&s.max), "must be >= spawn.min in both coordinates"));
            }
            non_negative("robots.spawn.min_separation", s.min_separation)?;
            s.count
        }
    };
    positive("robots.max_speed", r.max_speed)?;
    positive("robots.max_accel", r.max_accel)?;
    non_negative("robots.radius", r.radius)?;
    for (i, b) in r.breaks.iter().enumerate() {
        if b.robot >= n {
            return Err(CoreError::bad_value(format!("robots.breaks[{i}].robot"), b.robot, format!("must be a robot index in 0..{n}")));
        }
        non_negative(&format!("robots.breaks[{i}].at"), b.at)?;
    }
    Ok(n)
}

fn target(path: &str, t: &TargetConfig) -> Result<()> {
    non_negative(&format!("{path}.appear_at"), t.appear_at)?;
    if let Some(d) = t.disappear_at {
        finite(&format!("{path}.disappear_at"), d)?;
        if d <= t.appear_at {
            return Err(CoreError::bad_value(format!("{path}.disappear_at"), d, format!("must be > appear_at = {}", t.appear_at)));
        }
    }
    if let Some(s) = &t.start {
        point(&format!("{path}.start"), s)?;
    }
    if let Some(w) = &t.waypoints {
        if t.velocity.is_some() || t.sine.is_some() {
            return Err(CoreError::config(path, "`waypoints` cannot be combined with `velocity` or `sine`"));
        }
        if w.is_empty() {
            return Err(CoreError::bad_value(format!("{path}.waypoints"), "[]", "must list at least one [x, y]"));
        }
        for (i, q) in w.iter().enumerate() {
            point(&format!("{path}.waypoints[{i}]"), q)?;
        }
        match t.speed {
            Some(s) => positive(&format!("{path}.speed"), s)?,
            None => return Err(CoreError::config(format!("{path}.speed"), "required with `waypoints` (m/s, > 0)")),
        }
    } else {
        if t.start.is_none() {
            return Err(CoreError::config(format!("{path}.start"), "required (the position [x, y] at appear_at) unless `waypoints` is given"));
        }
        if t.speed.is_some() {
            return Err(CoreError::config(format!("{path}.speed"), "only allowed with `waypoints`"));
        }
    }
    if let Some(v) = &t.velocity {
        point(&format!("{path}.velocity"), v)?;
    }
    if let Some(s) = &t.sine {
        point(&format!("{path}.sine.amplitude"), &s.amplitude)?;
        finite(&format!("{path}.sine.omega"), s.omega)?;
        finite(&format!("{path}.sine.phase"), s.phase)?;
    }
    Ok(())
}

fn obstacle(path: &str, o: &ObstacleConfig) -> Result<()> {
    let given = [o.circle.is_some(), o.rectangle.is_some(), o.segment.is_some(), o.polygon.is_some(), o.u_shape.is_some(), o.wall.is_some()];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(CoreError::config(path, "give exactly one of circle, rectangle, segment, polygon, u_shape, wall"));
    }
    if let Some(v) = &o.velocity {
        point(&format!("{path}.velocity"), v)?;
    }
    if let Some(c) = &o.circle {
        point(&format!("{path}.circle.center"), &c.center)?;
        positive(&format!("{path}.circle.radius"), c.radius)?;
    }
    if let Some(r) = &o.rectangle {
        point(&format!("{path}.rectangle.min"), &r.min)?;
        point(&format!("{path}.rectangle.max"), &r.max)?;
        if !(r.max[0] > r.min[0] && r.max[1] > r.min[1]) {
            return Err(CoreError::bad_value(format!("{path}.rectangle.max"), fmt_p(&r.max), format!("must be > min = {} in both coordinates", fmt_p(&r.min))));
        }
    }
    if let Some(s) = &o.segment {
        point(&format!("{path}.segment.a"), &s.a)?;
        point(&format!("{path}.segment.b"), &s.b)?;
        if s.a == s.b {
            return Err(CoreError::bad_value(format!("{path}.segment.b"), fmt_p(&s.b), "must differ from `a` (zero-length segment)"));
        }
    }
    if let Some(p) = &o.polygon {
        for (i, q) in p.points.iter().enumerate() {
            point(&format!("{path}.polygon.points[{i}]"), q)?;
        }
        let pts: Vec<_> = p.points.iter().map(|q| vec2(q[0], q[1])).collect();
        if pts.len() < 3 {
            return Err(CoreError::bad_value(format!("{path}.polygon.points"), format!("{} points", pts.len()), "needs at least 3 vertices"));
        }
        if !is_convex_ccw(&pts) {
            let hint = if signed_area(&pts) < 0.0 { " (the vertices are clockwise: reverse them)" } else { "" };
            return Err(CoreError::config(
                format!("{path}.polygon.points"),
                format!("must be a strictly convex polygon with counter-clockwise vertices{hint}"),
            ));
        }
    }
    if let Some(u) = &o.u_shape {
        let p = format!("{path}.u_shape");
        point(&format!("{p}.center"), &u.center)?;
        positive(&format!("{p}.width"), u.width)?;
        positive(&format!("{p}.depth"), u.depth)?;
        positive(&format!("{p}.thickness"), u.thickness)?;
        if 2.0 * u.thickness >= u.width {
            return Err(CoreError::bad_value(format!("{p}.thickness"), u.thickness, format!("must be < width / 2 = {}", u.width / 2.0)));
        }
        if u.thickness >= u.depth {
            return Err(CoreError::bad_value(format!("{p}.thickness"), u.thickness, format!("must be < depth = {}", u.depth)));
        }
    }
    if let Some(w) = &o.wall {
        point(&format!("{path}.wall.a"), &w.a)?;
        point(&format!("{path}.wall.b"), &w.b)?;
        if w.a == w.b {
            return Err(CoreError::bad_value(format!("{path}.wall.b"), fmt_p(&w.b), "must differ from `a` (zero-length wall)"));
        }
        positive(&format!("{path}.wall.thickness"), w.thickness)?;
    }
    Ok(())
}

fn formation(f: &FormationConfig) -> Result<()> {
    if let Some(a) = f.angle {
        finite("formation.angle", a)?;
        if f.shape == FormationShape::V && !(a > 0.0 && a < std::f64::consts::PI * 2.0) {
            return Err(CoreError::bad_value("formation.angle", a, "the V-shape angle φ_d must be in (0, 2π)"));
        }
    }
    if let Some(d) = f.spacing {
        positive("formation.spacing", d)?;
    }
    if let Some(h) = f.heading {
        finite("formation.heading", h)?;
    }
    let mut last = f64::NEG_INFINITY;
    for (i, [t, a]) in f.angle_schedule.iter().enumerate() {
        non_negative(&format!("formation.angle_schedule[{i}][0]"), *t)?;
        finite(&format!("formation.angle_schedule[{i}][1]"), *a)?;
        if *t < last {
            return Err(CoreError::bad_value(format!("formation.angle_schedule[{i}][0]"), t, "times must be non-decreasing"));
        }
        last = *t;
    }
    Ok(())
}

fn options(o: &OptionsConfig, n: usize) -> Result<()> {
    non_negative("options.prediction_horizon", o.prediction_horizon)?;
    non_negative("options.trap_speed", o.trap_speed)?;
    non_negative("options.trap_progress", o.trap_progress)?;
    positive("options.trap_window", o.trap_window)?;
    finite("options.escape_reach", o.escape_reach)?;
    if o.escape_reach < 1.0 {
        return Err(CoreError::bad_value("options.escape_reach", o.escape_reach, "must be >= 1 (a multiple of r_β)"));
    }
    finite("options.leader_speed_fraction", o.leader_speed_fraction)?;
    if !(o.leader_speed_fraction > 0.0 && o.leader_speed_fraction <= 1.0) {
        return Err(CoreError::bad_value("options.leader_speed_fraction", o.leader_speed_fraction, "must be in (0, 1]"));
    }
    non_negative("options.stall_progress", o.stall_progress)?;
    positive("options.stall_window", o.stall_window)?;
    positive("options.reach_tolerance", o.reach_tolerance)?;
    positive("options.formation_tolerance", o.formation_tolerance)?;
    if let SplitMode::Count(k) = o.split
        && (k == 0 || k >= n)
    {
        return Err(CoreError::bad_value("options.split", k, format!("a sensor count must be in 1..{n} (or \"line\" / \"balanced\")")));
    }
    Ok(())
}

/// Given start positions: no robot inside an obstacle, no two robots closer than the
/// collision distance (`robots.allow_overlap` lifts both, for scenarios that mean it).
fn start_clear(c: &ScenarioConfig) -> Result<()> {
    let Some(pos) = &c.robots.positions else { return Ok(()) };
    let r = c.robots.radius;
    let at = |q: &P2| vec2(q[0], q[1]);
    for (k, o) in c.obstacles.iter().enumerate() {
        for prim in super::obstacles(o) {
            for (i, q) in pos.iter().enumerate() {
                let clearance = prim.clearance(at(q), 0.0);
                if clearance < r {
                    return Err(CoreError::bad_value(
                        format!("robots.positions[{i}]"),
                        fmt_p(q),
                        format!(
                            "robot {i} starts inside obstacles[{k}] (clearance {clearance:.2} m, its radius {r} m); move it, or set robots.allow_overlap = true"
                        ),
                    ));
                }
            }
        }
    }
    if !(r > 0.0) {
        return Ok(()); // no distance is below a collision distance <= 0
    }
    // The first pair (i, then j, ascending) closer than 2r, found through a grid of
    // cells 2r wide: linear in N where all pairs were quadratic.
    let p: Vec<Vec2> = pos.iter().map(at).collect();
    let alive = vec![true; p.len()];
    let mut grid = Grid::default();
    grid.rebuild(&p, &alive, 2.0 * r);
    for i in 0..p.len() {
        let mut first: Option<usize> = None;
        grid.visit(&p, &alive, i, 2.0 * r, |j, _| {
            if j > i && (p[i] - p[j]).norm() < 2.0 * r && first.is_none_or(|k| j < k) {
                first = Some(j);
            }
        });
        if let Some(j) = first {
            let d = (p[i] - p[j]).norm();
            return Err(CoreError::bad_value(
                format!("robots.positions[{j}]"),
                fmt_p(&pos[j]),
                format!(
                    "robots {i} and {j} start {d:.2} m apart, closer than the collision distance 2 × robots.radius = {} m; move one, or set robots.allow_overlap = true",
                    2.0 * r
                ),
            ));
        }
    }
    Ok(())
}
