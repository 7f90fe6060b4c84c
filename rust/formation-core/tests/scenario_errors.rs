//! Every scenario-format error path gives a message naming the field, with its line.

use formation_core::CoreError;
use formation_core::scenario::{apply_overrides, parse};

const BASE: &str = r#"name = "t"
duration = 10.0
controller = "single"

[robots]
positions = [[0.0, 0.0]]

[[targets]]
start = [100.0, 0.0]

[[obstacles]]
circle = { center = [50.0, 0.0], radius = 5.0 }
"#;

fn err(text: &str) -> String {
    match parse(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn replace(from: &str, to: &str) -> String {
    assert!(BASE.contains(from), "{from}");
    BASE.replace(from, to)
}

#[test]
fn base_parses() {
    let c = parse(BASE).unwrap();
    assert_eq!(c.robots.positions.as_ref().unwrap().len(), 1);
    assert_eq!(c.dt, 0.1);
}

#[test]
fn negative_radius_names_field_value_and_line() {
    let e = err(&replace("radius = 5.0", "radius = -3.0"));
    assert_eq!(e, "obstacles[0].circle.radius = -3: must be > 0 (line 12)");
}

#[test]
fn unknown_key_names_table_and_line() {
    let e = err(&replace("positions = [[0.0, 0.0]]", "positions = [[0.0, 0.0]]\nmax_sped = 3.0"));
    assert!(e.starts_with("robots.max_sped: unknown field `max_sped`"), "{e}");
    assert!(e.contains("(line 7)"), "{e}");
    assert!(e.contains("max_speed"), "lists the allowed keys: {e}");
}

#[test]
fn unknown_key_in_inline_table() {
    let e = err(&replace("radius = 5.0", "radius = 5.0, colour = 1"));
    assert!(e.starts_with("obstacles[0].circle.colour: unknown field"), "{e}");
    assert!(e.contains("line 12"), "{e}");
}

#[test]
fn unknown_controller_lists_allowed() {
    let e = err(&replace("\"single\"", "\"magic\""));
    assert!(e.contains("controller"), "{e}");
    assert!(e.contains("sensor_network"), "{e}");
    assert!(e.contains("line 3"), "{e}");
}

#[test]
fn wrong_type() {
    let e = err(&replace("duration = 10.0", "duration = \"long\""));
    assert!(e.starts_with("duration"), "{e}");
    assert!(e.contains("line 2"), "{e}");
}

#[test]
fn missing_required() {
    let e = err(&replace("duration = 10.0\n", ""));
    assert!(e.contains("duration"), "{e}");
}

#[test]
fn syntax_error_has_line() {
    let e = err(&replace("duration = 10.0", "duration = = 10.0"));
    assert!(e.contains("line 2"), "{e}");
}

#[test]
fn range_errors() {
    let cases = [
        ("duration = 10.0", "duration = -1.0", "duration = -1: must be > 0 (line 2)"),
        ("duration = 10.0", "duration = 10.0\ndt = 0.0", "dt = 0: must be > 0 (line 3)"),
        ("duration = 10.0", "duration = nan", "duration = NaN: must be a finite number (line 2)"),
        ("positions = [[0.0, 0.0]]", "positions = [[0.0, 0.0]]\nmax_speed = 0.0", "robots.max_speed = 0: must be > 0 (line 7)"),
        ("positions = [[0.0, 0.0]]", "positions = [[0.0, 0.0]]\nmax_accel = -2.0", "robots.max_accel = -2: must be > 0 (line 7)"),
        ("positions = [[0.0, 0.0]]", "positions = []", "robots.positions = []: must list at least one [x, y] (line 6)"),
        (
            "positions = [[0.0, 0.0]]",
            "positions = [[0.0, 0.0]]\nbreaks = [{ robot = 3, at = 1.0 }]",
            "robots.breaks[0].robot = 3: must be a robot index in 0..1 (line 7)",
        ),
        (
            "circle = { center = [50.0, 0.0], radius = 5.0 }",
            "segment = { a = [1.0, 1.0], b = [1.0, 1.0] }",
            "obstacles[0].segment.b = [1, 1]: must differ from `a` (zero-length segment) (line 12)",
        ),
        (
            "circle = { center = [50.0, 0.0], radius = 5.0 }",
            "rectangle = { min = [0.0, 0.0], max = [0.0, 5.0] }",
            "obstacles[0].rectangle.max = [0, 5]: must be > min = [0, 0] in both coordinates (line 12)",
        ),
        (
            "circle = { center = [50.0, 0.0], radius = 5.0 }",
            "wall = { a = [0.0, 0.0], b = [5.0, 0.0], thickness = 0.0 }",
            "obstacles[0].wall.thickness = 0: must be > 0 (line 12)",
        ),
        (
            "circle = { center = [50.0, 0.0], radius = 5.0 }",
            "u_shape = { center = [0.0, 0.0], width = 30.0, depth = 50.0, thickness = 20.0, opening = \"west\" }",
            "obstacles[0].u_shape.thickness = 20: must be < width / 2 = 15 (line 12)",
        ),
        ("start = [100.0, 0.0]", "start = [100.0, 0.0]\nappear_at = 5.0\ndisappear_at = 2.0", "targets[0].disappear_at = 2: must be > appear_at = 5 (line 11)"),
        ("start = [100.0, 0.0]", "waypoints = [[1.0, 1.0]]", "targets[0].speed: required with `waypoints` (m/s, > 0) (line 8)"),
    ];
    for (from, to, want) in cases {
        assert_eq!(err(&replace(from, to)), want);
    }
}

#[test]
fn clockwise_polygon_is_rejected_with_hint() {
    let e = err(&replace("circle = { center = [50.0, 0.0], radius = 5.0 }", "polygon = { points = [[0.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]] }"));
    assert!(e.starts_with("obstacles[0].polygon.points: must be a strictly convex polygon"), "{e}");
    assert!(e.contains("clockwise"), "{e}");
}

#[test]
fn two_shapes_in_one_obstacle() {
    let e = err(&replace("radius = 5.0 }", "radius = 5.0 }\nsegment = { a = [0.0, 0.0], b = [1.0, 0.0] }"));
    assert_eq!(e, "obstacles[0]: give exactly one of circle, rectangle, segment, polygon, u_shape, wall (line 11)");
}

#[test]
fn positions_and_spawn_exclusive() {
    let e = err(&replace("positions = [[0.0, 0.0]]", "positions = [[0.0, 0.0]]\nspawn = { count = 3, min = [0.0, 0.0], max = [10.0, 10.0] }"));
    assert!(e.starts_with("robots: give exactly one of `positions` or `spawn`"), "{e}");
}

#[test]
fn overrides_set_values_and_reject_unknown_keys() {
    let t = apply_overrides(BASE, &[("options.rotational_field".into(), "false".into()), ("duration".into(), "3".into())]).unwrap();
    let c = parse(&t).unwrap();
    assert!(!c.options.rotational_field);
    assert_eq!(c.duration, 3.0);
    let t = apply_overrides(BASE, &[("targets[0].start".into(), "[5.0, 6.0]".into())]).unwrap();
    assert_eq!(parse(&t).unwrap().targets[0].start, Some([5.0, 6.0]));
    let t = apply_overrides(BASE, &[("options.no_such".into(), "1".into())]).unwrap();
    assert!(err(&t).starts_with("options.no_such: unknown field"));
    assert!(matches!(apply_overrides(BASE, &[("targets[4].start".into(), "[1, 1]".into())]), Err(CoreError::Config { .. })));
}

/// Found by the fuzz test: a target velocity of 1e308 overflowed squared norms to inf and
/// the state to NaN. Coordinates and velocities are bounded by 1e12.
#[test]
fn huge_coordinates_and_velocities_are_rejected() {
    let e = err(&replace("start = [100.0, 0.0]", "start = [100.0, 0.0]\nvelocity = [1e308, -0.2]"));
    assert!(e.contains("targets[0].velocity") && e.contains("1e12"), "{e}");
    let e = err(&replace("positions = [[0.0, 0.0]]", "positions = [[0.0, -2e12]]"));
    assert!(e.contains("robots.positions[0]") && e.contains("1e12"), "{e}");
    assert!(parse(&replace("start = [100.0, 0.0]", "start = [1e12, 0.0]")).is_ok());
}

/// The profile and its rules: the dissertation's controller by default, every rule on
/// under `robust`, one rule switched on its own, unknown names and the replaced
/// `literal_*` switches rejected with the key, the replacement and the line.
#[test]
fn profiles_rules_and_replaced_switches() {
    use formation_core::scenario::{Profile, Rules};
    let c = parse(BASE).unwrap();
    assert_eq!(c.options.profile, Profile::Dissertation);
    assert_eq!(c.options.rules(), Rules::all(false));
    let robust = parse(&format!("{BASE}[options]\nprofile = \"robust\"\n")).unwrap();
    assert_eq!(robust.options.rules(), Rules::all(true));
    let one = parse(&format!("{BASE}[options]\nprofile = \"robust\"\n[options.rules]\ngive_way = false\n")).unwrap().options.rules();
    assert!(!one.give_way && one.escape_traps && one.gabriel_links);
    let on_its_own = parse(&format!("{BASE}[options.rules]\nescape_traps = true\n")).unwrap().options.rules();
    assert!(on_its_own.escape_traps && !on_its_own.give_way);
    let e = err(&format!("{BASE}[options]\nprofile = \"fast\"\n"));
    assert!(e.contains("options.profile") && e.contains("dissertation") && e.contains("robust"), "{e}");
    let e = err(&format!("{BASE}[options.rules]\ngive_way_now = true\n"));
    assert!(e.contains("give_way_now") && e.contains("escape_traps"), "{e}");
    for (key, hint) in [("literal_push", "rules.give_way"), ("literal_links", "rules.gabriel_links"), ("trap_stall", "rules.end_stalled_escapes")] {
        let e = err(&format!("{BASE}[options]\n{key} = true\n"));
        assert!(e.contains(&format!("options.{key}")) && e.contains("replaced") && e.contains(hint) && e.contains("line 14"), "{key}: {e}");
    }
    let set = apply_overrides(BASE, &[("options.rules.give_way".into(), "true".into())]).unwrap();
    assert!(parse(&set).unwrap().options.rules().give_way);
}
