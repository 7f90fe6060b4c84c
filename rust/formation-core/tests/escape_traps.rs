//! The U-trap ablation on geometries other than the presets': plain potential fields
//! stall short of the target (speed → 0), the hybrid field with the robust profile's
//! trap escape (`rules.escape_traps`) escapes and arrives.

use formation_core::math::vec2;
use formation_core::{Action, Sim};

struct Trap {
    label: &'static str,
    robot: [f64; 2],
    target: [f64; 2],
    obstacles: &'static str,
}

const TRAPS: &[Trap] = &[
    Trap {
        label: "U opening south",
        robot: [0.0, -400.0],
        target: [0.0, 300.0],
        obstacles: "[[obstacles]]\nu_shape = { center = [0.0, 0.0], width = 250.0, depth = 180.0, thickness = 15.0, opening = \"south\" }",
    },
    Trap {
        label: "small U opening east",
        robot: [500.0, 0.0],
        target: [-300.0, 10.0],
        obstacles: "[[obstacles]]\nu_shape = { center = [0.0, 0.0], width = 120.0, depth = 100.0, thickness = 10.0, opening = \"east\" }",
    },
    Trap {
        label: "deep U, target off-axis",
        robot: [-450.0, 0.0],
        target: [400.0, 150.0],
        obstacles: "[[obstacles]]\nu_shape = { center = [0.0, 0.0], width = 300.0, depth = 400.0, thickness = 20.0, opening = \"west\" }",
    },
    Trap {
        label: "U of segments and a polygon base",
        robot: [-400.0, 0.0],
        target: [300.0, 0.0],
        obstacles: "[[obstacles]]\nsegment = { a = [-100.0, 120.0], b = [100.0, 120.0] }\n[[obstacles]]\nsegment = { a = [-100.0, -120.0], b = [100.0, -120.0] }\n[[obstacles]]\npolygon = { points = [[100.0, -130.0], [130.0, -130.0], [130.0, 130.0], [100.0, 130.0]] }",
    },
];

fn sim(t: &Trap, rotational: bool) -> Sim {
    let text = format!(
        "name = \"trap\"\nduration = 2500.0\ncontroller = \"single\"\n[robots]\npositions = [[{}, {}]]\n[[targets]]\nstart = [{}, {}]\n{}\n[options]\nprofile = \"robust\"\nrotational_field = {rotational}\n",
        t.robot[0], t.robot[1], t.target[0], t.target[1], t.obstacles
    );
    Sim::from_toml(&text, None).expect("scenario")
}

#[test]
fn potential_fields_stall_and_the_hybrid_field_escapes() {
    for t in TRAPS {
        let mut plain = sim(t, false);
        let mut closest = f64::INFINITY;
        while !plain.finished() {
            plain.step(Action::Avf).unwrap();
            closest = closest.min((plain.world.pos[0] - vec2(t.target[0], t.target[1])).norm());
        }
        assert!(plain.world.vel[0].norm() < 1e-3, "{}: plain fields stop ({} m/s)", t.label, plain.world.vel[0].norm());
        assert!(closest > 100.0, "{}: plain fields never get within 100 m ({closest:.0})", t.label);

        let mut hybrid = sim(t, true);
        while !hybrid.finished() {
            hybrid.step(Action::Avf).unwrap();
        }
        let m = &hybrid.metrics;
        assert!(m.reached, "{}: the hybrid field reaches the target (final error {:.0} m)", t.label, m.final_tracking_error);
        assert_eq!(m.obstacle_penetrations, 0, "{}: no contact", t.label);
    }
}

#[test]
fn long_wall_is_passed() {
    let t = Trap {
        label: "long wall",
        robot: [-300.0, 20.0],
        target: [300.0, 0.0],
        obstacles: "[[obstacles]]\nwall = { a = [0.0, -400.0], b = [0.0, 400.0], thickness = 20.0 }",
    };
    let mut s = sim(&t, true);
    while !s.finished() {
        s.step(Action::Avf).unwrap();
    }
    assert!(s.metrics.reached, "final error {:.0} m", s.metrics.final_tracking_error);
    assert_eq!(s.metrics.obstacle_penetrations, 0);
}

/// U traps whose opening is as wide as 2 r_β, with chapter-3 gains (r_β = 30 m, pull 9,
/// repulsion 90/15): a robot pulled along the axis meets both wall ends at r_β at once,
/// the rotational field that starts there turns it back out of range, and it chattered
/// at the mouth for good (trap detection only counted steps with an obstacle inside r_β).
#[test]
fn an_opening_of_two_detection_ranges_is_no_hiding_place() {
    for (width, depth, thickness, offset) in [(100.0, 120.0, 20.0, 0.0), (80.0, 80.0, 10.0, -25.0), (101.0, 200.0, 20.0, 0.0)] {
        let text = format!(
            "name = \"mouth\"\nduration = 1500.0\ncontroller = \"single\"\n[robots]\npositions = [[-400.0, {offset}]]\n[[targets]]\nstart = [400.0, 0.0]\n\
             [[obstacles]]\nu_shape = {{ center = [0.0, 0.0], width = {width}, depth = {depth}, thickness = {thickness}, opening = \"west\" }}\n\
             [options]\nprofile = \"robust\"\n[gains]\nobstacle_range = 30.0\ntarget_attraction = 9.0\nobstacle_repulsion_inverse = 90.0\nobstacle_repulsion_linear = 15.0\n"
        );
        let mut s = Sim::from_toml(&text, None).expect("scenario");
        while !s.finished() {
            s.step(Action::Avf).unwrap();
        }
        let label = format!("U {width} × {depth}, walls {thickness}, start offset {offset}");
        assert!(s.metrics.reached, "{label}: reaches the target (final error {:.0} m)", s.metrics.final_tracking_error);
        assert_eq!(s.metrics.obstacle_penetrations, 0, "{label}: no contact");
    }
}
