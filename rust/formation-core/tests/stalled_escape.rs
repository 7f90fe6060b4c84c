//! An escape that goes nowhere ends (`controller/escape.rs`, `docs/controller.md`, `end_stalled_escapes`; "Trap detection and
//! escape"), on a run of the sweep (`examples/obstacle_sweep.rs --kind u`, case 11).
//!
//! A V of 4 robots whose target starts behind a U's back wall and moves off west, past
//! the U's open side. Two followers, sent round the outside of the U's lower arm, were
//! found trapped there with the sense that led east, away from their nodes; at the
//! arm's end, at r_β from the arm and the back wall, the two walls' turns held them in
//! place for the rest of the run (formation error 439 m at 1500 s and growing). Held
//! within `trap_progress` of one spot for a window, their escape ends, and the sense
//! Table 2.1 gives then takes them along the arm to their nodes.

mod common;

use common::{run, sweep_case};

#[test]
fn followers_held_at_a_corner_by_their_escape_let_go_and_form() {
    let u = "[[obstacles]]\nu_shape = { center = [286.0, 126.2], width = 171.6, depth = 158.9, thickness = 10.0, opening = \"west\" }\n";
    let mut s = sweep_case("shape", 4, 11, [347.7, 208.0], [-0.456, -0.028], u);
    run(&mut s);
    let m = &s.metrics;
    assert!(m.reached, "reaches (final error {:.0} m)", m.final_tracking_error);
    assert!(m.final_formation_error <= s.config.options.formation_tolerance, "formed at the end: formation error {:.1} m", m.final_formation_error);
    assert_eq!((m.robot_collisions, m.obstacle_penetrations), (0, 0), "no collision, no contact");
}
