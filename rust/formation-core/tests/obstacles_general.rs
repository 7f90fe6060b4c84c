//! Walls and U's that no preset has, between a swarm and a target that keeps moving
//! (drawn from a sweep of random geometries; each case failed before the rule it tests).

mod common;
use common::{run, sweep_case};
use formation_core::Sim;

/// The sweep's scenario (80 m spawn box) with one obstacle table.
fn scenario(controller: &str, count: usize, seed: u64, target: [f64; 2], velocity: [f64; 2], obstacle: &str) -> Sim {
    sweep_case(controller, count, seed, target, velocity, &format!("[[obstacles]]\n{obstacle}"))
}

/// A target moving away about as fast as a robot following an obstacle's boundary gets
/// round it: the robot never came `trap_progress` closer to the target than where it
/// was trapped, so it kept circling the wall (or the U) for the whole run. It now leaves
/// once it is that much closer to where the target was.
#[test]
fn a_receding_target_does_not_keep_a_robot_circling_the_obstacle() {
    let cases = [
        (54, [313.4, 170.5], [0.260, 0.136], "wall = { a = [202.5, -86.7], b = [115.6, 73.1], thickness = 10.0 }"),
        (96, [279.0, 139.2], [0.245, 0.345], "wall = { a = [199.4, 12.8], b = [68.3, 275.7], thickness = 10.0 }"),
        (196, [360.8, 76.6], [0.445, 0.172], "wall = { a = [225.2, 4.1], b = [175.4, 238.6], thickness = 10.0 }"),
        (98, [431.6, -7.4], [-0.351, -0.150], "wall = { a = [187.6, -183.4], b = [192.7, 116.5], thickness = 10.0 }"),
        (26, [379.0, 201.6], [0.224, 0.034], "u_shape = { center = [286.6, 129.5], width = 179.8, depth = 156.1, thickness = 10.0, opening = \"west\" }"),
        (46, [451.2, 68.6], [0.252, -0.125], "u_shape = { center = [277.9, 32.6], width = 172.1, depth = 130.5, thickness = 10.0, opening = \"west\" }"),
    ];
    for (seed, target, velocity, obstacle) in cases {
        let mut s = scenario("single", 1, seed, target, velocity, obstacle);
        run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "case {seed} ({obstacle}): reaches the target (final error {:.0} m)", m.final_tracking_error);
        assert_eq!(m.obstacle_penetrations, 0, "case {seed}: no contact");
    }
}

/// (4.30) shares every robot's obstacle terms with all: in a concave corner one robot's
/// turn along one wall pointed into the other wall for its neighbour, at least as strong
/// as that neighbour's own repulsion, and the swarm was driven into and through the U.
/// The cases were drawn with every robot in r_α linked (`gabriel_links = false`), and
/// reach the target so; with the Gabriel links two of them (88, 195: the target crosses
/// the U and the swarm waits for it by or in the U) end short of it (`docs/controller.md`, "Cooperative
/// control"), but no robot enters a wall or touches another with either.
#[test]
fn shared_obstacle_terms_never_push_a_robot_through_a_wall() {
    let cases = [
        (142, 5, [428.3, 68.8], [-0.459, -0.056], "u_shape = { center = [306.4, 33.9], width = 139.1, depth = 153.2, thickness = 10.0, opening = \"west\" }"),
        (183, 4, [385.7, 205.8], [-0.344, -0.133], "u_shape = { center = [248.5, 108.7], width = 183.1, depth = 135.1, thickness = 10.0, opening = \"west\" }"),
        (195, 7, [337.9, -95.2], [-0.178, 0.031], "u_shape = { center = [223.2, -64.3], width = 120.0, depth = 90.0, thickness = 10.0, opening = \"west\" }"),
        (88, 4, [300.2, -23.1], [-0.090, 0.076], "u_shape = { center = [232.6, 1.3], width = 98.7, depth = 117.2, thickness = 10.0, opening = \"west\" }"),
    ];
    for (seed, count, target, velocity, obstacle) in cases {
        for literal in [true, false] {
            let obstacle = format!("{obstacle}\n[options.rules]\ngabriel_links = {}", !literal);
            let mut s = scenario("cooperative", count, seed, target, velocity, &obstacle);
            run(&mut s);
            let m = &s.metrics;
            assert_eq!(m.obstacle_penetrations, 0, "case {seed} ({literal}): no robot inside the U (min clearance {:.1} m)", m.min_obstacle_clearance);
            assert_eq!(m.robot_collisions, 0, "case {seed} ({literal}): no collisions");
            if literal {
                assert!(m.reached, "case {seed}: reaches the target (final error {:.0} m)", m.final_tracking_error);
            }
        }
    }
}

