//! No law returns NaN or infinity, for random states and for degenerate ones: a robot
//! on an obstacle, on the target, on a node, robots on top of each other. `control`
//! is idempotent (it must not change the law's state).

use formation_core::controller::Controller;
use formation_core::formation::nodes::{NodeShape, heading, place};
use formation_core::math::{Vec2, vec2};
use formation_core::{Action, Sim};
use proptest::prelude::*;

const OBSTACLES: &str = r#"
[[obstacles]]
circle = { center = [100.0, 100.0], radius = 20.0 }
[[obstacles]]
rectangle = { min = [-50.0, 150.0], max = [0.0, 200.0] }
[[obstacles]]
segment = { a = [200.0, -50.0], b = [200.0, 50.0] }
"#;

fn scenario(controller: &str, pos: &[Vec2], noise: f64) -> Sim {
    let p: Vec<String> = pos.iter().map(|q| format!("[{}, {}]", q.x, q.y)).collect();
    let text = format!(
        "name = \"degenerate\"\nduration = 10.0\ncontroller = \"{controller}\"\n[robots]\npositions = [{}]\nallow_overlap = true\n[[targets]]\nstart = [50.0, 50.0]\nvelocity = [0.5, 0.2]\n{OBSTACLES}\n[noise]\nposition_std = {noise}\n",
        p.join(", ")
    );
    Sim::from_toml(&text, Some(3)).expect("scenario")
}

fn check(mut sim: Sim, label: &str) {
    let mut u1 = vec![Vec2::zeros(); sim.n_robots()];
    let mut u2 = u1.clone();
    for _ in 0..20 {
        sim.controller.control(&sim.world, &mut sim.diag, &mut u1);
        sim.controller.control(&sim.world, &mut sim.diag, &mut u2);
        assert_eq!(u1, u2, "{label}: control is idempotent");
        for (i, u) in u1.iter().enumerate() {
            assert!(u.x.is_finite() && u.y.is_finite(), "{label}: robot {i} u = {u:?}");
        }
        assert!(sim.diag.rot_mag.iter().all(|w| w.is_finite()), "{label}: rotational magnitudes");
        sim.step(Action::Avf).unwrap();
        assert!(sim.world.pos.iter().all(|p| p.x.is_finite() && p.y.is_finite()), "{label}: positions");
    }
}

#[test]
fn degenerate_positions_give_finite_controls() {
    let target = vec2(50.0, 50.0);
    let cases: Vec<(&str, Vec<Vec2>)> = vec![
        ("on the circle's centre", vec![vec2(100.0, 100.0), vec2(0.0, 0.0)]),
        ("on the circle's boundary", vec![vec2(120.0, 100.0), vec2(0.0, 0.0)]),
        ("inside the rectangle", vec![vec2(-25.0, 175.0), vec2(0.0, 0.0)]),
        ("on the segment", vec![vec2(200.0, 0.0), vec2(0.0, 0.0)]),
        ("on the target", vec![target, vec2(0.0, 0.0)]),
        ("robots on each other", vec![vec2(10.0, 10.0), vec2(10.0, 10.0), vec2(10.0, 10.0)]),
        ("everyone on the target", vec![target, target, target]),
    ];
    for controller in ["single", "shape", "collinear"] {
        for (label, pos) in &cases {
            check(scenario(controller, pos, 0.0), &format!("{controller}, {label}"));
        }
    }
    // A follower exactly on its node (the leader beyond r_t: a V).
    let leader = vec2(-300.0, -300.0);
    let mut q = vec![Vec2::zeros(); 2];
    place(NodeShape::V { phi: 2.0 * std::f64::consts::FRAC_PI_3 }, leader, target, heading(leader, target).unwrap(), 60.0, &mut q);
    let sim = scenario("shape", &[leader, q[1]], 0.0);
    assert!((sim.diag.nodes[1] - q[1]).norm() < 1e-9, "the follower sits on node 2");
    check(sim, "shape, on a node");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(60))]
    #[test]
    fn random_states_give_finite_controls(
        xs in prop::collection::vec((-100.0..300.0f64, -100.0..300.0f64), 1..7),
        noise in prop::sample::select(vec![0.0, 1.0]),
        which in 0usize..3,
    ) {
        let pos: Vec<Vec2> = xs.iter().map(|(x, y)| vec2(*x, *y)).collect();
        let controller = ["single", "shape", "collinear"][which];
        let sim = scenario(controller, &pos, noise);
        prop_assert!(matches!(
            (&sim.controller, which),
            (Controller::Single(_), 0) | (Controller::Shape(_), 1) | (Controller::Collinear(_), 2)
        ));
        check(sim, controller);
    }
}
