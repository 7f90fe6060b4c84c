//! Where a batched learning step's time goes, part by part, on one thread: B worlds of a
//! task family (default: the shape family, 9 robots) stepped in order with the analytic
//! controller acting (the residual mode's zero residual), each step split into the parts
//! `Task::step` runs, each timed. Beside them, two floors measured the same way: writing
//! the observation rows' bytes, and the world alone under the controller "none".
//!
//! ```text
//! cargo run --release -p formation-core --example step_parts -- [--family shape] [--worlds 4096] [--steps 60]
//! ```

use std::hint::black_box;
use std::time::Instant;

use formation_core::math::Vec2;
use formation_core::observe::ObsConfig;
use formation_core::reward::RewardConfig;
use formation_core::scenario::random::{Family, Split};
use formation_core::task::{ActionConfig, Source, Task, TaskConfig};

fn arg<T: std::str::FromStr>(args: &[String], name: &str, default: T) -> T {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).and_then(|v| v.parse().ok()).unwrap_or(default)
}

const PARTS: [&str; 7] = ["controller: u_AVF", "world: integrate, sense", "controller: update", "metrics", "rewards", "observations", "resets"];

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let family_name: String = arg(&args, "--family", "shape".to_string());
    let family = Family::from_name(&family_name).unwrap_or_else(|| panic!("--family {family_name}: not a family"));
    let worlds: usize = arg(&args, "--worlds", 4096);
    let steps: usize = arg(&args, "--steps", 60);
    let cfg = TaskConfig {
        source: Source::Family { family, robots: family.default_robots(), split: Split::Train, profile: Default::default(), rules: Default::default() },
        action: ActionConfig::default(),
        obs: ObsConfig::default(),
        reward: RewardConfig::default(),
        max_steps: None,
        terminate_on_success: None,
        trail_len: 0,
        episode_metrics: true,
    };
    let mut tasks: Vec<Task> = (0..worlds)
        .map(|i| {
            let mut t = Task::new(cfg.clone()).unwrap();
            t.seed(i as u64);
            t.reset().unwrap();
            t
        })
        .collect();
    let (n, d) = (tasks[0].n_robots(), tasks[0].obs_dim());
    let mut u = vec![Vec2::zeros(); n];
    let mut obs = vec![0.0f32; worlds * n * d];
    let mut counted = vec![false; n];
    let mut spent = [0.0f64; PARTS.len()];
    let t_all = Instant::now();
    for _ in 0..steps {
        for (t, o) in tasks.iter_mut().zip(obs.chunks_mut(n * d)) {
            let mut clock = Instant::now();
            let mut lap = |k: usize| {
                let now = Instant::now();
                spent[k] += (now - clock).as_secs_f64();
                clock = now;
            };
            counted.copy_from_slice(&t.sim.world.alive);
            let sim = &mut t.sim;
            sim.controller.control(&sim.world, &mut sim.diag, &mut u);
            lap(0);
            sim.world.step(&u);
            lap(1);
            sim.controller.update(&sim.world, &mut sim.diag);
            lap(2);
            sim.metrics.record(&sim.world, &sim.diag);
            lap(3);
            t.rewards.compute(&t.cfg.reward, &t.sim.world, &t.sim.diag, &counted);
            lap(4);
            t.observe(o);
            lap(5);
            if t.sim.world.steps >= t.step_limit_now() || t.sim.world.n_alive() == 0 {
                t.reset().unwrap();
                t.observe(o);
            }
            lap(6);
        }
    }
    let total = t_all.elapsed().as_secs_f64();
    let per = |s: f64| s / (steps * worlds) as f64 * 1e9;

    // Floors: the observation bytes written (the buffer the rows fill), and the world
    // with no controller (integration, sensing noise, obstacle boxes).
    let t0 = Instant::now();
    for s in 0..steps {
        obs.fill(s as f32);
        black_box(&obs);
    }
    let write_floor = per(t0.elapsed().as_secs_f64());
    let mut world_only: Vec<_> = tasks.iter().map(|t| t.sim.world.clone()).collect();
    let zero = vec![Vec2::zeros(); n];
    let t0 = Instant::now();
    for _ in 0..steps {
        for w in &mut world_only {
            w.step(&zero);
        }
    }
    let world_floor = per(t0.elapsed().as_secs_f64());

    println!("{family_name} family, {n} robots, D = {d}; {worlds} worlds × {steps} steps on one thread, AVF acting");
    println!();
    println!("| part | ns per env-step | share |");
    println!("|---|---:|---:|");
    for (name, s) in PARTS.iter().zip(spent) {
        println!("| {name} | {:.0} | {:.0} % |", per(s), 100.0 * s / total);
    }
    println!("| **all** | **{:.0}** | |", per(total));
    println!();
    println!("floors: writing the observation rows' bytes {write_floor:.0} ns; the world alone under zero control {world_floor:.0} ns");
    println!("one thread: {:.0} env-steps/s", (steps * worlds) as f64 / total);
}
