//! Randomized task families for training: each episode seed draws a fresh scenario —
//! random start box, an obstacle course (circles, walls, U-traps, narrow passages) on the
//! way, and a target trajectory — in the dissertation's geometry for that controller.
//! The same seed always gives the same scenario; the `Eval` split draws from a disjoint
//! stream, so evaluation episodes are never training episodes. The `Hard` split, a third
//! stream, draws the same families harder (see [`Harder`]): for generalization tests.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::config::*;
use super::validate::validate;
use crate::error::{CoreError, Result};
use crate::math::{Vec2, rotate, vec2};
use crate::world::sub_seed;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Family {
    /// Chapter 3: V-shape that turns into a circle around a sine-moving target; circles.
    Shape,
    /// Chapter 3.5: line abreast with a held heading towards a fixed target; circles, walls.
    Collinear,
    /// Chapter 2: one robot, a U-trap opening towards it, sometimes a wall, fixed target.
    UTrap,
    /// Chapter 4.5: linked robots with shared obstacle information; U-traps, walls, circles.
    Cooperative,
    /// Chapter 4.4: linked robots that shrink through narrow passages.
    Adaptive,
    /// Chapter 5: a sensor network; a second target appears and disappears; circles.
    SensorNetwork,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Split {
    Train,
    Eval,
    /// Held-out and harder: two more circles on the way, targets 1.3× faster, gaps 0.85× as wide.
    Hard,
}

impl Split {
    pub const NAMES: [&'static str; 3] = ["train", "eval", "hard"];

    pub fn from_name(name: &str) -> Option<Split> {
        match name {
            "train" => Some(Split::Train),
            "eval" => Some(Split::Eval),
            "hard" => Some(Split::Hard),
            _ => None,
        }
    }
}

/// How much harder than the training distribution a split draws its episodes.
/// Extra circles are drawn after every other draw, so `Harder::NONE` leaves a stream's
/// episodes exactly as they were.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harder {
    /// Circles added in the middle of the way (the family's own sizes and spread).
    pub extra_circles: usize,
    /// Factor on every target's velocity.
    pub target_speed: f64,
    /// Factor on the width of the adaptive family's passages.
    pub gap: f64,
}

impl Harder {
    pub const NONE: Harder = Harder { extra_circles: 0, target_speed: 1.0, gap: 1.0 };
    pub const HARD: Harder = Harder { extra_circles: 2, target_speed: 1.3, gap: 0.85 };

    fn of(split: Split) -> Harder {
        if split == Split::Hard { Harder::HARD } else { Harder::NONE }
    }
}

impl Family {
    pub const ALL: [Family; 6] = [Family::Shape, Family::Collinear, Family::UTrap, Family::Cooperative, Family::Adaptive, Family::SensorNetwork];

    pub fn name(self) -> &'static str {
        match self {
            Family::Shape => "shape",
            Family::Collinear => "collinear",
            Family::UTrap => "u_trap",
            Family::Cooperative => "cooperative",
            Family::Adaptive => "adaptive",
            Family::SensorNetwork => "sensor_network",
        }
    }

    pub fn from_name(name: &str) -> Option<Family> {
        Family::ALL.into_iter().find(|f| f.name() == name)
    }

    pub fn controller(self) -> ControllerKind {
        match self {
            Family::Shape => ControllerKind::Shape,
            Family::Collinear => ControllerKind::Collinear,
            Family::UTrap => ControllerKind::Single,
            Family::Cooperative => ControllerKind::Cooperative,
            Family::Adaptive => ControllerKind::Adaptive,
            Family::SensorNetwork => ControllerKind::SensorNetwork,
        }
    }

    /// Robots per episode unless overridden.
    pub fn default_robots(self) -> usize {
        match self {
            Family::Shape | Family::Collinear => 9,
            Family::UTrap => 1,
            Family::Cooperative | Family::Adaptive => 4,
            Family::SensorNetwork => 12,
        }
    }

    /// Episode length, s (the time limit of the registered environments).
    pub fn duration(self) -> f64 {
        match self {
            Family::Shape => 600.0,
            Family::Collinear => 400.0,
            Family::UTrap => 1300.0,
            Family::Cooperative => 500.0,
            Family::Adaptive => 700.0,
            Family::SensorNetwork => 120.0,
        }
    }

    /// The scenario of episode `seed` with `robots` robots.
    pub fn generate(self, seed: u64, split: Split, robots: usize) -> Result<ScenarioConfig> {
        if robots == 0 {
            return Err(CoreError::bad_value("robots", 0, "must be >= 1"));
        }
        let stream = match split {
            Split::Train => sub_seed(seed, 0x7EA1),
            Split::Eval => sub_seed(seed, 0xE7A1),
            Split::Hard => sub_seed(seed, 0x4A4D),
        };
        let h = Harder::of(split);
        let mut rng = ChaCha8Rng::seed_from_u64(stream);
        let mut c = base(self, stream, robots);
        let way = match self {
            Family::Shape => shape(&mut rng, &mut c),
            Family::Collinear => collinear(&mut rng, &mut c),
            Family::UTrap => u_trap(&mut rng, &mut c),
            Family::Cooperative => cooperative(&mut rng, &mut c),
            Family::Adaptive => adaptive(&mut rng, &mut c, h.gap),
            Family::SensorNetwork => sensor_network(&mut rng, &mut c),
        };
        harden(&mut rng, &mut c, way, h);
        validate(&c).map_err(|e| CoreError::State(format!("family {:?} generated an invalid scenario: {e}", self.name())))?;
        Ok(c)
    }
}

