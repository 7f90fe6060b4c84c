//! Random obstacles between a swarm and a moving target, none of them a preset's: the
//! sweep behind `docs/performance.md`'s obstacle-sweep table. Case k draws, with seed k, a swarm of
//! 3, 4, 5 or 7 robots (or `--robots` N) spawned in an 80 m box at the origin (side
//! 24 √N m when wider), a target 300-500 m away moving at 0.1-0.5 m/s in any
//! direction, and across the line between them a wall, a U open towards the swarm, two
//! walls in line with a 30-160 m gap, a field of 4-9 circles, a barrier of two 400 m
//! walls with one passage 25-80 m wide on the line (`narrow`), or nothing (`none`).
//! A case fails unless the controller reaches its goal within 1500 s with no collision
//! and no obstacle contact; the summary also counts the runs of a formation that end
//! with its formation error above `options.formation_tolerance` ("unformed"). Every
//! case runs under each profile of `--profile` (both by default), and the summary has
//! one line per profile.
//!
//! ```text
//! cargo run --release -p formation-core --example obstacle_sweep -- --controller shape
//!     [--kind wall|u|gap|field|narrow|none] [--cases 200] [--robots N] [--profile dissertation,robust]
//!     [--extra '[options.rules]\ngive_way = false'] [--print K]
//! ```

use formation_core::scenario::apply_overrides;
use formation_core::{Action, Sim};
use rand::{Rng, RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn arg(args: &[String], name: &str) -> Option<String> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).cloned()
}

/// The kinds of obstacle a case can draw.
const KINDS: [&str; 6] = ["wall", "u", "gap", "field", "narrow", "none"];

/// A wall table from `a` to `b`.
fn wall(a: (f64, f64), b: (f64, f64)) -> String {
    format!("wall = {{ a = [{:.1}, {:.1}], b = [{:.1}, {:.1}], thickness = 10.0 }}", a.0, a.1, b.0, b.1)
}

/// The obstacle tables of one case (one of `KINDS`), across the line from the origin
/// along `u` at `mid`.
fn obstacle(r: &mut impl Rng, kind: &str, u: (f64, f64), mid: f64) -> String {
    let (mx, my) = (mid * u.0, mid * u.1);
    // Across the line: the unit normal of `u`.
    let (px, py) = (-u.1, u.0);
    match kind {
        // The same swarms and targets with nothing in the way (the baseline).
        "none" => String::new(),
        "wall" => {
            let (l, off) = (r.random_range(80.0..300.0), r.random_range(-0.5..0.5));
            let (cx, cy) = (mx + px * off * l, my + py * off * l);
            wall((cx - px * l / 2.0, cy - py * l / 2.0), (cx + px * l / 2.0, cy + py * l / 2.0))
        }
        "gap" => {
            // Two collinear walls with a gap between them, off the line by up to half a wall.
            let (gap, l1, l2) = (r.random_range(30.0..160.0), r.random_range(60.0..200.0), r.random_range(60.0..200.0));
            let off = r.random_range(-0.5..0.5) * (l1 + l2) / 2.0;
            let at = |s: f64| (mx + px * (off + s), my + py * (off + s));
            format!("{}\n[[obstacles]]\n{}", wall(at(-gap / 2.0 - l1), at(-gap / 2.0)), wall(at(gap / 2.0), at(gap / 2.0 + l2)))
        }
        "narrow" => {
            // A barrier no detour gets round in the run: the passage is the way through.
            let (gap, off) = (r.random_range(25.0..80.0), r.random_range(-5.0..5.0));
            let at = |s: f64| (mx + px * (off + s), my + py * (off + s));
            format!("{}\n[[obstacles]]\n{}", wall(at(-gap / 2.0 - 400.0), at(-gap / 2.0)), wall(at(gap / 2.0), at(gap / 2.0 + 400.0)))
        }
        "field" => {
            // 4-9 circles of radius 5-25 m scattered over the middle of the course.
            let k = r.random_range(4..10);
            (0..k)
                .map(|_| {
                    let (a, b, rad) = (r.random_range(-0.3..0.3) * mid, r.random_range(-120.0..120.0), r.random_range(5.0..25.0));
                    format!("circle = {{ center = [{:.1}, {:.1}], radius = {rad:.1} }}", mx + u.0 * a + px * b, my + u.1 * a + py * b)
                })
                .collect::<Vec<_>>()
                .join("\n[[obstacles]]\n")
        }
        "u" => {
            let (w, d) = (r.random_range(70.0..200.0), r.random_range(50.0..160.0));
            let off = r.random_range(-0.25..0.25) * w;
            format!("u_shape = {{ center = [{:.1}, {:.1}], width = {w:.1}, depth = {d:.1}, thickness = 10.0, opening = \"west\" }}", mx + d / 2.0, my + off)
        }
        _ => unreachable!("kind checked in main"),
    }
}

