//! The state of one swarm of the scaling scenario over a fixed number of steps: the
//! numbers behind `gabriel_links` in `docs/controller.md`. Every `--every` steps it prints the
//! step rate since the last report (wall time), the closest pair, the pairs in contact
//! (closer than two robot radii), the mean number of robots within 10 m of a robot and
//! the mean distance to the first target. Pairs are counted directly (N² at each report).
//!
//! ```text
//! cargo run --release -p formation-core --example swarm_state -- [--controller cooperative]
//!     [--robots 30] [--steps 3000] [--every 1000] [--mean] [--max-accel 20] [--profile dissertation|robust]
//! ```

#[path = "../benches/common/scenarios.rs"]
mod scenarios;

use std::time::Instant;

use formation_core::scenario::{ObstacleSharing, Profile, parse};
use formation_core::world::World;
use formation_core::{Action, Sim};

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// Closest pair, pairs in contact, mean robots within 10 m, mean distance to target 0.
fn state(w: &World) -> (f64, usize, f64, f64) {
    let n = w.pos.len();
    let (mut closest, mut contact, mut near) = (f64::INFINITY, 0usize, 0usize);
    for i in 0..n {
        for j in i + 1..n {
            let d = (w.pos[i] - w.pos[j]).norm();
            closest = closest.min(d);
            contact += (d < 2.0 * w.spec.robot_radius) as usize;
            near += 2 * (d < 10.0) as usize;
        }
    }
    let target = w.targets[0].pos;
    let to_target = w.pos.iter().map(|p| (p - target).norm()).sum::<f64>() / n as f64;
    (closest, contact, near as f64 / n as f64, to_target)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let controller: String = arg(&args, "--controller", "cooperative".to_string());
    let n: usize = arg(&args, "--robots", 30);
    let steps: usize = arg(&args, "--steps", 3000);
    let every: usize = arg(&args, "--every", 1000).max(1);
    let mut config = parse(&scenarios::scenario(&controller, n, 5, 1, false)).expect("the scaling scenario parses");
    if args.iter().any(|a| a == "--mean") {
        config.options.share_obstacles = ObstacleSharing::Mean;
    }
    config.robots.max_accel = arg(&args, "--max-accel", config.robots.max_accel);
    config.options.profile = if arg(&args, "--profile", "dissertation".to_string()) == "robust" { Profile::Robust } else { Profile::Dissertation };
    let mut sim = Sim::new(config, Some(1)).expect("valid scenario");
    println!("{controller}, {n} robots, 5 obstacles");
    println!("| step | steps/s | closest pair, m | pairs in contact | robots within 10 m | distance to target, m |");
    println!("|---:|---:|---:|---:|---:|---:|");
    let (mut t0, mut last) = (Instant::now(), 0);
    for k in 1..=steps {
        sim.step(Action::Avf).expect("AVF steps need no input");
        if k % every == 0 || k == steps {
            let rate = (k - last) as f64 / t0.elapsed().as_secs_f64();
            let (closest, contact, near, to_target) = state(&sim.world);
            println!("| {k} | {rate:.0} | {closest:.2} | {contact} | {near:.1} | {to_target:.0} |");
            (t0, last) = (Instant::now(), k);
        }
    }
}
