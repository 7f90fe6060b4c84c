//! B tasks stepped in one call, in parallel with rayon. Each task is independent and
//! owns its RNG streams, so a batch is bit-identical to B single tasks stepped one by
//! one. Outputs go straight into caller-provided buffers (no copies, no allocation).
//!
//! With `autoreset`, a task that terminates or truncates has its final observation
//! written to `final_obs`, is reset to the next episode of its seed stream, and its
//! `obs` row holds the new episode's first observation (Gymnasium's SAME_STEP mode).

use rayon::prelude::*;

use crate::error::{CoreError, Result};
use crate::task::{Task, TaskConfig, action};

/// Per-step output buffers for B tasks of N robots with D-dimensional observations.
pub struct BatchOut<'a> {
    /// B × N × D.
    pub obs: &'a mut [f32],
    /// B × N × D; written only where `reset` is set.
    pub final_obs: &'a mut [f32],
    /// B: the single-agent reward.
    pub reward: &'a mut [f64],
    /// B × N: each robot's reward.
    pub agent_reward: &'a mut [f32],
    /// B × N: alive after the step (before any autoreset).
    pub alive: &'a mut [bool],
    /// B × 5: the reward terms (`reward::TERM_NAMES`).
    pub terms: &'a mut [f64],
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    pub success: &'a mut [bool],
    /// B: the task was reset after this step.
    pub reset: &'a mut [bool],
    /// B × S global states after the step (after any autoreset), when given.
    pub state: Option<&'a mut [f32]>,
    /// B × S: the states of the tasks reset in the step, before their reset (the
    /// episode's last, as `final_obs`), when given; written only where `reset`.
    pub final_state: Option<&'a mut [f32]>,
}

/// Owned output buffers sized for a batch, for Rust callers (the Python bindings write
/// into their own numpy arrays through `BatchOut` instead).
#[derive(Clone, Debug, Default)]
pub struct BatchBuffers {
    pub obs: Vec<f32>,
    pub final_obs: Vec<f32>,
    pub reward: Vec<f64>,
    pub agent_reward: Vec<f32>,
    pub alive: Vec<bool>,
    pub terms: Vec<f64>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
    pub success: Vec<bool>,
    pub reset: Vec<bool>,
    pub state: Vec<f32>,
    pub final_state: Vec<f32>,
}

impl BatchBuffers {
    pub fn new(batch: &Batch) -> Self {
        let (b, n, d) = (batch.len(), batch.task0().n_robots(), batch.task0().obs_dim());
        Self {
            obs: vec![0.0; b * n * d],
            final_obs: vec![0.0; b * n * d],
            reward: vec![0.0; b],
            agent_reward: vec![0.0; b * n],
            alive: vec![false; b * n],
            terms: vec![0.0; b * 5],
            terminated: vec![false; b],
            truncated: vec![false; b],
            success: vec![false; b],
            reset: vec![false; b],
            state: vec![0.0; b * batch.task0().state_dim()],
            final_state: vec![0.0; b * batch.task0().state_dim()],
        }
    }

    /// The buffers as the `out` argument of [`Batch::step`].
    pub fn out(&mut self) -> BatchOut<'_> {
        BatchOut {
            obs: &mut self.obs,
            final_obs: &mut self.final_obs,
            reward: &mut self.reward,
            agent_reward: &mut self.agent_reward,
            alive: &mut self.alive,
            terms: &mut self.terms,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            success: &mut self.success,
            reset: &mut self.reset,
            state: Some(&mut self.state),
            final_state: Some(&mut self.final_state),
        }
    }
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Batch {
    pub tasks: Vec<Task>,
    /// Two values per task standing in for the state and final-state rows when a step is
    /// not asked for them, so that the parallel split has the same shape either way
    /// (never read).
    #[serde(skip)]
    no_state: Vec<f32>,
}

