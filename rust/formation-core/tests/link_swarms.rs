//! Chapter-4 swarms larger than any preset. With every robot within r_α linked, as (4.2)
//! prints, a crowded swarm gains attracting second neighbours and contracts; the
//! robust profile's links attract only Gabriel-graph neighbours (`rules.gabriel_links`). The
//! obstacle cases are from `examples/obstacle_sweep.rs --robots 25`, each one that the
//! literal links failed (short of the target).

mod common;
use common::{run, sweep_case};
use formation_core::Sim;

/// The sweep's scenario with obstacle tables and extra TOML.
fn scenario(controller: &str, count: usize, seed: u64, target: [f64; 2], velocity: [f64; 2], obstacles: &[&str], extra: &str) -> Sim {
    let tables: String = obstacles.iter().map(|o| format!("[[obstacles]]\n{o}\n")).collect();
    sweep_case(controller, count, seed, target, velocity, &format!("{tables}{extra}"))
}

type Case = (&'static str, u64, [f64; 2], [f64; 2], &'static [&'static str]);

#[test]
fn swarms_of_25_get_past_walls_u_traps_gaps_and_fields() {
    let cases: [Case; 6] = [
        ("cooperative", 13, [340.5, 83.8], [0.189, 0.396], &["wall = { a = [158.9, -73.1], b = [100.3, 165.1], thickness = 10.0 }"]),
        (
            "cooperative",
            8,
            [403.2, -197.5],
            [0.212, 0.040],
            &["u_shape = { center = [262.1, -116.5], width = 121.4, depth = 54.5, thickness = 10.0, opening = \"west\" }"],
        ),
        (
            "cooperative",
            0,
            [386.3, 109.3],
            [0.109, 0.305],
            &["wall = { a = [233.8, -96.1], b = [186.0, 72.5], thickness = 10.0 }", "wall = { a = [163.2, 153.3], b = [128.0, 277.6], thickness = 10.0 }"],
        ),
        (
            "cooperative",
            2,
            [306.3, 8.2],
            [0.080, 0.175],
            &[
                "circle = { center = [216.6, -110.3], radius = 8.4 }",
                "circle = { center = [140.4, 64.0], radius = 24.5 }",
                "circle = { center = [148.3, 77.0], radius = 5.2 }",
                "circle = { center = [127.7, 54.9], radius = 22.4 }",
                "circle = { center = [186.4, 89.7], radius = 5.3 }",
                "circle = { center = [176.2, 51.1], radius = 8.4 }",
                "circle = { center = [181.8, -12.1], radius = 19.8 }",
                "circle = { center = [119.3, 29.6], radius = 6.3 }",
            ],
        ),
        ("adaptive", 2, [306.3, 8.2], [0.080, 0.175], &["wall = { a = [171.6, -68.6], b = [168.6, 40.3], thickness = 10.0 }"]),
        (
            "adaptive",
            0,
            [386.3, 109.3],
            [0.109, 0.305],
            &["wall = { a = [233.8, -96.1], b = [186.0, 72.5], thickness = 10.0 }", "wall = { a = [163.2, 153.3], b = [128.0, 277.6], thickness = 10.0 }"],
        ),
    ];
    for (controller, seed, target, velocity, obstacles) in cases {
        let mut s = scenario(controller, 25, seed, target, velocity, obstacles, "");
        run(&mut s);
        let m = &s.metrics;
        assert!(m.reached, "{controller} case {seed}: reaches the target (final error {:.0} m)", m.final_tracking_error);
        assert_eq!((m.robot_collisions, m.obstacle_penetrations), (0, 0), "{controller} case {seed}: no collision, no contact");
    }
}

/// 64 robots, nothing in the way: the Gabriel links keep the spacing near r_α0 = 20 m
/// all the way to the target; with the literal links the same swarm contracts until
/// robots touch (the reason for the choice).
#[test]
fn a_swarm_of_64_keeps_its_spacing_where_the_literal_links_contract_it() {
    let run_with = |extra: &str| {
        let mut s = scenario("cooperative", 64, 7, [400.0, 60.0], [0.3, 0.1], &[], extra);
        run(&mut s);
        (s.metrics.reached, s.metrics.robot_collisions, s.metrics.min_robot_distance, s.metrics.final_formation_error)
    };
    let (reached, collisions, closest, error) = run_with("");
    assert!(reached, "reaches the target");
    assert_eq!(collisions, 0);
    assert!(closest > 10.0, "closest pair {closest:.1} m");
    assert!(error < 3.0, "final spacing error {error:.2} m");
    let (_, collisions, closest, error) = run_with("[options.rules]\ngabriel_links = false");
    assert!(collisions > 0 || error > 10.0, "literal links: {collisions} collisions, closest {closest:.1} m, spacing error {error:.2} m");
}