/// Where a family puts its circles: the way from `a` to `b`, radii and spread across it.
struct Way {
    a: Vec2,
    b: Vec2,
    radius: (f64, f64),
    spread: f64,
}

fn harden(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig, way: Way, h: Harder) {
    for t in &mut c.targets {
        if let Some(v) = &mut t.velocity {
            *v = [v[0] * h.target_speed, v[1] * h.target_speed];
        }
    }
    if h.extra_circles > 0 {
        c.obstacles.extend(circles(rng, way.a, way.b, h.extra_circles, way.radius, way.spread));
    }
}

fn base(f: Family, seed: u64, robots: usize) -> ScenarioConfig {
    // Reaching ends the episode; following a target that keeps moving does not.
    let options = OptionsConfig { stop_on_success: !matches!(f, Family::Adaptive | Family::SensorNetwork), ..OptionsConfig::default() };
    ScenarioConfig {
        name: format!("{}_random", f.name()),
        description: format!("randomized {} family episode", f.name()),
        dt: 0.1,
        duration: f.duration(),
        seed,
        controller: f.controller(),
        robots: RobotsConfig {
            positions: None,
            spawn: Some(SpawnConfig { count: robots, min: [0.0, 0.0], max: [0.0, 0.0], min_separation: 0.0 }),
            max_speed: 3.0,
            max_accel: 20.0,
            radius: 1.0,
            breaks: Vec::new(),
            allow_overlap: false,
        },
        targets: Vec::new(),
        obstacles: Vec::new(),
        formation: None,
        gains: toml::Table::new(),
        noise: NoiseConfig::default(),
        options,
        figure: Default::default(),
        expect: Vec::new(),
    }
}

fn p2(v: Vec2) -> P2 {
    [v.x, v.y]
}

fn count(c: &ScenarioConfig) -> usize {
    c.robots.spawn.as_ref().map_or(1, |s| s.count)
}

/// Robots spawn in a square box of side `side` centred at `centre`, `sep` apart.
fn spawn(c: &mut ScenarioConfig, centre: Vec2, side: f64, sep: f64) {
    spawn_box(c, centre, vec2(side, side), sep);
}

fn spawn_box(c: &mut ScenarioConfig, centre: Vec2, size: Vec2, sep: f64) {
    let n = count(c);
    let h = size / 2.0;
    c.robots.spawn = Some(SpawnConfig { count: n, min: p2(centre - h), max: p2(centre + h), min_separation: sep });
}

fn fixed_target(p: Vec2) -> TargetConfig {
    TargetConfig { start: Some(p2(p)), velocity: None, sine: None, waypoints: None, speed: None, appear_at: 0.0, disappear_at: None }
}

fn circle(centre: Vec2, radius: f64) -> ObstacleConfig {
    ObstacleConfig { circle: Some(CircleConfig { center: p2(centre), radius }), ..Default::default() }
}

fn wall(a: Vec2, b: Vec2, thickness: f64) -> ObstacleConfig {
    ObstacleConfig { wall: Some(WallConfig { a: p2(a), b: p2(b), thickness }), ..Default::default() }
}

