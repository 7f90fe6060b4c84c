//! Soak (issue 10): many steps of the randomized families under the analytic controller,
//! episode after episode as in training — no NaN, no growth of resident memory after
//! warm-up, and snapshots that resume bit-identically. `SOAK_STEPS` sets the length
//! (CI default 1 000 000; `docs/development.md` gives the 10⁷-step command).

use formation_core::scenario::random::{Family, Split};
use formation_core::{Action, Sim};

fn steps() -> u64 {
    std::env::var("SOAK_STEPS").ok().and_then(|s| s.parse().ok()).unwrap_or(1_000_000)
}

/// Resident set size in bytes (Linux), or None elsewhere.
fn rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/statm").ok()?;
    let pages: u64 = s.split_whitespace().nth(1)?.parse().ok()?;
    Some(pages * 4096)
}

fn finite(sim: &Sim) -> bool {
    sim.world.pos.iter().chain(&sim.world.vel).all(|v| v.x.is_finite() && v.y.is_finite())
}

#[test]
fn soak_randomized_families_under_avf() {
    let total = steps();
    let mut done = 0u64;
    let mut episode = 0u64;
    let mut baseline_rss = None;
    let mut peak_rss = 0u64;
    while done < total {
        let family = Family::ALL[(episode % Family::ALL.len() as u64) as usize];
        let cfg = family.generate(episode, Split::Train, family.default_robots()).expect("family scenario");
        let mut sim = Sim::new(cfg, Some(episode)).expect("sim");
        let len = sim.steps_in_duration().min(total - done);
        for k in 0..len {
            sim.step(Action::Avf).expect("step");
            let u_ok = sim.avf().iter().all(|u| u.x.is_finite() && u.y.is_finite());
            assert!(u_ok && finite(&sim), "{family:?} episode {episode}: non-finite state at step {k}");
            if k == len / 2 && episode.is_multiple_of(7) {
                // Resume from a snapshot mid-episode: both copies must stay bit-identical.
                let mut twin = Sim::restore(&sim.snapshot()).expect("restore");
                for _ in 0..200 {
                    sim.step(Action::Avf).unwrap();
                    twin.step(Action::Avf).unwrap();
                }
                assert_eq!(sim.snapshot(), twin.snapshot(), "{family:?} episode {episode}: resumed run diverged");
            }
        }
        done += len;
        episode += 1;
        if let Some(r) = rss() {
            if done >= total / 5 && baseline_rss.is_none() {
                baseline_rss = Some(r);
            }
            peak_rss = peak_rss.max(r);
        }
    }
    if let Some(b) = baseline_rss {
        // Allocator noise is allowed; steady growth over the last 80% of the run is not.
        assert!(peak_rss <= b + 64 * 1024 * 1024, "resident memory grew from {b} to {peak_rss} bytes");
    }
    assert!(episode >= 2, "the soak covered {episode} episodes");
}
