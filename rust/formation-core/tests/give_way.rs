//! The rotational push giving way (`rules.give_way`, `docs/controller.md`), on runs of the sweep that
//! collided or touched a wall with the pushes summed as printed.
//!
//! Robots following a boundary in opposite senses in larger swarms of the sweep
//! (`examples/obstacle_sweep.rs --robots 20`): each pushed round the wall, or round the
//! robot walling it off, with the Algorithm 2.1 fallback magnitude (several times the
//! (3.37) repulsion at any distance), and the two drove into each other (before the
//! push gave way, `node_formation::YIELD_FRACTION`, each of these runs had a collision:
//! head on at 4 m/s, down to 1.25 m; `rules.give_way = false` still does, with the
//! escapes of that release, `trap_stall = false`, and its collinear leader,
//! `release_heading = false`). Now each reaches, with no collision
//! and no contact.

mod common;

use common::{run, sweep_case, sweep_case_with};

fn wall(a: [f64; 2], b: [f64; 2]) -> String {
    format!("[[obstacles]]\nwall = {{ a = [{}, {}], b = [{}, {}], thickness = 10.0 }}\n", a[0], a[1], b[0], b[1])
}

#[test]
fn robots_meeting_head_on_round_an_obstacle_give_way() {
    let u = "[[obstacles]]\nu_shape = { center = [183.3, -74.9], width = 185.5, depth = 79.2, thickness = 10.0, opening = \"west\" }\n";
    let cases = [
        ("shape", 18, [311.2, 80.6], [0.173, 0.227], wall([166.9, -158.0], [108.3, 68.2])),
        ("shape", 31, [270.6, 156.8], [0.362, 0.128], wall([141.1, 16.9], [89.9, 105.1])),
        ("shape", 31, [270.6, 156.8], [0.362, 0.128], wall([148.3, 4.5], [86.6, 110.9]) + &wall([65.0, 148.1], [-31.0, 313.9])),
        ("collinear", 37, [325.0, -116.7], [0.044, -0.272], u.to_string()),
    ];
    for (law, seed, target, velocity, tables) in cases {
        let mut s = sweep_case(law, 20, seed, target, velocity, &tables);
        run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "{law} case {seed}: reaches (final error {:.0} m)", m.final_tracking_error);
        assert_eq!(m.robot_collisions, 0, "{law} case {seed}: no collision (closest pair {:.2} m)", m.min_robot_distance);
        assert_eq!(m.obstacle_penetrations, 0, "{law} case {seed}: no contact");
        let mut literal = sweep_case_with(law, 20, seed, target, velocity, &tables, "robust", &["give_way", "end_stalled_escapes", "release_heading"]);
        run(&mut literal);
        assert!(literal.metrics.robot_collisions > 0, "{law} case {seed}: the push as printed collides");
    }
}

/// A V of 5 robots at a U (sweep U case 1): with the turns summed as printed, followers
/// in the U's inner corner turned round the arm and the back wall at once and one
/// touched the U at 293 s. At a concave corner the turn into the other obstacle is
/// dropped (`avoid_obstacles::rotates_into_another`).
#[test]
fn a_robot_at_the_corner_of_a_u_turns_out_of_it() {
    let u = "[[obstacles]]\nu_shape = { center = [229.5, 77.9], width = 134.5, depth = 128.1, thickness = 10.0, opening = \"west\" }\n";
    let mut s = sweep_case("shape", 5, 1, [286.0, 188.0], [0.126, -0.221], u);
    run(&mut s);
    assert!(s.metrics.reached);
    assert_eq!((s.metrics.robot_collisions, s.metrics.obstacle_penetrations), (0, 0), "no collision, no contact");
    let mut literal = sweep_case_with("shape", 5, 1, [286.0, 188.0], [0.126, -0.221], u, "robust", &["give_way", "end_stalled_escapes"]);
    run(&mut literal);
    assert!(literal.metrics.obstacle_penetrations > 0, "the turns summed as printed touch the wall");
}

/// A cooperative swarm of 25 at a gap (sweep gap case 70): the obstacle terms of all
/// robots, summed (4.30), drove robots into robots stopped ahead of them (one collision,
/// at the gap). The other robots' terms now give way to a robot closing in within
/// r_α0 / 2 (`cooperative::CLOSE_FRACTION`).
#[test]
fn a_cooperative_swarm_does_not_push_its_robots_into_each_other() {
    let gap = wall([353.1, -47.1], [254.6, 126.4]) + &wall([208.5, 207.5], [109.9, 381.2]);
    let mut s = sweep_case("cooperative", 25, 70, [434.6, 246.8], [-0.221, -0.081], &gap);
    run(&mut s);
    assert!(s.metrics.reached, "reaches (final error {:.0} m)", s.metrics.final_tracking_error);
    assert_eq!(s.metrics.robot_collisions, 0, "no collision (closest pair {:.2} m)", s.metrics.min_robot_distance);
    assert_eq!(s.metrics.obstacle_penetrations, 0, "no contact");
    let mut literal = sweep_case_with("cooperative", 25, 70, [434.6, 246.8], [-0.221, -0.081], &gap, "robust", &["give_way", "end_stalled_escapes"]);
    run(&mut literal);
    assert!(literal.metrics.robot_collisions > 0, "the terms summed as printed collide");
}
