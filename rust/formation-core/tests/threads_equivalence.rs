//! A large world steps bit-identically on one thread and on two: every controller's
//! per-robot laws, neighbour sets, observation rows and the metrics' pair scan and
//! obstacle clearances run in parallel jobs above 2048 robots, and each robot's result
//! reads only the shared state.

#[path = "../benches/common/scenarios.rs"]
mod scenarios;

use formation_core::scenario::parse;
use formation_core::{Action, Sim};

/// Everything a step writes, printed exactly (`{:?}` of an f64 round-trips its bits).
fn fingerprint(s: &Sim) -> String {
    let m = &s.metrics;
    format!(
        "{:?}|{:?}|{:?}|{:?}|{:?}|{}|{:?}|{}",
        s.world.pos, s.world.vel, s.world.applied_u, s.diag, m.min_robot_distance, m.robot_collisions, m.min_obstacle_clearance, m.obstacle_penetrations
    )
}

fn run(text: &str, threads: usize, steps: usize) -> Vec<String> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        let mut sim = Sim::new(parse(text).unwrap(), None).unwrap();
        let mut out = vec![fingerprint(&sim)];
        for _ in 0..steps {
            sim.step(Action::Avf).unwrap();
            out.push(fingerprint(&sim));
        }
        out
    })
}

#[test]
fn large_worlds_step_the_same_on_one_and_two_threads() {
    let mut names = vec!["none"];
    names.extend(scenarios::CONTROLLERS);
    for name in names {
        let text = scenarios::scenario(name, 2500, 12, 4, true);
        let (one, two) = (run(&text, 1, 6), run(&text, 2, 6));
        for (k, (a, b)) in one.iter().zip(&two).enumerate() {
            assert!(a == b, "{name}: step {k} differs between 1 and 2 threads");
        }
    }
}
