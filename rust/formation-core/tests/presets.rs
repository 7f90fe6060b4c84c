//! Every preset reproduces what the dissertation reports: each is run to its
//! `Checker::horizon` and every `[[expect]]` outcome must pass. The claims, bounds and
//! the reasons for each tolerance live in the preset files, nowhere else.

use std::f64::consts::PI;
use std::path::PathBuf;

use formation_core::expect::{Checker, Outcome};
use formation_core::scenario::{self, Quantity, ScenarioConfig};
use formation_core::{Action, Sim};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../formation_env/scenarios")
}

fn config(name: &str) -> ScenarioConfig {
    let path = dir().join(format!("{name}.toml"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    scenario::parse(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// Runs the analytic controller until every expectation is decided.
fn outcomes(cfg: ScenarioConfig) -> Vec<Outcome> {
    let horizon = Checker::horizon(&cfg.expect, cfg.duration);
    let mut checker = Checker::new(&cfg.expect);
    let mut sim = Sim::new(cfg, None).expect("the preset builds");
    checker.observe(&sim.world, &sim.diag, &sim.metrics);
    while sim.world.t + 1e-9 < horizon {
        sim.step(Action::Avf).expect("steps");
        checker.observe(&sim.world, &sim.diag, &sim.metrics);
    }
    checker.outcomes()
}

fn bound(o: &Outcome) -> String {
    match (o.min, o.max) {
        (Some(a), Some(b)) => format!("[{a}, {b}]"),
        (Some(a), None) => format!(">= {a}"),
        (None, Some(b)) => format!("<= {b}"),
        (None, None) => "none".into(),
    }
}

fn assert_pass(label: &str, cfg: ScenarioConfig) {
    assert!(!cfg.expect.is_empty(), "{label}: no [[expect]] tables");
    let failed: Vec<String> = outcomes(cfg)
        .iter()
        .filter(|o| !o.pass)
        .map(|o| {
            let m = o.measured.map_or("undefined".into(), |m| format!("{m:.6}"));
            format!("  {label}: \"{}\" ({}): {} = {m}, bound {}", o.claim, o.source, o.measure, bound(o))
        })
        .collect();
    assert!(failed.is_empty(), "claims not reproduced:\n{}", failed.join("\n"));
}

macro_rules! presets {
    ($($name:ident),* $(,)?) => {
        $(#[test] fn $name() { assert_pass(stringify!($name), config(stringify!($name))); })*
        const NAMES: &[&str] = &[$(stringify!($name)),*];
    };
}

presets!(
    ch2_free,
    ch2_moving,
    ch2_trap_potential,
    ch2_trap_rotational,
    ch3_collinear_angles,
    ch3_collinear_heading,
    ch3_collinear_leader_trap,
    ch3_leader_trap,
    ch3_noise_angle,
    ch3_noise_obstacles,
    ch3_v_to_circle,
    ch4_link_four,
    ch4_narrow_four,
    ch4_narrow_seven,
    ch4_u_shape_a,
    ch4_u_shape_b,
    ch4_wall,
    ch5_merge_four,
    ch5_merge_seven,
    ch5_split,
    ch5_split_balanced,
    ch5_split_four,
);

#[test]
fn every_preset_is_checked_and_cites_its_figure() {
    let mut files: Vec<String> =
        std::fs::read_dir(dir()).expect("the presets directory").filter_map(|e| e.ok()?.path().file_stem()?.to_str().map(str::to_string)).collect();
    files.sort();
    assert_eq!(files, NAMES, "a test per preset file");
    for name in NAMES {
        let cfg = config(name);
        assert!(cfg.description.contains("Fig."), "{name}: the description cites its figure");
        assert!(cfg.expect.iter().all(|e| e.source.starts_with("Fig.")), "{name}: every claim names its figure");
        assert!(!cfg.figure.snapshots.is_empty(), "{name}: snapshot times of the figure");
    }
}

/// Fig. 3.22 b-d: the same file with the other δ_d; its line-angle claims are re-aimed at
/// the new δ_d (folded into [0, π/2]) with the file's own tolerance.
#[test]
fn ch3_collinear_angles_other_deltas() {
    let fold = |a: f64| a.rem_euclid(PI).min(PI - a.rem_euclid(PI));
    for delta in [PI / 3.0, 2.0 * PI / 3.0, 0.0] {
        let mut cfg = config("ch3_collinear_angles");
        let f = cfg.formation.as_mut().expect("a formation table");
        let shift = fold(delta) - fold(f.angle.expect("δ_d is stated"));
        f.angle = Some(delta);
        let mut aimed = 0;
        for e in cfg.expect.iter_mut().filter(|e| e.quantity == Quantity::LineAngle) {
            e.min = e.min.map(|v| v + shift);
            e.max = e.max.map(|v| v + shift);
            aimed += 1;
        }
        assert_eq!(aimed, 1, "one line-angle claim to re-aim");
        assert_pass(&format!("ch3_collinear_angles δ_d = {delta:.4}"), cfg);
    }
}