/// Below this many tasks per thread the batch runs sequentially.
const MIN_PER_THREAD: usize = 4;
/// A batch of fewer robots in all steps on the calling thread: handing a step to the
/// pool and waking it costs about as much as stepping ~250 robots (B = 4 × 9 robots ran
/// 2–3× slower through the pool than in a plain loop on the 2-core machine).
const PARALLEL_MIN_ROBOTS: usize = 256;
/// A step splits the batch into at least this many runs per thread (for balance) of at
/// most `MAX_RUN` tasks.
const RUNS_PER_THREAD: usize = 4;
const MAX_RUN: usize = 64;

impl Batch {
    pub fn new(cfg: TaskConfig, size: usize) -> Result<Self> {
        if size == 0 {
            return Err(CoreError::bad_value("num_envs", 0, "must be >= 1"));
        }
        let first = Task::new(cfg)?;
        Ok(Self { tasks: vec![first; size], no_state: vec![0.0; 2 * size] })
    }

    pub fn len(&self) -> usize {
        self.tasks.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tasks.is_empty()
    }

    fn task0(&self) -> &Task {
        &self.tasks[0]
    }

    /// Whether a step is worth handing to the thread pool (results are the same either way).
    fn parallel(&self) -> bool {
        rayon::current_num_threads() > 1 && self.len() * self.task0().n_robots() >= PARALLEL_MIN_ROBOTS
    }

    /// Flat length of one task's action.
    pub fn action_len(&self) -> usize {
        let (r, c) = self.task0().action_shape();
        r * c
    }

    /// Seeds task i's episode stream with `streams[i]` (unless None) and resets the tasks in `mask`
    /// (all when None), writing their first observations into `obs`.
    pub fn reset(&mut self, streams: Option<&[Option<u64>]>, mask: Option<&[bool]>, obs: &mut [f32]) -> Result<()> {
        let b = self.len();
        if let Some(s) = streams
            && s.len() != b
        {
            return Err(CoreError::bad_value("seed", format!("{} seeds", s.len()), format!("must give one seed per env ({b})")));
        }
        if let Some(m) = mask
            && m.len() != b
        {
            return Err(CoreError::bad_value("reset_mask", format!("length {}", m.len()), format!("must have length num_envs = {b}")));
        }
        let od = self.task0().n_robots() * self.task0().obs_dim();
        let reset_one = |(i, (t, o)): (usize, (&mut Task, &mut [f32]))| {
            if mask.is_none_or(|m| m[i]) {
                if let Some(s) = streams.and_then(|s| s[i]) {
                    t.seed(s);
                }
                t.reset()?;
                t.observe(o);
            }
            Ok(())
        };
        if self.parallel() {
            self.tasks.par_iter_mut().zip(obs.par_chunks_mut(od)).enumerate().with_min_len(MIN_PER_THREAD).try_for_each(reset_one)
        } else {
            self.tasks.iter_mut().zip(obs.chunks_mut(od)).enumerate().try_for_each(reset_one)
        }
    }

