//! Scenario files: parse (with line-numbered errors), validate, apply `--set` overrides,
//! and build the world they describe.

pub mod config;
pub mod expand;
pub mod locate;
pub mod random;
pub mod validate;

pub use config::*;

use crate::error::{CoreError, Result};
use crate::math::vec2;
use crate::world::{Break, Limits, Motion, NoiseParams, Obstacle, Shape, Sine, Start, Target, WorldSpec};
use locate::Locator;

/// Parses and validates scenario TOML text. Errors name the field, its table and line.
pub fn parse(text: &str) -> Result<ScenarioConfig> {
    let loc = Locator::new(text);
    let cfg: ScenarioConfig = toml::from_str(text).map_err(|e| {
        let (path, line) = match e.span() {
            Some(s) => (loc.path_at(s.start), Some(loc.line_of_offset(s.start))),
            None => (None, None),
        };
        let msg = e.message().trim().to_string();
        if let Some((key, hint)) = REPLACED_OPTIONS.iter().find(|(k, _)| msg.starts_with(&format!("unknown field `{k}`"))) {
            let (path, message) = (format!("options.{key}"), format!("replaced by the controller profile and its rules: {hint}"));
            return CoreError::Config { line: loc.line_of(&path).or(line), path, value: None, message };
        }
        match path {
            Some(p) if !p.is_empty() => CoreError::Config { path: p, value: None, line, message: msg },
            _ => CoreError::Parse(match line {
                Some(l) => format!("{msg} (line {l})"),
                None => msg,
            }),
        }
    })?;
    validate::validate(&cfg).map_err(|e| with_line(e, &loc))?;
    Ok(cfg)
}

/// Applies `overrides` to `text` (as [`apply_overrides`]) and parses the result. An error
/// in a field an override set names the override, not a line; any other names its line
/// in `text` (an override can shift the lines of the text it edits).
pub fn parse_with_overrides(text: &str, overrides: &[(String, String)]) -> Result<ScenarioConfig> {
    if overrides.is_empty() {
        return parse(text);
    }
    let edited = apply_overrides(text, overrides)?;
    parse(&edited).map_err(|e| match e {
        CoreError::Config { path, value, line: _, message } => {
            let by = overrides
                .iter()
                .find(|(k, _)| path == *k || path.starts_with(&format!("{k}.")) || path.starts_with(&format!("{k}[")) || k.starts_with(&format!("{path}.")));
            match by {
                Some((k, v)) => CoreError::Config { path, value, line: None, message: format!("{message} (set by the override {k}={v})") },
                None => {
                    let line = Locator::new(text).line_of(&path);
                    CoreError::Config { path, value, line, message }
                }
            }
        }
        other => other,
    })
}

/// Adds the line of the named field to a configuration error.
pub fn with_line(e: CoreError, loc: &Locator) -> CoreError {
    match e {
        CoreError::Config { path, value, line: None, message } => {
            let line = loc.line_of(&path);
            CoreError::Config { path, value, line, message }
        }
        other => other,
    }
}

/// Applies `key = value` overrides (dotted keys, `targets[0].start` style indices,
/// values in TOML syntax; bare words are strings) and returns the new text.
pub fn apply_overrides(text: &str, overrides: &[(String, String)]) -> Result<String> {
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e: toml_edit::TomlError| CoreError::Parse(e.to_string()))?;
    for (key, raw) in overrides {
        let value: toml_edit::Value = raw.parse().unwrap_or_else(|_| toml_edit::Value::from(raw.as_str()));
        set_path(doc.as_item_mut(), key, value)?;
    }
    Ok(doc.to_string())
}

enum PathSeg {
    Key(String),
    Index(usize),
}

