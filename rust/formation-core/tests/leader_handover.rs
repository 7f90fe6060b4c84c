//! Algorithm 3.2: the leadership passes to the nearest-to-target robot that is neither
//! broken nor hindered, for a broken leader (robots.breaks) and a hindered one. The
//! swarm runs under the robust profile: with the leader uncapped (the dissertation
//! profile) the followers, as fast as it, never catch up with their nodes.

use formation_core::controller::Role;
use formation_core::{Action, Sim};

fn swarm(extra: &str) -> Sim {
    let text = format!(
        r#"
name = "handover"
duration = 120.0
controller = "shape"
[robots]
positions = [[300.0, 0.0], [240.0, 60.0], [240.0, -60.0], [180.0, 120.0], [180.0, -120.0]]
max_speed = 5.0
{extra}
[[targets]]
start = [900.0, 0.0]
[formation]
shape = "v"
[options]
profile = "robust"
"#
    );
    Sim::from_toml(&text, None).expect("scenario")
}

fn run_to(sim: &mut Sim, t: f64) {
    while sim.world.t + 1e-9 < t {
        sim.step(Action::Avf).unwrap();
    }
}

#[test]
fn broken_leader_hands_over_to_the_nearest_robot() {
    let mut sim = swarm("breaks = [{ robot = 0, at = 30.0 }]");
    assert_eq!(sim.diag.leader, 0, "the robot nearest the target leads at t = 0");
    run_to(&mut sim, 29.9);
    assert_eq!(sim.diag.leader, 0);
    run_to(&mut sim, 30.1);
    let l = sim.diag.leader as usize;
    assert_ne!(l, 0);
    assert_eq!(sim.diag.role[0], Role::Broken);
    let d = |i: usize| (sim.world.pos[i] - sim.world.targets[0].pos).norm();
    assert!((1..5).all(|i| d(l) <= d(i)), "the new leader is the nearest alive robot");
    // One node per alive robot; the broken robot is left out.
    assert_eq!(sim.diag.nodes.len(), 4);
    assert_eq!(sim.diag.node[0], -1);
    run_to(&mut sim, 120.0);
    assert_eq!(sim.diag.leader as usize, l, "the new leader keeps the role");
    assert!(sim.metrics.final_formation_error < 5.0, "the four re-form the V: {:.1} m", sim.metrics.final_formation_error);
    assert_eq!(sim.metrics.robot_collisions, 0);
}

#[test]
fn hindered_leader_hands_over_and_becomes_free() {
    // A wall across the leader's path only: the members pass beside it.
    let mut sim = swarm("");
    let text = sim.config.clone();
    let mut cfg = text;
    cfg.obstacles.push(formation_core::scenario::ObstacleConfig {
        wall: Some(formation_core::scenario::WallConfig { a: [450.0, -30.0], b: [450.0, 30.0], thickness: 10.0 }),
        ..Default::default()
    });
    sim = Sim::new(cfg, None).unwrap();
    let mut hand = None;
    while !sim.finished() {
        sim.step(Action::Avf).unwrap();
        if hand.is_none() && sim.diag.leader != 0 {
            hand = Some((sim.world.t, sim.diag.leader as usize));
            let c = sim.world.spec.obstacles[0].clearance(sim.world.pos[0], sim.world.t);
            assert!(c <= 30.0 + 1.0, "handed over when the wall came within r_β: clearance {c:.1}");
            assert_ne!(sim.diag.role[0], Role::Leader);
        }
    }
    let (t, l) = hand.expect("the hindered leader hands over");
    assert!(t > 10.0 && t < 60.0, "at {t:.1} s");
    let c = sim.world.spec.obstacles[0].clearance(sim.world.pos[l], t);
    assert!(c > 30.0, "the new leader is not hindered");
    assert_eq!(sim.metrics.robot_collisions, 0);
    assert_eq!(sim.metrics.obstacle_penetrations, 0);
}

#[test]
fn circle_shape_encircles_from_the_start() {
    let text = r#"
name = "circle"
duration = 300.0
controller = "shape"
[robots]
positions = [[-300.0, 0.0], [-360.0, 40.0], [-360.0, -40.0], [-420.0, 0.0]]
max_speed = 5.0
[[targets]]
start = [0.0, 0.0]
[formation]
shape = "circle"
"#;
    let mut sim = Sim::from_toml(text, None).unwrap();
    let r_min = formation_core::formation::nodes::circle_min_radius(45.0, 4);
    let d0 = (sim.world.pos[0] - sim.world.targets[0].pos).norm();
    for q in &sim.diag.nodes {
        assert!(((q - sim.world.targets[0].pos).norm() - d0.max(r_min)).abs() < 1e-9, "nodes on the circle through the leader");
    }
    run_to(&mut sim, 300.0);
    assert!(sim.metrics.final_formation_error < 2.0, "{:.1}", sim.metrics.final_formation_error);
    assert!(sim.metrics.final_tracking_error < 1.0, "leader at r_τ: {:.2}", sim.metrics.final_tracking_error);
}
