//! Every preset states the dissertation's claims by the tolerance rule (a reported number,
//! no hand-set bound) and runs under both profiles; on the shipped seed each claim a
//! profile fails carries the reason that profile departs. The pass rates over seeds are
//! held in `tests/test_reproduction.py`.

use std::path::PathBuf;

use formation_core::expect::{Checker, Outcome, tolerance, unit};
use formation_core::scenario::{self, Profile, ScenarioConfig};
use formation_core::{Action, Sim};

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../formation_env/scenarios")
}

fn names() -> Vec<String> {
    let mut files: Vec<String> =
        std::fs::read_dir(dir()).expect("the presets directory").filter_map(|e| e.ok()?.path().file_stem()?.to_str().map(str::to_string)).collect();
    files.sort();
    files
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

#[test]
fn every_claim_is_a_reported_number_under_the_tolerance_rule() {
    for name in names() {
        let cfg = config(&name);
        assert!(cfg.description.contains("Fig."), "{name}: the description cites its figure");
        assert!(!cfg.figure.snapshots.is_empty(), "{name}: snapshot times of the figure");
        assert!(cfg.expect.len() >= 3, "{name}: the headline behaviour and the safety claims");
        for e in &cfg.expect {
            let label = format!("{name}: \"{}\"", e.claim);
            assert!(e.source.starts_with("Fig."), "{label}: names its figure");
            let x = e.reported.unwrap_or_else(|| panic!("{label}: states the source's number (`reported`)"));
            assert!(e.min.is_none() && e.max.is_none(), "{label}: its bound follows from `reported` by the tolerance rule, not set by hand");
            let t = tolerance(x, unit(e));
            assert!(t >= unit(e).floor() && t >= unit(e).relative() * x.abs() - 1e-12, "{label}: tolerance {t}");
            for p in Profile::ALL {
                assert!(e.departs.of(p).is_none_or(|why| why.len() > 20), "{label}: a {} departure states its reason", p.name());
            }
        }
    }
}

#[test]
fn a_claim_a_profile_fails_on_the_shipped_seed_says_why() {
    for name in names() {
        for p in Profile::ALL {
            let mut cfg = config(&name);
            cfg.options.profile = p;
            let unexplained: Vec<String> = outcomes(cfg.clone())
                .iter()
                .zip(&cfg.expect)
                .filter(|(o, e)| !o.pass && e.departs.of(p).is_none())
                .map(|(o, _)| format!("  {name} ({}): \"{}\": {} = {:?}, bounds {:?}..{:?}", p.name(), o.claim, o.measure, o.measured, o.min, o.max))
                .collect();
            assert!(unexplained.is_empty(), "claims failing without a stated departure:\n{}", unexplained.join("\n"));
        }
    }
}

#[test]
fn the_tolerance_rule() {
    use formation_core::expect::Unit;
    assert_eq!(tolerance(70.0, Unit::Seconds), 10.0, "the 10 s floor");
    assert_eq!(tolerance(320.0, Unit::Seconds), 32.0, "10 % of a long time");
    assert_eq!(tolerance(0.0, Unit::Metres), 2.0);
    assert_eq!(tolerance(60.0, Unit::Metres), 6.0);
    assert_eq!(tolerance(0.0, Unit::MetresPerSecond), 0.1);
    assert_eq!(tolerance(std::f64::consts::FRAC_PI_2, Unit::Radians), 0.1 * std::f64::consts::FRAC_PI_2);
    assert_eq!(tolerance(17.0, Unit::Count), 0.0, "counts hold exactly");
}
