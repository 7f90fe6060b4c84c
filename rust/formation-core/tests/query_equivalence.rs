//! Spatial queries never change a result: every controller steps bit-identically with
//! the spatial grids and the obstacle bounding test (`QueryMode::Auto`), with the grids
//! forced on even for small swarms (`Indexed`), and with every query a full scan and no
//! obstacle skipped (`Brute`) — on random scenarios with and without sensing noise.
//! Also: the obstacle bounding test never drops an obstacle within range, and the boxes
//! a step keeps (it refreshes only the moving ones) answer as boxes computed afresh.

#[path = "../benches/common/scenarios.rs"]
mod scenarios;

use formation_core::controller::avoid_obstacles::{nearest, nearest_within, obstacle_within};
use formation_core::math::{Vec2, vec2};
use formation_core::scenario::parse;
use formation_core::world::grid::{QueryMode, set_query_mode};
use formation_core::world::{Obstacle, Shape};
use formation_core::{Action, Sim};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Everything a step produces that a query could influence, printed exactly (`{:?}`
/// of an f64 round-trips its bits).
fn fingerprint(s: &Sim) -> String {
    let m = &s.metrics;
    format!(
        "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
        s.world.pos,
        s.world.vel,
        s.world.applied_u,
        s.diag,
        m.min_robot_distance,
        m.robot_collisions,
        m.min_obstacle_clearance,
        m.obstacle_penetrations,
        m.path_length,
        m.control_effort,
        m.group_sizes,
        m.mean_formation_error,
        m.time_to_reach,
        m.final_tracking_error,
    )
}

fn run(text: &str, mode: QueryMode, steps: usize) -> Vec<String> {
    let prev = set_query_mode(mode);
    let mut sim = Sim::new(parse(text).unwrap(), None).unwrap();
    let mut out = vec![fingerprint(&sim)];
    for k in 0..steps {
        // Alternate the analytic controller with external and residual actions.
        let n = sim.n_robots();
        let a: Vec<Vec2> = (0..n).map(|i| vec2(((i + k) % 7) as f64 - 3.0, ((i * 3 + k) % 5) as f64 - 2.0)).collect();
        match k % 5 {
            3 => sim.step(Action::Accel(&a)).unwrap(),
            4 => sim.step(Action::Residual(&a)).unwrap(),
            _ => sim.step(Action::Avf).unwrap(),
        }
        out.push(fingerprint(&sim));
    }
    set_query_mode(prev);
    out
}

fn assert_same(label: &str, a: &[String], b: &[String]) {
    assert_eq!(a.len(), b.len());
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(x == y, "{label}: step {k} differs");
    }
}

#[test]
fn every_controller_is_bit_identical_with_and_without_the_grids() {
    let mut names = vec!["none"];
    names.extend(scenarios::CONTROLLERS);
    for name in names {
        for (n, m, seed, noise) in [(9, 5, 1, false), (60, 8, 2, true), (150, 20, 3, false)] {
            let text = scenarios::scenario(name, n, m, seed, noise);
            let steps = 60;
            let brute = run(&text, QueryMode::Brute, steps);
            let auto = run(&text, QueryMode::Auto, steps);
            let indexed = run(&text, QueryMode::Indexed, steps);
            let label = format!("{name} n={n} m={m} noise={noise}");
            assert_same(&format!("{label} auto vs brute"), &auto, &brute);
            assert_same(&format!("{label} indexed vs brute"), &indexed, &brute);
        }
    }
}

#[test]
fn presets_are_bit_identical_with_and_without_the_grids() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../formation_env/scenarios");
    let mut files: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect();
    files.sort();
    assert!(!files.is_empty());
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let brute = run(&text, QueryMode::Brute, 80);
        let indexed = run(&text, QueryMode::Indexed, 80);
        assert_same(&format!("{}", f.display()), &indexed, &brute);
    }
}

