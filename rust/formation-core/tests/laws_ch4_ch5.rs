//! The chapter-4 and chapter-5 laws on states no preset reaches: determinism with
//! targets appearing and disappearing, and finite controls on random and degenerate
//! states (robots on each other, on obstacles, on targets).

use formation_core::formation::split::{SplitParams, split_group};
use formation_core::math::{Vec2, vec2};
use formation_core::scenario::SplitMode;
use formation_core::{Action, Sim};
use proptest::prelude::*;

/// Three targets: T0 throughout, T1 from 10 to 40 s, T2 from 20 s; 24 random sensors.
const NETWORK: &str = r#"
name = "network"
duration = 60.0
controller = "sensor_network"
[robots]
spawn = { count = 24, min = [0.0, 0.0], max = [120.0, 120.0], min_separation = 6.0 }
max_speed = 6.0
[[targets]]
start = [60.0, 60.0]
velocity = [2.0, 0.5]
[[targets]]
start = [40.0, 200.0]
velocity = [1.0, 1.0]
appear_at = 10.0
disappear_at = 40.0
[[targets]]
start = [200.0, -40.0]
velocity = [1.0, 0.0]
appear_at = 20.0
[[obstacles]]
circle = { center = [150.0, 80.0], radius = 10.0 }
[noise]
position_std = 0.5
velocity_std = 0.1
"#;

/// Final positions, final groups and the group sizes over time of a run.
type Outcome = (Vec<Vec2>, Vec<i32>, Vec<(f64, Vec<usize>)>);

fn run(text: &str, seed: u64) -> Outcome {
    let mut sim = Sim::from_toml(text, Some(seed)).unwrap();
    while !sim.finished() {
        sim.step(Action::Avf).unwrap();
    }
    (sim.world.pos.clone(), sim.diag.group.clone(), sim.metrics.group_sizes.clone())
}

#[test]
fn same_seed_is_bit_identical_with_targets_coming_and_going() {
    let (p1, g1, s1) = run(NETWORK, 7);
    let (p2, g2, s2) = run(NETWORK, 7);
    assert!(p1.iter().zip(&p2).all(|(a, b)| a.x.to_bits() == b.x.to_bits() && a.y.to_bits() == b.y.to_bits()));
    assert_eq!(g1, g2);
    assert_eq!(s1, s2);
    // The events happened: a split at 10 s, another at 20 s, T1's sensors rejoin at 40 s.
    let at = |t: f64| s1.iter().rev().find(|(u, _)| *u <= t + 1e-9).map(|(_, s)| s.clone()).unwrap();
    assert_eq!(at(5.0), vec![24, 0, 0]);
    assert!(at(15.0)[1] > 0 && at(15.0)[0] + at(15.0)[1] == 24);
    assert!(at(30.0).iter().all(|&n| n > 0), "three groups at 30 s: {:?}", at(30.0));
    assert_eq!(at(50.0)[1], 0, "T1's group handed over when it disappeared");
    let (p3, _, _) = run(NETWORK, 8);
    assert!(p1.iter().zip(&p3).any(|(a, b)| a != b), "another seed gives another run");
}

fn scenario(controller: &str, positions: &[Vec2]) -> String {
    let pos: Vec<String> = positions.iter().map(|p| format!("[{:?}, {:?}]", p.x, p.y)).collect();
    format!(
        r#"name = "degenerate"
duration = 5.0
controller = "{controller}"
[robots]
positions = [{}]
allow_overlap = true
[[targets]]
start = [50.0, 50.0]
velocity = [0.5, -0.3]
[[targets]]
start = [0.0, 0.0]
appear_at = 0.0
[[obstacles]]
circle = {{ center = [20.0, 20.0], radius = 5.0 }}
[[obstacles]]
rectangle = {{ min = [60.0, 0.0], max = [80.0, 10.0] }}
[[obstacles]]
segment = {{ a = [0.0, 40.0], b = [30.0, 40.0] }}
"#,
        pos.join(", ")
    )
}

/// Points where the fields are singular or balanced: targets, obstacle centres and
/// boundaries, a segment end, and the origin.
const SPECIAL: [(f64, f64); 8] = [(50.0, 50.0), (0.0, 0.0), (20.0, 20.0), (25.0, 20.0), (70.0, 5.0), (60.0, 10.0), (30.0, 40.0), (15.0, 40.0)];