    /// Steps every task with its row of `actions` (B × action_len). All actions and
    /// states are checked first, so an error leaves every task unchanged.
    pub fn step(&mut self, actions: &[f32], autoreset: bool, out: BatchOut<'_>) -> Result<()> {
        let a = self.action_len();
        let b = self.len();
        if actions.len() != a * b {
            return Err(CoreError::action("actions", format!("expected {} values ({b} envs × {a}), got {}", a * b, actions.len())));
        }
        // Checked first (in parallel for a large batch); only a failure scans in order
        // for the first bad env. Every task has the first one's action shape, so the
        // check reads no more of a task than its episode flags.
        let (rows, cols) = self.task0().action_shape();
        let parallel = self.parallel();
        let valid = |(t, act): (&Task, &[f32])| t.check_state().is_ok() && action::check(act, rows, cols).is_ok();
        let ok = if parallel {
            self.tasks.par_iter().zip(actions.par_chunks(a.max(1))).with_min_len(MIN_PER_THREAD).all(valid)
        } else {
            self.tasks.iter().zip(actions.chunks(a.max(1))).all(valid)
        };
        if !ok {
            for (i, (t, act)) in self.tasks.iter().zip(actions.chunks(a.max(1))).enumerate() {
                t.check(act).map_err(|e| with_env(e, i))?;
            }
        }
        let n = self.task0().n_robots();
        let od = n * self.task0().obs_dim();
        let sd = self.task0().state_dim();
        let BatchOut { obs, final_obs, reward, agent_reward, alive, terms, terminated, truncated, success, reset, state, final_state } = out;
        if self.no_state.len() != 2 * b {
            self.no_state.resize(2 * b, 0.0); // once, after a restore
        }
        // Without state rows each task gets one unread stand-in value.
        let (no_state, no_final) = self.no_state.split_at_mut(b);
        let (want_state, state, sw) = state_rows("state", state, no_state, b, sd)?;
        let (want_final, final_state, fw) = state_rows("final_state", final_state, no_final, b, sd)?;
        // Runs of tasks stepped in order on one thread, so that each can prefetch the
        // next one's state (scattered over the heap; the cache misses of a large batch).
        let run = if parallel { (b / (RUNS_PER_THREAD * rayon::current_num_threads())).clamp(1, MAX_RUN) } else { b };
        // Run c: its tasks, their actions and their rows of the buffers.
        let step_run = |c: usize, ts: &mut [Task], act: &[f32], out: BatchOut<'_>| -> Result<()> {
            let (mut state, mut final_state) = (out.state, out.final_state);
            for k in 0..ts.len() {
                if let Some(next) = ts.get(k + 1) {
                    next.prefetch();
                }
                // Task k's rows of the run's buffers, `w` values to a task.
                let (i, row) = (c * run + k, |w: usize| k * w..(k + 1) * w);
                let t = &mut ts[k];
                let r = t.step_checked(&act[row(a)]).map_err(|e| with_env(e, i))?;
                t.agent_rewards(&mut out.agent_reward[row(n)]);
                out.alive[row(n)].copy_from_slice(&t.sim.world.alive);
                out.terms[row(5)].copy_from_slice(&t.rewards.terms());
                (out.reward[k], out.terminated[k], out.truncated[k], out.success[k]) = (r.reward, r.terminated, r.truncated, r.success);
                out.reset[k] = autoreset && (r.terminated || r.truncated);
                if out.reset[k] {
                    t.observe(&mut out.final_obs[row(od)]);
                    if let Some(s) = final_state.as_deref_mut() {
                        t.state(&mut s[row(sd)]);
                    }
                    t.reset().map_err(|e| with_env(e, i))?;
                }
                t.observe(&mut out.obs[row(od)]);
                if let Some(s) = state.as_deref_mut() {
                    t.state(&mut s[row(sd)]);
                }
            }
            Ok(())
        };
        if !parallel {
            let (state, final_state) = (want_state.then_some(state), want_final.then_some(final_state));
            let out = BatchOut { obs, final_obs, reward, agent_reward, alive, terms, terminated, truncated, success, reset, state, final_state };
            return step_run(0, &mut self.tasks, actions, out);
        }
        self.tasks
            .par_chunks_mut(run)
            .zip(actions.par_chunks(run * a.max(1)))
            .zip(obs.par_chunks_mut(run * od))
            .zip(final_obs.par_chunks_mut(run * od))
            .zip(agent_reward.par_chunks_mut(run * n))
            .zip(alive.par_chunks_mut(run * n))
            .zip(terms.par_chunks_mut(run * 5))
            .zip(reward.par_chunks_mut(run))
            .zip(terminated.par_chunks_mut(run))
            .zip(truncated.par_chunks_mut(run))
            .zip(success.par_chunks_mut(run))
            .zip(reset.par_chunks_mut(run))
            .zip(state.par_chunks_mut(run * sw))
            .zip(final_state.par_chunks_mut(run * fw))
            .enumerate()
            .try_for_each(
                |(
                    c,
                    (
                        ((((((((((((ts, act), obs), final_obs), agent_reward), alive), terms), reward), terminated), truncated), success), reset), state),
                        final_state,
                    ),
                )| {
                    let (state, final_state) = (want_state.then_some(state), want_final.then_some(final_state));
                    let out = BatchOut { obs, final_obs, reward, agent_reward, alive, terms, terminated, truncated, success, reset, state, final_state };
                    step_run(c, ts, act, out)
                },
            )
    }

    /// Writes every task's global state (B × S) into `out`.
    pub fn states(&self, out: &mut [f32]) {
        let sd = self.task0().state_dim();
        if self.parallel() {
            self.tasks.par_iter().zip(out.par_chunks_mut(sd)).with_min_len(MIN_PER_THREAD).for_each(|(t, o)| t.state(o));
        } else {
            self.tasks.iter().zip(out.chunks_mut(sd)).for_each(|(t, o)| t.state(o));
        }
    }
}