fn set_path(root: &mut toml_edit::Item, key: &str, value: toml_edit::Value) -> Result<()> {
    let bad = |why: String| CoreError::config(format!("--set {key}"), why);
    let mut segs = Vec::new();
    for part in key.split('.') {
        let (name, rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty() {
            return Err(bad("empty key segment".into()));
        }
        segs.push(PathSeg::Key(name.to_string()));
        for idx in rest.split(['[', ']']).filter(|s| !s.is_empty()) {
            segs.push(PathSeg::Index(idx.parse().map_err(|_| bad(format!("bad index `{idx}`")))?));
        }
    }
    let mut value = Some(value);
    set_item(root, &segs, &mut value).map_err(bad)
}

/// Walks `segs` below `item`, creating missing tables, and stores the value at the end.
fn set_item(item: &mut toml_edit::Item, segs: &[PathSeg], value: &mut Option<toml_edit::Value>) -> std::result::Result<(), String> {
    let Some((first, rest)) = segs.split_first() else {
        *item = toml_edit::Item::Value(value.take().expect("set once"));
        return Ok(());
    };
    match first {
        PathSeg::Key(k) => {
            let tbl = item.as_table_like_mut().ok_or_else(|| format!("`{k}`'s parent is not a table"))?;
            if rest.is_empty() {
                tbl.insert(k, toml_edit::Item::Value(value.take().expect("set once")));
                return Ok(());
            }
            if tbl.get(k).is_none() {
                tbl.insert(k, toml_edit::Item::Table(toml_edit::Table::new()));
            }
            set_item(tbl.get_mut(k).expect("present"), rest, value)
        }
        PathSeg::Index(i) => match item {
            toml_edit::Item::ArrayOfTables(a) => {
                let n = a.len();
                let t = a.get_mut(*i).ok_or_else(|| format!("index {i} out of range 0..{n}"))?;
                let mut tmp = toml_edit::Item::Table(std::mem::take(t));
                let r = set_item(&mut tmp, rest, value);
                if let toml_edit::Item::Table(back) = tmp {
                    *t = back;
                }
                r
            }
            toml_edit::Item::Value(toml_edit::Value::Array(arr)) if rest.is_empty() => {
                let n = arr.len();
                let slot = arr.get_mut(*i).ok_or_else(|| format!("index {i} out of range 0..{n}"))?;
                *slot = value.take().expect("set once");
                Ok(())
            }
            _ => Err(format!("cannot index [{i}] here")),
        },
    }
}

/// The world a validated scenario describes.
pub fn world_spec(c: &ScenarioConfig) -> WorldSpec {
    let start = match (&c.robots.positions, &c.robots.spawn) {
        (Some(p), _) => Start::Explicit(p.iter().map(|q| vec2(q[0], q[1])).collect()),
        (None, Some(s)) => Start::Random { count: s.count, min: vec2(s.min[0], s.min[1]), max: vec2(s.max[0], s.max[1]), min_separation: s.min_separation },
        (None, None) => Start::Explicit(Vec::new()),
    };
    WorldSpec {
        dt: c.dt,
        limits: Limits { max_speed: c.robots.max_speed, max_accel: c.robots.max_accel },
        robot_radius: c.robots.radius,
        start,
        breaks: c.robots.breaks.iter().map(|b| Break { robot: b.robot, at: b.at }).collect(),
        targets: c.targets.iter().map(target).collect(),
        obstacles: c.obstacles.iter().flat_map(obstacles).collect(),
        noise: NoiseParams { position_std: c.noise.position_std, velocity_std: c.noise.velocity_std },
    }
}

fn target(t: &TargetConfig) -> Target {
    let p = |q: &P2| vec2(q[0], q[1]);
    let motion = match &t.waypoints {
        Some(w) => {
            let mut pts: Vec<_> = t.start.iter().map(p).collect();
            pts.extend(w.iter().map(p));
            Motion::waypoints(pts, t.speed.unwrap_or(1.0))
        }
        None => Motion::Linear {
            start: t.start.as_ref().map(p).unwrap_or_default(),
            velocity: t.velocity.as_ref().map(p).unwrap_or_default(),
            sine: t.sine.as_ref().map(|s| Sine { amplitude: p(&s.amplitude), omega: s.omega, phase: s.phase }),
        },
    };
    Target { motion, appear_at: t.appear_at, disappear_at: t.disappear_at }
}

pub(crate) fn obstacles(o: &ObstacleConfig) -> Vec<Obstacle> {
    let p = |q: &P2| vec2(q[0], q[1]);
    let shapes: Vec<Shape> = if let Some(c) = &o.circle {
        vec![Shape::Circle { center: p(&c.center), radius: c.radius }]
    } else if let Some(r) = &o.rectangle {
        vec![Shape::Rectangle { min: p(&r.min), max: p(&r.max) }]
    } else if let Some(s) = &o.segment {
        vec![Shape::Segment { a: p(&s.a), b: p(&s.b) }]
    } else if let Some(poly) = &o.polygon {
        vec![Shape::Polygon { points: poly.points.iter().map(p).collect() }]
    } else if let Some(u) = &o.u_shape {
        expand::u_shape(u)
    } else if let Some(w) = &o.wall {
        vec![expand::wall(w)]
    } else {
        Vec::new()
    };
    let velocity = o.velocity.as_ref().map(p).unwrap_or_default();
    shapes.into_iter().map(|shape| Obstacle { shape, velocity }).collect()
}
