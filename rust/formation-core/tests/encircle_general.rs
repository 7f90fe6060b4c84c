//! V formations that reach a moving target with nothing in the way must end on the
//! circle round it under the robust profile (drawn from `examples/obstacle_sweep.rs
//! --kind none`; each case ended the run unformed before the circle's contention rules
//! of `formation/assign.rs`, `rules.ring_contention`).

mod common;
use common::{run, sweep_case, with_profile};
use formation_core::Sim;

/// The sweep's scenario for a V (the `shape` law), nothing in the way.
fn scenario(count: usize, seed: u64, target: [f64; 2], velocity: [f64; 2]) -> Sim {
    sweep_case("shape", count, seed, target, velocity, "")
}

/// Two followers pulled to one free node of the circle stopped where their repulsion
/// balanced the pulls, both outside r_a (17–37 m mean robot-node error for good), or a
/// robot at the edge of r_a chattered between moving up (case 2) and being pulled back
/// (case 3), or two robots in case 4 chased the same free node round the ring.
#[test]
fn two_robots_never_hold_up_the_circle_by_contending_for_one_node() {
    let cases = [
        (6, 4, [332.9, 10.5], [-0.050, 0.222]),
        (20, 7, [300.8, 115.6], [-0.208, 0.277]),
        (27, 3, [302.5, -183.3], [0.159, -0.441]),
        (46, 4, [451.2, 68.6], [0.252, -0.125]),
        (80, 5, [349.6, -13.2], [0.066, -0.104]),
        (164, 5, [398.6, -98.1], [0.016, 0.184]),
    ];
    for (seed, count, target, velocity) in cases {
        let mut s = scenario(count, seed, target, velocity);
        run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "case {seed}: reaches the target (final error {:.0} m)", m.final_tracking_error);
        assert!(
            m.final_formation_error < s.config.options.formation_tolerance,
            "case {seed}: {count} robots end on the circle (final formation error {:.1} m)",
            m.final_formation_error
        );
        assert_eq!(m.robot_collisions, 0, "case {seed}: no collisions");
    }
}

/// Twelve robots: the ring's floor r_τ^min (86.9 m) is wider than r_τ = 60 m, where
/// (3.44) holds the leader. Centred on the target, the ring left the leader 27 m inside
/// it, off node 0, and two followers stood off each other or held one node 20 m either
/// side while another stayed free (82 of 100 such runs ended unformed, these four
/// among them, 7-32 m). The ring now passes through the leader, and of two robots
/// within r_a of one node the nearer holds it.
#[test]
fn circles_wider_than_r_tau_close_round_the_leader() {
    let cases =
        [(0, [386.3, 109.3], [0.109, 0.305]), (1, [286.0, 188.0], [0.126, -0.221]), (3, [476.5, 80.2], [0.080, -0.412]), (5, [384.9, -105.5], [0.099, -0.177])];
    for (seed, target, velocity) in cases {
        let mut s = scenario(12, seed, target, velocity);
        run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "case {seed}: reaches the target (final error {:.0} m)", m.final_tracking_error);
        assert!(s.diag.formation_error < 5.0, "case {seed}: on the circle at the end ({:.1} m)", s.diag.formation_error);
        assert_eq!((m.robot_collisions, m.obstacle_penetrations), (0, 0), "case {seed}");
        let l = s.diag.leader as usize;
        assert!((s.world.pos[l] - s.diag.nodes[0]).norm() < 1.0, "case {seed}: the leader on node 0");
    }
}

/// `ch3_noise_angle` with 5 robots (σ = 1 m position noise): a follower walled off at
/// the circle stood off the leader at about r_r, and the noise moved the leader in and
/// out of r_r from step to step, so its trap window never completed and it stayed 110 m
/// from its node in every seed. A blocker now counts for `BLOCKER_HOLD` after it was
/// last within r_r.
#[test]
fn sensing_noise_does_not_keep_a_walled_off_robot_from_its_circle_node() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../formation_env/scenarios/ch3_noise_angle.toml");
    let text = with_profile(&std::fs::read_to_string(path).expect("preset").replace("count = 9", "count = 5"), "robust", &[]);
    for seed in [0, 1, 2] {
        let mut s = Sim::from_toml(&text, Some(seed)).expect("scenario");
        run(&mut s);
        assert!(s.metrics.reached, "seed {seed}: the leader reaches r_τ");
        assert!(s.diag.formation_error < 5.0, "seed {seed}: on the circle at the end ({:.1} m)", s.diag.formation_error);
        assert_eq!(s.metrics.robot_collisions, 0, "seed {seed}");
    }
}
