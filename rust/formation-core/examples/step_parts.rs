//! Where a batched learning step's time goes, part by part, on one thread: B worlds of a
//! task family (default: the shape family, 9 robots) stepped in order with the analytic
//! controller acting (the residual mode's zero residual), each step split into the parts
//! `Task::step` runs, each timed, each world prefetching the next one's state as the
//! batch does (`Task::prefetch`). Each part is timed twice: over the B worlds, and over a
//! batch small enough to stay in the cache (`--small`, default 16 worlds), where the part
//! costs what its own code computes with no wait on memory; each keeps the best of
//! `--rounds` alternating rounds. Beside them, two floors measured the same way: writing
//! the observation rows' bytes, and the world alone under the controller "none".
//!
//! ```text
//! cargo run --release -p formation-core --example step_parts -- [--family shape] [--robots N] [--worlds 4096] [--steps 60] [--small 16] [--rounds 3]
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

const PARTS: [&str; 8] =
    ["prefetch the next world", "controller: u_AVF", "world: integrate, sense", "controller: update", "metrics", "rewards", "observations", "resets"];

/// Per-part seconds over `steps × worlds` env-steps, the total, and the last observations.
struct Run {
    spent: [f64; PARTS.len()],
    total: f64,
    env_steps: usize,
    tasks: Vec<Task>,
    obs: Vec<f32>,
}

fn run(cfg: &TaskConfig, worlds: usize, steps: usize) -> Run {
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
        for (k, o) in obs.chunks_mut(n * d).enumerate() {
            let mut clock = Instant::now();
            let mut lap = |k: usize| {
                let now = Instant::now();
                spent[k] += (now - clock).as_secs_f64();
                clock = now;
            };
            if let Some(next) = tasks.get(k + 1) {
                next.prefetch();
            }
            lap(0);
            let t = &mut tasks[k];
            counted.copy_from_slice(&t.sim.world.alive);
            let sim = &mut t.sim;
            sim.controller.control(&sim.world, &mut sim.diag, &mut u);
            lap(1);
            sim.world.step(&u);
            lap(2);
            sim.controller.update(&sim.world, &mut sim.diag);
            lap(3);
            sim.metrics.record(&sim.world, &sim.diag);
            lap(4);
            t.rewards.compute(&t.cfg.reward, &t.sim.world, &t.sim.diag, &counted);
            lap(5);
            t.observe(o);
            lap(6);
            if t.sim.world.steps >= t.step_limit_now() || t.sim.world.n_alive() == 0 {
                t.reset().unwrap();
                t.observe(o);
            }
            lap(7);
        }
    }
    Run { spent, total: t_all.elapsed().as_secs_f64(), env_steps: steps * worlds, tasks, obs }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let family_name: String = arg(&args, "--family", "shape".to_string());
    let family = Family::from_name(&family_name).unwrap_or_else(|| panic!("--family {family_name}: not a family"));
    let worlds: usize = arg(&args, "--worlds", 4096);
    let steps: usize = arg(&args, "--steps", 60);
    // The in-cache batch is never the larger one.
    let small: usize = arg(&args, "--small", 16).clamp(1, worlds.max(1));
    let cfg = TaskConfig {
        source: Source::Family {
            family,
            robots: arg(&args, "--robots", family.default_robots()),
            split: Split::Train,
            profile: Default::default(),
            rules: Default::default(),
        },
        action: ActionConfig::default(),
        obs: ObsConfig::default(),
        reward: RewardConfig::default(),
        max_steps: None,
        terminate_on_success: None,
        trail_len: 0,
        episode_metrics: true,
    };
    // The small batch steps as many env-steps as the large one, so both see the same
    // mix of episode phases (and resets). Rounds alternate between the two and each part
    // keeps its best round: the VM's speed swings from second to second.
    let rounds: usize = arg(&args, "--rounds", 3);
    let best = |a: Run, b: Run| Run { spent: std::array::from_fn(|k| a.spent[k].min(b.spent[k])), total: a.total.min(b.total), ..b };
    let (mut cached, mut big) = (run(&cfg, small, (steps * worlds / small).max(1)), run(&cfg, worlds, steps));
    for _ in 1..rounds {
        cached = best(cached, run(&cfg, small, (steps * worlds / small).max(1)));
        big = best(big, run(&cfg, worlds, steps));
    }
    let per = |s: f64, r: &Run| s / r.env_steps as f64 * 1e9;

    // Floors: the observation bytes written (the buffer the rows fill), and the world
    // with no controller (integration, sensing noise, obstacle boxes).
    let mut obs = std::mem::take(&mut big.obs);
    let t0 = Instant::now();
    for s in 0..steps {
        obs.fill(s as f32);
        black_box(&obs);
    }
    let write_floor = t0.elapsed().as_secs_f64() / big.env_steps as f64 * 1e9;
    let mut world_only: Vec<_> = big.tasks.iter().map(|t| t.sim.world.clone()).collect();
    let (n, d) = (big.tasks[0].n_robots(), big.tasks[0].obs_dim());
    let zero = vec![Vec2::zeros(); n];
    let t0 = Instant::now();
    for _ in 0..steps {
        for w in &mut world_only {
            w.step(&zero);
        }
    }
    let world_floor = t0.elapsed().as_secs_f64() / big.env_steps as f64 * 1e9;

    println!(
        "{family_name} family, {n} robots, D = {d}; {worlds} worlds × {steps} steps on one thread, AVF acting, and {small} worlds (in cache) for as many env-steps"
    );
    println!();
    println!("| part | ns per env-step, {worlds} worlds | share | ns, {small} worlds | waiting on memory |");
    println!("|---|---:|---:|---:|---:|");
    for (k, name) in PARTS.iter().enumerate() {
        let (b, c) = (per(big.spent[k], &big), per(cached.spent[k], &cached));
        println!("| {name} | {b:.0} | {:.0} % | {c:.0} | {:.0} % |", 100.0 * big.spent[k] / big.total, 100.0 * (b - c).max(0.0) / b);
    }
    let (b, c) = (per(big.total, &big), per(cached.total, &cached));
    println!("| **all** | **{b:.0}** | | **{c:.0}** | {:.0} % |", 100.0 * (b - c).max(0.0) / b);
    println!();
    println!("floors: writing the observation rows' bytes {write_floor:.0} ns; the world alone under zero control {world_floor:.0} ns");
    println!(
        "one thread: {:.0} env-steps/s ({worlds} worlds), {:.0} ({small} worlds)",
        big.env_steps as f64 / big.total,
        cached.env_steps as f64 / cached.total
    );
}