/// A point at fraction `s` of the way from `a` to `b`, shifted `off` across the path.
fn along(a: Vec2, b: Vec2, s: f64, off: f64) -> Vec2 {
    let d = b - a;
    let across = rotate(d.normalize(), std::f64::consts::FRAC_PI_2);
    a + d * s + across * off
}

/// `count` circles in the middle of the path a → b.
fn circles(rng: &mut ChaCha8Rng, a: Vec2, b: Vec2, count: usize, radius: (f64, f64), spread: f64) -> Vec<ObstacleConfig> {
    (0..count)
        .map(|_| {
            let s = rng.random_range(0.3..0.7);
            let off = rng.random_range(-spread..=spread);
            circle(along(a, b, s, off), rng.random_range(radius.0..=radius.1))
        })
        .collect()
}

/// A wall across the path a → b at fraction `s`, centred `off` to one side.
fn wall_across(a: Vec2, b: Vec2, s: f64, off: f64, length: f64, thickness: f64) -> ObstacleConfig {
    let m = along(a, b, s, off);
    let across = rotate((b - a).normalize(), std::f64::consts::FRAC_PI_2) * (length / 2.0);
    wall(m - across, m + across, thickness)
}

/// A U with its cavity facing `a`, on the straight path from `a` to `b` (axis-aligned).
fn u_facing(centre: Vec2, a: Vec2, width: f64, depth: f64, thickness: f64) -> ObstacleConfig {
    let d = a - centre;
    let opening = if d.x.abs() >= d.y.abs() {
        if d.x < 0.0 { Opening::West } else { Opening::East }
    } else if d.y < 0.0 {
        Opening::South
    } else {
        Opening::North
    };
    ObstacleConfig { u_shape: Some(UShapeConfig { center: p2(centre), width, depth, thickness, opening }), ..Default::default() }
}

/// Two obstacles either side of the path leaving a gap of `gap` metres at fraction `s`.
fn passage(a: Vec2, b: Vec2, s: f64, gap: f64, radius: f64) -> Vec<ObstacleConfig> {
    let off = gap / 2.0 + radius;
    vec![circle(along(a, b, s, off), radius), circle(along(a, b, s, -off), radius)]
}

fn shape(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig) -> Way {
    // ch3_v_to_circle: a 100 × 400 m start box, a sine target at 0.9 m/s, robots at 5 m/s.
    let n = count(c) as f64;
    let start = vec2(50.0, rng.random_range(300.0..=400.0));
    spawn_box(c, start, vec2(100.0f64.max(12.0 * n), 400.0f64.max(45.0 * n)), 40.0);
    c.robots.max_speed = 5.0;
    let t0 = vec2(rng.random_range(580.0..=700.0), rng.random_range(200.0..=300.0));
    let amp = rng.random_range(80.0..=160.0);
    c.targets = vec![TargetConfig {
        velocity: Some([rng.random_range(0.6..=0.9), 0.0]),
        sine: Some(SineConfig { amplitude: [0.0, amp], omega: rng.random_range(0.008..=0.012), phase: 0.0 }),
        ..fixed_target(t0)
    }];
    let k = rng.random_range(0..=3usize);
    c.obstacles = circles(rng, start, t0, k, (15.0, 25.0), 120.0);
    c.formation = Some(formation("v", Some(2.0944), 60.0, None));
    Way { a: start, b: t0, radius: (15.0, 25.0), spread: 120.0 }
}

fn formation(shape: &str, angle: Option<f64>, spacing: f64, heading: Option<f64>) -> FormationConfig {
    let shape = match shape {
        "v" => FormationShape::V,
        _ => FormationShape::LineCentered,
    };
    FormationConfig { shape, angle, spacing: Some(spacing), heading, angle_schedule: Vec::new(), encircle: shape == FormationShape::V }
}

fn collinear(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig) -> Way {
    // ch3_collinear_*: a 200 m start box in the lower left, a fixed target ~700 m away.
    let n = count(c) as f64;
    let start = vec2(100.0, 100.0);
    spawn(c, start, 200.0f64.max(65.0 * n.sqrt()), 40.0);
    c.robots.max_speed = 5.0;
    let t = vec2(rng.random_range(620.0..=780.0), rng.random_range(280.0..=420.0));
    c.targets = vec![fixed_target(t)];
    let k = rng.random_range(0..=2usize);
    c.obstacles = circles(rng, start, t, k, (20.0, 30.0), 120.0);
    let heading = rng.random_range(-0.4..=0.4);
    c.formation = Some(formation("line_centered", Some(std::f64::consts::FRAC_PI_2), 60.0, Some(heading)));
    Way { a: start, b: t, radius: (20.0, 30.0), spread: 120.0 }
}

