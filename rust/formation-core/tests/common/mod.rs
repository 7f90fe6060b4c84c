//! The scenario of `examples/obstacle_sweep.rs`, shared by the tests that replay its cases.
//! These tests check the engineered rules, so the cases run under the robust profile.

#![allow(dead_code)]

use formation_core::scenario::apply_overrides;
use formation_core::{Action, Sim};

/// `count` robots of `controller` spawned as in the sweep (a box of side 24 √count m, at
/// least 80 m, at the origin, seed `seed`), a target from `target` at `velocity`,
/// chapter-4 speeds, 1500 s, the robust profile; `tables` (obstacle tables, options, a
/// formation) is appended to the file.
pub fn sweep_case(controller: &str, count: usize, seed: u64, target: [f64; 2], velocity: [f64; 2], tables: &str) -> Sim {
    sweep_case_with(controller, count, seed, target, velocity, tables, "robust", &[])
}

/// [`sweep_case`] under `profile` with the rules `off` switched off.
#[allow(clippy::too_many_arguments)]
pub fn sweep_case_with(controller: &str, count: usize, seed: u64, target: [f64; 2], velocity: [f64; 2], tables: &str, profile: &str, off: &[&str]) -> Sim {
    let half = (12.0 * (count as f64).sqrt()).max(40.0);
    let text = format!(
        "name = \"sweep\"\ndt = 0.1\nduration = 1500.0\ncontroller = \"{controller}\"\n[robots]\n\
         spawn = {{ count = {count}, min = [-{half:.1}, -{half:.1}], max = [{half:.1}, {half:.1}], min_separation = 15.0 }}\nmax_speed = 2.0\nmax_accel = 20.0\n\
         [[targets]]\nstart = [{}, {}]\nvelocity = [{}, {}]\n{tables}\n",
        target[0], target[1], velocity[0], velocity[1]
    );
    Sim::from_toml(&with_profile(&text, profile, off), Some(seed)).expect("scenario")
}

/// `text` with `options.profile = profile` and each rule of `off` switched off.
pub fn with_profile(text: &str, profile: &str, off: &[&str]) -> String {
    let mut sets = vec![("options.profile".to_string(), format!("\"{profile}\""))];
    sets.extend(off.iter().map(|r| (format!("options.rules.{r}"), "false".to_string())));
    apply_overrides(text, &sets).expect("overrides")
}

/// Runs to the end; returns the number of leader changes.
pub fn run(sim: &mut Sim) -> usize {
    let (mut changes, mut last) = (0, sim.diag.leader);
    while !sim.finished() {
        sim.step(Action::Avf).unwrap();
        changes += usize::from(sim.diag.leader != last);
        last = sim.diag.leader;
    }
    changes
}