/// With a leader hindered as soon as an obstacle is in range (Algorithm 3.2 as printed),
/// every robot that took the lead at a wall met the same wall and handed it on: 40-100
/// hand-overs, and the formation never got round. Hindered now also needs stalled
/// progress (the `stall_progress` default): 9-16 hand-overs, and it gets round.
#[test]
fn a_formation_gets_round_a_wall_without_passing_the_lead_back_and_forth() {
    let cases = [
        (0, 5, [386.3, 109.3], [0.109, 0.305], "wall = { a = [199.5, 25.1], b = [152.8, 189.8], thickness = 10.0 }"),
        (13, 3, [340.5, 83.8], [0.189, 0.396], "wall = { a = [158.9, -73.1], b = [100.3, 165.1], thickness = 10.0 }"),
        (27, 3, [302.5, -183.3], [0.159, -0.441], "wall = { a = [72.5, -149.1], b = [125.0, -62.5], thickness = 10.0 }"),
        (31, 4, [270.6, 156.8], [0.362, 0.128], "wall = { a = [141.1, 16.9], b = [89.9, 105.1], thickness = 10.0 }"),
    ];
    for (seed, count, target, velocity, obstacle) in cases {
        let mut s = scenario("shape", count, seed, target, velocity, obstacle);
        let changes = run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "case {seed}: the leader reaches r_τ (final error {:.0} m, {changes} hand-overs)", m.final_tracking_error);
        assert!(changes <= 20, "case {seed}: {changes} hand-overs");
        assert_eq!(m.obstacle_penetrations, 0, "case {seed}: no contact");
    }
}

/// Two walls with a gap narrower than the V, and U's deeper than r_β, across a V's way.
/// With the stall measured against the moving target (which recedes while a leader
/// slides round a wall end) and the doubled window ending after a leader had a window
/// clear of obstacles (the next one walks up from behind the swarm), the lead went back
/// and forth between two robots at the same wall for the whole run; and a leader
/// following a U's wall out of it was deposed for moving away from the target, for a
/// robot outside that walked back in. Now the stall is measured towards where the
/// target was when the window began, the doubling lasts until a leader is past where the
/// lead was handed on, and a leader escaping the obstacle that deposed the one before is
/// not hindered by it.
#[test]
fn a_formation_gets_past_gaps_and_out_of_u_traps() {
    let gap = |a: [f64; 4], b: [f64; 4]| {
        format!(
            "wall = {{ a = [{}, {}], b = [{}, {}], thickness = 10.0 }}\n[[obstacles]]\nwall = {{ a = [{}, {}], b = [{}, {}], thickness = 10.0 }}",
            a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]
        )
    };
    let u =
        |c: [f64; 2], w: f64, d: f64| format!("u_shape = {{ center = [{}, {}], width = {w}, depth = {d}, thickness = 10.0, opening = \"west\" }}", c[0], c[1]);
    let cases = [
        (5, 3, [384.9, -105.5], [0.099, -0.177], gap([106.1, -251.4, 154.6, -74.3], [162.8, -44.4, 200.7, 94.0])),
        (38, 3, [287.2, 138.5], [0.144, 0.032], gap([184.2, -66.5, 125.6, 55.0], [110.3, 86.8, 36.3, 240.1])),
        (89, 7, [432.3, 164.4], [0.127, 0.009], gap([263.1, -90.8, 199.9, 75.4], [186.2, 111.4, 155.0, 193.4])),
        (12, 3, [350.8, 235.2], [0.452, -0.111], u([184.7, 111.9], 123.3, 103.7)),
        (19, 3, [276.6, 129.1], [0.097, -0.069], u([138.0, 81.2], 190.4, 81.9)),
        (43, 4, [454.7, -79.1], [0.150, 0.275], u([234.8, 8.2], 162.3, 139.3)),
    ];
    for (seed, count, target, velocity, obstacle) in cases {
        let mut s = scenario("shape", count, seed, target, velocity, &obstacle);
        let changes = run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "case {seed}: the leader reaches r_τ (final error {:.0} m, {changes} hand-overs)", m.final_tracking_error);
        assert_eq!((m.robot_collisions, m.obstacle_penetrations), (0, 0), "case {seed}: no collision, no contact");
    }
}

/// A single robot waiting by a wall's end for a target that comes towards it along the
/// far side: the target closed the distance by itself, so each escape ended after a few
/// metres, and Table 2.1, evaluated afresh, turned the robot back (case 24: 650 s at the
/// wall's end, then once round the wall; 143–304 m short at 1500 s). An escape now ends
/// on the target's distance only once the robot is `trap_progress` closer to it than its
/// trap point is.
#[test]
fn a_robot_leaves_a_wall_when_it_gains_on_the_target_not_when_the_target_comes() {
    let cases = [
        (24, [423.2, -240.0], [-0.153, 0.251], [187.1, -162.1, 273.7, -9.3]),
        (28, [335.1, 176.1], [-0.254, -0.232], [196.7, 49.0, 158.7, 121.2]),
        (91, [422.4, 69.2], [-0.216, -0.058], [239.2, -47.7, 205.0, 160.7]),
    ];
    for (seed, target, velocity, [ax, ay, bx, by]) in cases {
        let wall = format!("wall = {{ a = [{ax}, {ay}], b = [{bx}, {by}], thickness = 10.0 }}");
        let mut s = scenario("single", 1, seed, target, velocity, &wall);
        run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "case {seed}: reaches the target (final error {:.0} m)", m.final_tracking_error);
        assert_eq!(m.obstacle_penetrations, 0, "case {seed}: no contact");
    }
}