fn u_trap(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig) -> Way {
    // ch2_trap_rotational: a U opening towards the robot on its line of sight, often a wall behind.
    let n = count(c);
    let start = vec2(50.0, rng.random_range(400.0..=500.0));
    spawn(c, start, 40.0f64.max(30.0 * (n as f64).sqrt()), if n > 1 { 10.0 } else { 0.0 });
    let t = vec2(rng.random_range(950.0..=1050.0), rng.random_range(420.0..=480.0));
    c.targets = vec![fixed_target(t)];
    let centre = along(start, t, rng.random_range(0.38..=0.45), rng.random_range(-30.0..=30.0));
    c.obstacles = vec![u_facing(centre, start, rng.random_range(240.0..=320.0), rng.random_range(160.0..=220.0), 20.0)];
    if rng.random_range(0.0..1.0) < 0.5 {
        c.obstacles.push(wall_across(start, t, 0.78, rng.random_range(-60.0..=60.0), 300.0, 20.0));
    }
    Way { a: start, b: t, radius: (20.0, 40.0), spread: 150.0 }
}

/// A linked swarm's course: one of U-trap, wall or circles between start and target.
fn linked_course(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig, start: Vec2, goal: Vec2) {
    c.obstacles = match rng.random_range(0..3u32) {
        0 => vec![u_facing(along(start, goal, 0.45, rng.random_range(-20.0..=20.0)), start, 120.0, 90.0, 10.0)],
        1 => vec![wall_across(start, goal, 0.5, rng.random_range(-60.0..=60.0), 100.0, 10.0)],
        _ => {
            let k = rng.random_range(1..=3usize);
            circles(rng, start, goal, k, (10.0, 25.0), 40.0)
        }
    };
}

fn moving_target(rng: &mut ChaCha8Rng, start: Vec2, dist: (f64, f64), speed: (f64, f64)) -> (TargetConfig, Vec2) {
    let ang = rng.random_range(-0.6..=0.6);
    let dir = rotate(vec2(1.0, 0.0), ang);
    let t0 = start + dir * rng.random_range(dist.0..=dist.1);
    let v = rotate(dir, rng.random_range(-0.5..=0.5)) * rng.random_range(speed.0..=speed.1);
    (TargetConfig { velocity: Some(p2(v)), ..fixed_target(t0) }, t0)
}

fn cooperative(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig) -> Way {
    let n = count(c);
    let start = vec2(50.0, rng.random_range(150.0..=250.0));
    spawn(c, start, 40.0f64.max(15.0 * (n as f64).sqrt()), 8.0);
    c.robots.max_speed = 1.5;
    let (t, t0) = moving_target(rng, start, (250.0, 350.0), (0.2, 0.5));
    c.targets = vec![t];
    linked_course(rng, c, start, t0);
    Way { a: start, b: t0, radius: (10.0, 25.0), spread: 40.0 }
}

fn adaptive(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig, gap: f64) -> Way {
    // ch4_narrow_four: the target leaves from the swarm at 0.7 m/s through two gaps.
    let n = count(c);
    let start = vec2(40.0, rng.random_range(180.0..=220.0));
    spawn(c, start, 40.0f64.max(15.0 * (n as f64).sqrt()), 8.0);
    c.robots.max_speed = 1.5;
    let t0 = start + vec2(20.0, 0.0);
    c.targets = vec![TargetConfig { velocity: Some([rng.random_range(0.5..=0.7), 0.0]), ..fixed_target(t0) }];
    let far = t0 + vec2(500.0, 0.0);
    let s1 = rng.random_range(0.2..=0.3);
    c.obstacles = passage(t0, far, s1, gap * rng.random_range(70.0..=90.0), 30.0);
    if rng.random_range(0.0..1.0) < 0.7 {
        let s2 = rng.random_range(0.55..=0.65);
        c.obstacles.extend(passage(t0, far, s2, gap * rng.random_range(45.0..=65.0), 30.0));
    }
    // Extra circles go beyond the passages, so that they narrow nothing further.
    Way { a: along(t0, far, 0.85, 0.0), b: along(t0, far, 1.15, 0.0), radius: (10.0, 20.0), spread: 40.0 }
}

