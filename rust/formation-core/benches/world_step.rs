//! Criterion benches of the core, grouped:
//!
//! - `world_step/...`: the bare world (controller "none", a fixed control) — dynamics,
//!   sensing and the per-step metrics — over N robots and M obstacles;
//! - `controller/<name>/N`: one full `Sim::step(Action::Avf)` (control → world →
//!   controller update → metrics) of each of the six controllers, N ∈ {9, …, 10 000};
//! - `batch/...`: `Batch::step` of B tasks of 9 robots and 5 obstacles (observations,
//!   rewards, autoreset), random actions and the analytic controller (residual 0), and
//!   random actions without a controller (`random_none`: no formation update).
//!
//! Scenarios come from `common/scenarios.rs` (lattice swarms at their working density).
//! Throughput is reported per step (elements = 1 step).

#[path = "common/scenarios.rs"]
mod scenarios;

use std::hint::black_box;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use formation_core::batch::{Batch, BatchBuffers};
use formation_core::math::Vec2;
use formation_core::observe::ObsConfig;
use formation_core::reward::RewardConfig;
use formation_core::scenario::{ControllerKind, parse};
use formation_core::task::{ActionConfig, ActionMode, Source, TaskConfig};
use formation_core::{Action, Sim};

/// The Python extension's allocator, so the batch rows measure what its users get.
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

const SIZES: [usize; 5] = [9, 30, 100, 1000, 10_000];

fn sim(controller: &str, n: usize, m: usize, noise: bool) -> Sim {
    let mut s = Sim::new(parse(&scenarios::scenario(controller, n, m, 1, noise)).unwrap(), Some(1)).unwrap();
    // Past the start-up transient (targets appear, leaders are chosen, first splits).
    for _ in 0..40 {
        s.step(Action::Avf).unwrap();
    }
    s
}

/// Fewer samples for the big swarms so the whole suite stays within a few minutes.
fn configure(g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>, n: usize) {
    let (samples, secs) = if n >= 10_000 {
        (10, 3)
    } else if n >= 1000 {
        (15, 2)
    } else {
        (30, 1)
    };
    g.sample_size(samples).measurement_time(Duration::from_secs(secs)).warm_up_time(Duration::from_millis(500));
}

fn world_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("world_step");
    let mut cases: Vec<(usize, usize, bool)> = SIZES.iter().map(|&n| (n, 5, false)).collect();
    cases.extend([(9, 5, true), (1000, 0, false), (1000, 50, false)]);
    for (n, m, noise) in cases {
        configure(&mut g, n);
        let mut s = sim("none", n, m, noise);
        let u = vec![Vec2::new(0.1, -0.05); n];
        g.throughput(Throughput::Elements(1));
        let id = format!("n{n}_m{m}{}", if noise { "_noise" } else { "" });
        g.bench_function(BenchmarkId::from_parameter(id), |b| b.iter(|| s.step(Action::Accel(black_box(&u))).unwrap()));
    }
    g.finish();
}

fn controllers(c: &mut Criterion) {
    for name in scenarios::CONTROLLERS {
        let mut g = c.benchmark_group(format!("controller/{name}"));
        for n in SIZES {
            configure(&mut g, n);
            let mut s = sim(name, n, 5, false);
            g.throughput(Throughput::Elements(1));
            g.bench_function(BenchmarkId::from_parameter(n), |b| b.iter(|| s.step(black_box(Action::Avf)).unwrap()));
        }
        g.finish();
    }
}

/// The 9-robot, 5-obstacle task of the environment comparisons, run by the shape
/// controller or by `ControllerKind::None` (the same swarm, obstacles and target).
fn task_config(controller: ControllerKind, mode: ActionMode) -> TaskConfig {
    let mut cfg = parse(&scenarios::scenario("shape", 9, 5, 1, false)).unwrap();
    cfg.controller = controller;
    TaskConfig {
        source: Source::Fixed(Box::new(cfg)),
        action: ActionConfig { mode, ..ActionConfig::default() },
        obs: ObsConfig::default(),
        reward: RewardConfig::default(),
        max_steps: Some(1000),
        terminate_on_success: Some(false),
        trail_len: 0,
        // As a learning batch that asks for no episode statistics.
        episode_metrics: false,
    }
}

fn batch(c: &mut Criterion) {
    let mut g = c.benchmark_group("batch");
    // `random_none`: the same task without a controller, so without the formation
    // controller's per-step update that the observations and rewards otherwise read.
    let cases = [
        ("random", ControllerKind::Shape, ActionMode::Acceleration, &[1usize, 64, 1024, 4096][..]),
        ("avf", ControllerKind::Shape, ActionMode::Residual, &[1024, 4096][..]),
        ("random_none", ControllerKind::None, ActionMode::Acceleration, &[1024, 4096][..]),
    ];
    for (label, controller, mode, sizes) in cases {
        for &b in sizes {
            let mut batch = Batch::new(task_config(controller, mode), b).unwrap();
            let mut buf = BatchBuffers::new(&batch);
            batch.reset(Some(&(0..b as u64).map(Some).collect::<Vec<_>>()), None, &mut buf.obs).unwrap();
            // Random actions in [-1, 1] (a fixed table, cycled); residual mode uses 0 = AVF.
            let a = batch.action_len();
            let mut x = 0x2545_F491_4F6C_DD1Du64;
            let table: Vec<Vec<f32>> = (0..8)
                .map(|_| {
                    (0..a * b)
                        .map(|_| {
                            x ^= x << 13;
                            x ^= x >> 7;
                            x ^= x << 17;
                            if mode == ActionMode::Residual { 0.0 } else { (x >> 40) as f32 / (1u64 << 23) as f32 - 1.0 }
                        })
                        .collect()
                })
                .collect();
            let mut k = 0;
            g.throughput(Throughput::Elements(b as u64));
            g.sample_size(if b >= 1024 { 15 } else { 30 }).measurement_time(Duration::from_secs(2)).warm_up_time(Duration::from_millis(500));
            g.bench_function(BenchmarkId::new(label, b), |bch| {
                bch.iter(|| {
                    k = (k + 1) % table.len();
                    batch.step(&table[k], true, buf.out()).unwrap();
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, world_step, controllers, batch);
criterion_main!(benches);
