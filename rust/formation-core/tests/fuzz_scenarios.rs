//! Property-based fuzzing of the scenario parser and of stepping (issue 10): mutated
//! preset texts (the seed corpus) must parse or fail with a message — never panic — and
//! every scenario that parses must step under the analytic controller and arbitrary
//! finite actions without a NaN. Case counts: `FUZZ_CASES` (CI default 64; `docs/development.md`
//! gives the long run).

use std::path::PathBuf;

use formation_core::math::Vec2;
use formation_core::scenario::parse;
use formation_core::{Action, CoreError, Sim};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};

fn corpus() -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../formation_env/scenarios");
    let mut texts: Vec<String> = std::fs::read_dir(&dir)
        .map(|rd| rd.filter_map(|e| e.ok()).map(|e| e.path()).filter(|p| p.extension().is_some_and(|x| x == "toml")).collect())
        .unwrap_or_else(|_| Vec::new())
        .into_iter()
        .map(|p: PathBuf| std::fs::read_to_string(p).expect("readable preset"))
        .collect();
    texts.sort();
    texts.push(MINIMAL.to_string());
    texts
}

const MINIMAL: &str = r#"name = "m"
duration = 5.0
controller = "single"
[robots]
positions = [[0.0, 0.0]]
[[targets]]
start = [50.0, 0.0]
[[obstacles]]
circle = { center = [25.0, 0.0], radius = 5.0 }
"#;

fn cases() -> u32 {
    std::env::var("FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(64)
}

#[derive(Clone, Debug)]
enum Mutation {
    /// Replace the k-th number in the text by this literal.
    Number(usize, String),
    DeleteLine(usize),
    DuplicateLine(usize),
    Truncate(usize),
    InsertKey(usize, String),
}

fn number_literal() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e308".to_string()),
        Just("1e-320".to_string()),
        Just("\"text\"".to_string()),
        Just("[]".to_string()),
        (-1e4f64..1e4).prop_map(|x| format!("{x:?}")),
        (0u64..40).prop_map(|x| x.to_string()),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (0usize..400, number_literal()).prop_map(|(k, s)| Mutation::Number(k, s)),
        (0usize..200).prop_map(Mutation::DeleteLine),
        (0usize..200).prop_map(Mutation::DuplicateLine),
        (0usize..20_000).prop_map(Mutation::Truncate),
        (0usize..200, "[a-z_]{1,12} = [0-9]{1,3}").prop_map(|(k, s)| Mutation::InsertKey(k, s)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len().max(1);
    match m {
        Mutation::Number(k, lit) => {
            let spans = number_spans(text);
            if spans.is_empty() {
                return text.to_string();
            }
            let (a, b) = spans[k % spans.len()];
            format!("{}{}{}", &text[..a], lit, &text[b..])
        }
        Mutation::DeleteLine(k) => lines.iter().enumerate().filter(|(i, _)| *i != k % n).map(|(_, l)| *l).collect::<Vec<_>>().join("\n"),
        Mutation::DuplicateLine(k) => {
            let mut v = lines.clone();
            if !v.is_empty() {
                v.insert(k % n, lines[k % n]);
            }
            v.join("\n")
        }
        Mutation::Truncate(k) => {
            let mut cut = (*k).min(text.len());
            while !text.is_char_boundary(cut) {
                cut -= 1;
            }
            text[..cut].to_string()
        }
        Mutation::InsertKey(k, kv) => {
            let mut v: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            v.insert(k % (n + 1), kv.clone());
            v.join("\n")
        }
    }
}

/// Byte ranges of the numeric literals outside comments and strings (roughly: runs
/// of digits, signs, dots and exponents that start with a digit or sign).
fn number_spans(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    let mut in_str = false;
    let mut in_comment = false;
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            in_comment = false;
        }
        if in_comment {
            i += 1;
            continue;
        }
        if c == b'"' {
            in_str = !in_str;
        } else if !in_str && c == b'#' {
            in_comment = true;
        } else if !in_str && (c.is_ascii_digit() || c == b'-') && (i == 0 || !b[i - 1].is_ascii_alphanumeric() && b[i - 1] != b'_') {
            let start = i;
            while i < b.len() && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'-' | b'+' | b'_')) {
                i += 1;
            }
            if i > start + usize::from(c == b'-') {
                out.push((start, i));
            }
            continue;
        }
        i += 1;
    }
    out
}