fn sensor_network(rng: &mut ChaCha8Rng, c: &mut ScenarioConfig) -> Way {
    // ch5_split: sensors around target 1's start; target 2 appears at ~25 s, leaves later.
    let n = count(c);
    let start = vec2(50.0, rng.random_range(230.0..=270.0));
    spawn(c, start, 60.0f64.max(18.0 * (n as f64).sqrt()), 8.0);
    c.robots.max_speed = 12.0;
    c.robots.max_accel = 30.0;
    let t1 = vec2(20.0, start.y + 100.0);
    let appear = rng.random_range(20.0..=30.0);
    let t2 = vec2(rng.random_range(130.0..=170.0), start.y + rng.random_range(0.0..=40.0));
    c.targets = vec![
        TargetConfig {
            velocity: Some([rng.random_range(6.0..=7.0), 0.0]),
            sine: Some(SineConfig { amplitude: [0.0, rng.random_range(80.0..=100.0)], omega: 0.06, phase: -std::f64::consts::FRAC_PI_2 }),
            ..fixed_target(t1)
        },
        TargetConfig {
            velocity: Some([rng.random_range(5.0..=6.0), rng.random_range(-3.0..=-2.0)]),
            appear_at: appear,
            disappear_at: Some(appear + rng.random_range(50.0..=70.0)),
            ..fixed_target(t2)
        },
    ];
    let far = t1 + vec2(700.0, 0.0);
    let k = rng.random_range(0..=3usize);
    c.obstacles = circles(rng, t1, far, k, (10.0, 15.0), 90.0);
    Way { a: t1, b: far, radius: (10.0, 15.0), spread: 90.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_scenario_and_splits_differ() {
        for f in Family::ALL {
            let n = f.default_robots();
            let a = f.generate(7, Split::Train, n).unwrap();
            assert_eq!(a, f.generate(7, Split::Train, n).unwrap(), "{}", f.name());
            assert_ne!(a, f.generate(8, Split::Train, n).unwrap(), "{}", f.name());
            assert_ne!(a, f.generate(7, Split::Eval, n).unwrap(), "{}", f.name());
        }
    }

    #[test]
    fn hard_split_has_more_circles_and_faster_targets() {
        let speed = |c: &ScenarioConfig| c.targets.iter().filter_map(|t| t.velocity).map(|v| vec2(v[0], v[1]).norm()).sum::<f64>();
        for f in Family::ALL {
            let n = f.default_robots();
            let (mut obstacles, mut v) = ([0usize; 2], [0.0f64; 2]);
            for seed in 0..200 {
                for (i, split) in [Split::Eval, Split::Hard].into_iter().enumerate() {
                    let c = f.generate(seed, split, n).unwrap();
                    obstacles[i] += c.obstacles.len();
                    v[i] += speed(&c);
                }
            }
            // Over 200 episodes each: two more circles per episode, targets 1.3× faster.
            let extra = (obstacles[1] as f64 - obstacles[0] as f64) / 200.0;
            assert!((extra - 2.0).abs() < 0.5, "{}: {extra} more obstacles per episode", f.name());
            if v[0] > 0.0 {
                assert!((v[1] / v[0] - 1.3).abs() < 0.08, "{}: targets {}× as fast", f.name(), v[1] / v[0]);
            }
        }
    }

    #[test]
    fn split_names_round_trip() {
        for name in Split::NAMES {
            assert!(Split::from_name(name).is_some(), "{name}");
        }
        assert_eq!(Split::from_name("test"), None);
    }

    #[test]
    fn every_family_spawns_its_robots() {
        for f in Family::ALL {
            for seed in 0..20 {
                for split in [Split::Train, Split::Hard] {
                    let c = f.generate(seed, split, f.default_robots() + 2).unwrap();
                    let w = crate::world::World::new(crate::scenario::world_spec(&c), seed);
                    assert!(w.is_ok(), "{} {split:?} seed {seed}: {:?}", f.name(), w.err());
                    assert_eq!(w.unwrap().n_robots(), f.default_robots() + 2);
                }
            }
        }
    }
}
