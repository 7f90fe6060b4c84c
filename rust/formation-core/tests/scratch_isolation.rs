//! The buffers that the controller, the observations and the rewards rebuild on every
//! call live per thread and are shared by every task the thread steps: nothing may carry
//! from one task into the next. Tasks stepped in turn on one thread (as a batch's
//! thread does) must follow, bit for bit, the trajectories each follows on its own.

use formation_core::observe::ObsConfig;
use formation_core::reward::RewardConfig;
use formation_core::scenario::random::{Family, Split};
use formation_core::task::{ActionConfig, ActionMode, Source, Task, TaskConfig};

fn task(family: Family, robots: usize, mode: ActionMode, seed: u64) -> Task {
    let cfg = TaskConfig {
        source: Source::Family { family, robots, split: Split::Train, profile: Default::default(), rules: Default::default() },
        action: ActionConfig { mode, per_robot_gains: mode == ActionMode::Gains, ..ActionConfig::default() },
        obs: ObsConfig { include_avf: true, ..ObsConfig::default() },
        reward: RewardConfig::default(),
        max_steps: Some(150),
        terminate_on_success: None,
        trail_len: 0,
        episode_metrics: true,
    };
    let mut t = Task::new(cfg).unwrap();
    t.seed(seed);
    t.reset().unwrap();
    t
}

/// Actions in [-1, 1] from a fixed sequence (`k`: the step, `i`: the task).
fn action(len: usize, k: usize, i: usize) -> Vec<f32> {
    (0..len).map(|j| (((j * 31 + k * 17 + i * 7) % 23) as f32 / 11.0) - 1.0).collect()
}

/// Each task's observations, rewards and reset points over `steps` steps.
fn run(tasks: &mut [Task], steps: usize, interleaved: bool) -> Vec<Vec<(Vec<u32>, u64)>> {
    let mut out = vec![Vec::new(); tasks.len()];
    let one = |t: &mut Task, i: usize, k: usize, out: &mut Vec<(Vec<u32>, u64)>| {
        let (r, c) = t.action_shape();
        let s = t.step(&action(r * c, k, i)).unwrap();
        if s.terminated || s.truncated {
            t.reset().unwrap();
        }
        let mut obs = vec![0.0f32; t.n_robots() * t.obs_dim()];
        t.observe(&mut obs);
        out.push((obs.iter().map(|x| x.to_bits()).collect(), s.reward.to_bits()));
    };
    if interleaved {
        for k in 0..steps {
            for (i, t) in tasks.iter_mut().enumerate() {
                one(t, i, k, &mut out[i]);
            }
        }
    } else {
        for (i, t) in tasks.iter_mut().enumerate() {
            for k in 0..steps {
                one(t, i, k, &mut out[i]);
            }
        }
    }
    out
}

#[test]
fn tasks_stepped_in_turn_on_one_thread_follow_their_own_trajectories() {
    // Different swarm sizes in turn (small swarms scan, 60 and 120 robots use the grids
    // and node indices), circles and lines, every action mode.
    for mode in [ActionMode::Acceleration, ActionMode::Residual, ActionMode::Gains] {
        let make =
            || vec![task(Family::Shape, 9, mode, 1), task(Family::Shape, 120, mode, 2), task(Family::Collinear, 60, mode, 3), task(Family::Shape, 9, mode, 4)];
        let alone = run(&mut make(), 150, false);
        let in_turn = run(&mut make(), 150, true);
        for (i, (a, b)) in alone.iter().zip(&in_turn).enumerate() {
            let first = a.iter().zip(b).position(|(x, y)| x != y);
            assert!(first.is_none(), "{mode:?}: task {i} departs from its own trajectory at step {first:?}");
        }
    }
}
