//! Per-robot index lists of a large world (neighbour sets) built on every core and
//! joined in robot order: the same lists as one thread builds, in the same order.

use rayon::prelude::*;

/// A world of at least this many robots builds its lists in parallel.
const PARALLEL_MIN_ROBOTS: usize = 2048;
/// Robots per parallel job.
const ROBOTS_PER_JOB: usize = 256;

/// One job's output and scratch, kept between calls (grown only).
#[derive(Clone, Debug, Default)]
struct Part {
    items: Vec<u32>,
    /// The end of each of the job's robots' lists in `items`.
    ends: Vec<u32>,
    scratch: Vec<u32>,
}

#[derive(Clone, Debug, Default)]
pub struct ParLists {
    parts: Vec<Part>,
}

impl ParLists {
    /// Whether `n` robots' lists are built in parallel (else the caller builds them).
    pub fn worth(n: usize) -> bool {
        n >= PARALLEL_MIN_ROBOTS && rayon::current_num_threads() > 1
    }

    /// Builds robot i's list with `list(i, scratch, out)` (appending to `out`) for every
    /// i < n in parallel, then hands each list to `emit(i, list)` in ascending i.
    pub fn build(&mut self, n: usize, list: impl Fn(usize, &mut Vec<u32>, &mut Vec<u32>) + Sync, mut emit: impl FnMut(usize, &[u32])) {
        let jobs = n.div_ceil(ROBOTS_PER_JOB);
        if self.parts.len() < jobs {
            self.parts.resize_with(jobs, Part::default);
        }
        self.parts[..jobs].par_iter_mut().enumerate().for_each(|(c, part)| {
            part.items.clear();
            part.ends.clear();
            for i in c * ROBOTS_PER_JOB..((c + 1) * ROBOTS_PER_JOB).min(n) {
                list(i, &mut part.scratch, &mut part.items);
                part.ends.push(part.items.len() as u32);
            }
        });
        for (c, part) in self.parts[..jobs].iter().enumerate() {
            let mut a = 0;
            for (k, &b) in part.ends.iter().enumerate() {
                emit(c * ROBOTS_PER_JOB + k, &part.items[a..b as usize]);
                a = b as usize;
            }
        }
    }
}
