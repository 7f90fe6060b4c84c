//! The collinear formation (§3.5) must form behind a moving target with nothing in the
//! way, at swarm sizes and starts none of the presets has (drawn from
//! `examples/obstacle_sweep.rs --controller collinear --kind none`; each case ended the
//! run unformed with Algorithm 3.1 as printed, `rules.crowd_at_target = false`).

mod common;
use common::{run, sweep_case, sweep_case_with};
use formation_core::Sim;

/// The sweep's scenario for the collinear law (80 m spawn box), nothing in the way,
/// `extra` appended, run to the end.
fn run_case(count: usize, seed: u64, target: [f64; 2], velocity: [f64; 2], extra: &str) -> Sim {
    let mut s = sweep_case("collinear", count, seed, target, velocity, extra);
    run(&mut s);
    s
}

/// Asserts that each case forms by the end of the run, and stays unformed as printed.
fn forms_only_with_the_rules(cases: &[(u64, usize, [f64; 2], [f64; 2])], formation: &str) {
    for &(seed, count, target, velocity) in cases {
        let s = run_case(count, seed, target, velocity, formation);
        let m = &s.metrics;
        assert!(m.reached, "case {seed}: reaches the target (final error {:.0} m)", m.final_tracking_error);
        assert!(
            m.final_formation_error < s.config.options.formation_tolerance,
            "case {seed}: {count} robots end formed (final formation error {:.1} m)",
            m.final_formation_error
        );
        assert_eq!((m.robot_collisions, m.obstacle_penetrations), (0, 0), "case {seed}");
        let mut literal = sweep_case_with("collinear", count, seed, target, velocity, formation, "robust", &["crowd_at_target"]);
        run(&mut literal);
        assert!(literal.metrics.final_formation_error > 5.0, "case {seed}: as printed the run ends unformed ({:.1} m)", literal.metrics.final_formation_error);
    }
}

/// The sweep's V led from the target. Two followers held one node 20 m either side for
/// good while another node stayed free (cases 172, 177), or a follower pulled to a node
/// on the leader's far side was walled off in the pocket between the leader and the
/// robot beside it, where circling the nearer of the two ran it into the other (cases 3,
/// 174, 183: 35-53 m mean robot-node error for 1 400 s).
#[test]
fn a_v_led_from_the_target_forms_behind_it() {
    forms_only_with_the_rules(
        &[
            (3, 3, [476.5, 80.2], [0.080, -0.412]),
            (174, 3, [300.1, 78.2], [0.070, 0.347]),
            (183, 4, [385.7, 205.8], [-0.344, -0.133]),
            (177, 5, [437.0, 83.4], [0.137, 0.412]),
            (172, 7, [445.1, -116.8], [0.168, 0.239]),
        ],
        "",
    );
}

/// The line through the leader at δ_d = π/2 (the presets' "parallel formation"): two
/// holders of one node (12 of the sweep's 200 such runs ended unformed, none now).
#[test]
fn a_line_centred_on_the_leader_forms_behind_the_target() {
    forms_only_with_the_rules(
        &[(1, 5, [286.0, 188.0], [0.126, -0.221]), (10, 4, [333.8, -117.7], [-0.285, 0.153])],
        "[formation]\nshape = \"line_centered\"\nangle = 1.5707963267948966\n",
    );
}