fn case(controller: &str, kind: &str, k: u64, robots: Option<usize>, extra: &str) -> (usize, String) {
    let mut r = ChaCha8Rng::seed_from_u64(k);
    let n = [3, 4, 5, 7][r.random_range(0..4)];
    let heading: f64 = r.random_range(-0.6..0.6);
    let u = (heading.cos(), heading.sin());
    let dist = r.random_range(300.0..500.0);
    let (speed, dir): (f64, f64) = (r.random_range(0.1..0.5), r.random_range(0.0..std::f64::consts::TAU));
    let mid = r.random_range(0.35..0.6) * dist;
    let obstacle = obstacle(&mut r, kind, u, mid);
    let n = robots.unwrap_or(n);
    // 80 m for the default sizes; wider for a larger `--robots`, so 15 m apart they fit.
    let half = (12.0 * (n as f64).sqrt()).max(40.0);
    let text = format!(
        "name = \"sweep_{kind}_{k}\"\ndt = 0.1\nduration = 1500.0\nseed = {k}\ncontroller = \"{controller}\"\n[robots]\n\
         spawn = {{ count = {n}, min = [-{half:.1}, -{half:.1}], max = [{half:.1}, {half:.1}], min_separation = 15.0 }}\nmax_speed = 2.0\nmax_accel = 20.0\n\
         [[targets]]\nstart = [{:.1}, {:.1}]\nvelocity = [{:.3}, {:.3}]\n{}{extra}\n",
        dist * u.0,
        dist * u.1,
        speed * dir.cos(),
        speed * dir.sin(),
        if obstacle.is_empty() { String::new() } else { format!("[[obstacles]]\n{obstacle}\n") }
    );
    (n, text)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let controller = arg(&args, "--controller").unwrap_or_else(|| "cooperative".into());
    let kind = arg(&args, "--kind").unwrap_or_else(|| "wall".into());
    if !KINDS.contains(&kind.as_str()) {
        eprintln!("--kind {kind:?}: must be one of {}", KINDS.join(", "));
        std::process::exit(2);
    }
    let cases: u64 = arg(&args, "--cases").and_then(|s| s.parse().ok()).unwrap_or(200);
    let robots: Option<usize> = arg(&args, "--robots").and_then(|s| s.parse().ok());
    let extra = arg(&args, "--extra").unwrap_or_default().replace("\\n", "\n");
    // `--print K`: case K as a scenario file (its seed included), for `formation-env run`.
    if let Some(k) = arg(&args, "--print").and_then(|s| s.parse().ok()) {
        print!("{}", case(&controller, &kind, k, robots, &extra).1);
        return;
    }
    let profiles = arg(&args, "--profile").unwrap_or_else(|| "dissertation,robust".into());
    let mut summary = Vec::new();
    for profile in profiles.split(',') {
        summary.push(sweep(&controller, &kind, cases, robots, &extra, profile));
    }
    for line in summary {
        println!("{line}");
    }
}

/// Runs every case under `profile` and returns the summary line.
fn sweep(controller: &str, kind: &str, cases: u64, robots: Option<usize>, extra: &str, profile: &str) -> String {
    let (mut fails, mut touched, mut collided, mut unformed) = (0, 0, 0, 0);
    for k in 0..cases {
        let (n, text) = case(controller, kind, k, robots, extra);
        let text = apply_overrides(&text, &[("options.profile".into(), format!("\"{profile}\""))]).expect("the profile is a string");
        let mut sim = Sim::from_toml(&text, Some(k)).unwrap_or_else(|e| panic!("case {k}: {e}"));
        let (mut handovers, mut leader) = (0, sim.diag.leader);
        while !sim.finished() {
            sim.step(Action::Avf).unwrap();
            handovers += usize::from(sim.diag.leader != leader);
            leader = sim.diag.leader;
        }
        let m = &sim.metrics;
        touched += usize::from(m.obstacle_penetrations > 0);
        // Formations only (NaN elsewhere): the shape not held at the end of the run.
        if m.final_formation_error > sim.config.options.formation_tolerance {
            unformed += 1;
            println!("{profile} UNFORMED case {k}: {n} robots, final formation error {:.1} m", m.final_formation_error);
        }
        collided += usize::from(m.robot_collisions > 0);
        if !(m.time_to_reach.is_some() && m.robot_collisions == 0 && m.obstacle_penetrations == 0) {
            fails += 1;
            println!(
                "{profile} FAIL case {k}: {n} robots, reached {:?}, final error {:.0} m, collisions {}, contacts {}, leader changes {handovers}",
                m.time_to_reach.map(f64::round),
                m.final_tracking_error,
                m.robot_collisions,
                m.obstacle_penetrations
            );
        }
    }
    format!("{controller} {kind} {profile}: {fails}/{cases} fail ({touched} with obstacle contact, {collided} with collisions); {unformed} end unformed")
}
