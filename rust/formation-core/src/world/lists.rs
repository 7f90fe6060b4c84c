//! Per-robot work of a large world on every core: index lists (neighbour sets, close
//! pairs) built in jobs and joined in robot order, and per-robot outputs (control laws,
//! observation rows) written by jobs. Each robot's result reads only the shared state, so
//! it is the same bits on any number of threads.

use rayon::prelude::*;

use super::grid::{query_mode, set_query_mode};
use crate::math::Vec2;

/// A world of at least this many robots does its per-robot work in parallel (its lists,
/// laws and observation rows): at 10 000 robots the rows are some 70 % of a learning step.
pub(crate) const PARALLEL_MIN_ROBOTS: usize = 2048;
/// Robots per parallel job.
pub(crate) const ROBOTS_PER_JOB: usize = 256;

/// One job's output and scratch, kept between calls (grown only).
#[derive(Clone, Debug, Default)]
struct Part {
    items: Vec<u32>,
    /// The end of each of the job's robots' lists in `items`.
    ends: Vec<u32>,
    scratch: Vec<u32>,
    /// The minimum of the job's values (`build_min`).
    min: f64,
}

#[derive(Clone, Debug, Default)]
pub struct ParLists {
    parts: Vec<Part>,
}

impl ParLists {
    /// Whether `n` robots' per-robot work runs in parallel (else the caller does it in order).
    pub fn worth(n: usize) -> bool {
        n >= PARALLEL_MIN_ROBOTS && rayon::current_num_threads() > 1
    }

    /// Builds robot i's list with `list(i, scratch, out)` (appending to `out`) for every
    /// i < n in parallel, then hands each list to `emit(i, list)` in ascending i.
    pub fn build(&mut self, n: usize, list: impl Fn(usize, &mut Vec<u32>, &mut Vec<u32>) + Sync, emit: impl FnMut(usize, &[u32])) {
        self.build_min(
            n,
            |i, scratch, out| {
                list(i, scratch, out);
                f64::INFINITY
            },
            emit,
        );
    }

    /// As `build`, with `list` also returning a value per robot: returns their minimum
    /// (∞ for none; a minimum is the same bits in any order).
    pub fn build_min(&mut self, n: usize, list: impl Fn(usize, &mut Vec<u32>, &mut Vec<u32>) -> f64 + Sync, mut emit: impl FnMut(usize, &[u32])) -> f64 {
        let jobs = n.div_ceil(ROBOTS_PER_JOB);
        if self.parts.len() < jobs {
            self.parts.resize_with(jobs, Part::default);
        }
        let mode = query_mode();
        self.parts[..jobs].par_iter_mut().enumerate().for_each(|(c, part)| {
            with_mode(mode, || {
                part.items.clear();
                part.ends.clear();
                part.min = f64::INFINITY;
                for i in c * ROBOTS_PER_JOB..((c + 1) * ROBOTS_PER_JOB).min(n) {
                    part.min = part.min.min(list(i, &mut part.scratch, &mut part.items));
                    part.ends.push(part.items.len() as u32);
                }
            })
        });
        let min = self.parts[..jobs].iter().fold(f64::INFINITY, |m, p| m.min(p.min));
        for (c, part) in self.parts[..jobs].iter().enumerate() {
            let mut a = 0;
            for (k, &b) in part.ends.iter().enumerate() {
                emit(c * ROBOTS_PER_JOB + k, &part.items[a..b as usize]);
                a = b as usize;
            }
        }
        min
    }
}

/// `u[i] = law(i)` for every alive robot and zero for the others, in parallel jobs for a
/// large world.
pub fn per_robot(alive: &[bool], u: &mut [Vec2], law: impl Fn(usize) -> Vec2 + Sync) {
    each_robot(u, |i| if alive[i] { law(i) } else { Vec2::zeros() });
}

/// `out[i] = f(i)` for every robot i, in parallel jobs for a large world.
pub fn each_robot<T: Send>(out: &mut [T], f: impl Fn(usize) -> T + Sync) {
    if ParLists::worth(out.len()) {
        jobs(out, 1, |first, rows| rows.iter_mut().enumerate().for_each(|(k, x)| *x = f(first + k)));
    } else {
        out.iter_mut().enumerate().for_each(|(i, x)| *x = f(i));
    }
}

/// `job(first, rows)` over `out` split into the rows of `ROBOTS_PER_JOB` robots (`width`
/// values each), in parallel, each job under the caller's query mode; `first` is the
/// job's first robot.
pub fn jobs<T: Send>(out: &mut [T], width: usize, job: impl Fn(usize, &mut [T]) + Sync) {
    let mode = query_mode();
    out.par_chunks_mut(ROBOTS_PER_JOB * width).enumerate().for_each(|(c, rows)| with_mode(mode, || job(c * ROBOTS_PER_JOB, rows)));
}

/// Runs `f` under the calling thread's query mode (a pool thread has its own).
pub fn with_mode<R>(mode: super::grid::QueryMode, f: impl FnOnce() -> R) -> R {
    let prev = set_query_mode(mode);
    let r = f();
    set_query_mode(prev);
    r
}
