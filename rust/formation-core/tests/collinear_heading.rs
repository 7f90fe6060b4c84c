//! The collinear leader's orientation term after a hand-over for hindrance (`docs/controller.md`,
//! "Leader hindrance", `rules.release_heading`), on runs of the sweep
//! (`examples/obstacle_sweep.rs --controller collinear --kind wall`) where a wall lies
//! across the line through the target at β_d = 0. With the term as printed, every leader
//! in turn is pulled onto that line behind the wall (case 7: 14 hand-overs) or round the
//! wall's end and back (case 99), and none reaches the target in 1500 s; with the term
//! dropped near obstacles until a leader is past where the lead was handed on, each run
//! reaches it, with no collision and no contact.

mod common;

use common::{run, sweep_case, sweep_case_with};

#[test]
fn successors_of_a_hindered_leader_get_round_a_wall_across_the_heading() {
    let cases =
        [(7, 3, [328.6, -131.8], [0.103, 0.049], ([144.7, -164.9], [194.3, -41.3])), (99, 3, [307.4, 131.7], [-0.143, 0.062], ([194.5, 16.4], [91.2, 257.5]))];
    for (seed, count, target, velocity, (a, b)) in cases {
        let wall = format!("[[obstacles]]\nwall = {{ a = [{}, {}], b = [{}, {}], thickness = 10.0 }}\n", a[0], a[1], b[0], b[1]);
        let mut s = sweep_case("collinear", count, seed, target, velocity, &wall);
        let changes = run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "wall case {seed}: reaches (final error {:.0} m, {changes} leader changes)", m.final_tracking_error);
        assert_eq!(m.robot_collisions, 0, "wall case {seed}: no collision");
        assert_eq!(m.obstacle_penetrations, 0, "wall case {seed}: no contact");
        let mut literal = sweep_case_with("collinear", count, seed, target, velocity, &wall, "robust", &["release_heading"]);
        run(&mut literal);
        assert!(!literal.metrics.reached, "wall case {seed}: with the term as printed the target is not reached");
    }
}