fn random_obstacles(rng: &mut ChaCha8Rng, m: usize) -> Vec<Obstacle> {
    (0..m)
        .map(|k| {
            let c = vec2(rng.random_range(-200.0..200.0), rng.random_range(-200.0..200.0));
            let s = rng.random_range(1.0..40.0);
            let shape = match k % 4 {
                0 => Shape::Circle { center: c, radius: s },
                1 => Shape::Rectangle { min: c, max: c + vec2(s, rng.random_range(1.0..40.0)) },
                2 => Shape::Segment { a: c, b: c + vec2(rng.random_range(-40.0..40.0), rng.random_range(-40.0..40.0)) },
                _ => Shape::Polygon { points: vec![c, c + vec2(s, 0.0), c + vec2(s * 0.7, s), c + vec2(-s * 0.2, s * 0.6)] },
            };
            let velocity = if k % 3 == 0 { vec2(rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)) } else { Vec2::zeros() };
            Obstacle { shape, velocity }
        })
        .collect()
}

#[test]
fn obstacle_bounding_test_never_drops_an_obstacle_in_range() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut text = scenarios::scenario("none", 4, 0, 1, false);
    text = text.replace("duration = 1e9", "duration = 1e9\n");
    let mut sim = Sim::new(parse(&text).unwrap(), None).unwrap();
    for round in 0..20 {
        sim.world.spec.obstacles = random_obstacles(&mut rng, 1 + round * 3);
        sim.world.t = rng.random_range(0.0..50.0);
        sim.world.refresh_obstacles();
        let w = &sim.world;
        for _ in 0..400 {
            let p = vec2(rng.random_range(-300.0..300.0), rng.random_range(-300.0..300.0));
            // Points on and inside boundaries too: the closest point of a random obstacle.
            let p = if rng.random_range(0.0..1.0) < 0.2 { w.contact(rng.random_range(0..w.spec.obstacles.len()), p).point } else { p };
            for r in [-5.0, -0.1, 0.0, 0.5, 5.0, 30.0, 120.0, f64::INFINITY] {
                let near: Vec<usize> = w.obstacles_near(p, r).collect();
                let within: Vec<usize> = (0..w.spec.obstacles.len()).filter(|&o| w.contact(o, p).clearance <= r).collect();
                assert!(within.iter().all(|o| near.contains(o)), "p={p:?} r={r} near={near:?} within={within:?}");
                assert!(near.windows(2).all(|x| x[0] < x[1]));
                for o in 0..w.spec.obstacles.len() {
                    assert!(!w.beyond(o, p, r) || w.contact(o, p).clearance > r, "skipped in range: o={o} p={p:?} r={r}");
                }
                assert_eq!(obstacle_within(w, p, r), !within.is_empty());
                let full = {
                    let prev = set_query_mode(QueryMode::Brute);
                    let x = nearest(w, p);
                    set_query_mode(prev);
                    x
                };
                assert_eq!(nearest(w, p), full);
                assert_eq!(nearest_within(w, p, r), full.filter(|(_, rho)| *rho <= r));
            }
        }
    }
}

/// A step refreshes only the moving obstacles' boxes: after many steps every bounding
/// test answers as with all boxes computed afresh (fixed obstacles with ±0 in their
/// coordinates and velocity included).
#[test]
fn stepped_obstacle_boxes_answer_as_fresh_ones() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let text = scenarios::scenario("none", 4, 0, 1, false);
    let mut sim = Sim::new(parse(&text).unwrap(), None).unwrap();
    let mut obstacles = random_obstacles(&mut rng, 16);
    obstacles.push(Obstacle { shape: Shape::Circle { center: vec2(-0.0, 0.0), radius: 10.0 }, velocity: vec2(-0.0, 0.0) });
    obstacles.push(Obstacle { shape: Shape::Segment { a: vec2(-0.0, -30.0), b: vec2(-0.0, 30.0) }, velocity: Vec2::zeros() });
    sim.world.spec.obstacles = obstacles;
    sim.world.reset(3).unwrap();
    let u = vec![Vec2::zeros(); sim.world.n_robots()];
    for step in 1..=300 {
        sim.world.step(&u);
        if step % 50 != 0 {
            continue;
        }
        let mut fresh = sim.world.clone();
        fresh.refresh_obstacles();
        for _ in 0..300 {
            let p = vec2(rng.random_range(-300.0..300.0), rng.random_range(-300.0..300.0));
            let p = if rng.random_range(0.0..1.0) < 0.2 { vec2(0.0, p.y) } else { p };
            for r in [0.0, 0.5, 5.0, 30.0, 120.0] {
                for o in 0..fresh.spec.obstacles.len() {
                    assert_eq!(sim.world.beyond(o, p, r), fresh.beyond(o, p, r), "step {step} o={o} p={p:?} r={r}");
                }
            }
        }
    }
}