/// The per-robot done flags of the multi-agent envs, B × N each, and the worlds' done (B).
pub struct AgentDone<'a> {
    pub terminated: &'a mut [bool],
    pub truncated: &'a mut [bool],
    pub done: &'a mut [bool],
    pub world_done: &'a mut [bool],
}

/// From a step's `alive` (B × N) and worlds' flags: a robot is terminated when it broke
/// or its world terminated, truncated when its world truncated and it is not terminated.
pub fn agent_done_flags(alive: &[bool], terminated: &[bool], truncated: &[bool], n: usize, out: AgentDone<'_>) {
    for (i, (&term, &trunc)) in terminated.iter().zip(truncated).enumerate() {
        out.world_done[i] = term || trunc;
        let rows = i * n..(i + 1) * n;
        let robots = alive[rows.clone()].iter().zip(&mut out.terminated[rows.clone()]);
        for ((a, rt), (rr, rd)) in robots.zip(out.truncated[rows.clone()].iter_mut().zip(&mut out.done[rows])) {
            *rt = !a || term;
            (*rr, *rd) = (trunc && !*rt, *rt || trunc);
        }
    }
}

/// A step's rows of S-value states: the caller's buffer (checked for B × S values) or,
/// when not asked for, one unread stand-in value per task. Returns (given, rows, width).
fn state_rows<'a>(name: &str, given: Option<&'a mut [f32]>, stand_in: &'a mut [f32], b: usize, sd: usize) -> Result<(bool, &'a mut [f32], usize)> {
    match given {
        Some(s) if s.len() == b * sd => Ok((true, s, sd)),
        Some(s) => Err(CoreError::action(name, format!("expected {} values ({b} envs × {sd}), got {}", b * sd, s.len()))),
        None => Ok((false, stand_in, 1)),
    }
}

