//! V formations that reach a moving target with nothing in the way must end on the
//! circle round it (drawn from `examples/obstacle_sweep.rs --kind none`; each case ended
//! the run unformed before the circle's contention rules of `formation/assign.rs`).

use formation_core::{Action, Sim};

/// A V of `count` robots spawned in an 80 m box at the origin (seed `seed`), a target
/// from `target` at `velocity`, chapter-4 speeds, nothing in the way.
fn scenario(count: usize, seed: u64, target: [f64; 2], velocity: [f64; 2]) -> Sim {
    let text = format!(
        "name = \"encircle\"\ndt = 0.1\nduration = 1500.0\ncontroller = \"shape\"\n[robots]\n\
         spawn = {{ count = {count}, min = [-40.0, -40.0], max = [40.0, 40.0], min_separation = 15.0 }}\nmax_speed = 2.0\nmax_accel = 20.0\n\
         [[targets]]\nstart = [{}, {}]\nvelocity = [{}, {}]\n",
        target[0], target[1], velocity[0], velocity[1]
    );
    Sim::from_toml(&text, Some(seed)).expect("scenario")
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
        while !s.finished() {
            s.step(Action::Avf).unwrap();
        }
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