/// Observations and per-robot rewards of a learning task, step by step.
fn run_task(text: &str, mode: QueryMode, steps: usize) -> (Vec<Vec<f32>>, Vec<Vec<f32>>) {
    use formation_core::observe::ObsConfig;
    use formation_core::reward::RewardConfig;
    use formation_core::task::{ActionConfig, Source, Task, TaskConfig};
    let prev = set_query_mode(mode);
    let cfg = TaskConfig {
        source: Source::Fixed(Box::new(parse(text).unwrap())),
        action: ActionConfig::default(),
        obs: ObsConfig { sensing_radius: 80.0, ..ObsConfig::default() },
        reward: RewardConfig::default(),
        max_steps: None,
        terminate_on_success: Some(false),
        trail_len: 0,
        episode_metrics: true,
    };
    let mut task = Task::new(cfg).unwrap();
    task.reset().unwrap();
    let (n, d) = (task.n_robots(), task.obs_dim());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut obs, mut rewards) = (Vec::new(), Vec::new());
    for _ in 0..steps {
        let a: Vec<f32> = (0..2 * n).map(|_| rng.random_range(-1.0..1.0)).collect();
        task.step(&a).unwrap();
        let (mut o, mut r) = (vec![0.0; n * d], vec![0.0; n]);
        task.observe(&mut o);
        task.agent_rewards(&mut r);
        obs.push(o);
        rewards.push(r);
    }
    set_query_mode(prev);
    (obs, rewards)
}

#[test]
fn observations_and_rewards_are_bit_identical_with_and_without_the_grids() {
    for (n, m, noise) in [(9, 5, false), (60, 8, true), (150, 20, false)] {
        // Large bodies, so robots driven at random collide (the collision term counts pairs).
        let text = scenarios::scenario("shape", n, m, 4, noise).replace("max_accel = 20.0", "max_accel = 20.0\nradius = 7.0");
        let brute = run_task(&text, QueryMode::Brute, 80);
        let auto = run_task(&text, QueryMode::Auto, 80);
        let indexed = run_task(&text, QueryMode::Indexed, 80);
        let collisions = brute.1.iter().flatten().filter(|r| **r <= -10.0).count();
        assert!(collisions > 0, "n={n}: no collision penalty in 80 random steps, so the pair count is untested");
        for (label, other) in [("auto", &auto), ("indexed", &indexed)] {
            for k in 0..80 {
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert!(bits(&other.0[k]) == bits(&brute.0[k]), "n={n} {label} vs brute: observation differs at step {k}");
                assert!(bits(&other.1[k]) == bits(&brute.1[k]), "n={n} {label} vs brute: rewards differ at step {k}");
            }
        }
    }
}

/// The observation's k nearest neighbours through the grid (first within one cell, then
/// the whole sensing radius) are those of a full scan, in a swarm where some robots have
/// their k nearest close by (a dense block) and others do not (pairs spread apart round
/// it, and robots with no neighbour in range at all).
#[test]
fn nearest_neighbours_of_dense_and_sparse_robots_equal_a_full_scan() {
    let mut pos: Vec<String> = (0..256).map(|i| format!("[{}.0, {}.0]", 8 * (i % 16), 8 * (i / 16))).collect();
    // Pairs 20 m apart, 70 m from the next pair: one neighbour within a cell, the rest beyond.
    pos.extend((0..40).map(|i| format!("[{}.0, {}.0]", 300 + 70 * (i % 8), 90 * (i / 8))));
    pos.extend((0..40).map(|i| format!("[{}.0, {}.0]", 300 + 70 * (i % 8), 20 + 90 * (i / 8))));
    pos.extend((0..4).map(|i| format!("[{}.0, -400.0]", 200 * i)));
    let text = format!(
        "name = \"dense and sparse\"\nduration = 100.0\ncontroller = \"none\"\n[robots]\nradius = 1.5\npositions = [{}]\n[[targets]]\nstart = [0.0, 900.0]\n",
        pos.join(", ")
    );
    let brute = run_task(&text, QueryMode::Brute, 20);
    let auto = run_task(&text, QueryMode::Auto, 20);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for k in 0..20 {
        assert!(bits(&auto.0[k]) == bits(&brute.0[k]), "observation differs at step {k}");
    }
}