fn point() -> impl Strategy<Value = Vec2> {
    prop_oneof![(0usize..SPECIAL.len()).prop_map(|k| vec2(SPECIAL[k].0, SPECIAL[k].1)), (-20.0f64..120.0, -20.0f64..120.0).prop_map(|(x, y)| vec2(x, y)),]
}

fn check_finite(controller: &str, positions: &[Vec2], velocities: &[Vec2]) {
    let text = scenario(controller, positions);
    let mut sim = Sim::from_toml(&text, Some(0)).unwrap();
    let n = sim.n_robots();
    for i in 0..n {
        sim.world.vel[i] = velocities[i % velocities.len()];
        sim.world.est_vel[i] = sim.world.vel[i];
    }
    let mut u = vec![Vec2::zeros(); n];
    sim.controller.control(&sim.world, &mut sim.diag, &mut u);
    for (i, ui) in u.iter().enumerate() {
        assert!(ui.x.is_finite() && ui.y.is_finite(), "{controller}: u[{i}] = {ui:?} at {:?}", positions[i]);
    }
    for _ in 0..20 {
        sim.step(Action::Avf).unwrap();
        assert!(sim.world.pos.iter().all(|p| p.x.is_finite() && p.y.is_finite()), "{controller}: positions stay finite");
        assert!(sim.diag.formation_error.is_finite(), "{controller}: formation error");
        assert!(sim.diag.r_alpha_k.is_finite() && sim.diag.r_alpha.is_finite());
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn laws_return_finite_controls(
        positions in prop::collection::vec(point(), 1..10),
        velocities in prop::collection::vec((-3.0f64..3.0, -3.0f64..3.0).prop_map(|(x, y)| vec2(x, y)), 1..4),
    ) {
        for c in ["cooperative", "adaptive", "sensor_network"] {
            check_finite(c, &positions, &velocities);
        }
    }
}

#[test]
fn all_robots_stacked_on_a_target_and_on_an_obstacle_centre() {
    for c in ["cooperative", "adaptive", "sensor_network"] {
        check_finite(c, &[vec2(50.0, 50.0); 6], &[Vec2::zeros()]);
        check_finite(c, &[vec2(20.0, 20.0); 6], &[vec2(1.0, 0.0)]);
        check_finite(c, &[vec2(70.0, 5.0), vec2(70.0, 5.0), vec2(0.0, 0.0)], &[Vec2::zeros()]);
    }
}

#[test]
fn control_is_idempotent() {
    for c in ["cooperative", "adaptive", "sensor_network"] {
        let text = scenario(c, &[vec2(10.0, 10.0), vec2(22.0, 14.0), vec2(18.0, 30.0), vec2(40.0, 45.0)]);
        let mut sim = Sim::from_toml(&text, Some(0)).unwrap();
        for _ in 0..30 {
            sim.step(Action::Avf).unwrap();
        }
        let n = sim.n_robots();
        let (mut u1, mut u2) = (vec![Vec2::zeros(); n], vec![Vec2::zeros(); n]);
        sim.controller.control(&sim.world, &mut sim.diag, &mut u1);
        sim.controller.control(&sim.world, &mut sim.diag, &mut u2);
        assert_eq!(u1, u2, "{c}");
    }
}

/// (4.23) on a world: r_αk = r_α0 with no obstacle in sight, smaller as a robot comes
/// closer to an obstacle, and below r_α1 the neighbourhood is r_α1 (4.24).
#[test]
fn adaptive_spacing_follows_the_obstacle_repulsion() {
    let text = |x: f64| {
        format!(
            r#"name = "a"
duration = 1.0
controller = "adaptive"
[robots]
positions = [[{x}, 0.0], [{x}, 20.0], [{x}, -20.0]]
[[targets]]
start = [500.0, 0.0]
[[obstacles]]
segment = {{ a = [0.0, -100.0], b = [0.0, 100.0] }}
"#
        )
    };
    let spacing = |x: f64| {
        let sim = Sim::from_toml(&text(x), Some(0)).unwrap();
        (sim.diag.r_alpha_k, sim.diag.r_alpha)
    };
    assert_eq!(spacing(31.0), (20.0, 30.0), "no obstacle within r_β = 30 m");
    // Robot 0 sees the wall at x m, robots 1 and 2 at the same distance: the mean is the
    // repulsion 95 (1/x − 1/30)/x² + 7 (30 − x) of one pair.
    let f = |x: f64| 95.0 * (1.0 / x - 1.0 / 30.0) / (x * x) + 7.0 * (30.0 - x);
    let mut last = 20.0;
    for x in [29.8, 29.5, 29.2, 29.0] {
        let (rk, ra) = spacing(x);
        assert!((rk - (20.0 - f(x))).abs() < 1e-9, "x = {x}: {rk}");
        assert!(rk < last);
        assert!((ra - 1.5 * rk).abs() < 1e-9);
        last = rk;
    }
    let (rk, ra) = spacing(28.0);
    assert!(rk < 10.0 && ra == 10.0, "below r_α1: r_α = r_α1 ({rk}, {ra})");
}

/// Algorithm 5.1 sensor by sensor: when target 2 of the split presets appears at 25 s,
/// each sensor joins the group `split_group` assigns it from the positions of that step
/// (no sensing noise, so the estimates are the truth), and each group's virtual leader
/// belongs to it.
#[test]
fn split_presets_assign_each_sensor_as_algorithm_5_1() {
    for name in ["ch5_split", "ch5_split_balanced", "ch5_split_four"] {
        let path = format!("{}/../../formation_env/scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let mut sim = Sim::from_toml(&std::fs::read_to_string(&path).unwrap(), None).unwrap();
        while !sim.world.targets[1].present {
            sim.step(Action::Avf).unwrap();
        }
        let w = &sim.world;
        let mode: SplitMode = sim.config.options.split;
        let sensors: Vec<u32> = (0..w.n_robots() as u32).collect();
        let (mut takes, mut order) = (Vec::new(), Vec::new());
        let prm = SplitParams { test_offset: 10.0, line_tolerance: 1e-9 };
        split_group(mode, &w.est_pos, &sensors, w.est_target_pos[0], w.est_target_pos[1], &prm, &mut takes, &mut order);
        for (i, t) in takes.iter().enumerate() {
            assert_eq!(sim.diag.group[i], *t as i32, "{name}: sensor {i}");
        }
        for (k, &l) in sim.diag.group_leader.iter().enumerate() {
            assert!(l >= 0 && sim.diag.group[l as usize] == k as i32, "{name}: group {k}'s virtual leader {l} is a member of it");
        }
    }
}

/// (5.3) reads "its *member* nearest the target": a group's virtual leader is a sensor
/// that was a linked member of that group at the previous step (a free one only while
/// the group has no member). When target 2 of ch5_split_four disappears at 95 s its four
/// sensors return as free sensors of group 1 (Remark 5.2); one of them passing nearer
/// target 1 than the group used to take the lead, and every linked sensor of the group
/// fell free until the four were back (26-27 free for ~100 s with seeds 1 and 2).
#[test]
fn virtual_leaders_are_members_and_returning_sensors_do_not_dissolve_the_group() {
    use formation_core::controller::Role;
    let path = format!("{}/../../formation_env/scenarios/ch5_split_four.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    for seed in 0..6 {
        let mut sim = Sim::from_toml(&text, Some(seed)).unwrap();
        let mut most_free = 0;
        while sim.world.t < 150.0 {
            let (role, group) = (sim.diag.role.clone(), sim.diag.group.clone());
            sim.step(Action::Avf).unwrap();
            for (k, &l) in sim.diag.group_leader.iter().enumerate() {
                let was_member = |i: usize| group[i] == k as i32 && matches!(role[i], Role::Active | Role::Leader);
                if l >= 0 && (0..role.len()).any(was_member) {
                    assert!(was_member(l as usize), "seed {seed}, t = {:.1}: group {k}'s leader {l} was not its member", sim.world.t);
                }
            }
            if sim.world.t > 95.05 {
                most_free = most_free.max(sim.diag.role.iter().filter(|r| **r == Role::Free).count());
            }
        }
        assert!(most_free < 10, "seed {seed}: {most_free} of 30 sensors free after the four returned");
    }
}
