//! Minimum-of-repeats cost of one task step and its stages (robust to a noisy machine).
#[path = "../benches/common/scenarios.rs"]
mod scenarios;
use std::time::Instant;
use formation_core::observe::ObsConfig;
use formation_core::reward::RewardConfig;
use formation_core::scenario::parse;
use formation_core::task::{ActionConfig, ActionMode, Source, Task, TaskConfig};

fn cfg(mode: ActionMode) -> TaskConfig {
    let cfg = parse(&scenarios::scenario("shape", 9, 5, 1, false)).unwrap();
    TaskConfig { source: Source::Fixed(Box::new(cfg)), action: ActionConfig { mode, ..ActionConfig::default() }, obs: ObsConfig::default(),
        reward: RewardConfig::default(), max_steps: Some(1000), terminate_on_success: Some(false), trail_len: 0 }
}

fn main() {
    if std::env::args().any(|a| a == "--size") { let mut t = Task::new(cfg(ActionMode::Acceleration)).unwrap(); t.seed(1); t.reset().unwrap(); let v = serde_json::to_value(&t).unwrap(); sizes("task", &v); return; }
    if std::env::args().any(|a| a == "--batch") { batch_sweep(); return; }
    for (label, mode) in [("random", ActionMode::Acceleration), ("avf", ActionMode::Residual)] {
        let mut t = Task::new(cfg(mode)).unwrap();
        t.seed(3);
        t.reset().unwrap();
        let (n, d) = (t.n_robots(), t.obs_dim());
        let mut obs = vec![0f32; n * d];
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let acts: Vec<Vec<f32>> = (0..64).map(|_| (0..2 * n).map(|_| { x ^= x << 13; x ^= x >> 7; x ^= x << 17;
            if mode == ActionMode::Residual { 0.0 } else { (x >> 40) as f32 / (1u64 << 23) as f32 - 1.0 } }).collect()).collect();
        let (mut best_step, mut best_obs) = (f64::INFINITY, f64::INFINITY);
        let reps = 200;
        for r in 0..400 {
            let t0 = Instant::now();
            for k in 0..reps {
                if t.last.truncated || t.last.terminated { t.reset().unwrap(); }
                t.step(&acts[(r + k) % 64]).unwrap();
            }
            best_step = best_step.min(t0.elapsed().as_secs_f64() / reps as f64);
            let t0 = Instant::now();
            for _ in 0..reps { t.observe(&mut obs); }
            best_obs = best_obs.min(t0.elapsed().as_secs_f64() / reps as f64);
        }
        println!("{label}: step {:.2} us, observe {:.2} us", best_step * 1e6, best_obs * 1e6);
    }
}

#[allow(dead_code)]
pub fn batch_sweep() {
    use formation_core::batch::{Batch, BatchOut};
    for b in [1usize, 16, 64, 256, 1024, 4096] {
        let mut batch = Batch::new(cfg(ActionMode::Acceleration), b).unwrap();
        let (n, d) = (batch.tasks[0].n_robots(), batch.tasks[0].obs_dim());
        let mut obs = vec![0f32; b * n * d];
        let mut fo = obs.clone();
        let (mut rw, mut ar, mut al, mut te) = (vec![0f64; b], vec![0f32; b * n], vec![false; b * n], vec![0f64; b * 5]);
        let (mut f1, mut f2, mut f3, mut f4) = (vec![false; b], vec![false; b], vec![false; b], vec![false; b]);
        batch.reset(Some(&(0..b as u64).map(Some).collect::<Vec<_>>()), None, &mut obs).unwrap();
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let tables: Vec<Vec<f32>> = (0..8).map(|_| (0..2 * n * b).map(|_| { x ^= x << 13; x ^= x >> 7; x ^= x << 17; (x >> 40) as f32 / (1u64 << 23) as f32 - 1.0 }).collect()).collect();
        let mut k = 0;
        let reps = (4096 / b).max(2);
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let t0 = Instant::now();
            for _ in 0..reps {
                k = (k + 1) % 8;
                batch.step(&tables[k], true, BatchOut { obs: &mut obs, final_obs: &mut fo, reward: &mut rw, agent_reward: &mut ar, alive: &mut al, terms: &mut te,
                    terminated: &mut f1, truncated: &mut f2, success: &mut f3, reset: &mut f4 }).unwrap();
            }
            best = best.min(t0.elapsed().as_secs_f64() / (reps * b) as f64);
        }
        println!("batch {b}: {:.2} us per env-step (wall), {:.0} env-steps/s", best * 1e6, 1.0 / best);
    }
}

fn sizes(path: &str, v: &serde_json::Value) {
    let n = serde_json::to_string(v).unwrap().len();
    if n < 2000 { return; }
    println!("{path}: {n} bytes json");
    if let serde_json::Value::Object(m) = v { for (k, x) in m { sizes(&format!("{path}.{k}"), x); } }
}