fn with_env(e: CoreError, i: usize) -> CoreError {
    match e {
        CoreError::Action { argument, message } => CoreError::Action { argument: format!("{argument}[{i}]"), message },
        CoreError::State(m) => CoreError::State(format!("env {i}: {m}")),
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observe::ObsConfig;
    use crate::reward::RewardConfig;
    use crate::scenario::random::{Family, Split};
    use crate::task::{ActionConfig, Source};

    fn shape_family(robots: usize, max_steps: Option<u64>) -> TaskConfig {
        TaskConfig {
            source: Source::Family { family: Family::Shape, robots, split: Split::Train, profile: Default::default(), rules: Default::default() },
            action: ActionConfig::default(),
            obs: ObsConfig::default(),
            reward: RewardConfig::default(),
            max_steps,
            terminate_on_success: None,
            trail_len: 0,
            episode_metrics: true,
        }
    }

    /// Bad actions in several envs: the error names the first, and no task moved, through
    /// the pool (40 × 9 robots) and on the calling thread (40 × 4).
    #[test]
    fn bad_actions_name_the_first_bad_env_and_change_nothing() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for (robots, parallel) in [(9, true), (4, false)] {
            let b = 40;
            let mut batch = Batch::new(shape_family(robots, None), b).unwrap();
            assert_eq!(pool.install(|| batch.parallel()), parallel);
            let a = batch.action_len();
            let mut bufs = BatchBuffers::new(&batch);
            batch.reset(Some(&(0..b as u64).map(Some).collect::<Vec<_>>()), None, &mut bufs.obs).unwrap();
            let before: Vec<_> = batch.tasks.iter().map(|t| t.sim.world.pos.clone()).collect();
            let mut act = vec![0.1f32; a * b];
            act[37 * a + 3] = f32::INFINITY;
            act[9 * a + 1] = f32::NAN;
            let err = pool.install(|| batch.step(&act, true, bufs.out())).unwrap_err().to_string();
            assert!(err.contains("action[9]") && err.contains("NaN"), "{err}");
            assert!(batch.tasks.iter().zip(&before).all(|(t, p)| &t.sim.world.pos == p));
        }
    }

    /// A batch (metrics off) follows the same trajectories as single tasks (metrics on),
    /// global states and the final observations and states of reset tasks included,
    /// across autoresets of a randomized family: on two threads 37 tasks of 9 robots
    /// step in runs of 4 (the last one short), each prefetching the next; 6 tasks of 5
    /// robots step on the calling thread.
    #[test]
    fn batch_equals_single_tasks_with_metrics() {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        for (b, robots, parallel) in [(37, 9, true), (6, 5, false)] {
            let cfg = shape_family(robots, Some(40));
            let mut batch = Batch::new(TaskConfig { episode_metrics: false, ..cfg.clone() }, b).unwrap();
            assert_eq!(pool.install(|| batch.parallel()), parallel);
            let mut singles: Vec<Task> = (0..b).map(|_| Task::new(cfg.clone()).unwrap()).collect();
            let (n, d, a) = (batch.tasks[0].n_robots(), batch.tasks[0].obs_dim(), batch.action_len());
            let mut bufs = BatchBuffers::new(&batch);
            pool.install(|| batch.reset(Some(&(0..b as u64).map(|i| Some(7 + i)).collect::<Vec<_>>()), None, &mut bufs.obs)).unwrap();
            let mut one = vec![0.0f32; n * d];
            let sd = batch.tasks[0].state_dim();
            let mut st = vec![0.0f32; sd];
            for (i, t) in singles.iter_mut().enumerate() {
                t.seed(7 + i as u64);
                t.reset().unwrap();
                t.observe(&mut one);
                assert_eq!(one, bufs.obs[i * n * d..(i + 1) * n * d], "reset env {i}");
            }
            let mut resets = 0;
            for step in 0..100 {
                let act: Vec<f32> = (0..a * b).map(|k| (((k * 7 + step * 13) % 17) as f32 / 8.0) - 1.0).collect();
                pool.install(|| batch.step(&act, true, bufs.out())).unwrap();
                let (rw, rs, obs) = (&bufs.reward, &bufs.reset, &bufs.obs);
                resets += rs.iter().filter(|r| **r).count();
                for (i, t) in singles.iter_mut().enumerate() {
                    let r = t.step(&act[i * a..(i + 1) * a]).unwrap();
                    assert_eq!(r.reward.to_bits(), rw[i].to_bits(), "step {step} env {i}");
                    assert_eq!(rs[i], r.terminated || r.truncated, "reset flag, step {step} env {i}");
                    if r.terminated || r.truncated {
                        // The episode's last observation and state, before the reset.
                        t.observe(&mut one);
                        assert_eq!(one, bufs.final_obs[i * n * d..(i + 1) * n * d], "final obs, step {step} env {i}");
                        t.state(&mut st);
                        assert_eq!(st, bufs.final_state[i * sd..(i + 1) * sd], "final state, step {step} env {i}");
                        t.reset().unwrap();
                    }
                    t.observe(&mut one);
                    assert_eq!(one, obs[i * n * d..(i + 1) * n * d], "step {step} env {i}");
                    t.state(&mut st);
                    assert_eq!(st, bufs.state[i * sd..(i + 1) * sd], "state, step {step} env {i}");
                }
            }
            assert!(resets >= b, "every env should have been reset at least once, got {resets} resets");
            assert!(batch.tasks.iter().all(|t| !t.sim.metrics_enabled()));
            assert!(singles.iter().all(|t| t.sim.metrics_enabled()));
        }
    }

    /// Robot flags: broken robots are terminated; a truncated world truncates the others.
    #[test]
    fn agent_done_flags_follow_the_worlds_and_the_broken_robots() {
        let alive = [true, false, true, false];
        let (mut t, mut r, mut d, mut w) = ([false; 4], [false; 4], [false; 4], [false; 2]);
        let out = AgentDone { terminated: &mut t, truncated: &mut r, done: &mut d, world_done: &mut w };
        agent_done_flags(&alive, &[false, true], &[true, false], 2, out);
        assert_eq!((t, r, d, w), ([false, true, true, true], [true, false, false, false], [true; 4], [true, true]));
    }

    /// A large world builds its observation rows and rewards on both threads, bit for bit
    /// as on one, alone and as one of a batch (the batch's worlds and their rows both on
    /// the pool).
    #[test]
    fn large_worlds_observe_the_same_on_two_threads() {
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let two = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let cfg = shape_family(2100, None);
        // More worlds than threads: a thread waiting on one world's jobs may step another.
        let (b, steps) = (6, 3);
        let mut batch = Batch::new(cfg.clone(), b).unwrap();
        let mut singles: Vec<Task> = (0..b).map(|_| Task::new(cfg.clone()).unwrap()).collect();
        let (n, d, a) = (batch.tasks[0].n_robots(), batch.tasks[0].obs_dim(), batch.action_len());
        assert!(n >= crate::world::lists::PARALLEL_MIN_ROBOTS);
        let mut bufs = BatchBuffers::new(&batch);
        let seeds: Vec<Option<u64>> = (0..b as u64).map(|i| Some(5 + i)).collect();
        two.install(|| batch.reset(Some(&seeds), None, &mut bufs.obs)).unwrap();
        let mut want = vec![0.0f32; n * d];
        for (i, t) in singles.iter_mut().enumerate() {
            t.seed(5 + i as u64);
            one.install(|| t.reset()).unwrap();
        }
        for step in 0..steps {
            let act: Vec<f32> = (0..a * b).map(|k| (((k * 5 + step * 3) % 11) as f32 / 5.0) - 1.0).collect();
            two.install(|| batch.step(&act, true, bufs.out())).unwrap();
            for (i, t) in singles.iter_mut().enumerate() {
                let r = one.install(|| t.step(&act[i * a..(i + 1) * a])).unwrap();
                one.install(|| t.observe(&mut want));
                assert!(want == bufs.obs[i * n * d..(i + 1) * n * d], "step {step} world {i}");
                let mut rewards = vec![0.0f32; n];
                t.agent_rewards(&mut rewards);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert!(bits(&rewards) == bits(&bufs.agent_reward[i * n..(i + 1) * n]), "rewards, step {step} world {i}");
                assert_eq!((r.reward.to_bits(), t.rewards.terms()), (bufs.reward[i].to_bits(), bufs.terms[i * 5..(i + 1) * 5].try_into().unwrap()));
                let mut got = vec![0.0f32; n * d];
                two.install(|| t.observe(&mut got));
                assert!(got == want, "alone, step {step} world {i}");
            }
        }
    }
}
