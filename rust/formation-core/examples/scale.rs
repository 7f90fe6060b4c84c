//! The scaling table of `docs/performance.md`: steps per second of one world of N
//! robots (5 obstacles) under each controller, `Sim::step(Action::Avf)` in release.
//! Each cell is the median of `--reps` timed runs of at least `--secs` seconds each, every
//! run from the same state (40 steps after the start).
//! `--cpu` divides by the thread's on-CPU time (`/proc/thread-self/schedstat`) instead
//! of wall time: on a machine shared with other jobs that is the rate of an unshared core.
//!
//! ```text
//! cargo run --release -p formation-core --example scale -- [--sizes 9,30,100,1000,10000]
//!     [--controllers none,single,...] [--obstacles 5] [--reps 5] [--secs 0.3] [--no-metrics]
//! ```

#[path = "../benches/common/scenarios.rs"]
mod scenarios;

use std::time::Instant;

use formation_core::scenario::parse;
use formation_core::{Action, Sim};

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

/// This thread's time on a CPU, s (Linux; None elsewhere).
fn cpu_time() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    Some(s.split_whitespace().next()?.parse::<f64>().ok()? * 1e-9)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sizes: Vec<usize> = arg(&args, "--sizes", "9,30,100,1000,10000".to_string()).split(',').map(|s| s.parse().unwrap()).collect();
    let all = format!("none,{}", scenarios::CONTROLLERS.join(","));
    let names: Vec<String> = arg(&args, "--controllers", all).split(',').map(String::from).collect();
    let m: usize = arg(&args, "--obstacles", 5);
    let reps: usize = arg(&args, "--reps", 5);
    let secs: f64 = arg(&args, "--secs", 0.3);
    let metrics = !args.iter().any(|a| a == "--no-metrics");
    let cpu = args.iter().any(|a| a == "--cpu") && cpu_time().is_some();
    let clock = |t0: &Instant| if cpu { cpu_time().unwrap() } else { t0.elapsed().as_secs_f64() };
    println!(
        "steps/s of one world, {m} obstacles, metrics {}; median of {reps} runs of >= {secs} s ({} time)",
        if metrics { "on" } else { "off" },
        if cpu { "CPU" } else { "wall" }
    );
    println!();
    println!("| N | {} |", names.join(" | "));
    println!("|---:|{}", "---:|".repeat(names.len()));
    for &n in &sizes {
        let mut row = format!("| {n} |");
        for name in &names {
            let mut sim = Sim::new(parse(&scenarios::scenario(name, n, m, 1, false)).unwrap(), Some(1)).unwrap();
            sim.set_metrics_enabled(metrics);
            for _ in 0..40 {
                sim.step(Action::Avf).unwrap();
            }
            // Every run starts from the same state: a step's cost follows the swarm's state
            // (a swarm that gathers gets slower), so runs going on from one another would
            // time later and later parts of the episode.
            let start = sim;
            let mut rates = Vec::with_capacity(reps);
            for _ in 0..reps {
                let mut sim = start.clone();
                let t0 = Instant::now();
                let c0 = clock(&t0);
                let mut k = 0u64;
                while k < 3 || t0.elapsed().as_secs_f64() < secs {
                    sim.step(Action::Avf).unwrap();
                    k += 1;
                }
                rates.push(k as f64 / (clock(&t0) - c0));
            }
            rates.sort_by(f64::total_cmp);
            row.push_str(&format!(" {:.0} |", rates[reps / 2]));
        }
        println!("{row}");
    }
}
