//! Table 2.1 against its cross-product form, and Algorithm 2.1's fallback at the
//! balance point of Fig. 2.3 (attraction and repulsion equal, opposite and collinear).

use formation_core::field::repel::repulsion_magnitude;
use formation_core::field::rotate_around_obstacle::direction;
use formation_core::math::{Vec2, vec2};
use formation_core::{Action, Sim};
use proptest::prelude::*;

/// Table 2.1 as printed: f(x, y) of (2.28) through A (robot) and B (target now), test
/// point D = (x_B, y_A), β the angle of the vector from B to A, and the four quadrant
/// rows. None where f is undefined (A and B share an x or a y).
fn table_2_1(a: Vec2, b: Vec2, c: Vec2) -> Option<f64> {
    if (b.x - a.x).abs() < 1e-6 || (b.y - a.y).abs() < 1e-6 {
        return None;
    }
    let f = |p: Vec2| (p.x - a.x) / (b.x - a.x) - (p.y - a.y) / (b.y - a.y);
    let d = vec2(b.x, a.y);
    let prod = f(c) * f(d);
    let ba = a - b;
    let beta = ba.y.atan2(ba.x).rem_euclid(std::f64::consts::TAU);
    let q = (beta / std::f64::consts::FRAC_PI_2).floor() as i32;
    let plus = match q {
        0 | 2 => prod <= 0.0,
        _ => prod >= 0.0,
    };
    Some(if plus { 1.0 } else { -1.0 })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]
    #[test]
    fn cross_product_rule_equals_table_2_1(
        ax in -1000.0..1000.0f64, ay in -1000.0..1000.0f64,
        bx in -1000.0..1000.0f64, by in -1000.0..1000.0f64,
        cx in -50.0..50.0f64, cy in -50.0..50.0f64,
    ) {
        let (a, b) = (vec2(ax, ay), vec2(bx, by));
        let c = b + vec2(cx, cy);
        if let Some(want) = table_2_1(a, b, c) {
            // Near-ties are decided by rounding either way; skip the sliver around them.
            let cross = formation_core::math::cross(b - a, c - b);
            prop_assume!(cross.abs() > 1e-6 * (b - a).norm() * (c - b).norm().max(1e-9));
            prop_assert_eq!(direction(a, b, c), want);
        }
    }
}

#[test]
fn table_2_1_ties_give_clockwise() {
    let (a, b) = (vec2(0.0, 0.0), vec2(30.0, 40.0));
    assert_eq!(table_2_1(a, b, b), Some(1.0));
    assert_eq!(direction(a, b, b), 1.0, "a target at rest");
    assert_eq!(direction(a, b, b * 1.5), 1.0, "moving along the line of sight");
}

/// Distance ρ from the obstacle where the (2.20) repulsion equals the far-field
/// attraction of (2.12), k_rp^t = 3 (bisection).
fn balance_distance() -> f64 {
    let (mut lo, mut hi) = (0.5, 20.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if repulsion_magnitude(mid, 20.0, 80.0, 6.0) > 3.0 { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

fn fig_2_3(rotational: bool) -> Sim {
    let x = 200.0 - balance_distance();
    let text = format!(
        r#"
name = "fig_2_3"
duration = 600.0
controller = "single"
[robots]
positions = [[{x}, 0.0]]
max_speed = 3.0
[[targets]]
start = [500.0, 0.0]
[[obstacles]]
circle = {{ center = [220.0, 0.0], radius = 20.0 }}
[options]
rotational_field = {rotational}
"#
    );
    Sim::from_toml(&text, None).expect("scenario")
}

#[test]
fn fallback_frees_a_robot_at_the_balance_point() {
    // At rest exactly where attraction and repulsion cancel: f^top = 0.
    let mut sim = fig_2_3(true);
    let u0 = sim.avf()[0];
    assert!(u0.x.abs() < 1e-6, "attraction and repulsion cancel along the line: {u0:?}");
    assert!((sim.diag.rot_mag[0] - 2.0).abs() < 1e-6, "the fallback gives w = λ_o: {}", sim.diag.rot_mag[0]);
    assert!(u0.y.abs() > 1.0, "and turns the robot off the line: {u0:?}");
    while !sim.finished() {
        sim.step(Action::Avf).unwrap();
    }
    assert!(sim.metrics.reached, "the hybrid field reaches the target behind the obstacle");
    assert_eq!(sim.metrics.obstacle_penetrations, 0);

    // Plain potential fields stay at the balance point (Algorithm 2.1 as printed, whose
    // fallback is never reached there, is checked in `field::rotate_around_obstacle`).
    let mut sim = fig_2_3(false);
    let start = sim.world.pos[0];
    while !sim.finished() {
        sim.step(Action::Avf).unwrap();
    }
    let moved = (sim.world.pos[0] - start).norm();
    assert!(moved < 1.0, "plain potential fields: moved {moved} m");
    assert!(!sim.metrics.reached);
}