fn finite(v: &[Vec2]) -> bool {
    v.iter().all(|p| p.x.is_finite() && p.y.is_finite())
}

/// Steps a parsed scenario a few times under AVF and random actions; checks no NaN.
fn exercise(text: &str, actions: &[(f64, f64)]) -> Result<(), TestCaseError> {
    let Ok(cfg) = parse(text) else { return Ok(()) };
    let sim = match Sim::new(cfg, Some(1)) {
        Ok(s) => s,
        Err(CoreError::Config { .. }) => return Ok(()),
        Err(e) => return Err(TestCaseError::fail(format!("unexpected error kind: {e}"))),
    };
    let mut sim = sim;
    let n = sim.n_robots();
    prop_assert!(n <= 100_000, "spawn counts are bounded by the parse");
    for (k, (ax, ay)) in actions.iter().enumerate() {
        let u = vec![Vec2::new(*ax, *ay); n];
        let action = match k % 3 {
            0 => Action::Avf,
            1 => Action::Accel(&u),
            _ => Action::Residual(&u),
        };
        sim.step(action).map_err(|e| TestCaseError::fail(format!("step failed: {e}")))?;
        prop_assert!(finite(&sim.world.pos) && finite(&sim.world.vel), "NaN state after step {k}");
        let u = sim.avf().to_vec();
        prop_assert!(finite(&u), "NaN control after step {k}");
    }
    Ok(())
}

#[test]
fn mutated_presets_parse_or_fail_cleanly_and_step_without_nan() {
    let corpus = corpus();
    let parsed = std::cell::Cell::new(0u32);
    // A fixed seed so that CI is reproducible; PROPTEST_RNG_SEED=<u64> explores others.
    let default = Config::default();
    let rng_seed = if std::env::var_os("PROPTEST_RNG_SEED").is_some() { default.rng_seed } else { RngSeed::Fixed(0x5EED_F022) };
    let mut runner = TestRunner::new(Config { cases: cases(), failure_persistence: None, rng_seed, ..default });
    let strategy = (0..corpus.len(), prop::collection::vec(mutation(), 1..4), prop::collection::vec((-1e6f64..1e6, -1e6f64..1e6), 1..8));
    runner
        .run(&strategy, |(k, muts, actions)| {
            let mut text = corpus[k].clone();
            for m in &muts {
                text = apply(&text, m);
            }
            // Parsing must never panic; a failure is a Config/Parse error with a message.
            match parse(&text) {
                Ok(_) => parsed.set(parsed.get() + 1),
                Err(CoreError::Config { path, message, .. }) => prop_assert!(!path.is_empty() && !message.is_empty()),
                Err(CoreError::Parse(m)) => prop_assert!(!m.is_empty()),
                Err(e) => return Err(TestCaseError::fail(format!("unexpected error kind: {e}"))),
            }
            exercise(&text, &actions)
        })
        .unwrap();
    // The corpus mutations must leave enough valid scenarios to exercise stepping too.
    assert!(parsed.get() * 10 >= cases(), "only {} of {} mutated scenarios parsed", parsed.get(), cases());
}

#[test]
fn every_preset_steps_under_extreme_finite_actions() {
    for text in corpus() {
        let extremes = [(1e300, -1e300), (0.0, 0.0), (-5e-324, 1e-300), (1e6, 1e6), (f64::MAX, f64::MIN)];
        exercise(&text, &extremes).unwrap();
    }
}

#[test]
fn non_finite_actions_are_rejected_and_leave_the_sim_unchanged() {
    let mut sim = Sim::new(parse(MINIMAL).unwrap(), Some(0)).unwrap();
    let before = sim.snapshot();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let u = [Vec2::new(bad, 0.0)];
        assert!(matches!(sim.step(Action::Accel(&u)), Err(CoreError::Action { .. })));
        assert!(matches!(sim.step(Action::Residual(&u)), Err(CoreError::Action { .. })));
    }
    assert!(matches!(sim.step(Action::Accel(&[])), Err(CoreError::Action { .. })));
    assert_eq!(sim.snapshot(), before);
}
