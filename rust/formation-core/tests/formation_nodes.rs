//! Virtual-node geometry of §3.3: spacing, formation angle, node 1 at the leader,
//! circle radius and equal arcs, predecessor chains, both arms for odd and even N,
//! and node velocities against finite differences.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, PI, TAU};

use formation_core::formation::nodes::{NodeShape, circle_min_radius, formation_angle, heading, phi_min, place, predecessor, velocities};
use formation_core::math::{Vec2, angle_of, vec2, wrap_angle};

const D: f64 = 60.0;

fn nodes(shape: NodeShape, n: usize, p_l: Vec2, p_t: Vec2) -> Vec<Vec2> {
    let mut q = vec![Vec2::zeros(); n];
    place(shape, p_l, p_t, heading(p_l, p_t).unwrap(), D, &mut q);
    q
}

/// Walks predecessors from node j back to node 0; returns the chain length.
fn chain(shape: NodeShape, n: usize, j: usize) -> usize {
    let (mut k, mut steps) = (j, 0);
    while let Some(p) = predecessor(shape, n, k) {
        k = p;
        steps += 1;
        assert!(steps <= n, "predecessor chain of node {j} loops");
    }
    assert_eq!(k, 0, "every chain ends at the leader's node");
    steps
}

#[test]
fn v_shape_arms_for_odd_and_even_n() {
    let (p_l, p_t) = (vec2(100.0, 50.0), vec2(400.0, 50.0));
    let phi = 2.0 * FRAC_PI_3;
    for n in [8usize, 9] {
        let q = nodes(NodeShape::V { phi }, n, p_l, p_t);
        assert_eq!(q[0], p_l, "node 1 is the leader");
        let right = n / 2;
        let left = n - 1 - right;
        assert_eq!((right, left), if n == 9 { (4, 4) } else { (4, 3) });
        for j in 1..n {
            let pred = predecessor(NodeShape::V { phi }, n, j).unwrap();
            // Neighbours along an arm are d apart, and every node is behind the leader.
            assert!(((q[j] - q[pred]).norm() - D).abs() < 1e-9, "n={n} j={j}");
            assert!(q[j].x < p_l.x);
            // Arm j makes φ/2 with the backward direction −e = −x.
            let ang = wrap_angle(angle_of(q[j] - p_l) - PI).abs();
            assert!((ang - phi / 2.0).abs() < 1e-9, "n={n} j={j}: {ang}");
            // Heading +x: the right arm below the heading line, the left arm above.
            assert_eq!(q[j].y > p_l.y, j > right, "n={n} j={j}");
        }
        // The angle between the two arms is φ.
        let a = angle_of(q[1] - p_l);
        let b = angle_of(q[right + 1] - p_l);
        assert!((wrap_angle(a - b).abs() - phi).abs() < 1e-9);
        assert_eq!(chain(NodeShape::V { phi }, n, right), right);
        assert_eq!(chain(NodeShape::V { phi }, n, n - 1), left);
        assert_eq!(predecessor(NodeShape::V { phi }, n, right + 1), Some(0), "first left node follows the leader");
        assert_eq!(predecessor(NodeShape::V { phi }, n, 0), None);
    }
}

#[test]
fn lines_row_and_centred() {
    let (p_l, p_t) = (vec2(0.0, 0.0), vec2(0.0, 500.0));
    let n = 7;
    // (3.7) row with the leader at one end, abreast (δ_d = π/2): heading +y, the row
    // runs to the leader's right (+x).
    let q = nodes(NodeShape::LineEnd { delta: FRAC_PI_2 }, n, p_l, p_t);
    assert_eq!(q.len(), n);
    for (j, qj) in q.iter().enumerate() {
        assert!((qj - (p_l + vec2(j as f64 * D, 0.0))).norm() < 1e-9, "j={j}: {qj:?}");
        assert_eq!(chain(NodeShape::LineEnd { delta: FRAC_PI_2 }, n, j), j);
    }
    // (3.9) centred: ⌊N/2⌋ nodes on one side, the rest on the other, all on the line.
    let q = nodes(NodeShape::LineCentered { delta: FRAC_PI_2 }, n, p_l, p_t);
    let (mut neg, mut pos) = (0, 0);
    for (j, p) in q.iter().enumerate().skip(1) {
        assert!(p.y.abs() < 1e-9, "on the line through the leader");
        let k = p.x.abs() / D;
        assert!((k - k.round()).abs() < 1e-9 && k.round() >= 1.0, "j={j}: multiples of d from the leader");
        if p.x < 0.0 { neg += 1 } else { pos += 1 }
    }
    assert_eq!((neg, pos), (3, 3));
    // In file (δ_d = 0): the row trails straight behind the leader.
    let q = nodes(NodeShape::LineEnd { delta: 0.0 }, 3, p_l, p_t);
    assert!((q[2] - vec2(0.0, -2.0 * D)).norm() < 1e-9);
}

#[test]
fn circle_radius_equal_arcs_and_leader_first() {
    let (p_t, n) = (vec2(300.0, 200.0), 9);
    let floor = circle_min_radius(45.0, n);
    for through_leader in [false, true] {
        for d_lt in [60.0, 80.0] {
            let p_l = p_t + vec2(-d_lt, 0.0);
            let radius = d_lt.max(floor);
            let shape = NodeShape::Circle { radius, through_leader };
            let q = nodes(shape, n, p_l, p_t);
            // Round the target as printed, node 1 on the leader's bearing (on the leader once
            // d_lt is above the floor); at the floor (d_lt = 60 < 65.8) the ring through the
            // leader (`rules.ring_through_leader`) is centred beyond the target, node 1 on it.
            let on_leader = through_leader || d_lt >= floor;
            let centre = if through_leader && d_lt < floor { p_l + vec2(radius, 0.0) } else { p_t };
            if on_leader {
                assert!((q[0] - p_l).norm() < 1e-9, "node 1 is the leader");
            } else {
                assert!((q[0] - (p_t + vec2(-radius, 0.0))).norm() < 1e-9, "node 1 on the leader's bearing at the floor");
            }
            for j in 0..n {
                assert!(((q[j] - centre).norm() - radius).abs() < 1e-9, "d_lt {d_lt}: node {j} on the ring");
                let k = (j + 1) % n;
                let arc = wrap_angle(angle_of(q[k] - centre) - angle_of(q[j] - centre));
                assert!((arc - TAU / n as f64).abs() < 1e-9, "equal arcs");
                assert!((q[k] - q[j]).norm() >= 45.0 - 1e-9, "neighbours at least r_r apart");
            }
            assert_eq!(chain(shape, n, n - 1), n - 1);
        }
    }
    // r_τ^min = r_r / (2 sin(π/N)): neighbouring nodes exactly r_r apart.
    let r = circle_min_radius(45.0, 9);
    assert!((2.0 * r * (PI / 9.0).sin() - 45.0).abs() < 1e-9);
}

#[test]
fn formation_angle_bounds_and_schedule() {
    let lo = phi_min(45.0, 60.0);
    // Two first nodes at φ_min are r_r apart.
    assert!((2.0 * 60.0 * (lo / 2.0).sin() - 45.0).abs() < 1e-9);
    let sched = [[0.0, 2.0], [70.0, 2.0], [70.0, 2.6], [170.0, 1.6]];
    assert_eq!(formation_angle(2.0, 1.0, &sched, 10.0, lo), (2.0, 0.0));
    let (phi, rate) = formation_angle(2.0, 1.0, &sched, 120.0, lo);
    assert!((phi - 2.1).abs() < 1e-12 && (rate + 0.01).abs() < 1e-12, "{phi} {rate}");
    assert!((formation_angle(2.0, 1.0, &sched, 71.0, lo).0 - 2.59).abs() < 1e-9, "step at 70 s");
    // ε1 scales the sensed deviation (3.14); never below φ_min.
    assert!((formation_angle(2.0, 0.5, &sched, 120.0, lo).0 - 2.05).abs() < 1e-12);
    assert_eq!(formation_angle(2.0, 1.0, &[[0.0, 0.1]], 0.0, lo).0, lo);
    assert_eq!(formation_angle(2.0, 1.0, &[], 50.0, lo), (2.0, 0.0));
}

#[test]
fn node_velocities_match_finite_differences() {
    // Leader and target moving; the formation turns with the heading.
    let (v_l, v_t) = (vec2(2.0, 0.5), vec2(0.3, 1.2));
    let pos = |t: f64| (vec2(0.0, 0.0) + v_l * t, vec2(500.0, 100.0) + v_t * t);
    let h = 1e-5;
    for shape in [NodeShape::V { phi: 2.0 }, NodeShape::LineCentered { delta: 1.0 }, NodeShape::LineEnd { delta: 0.4 }] {
        let n = 9;
        let at = |t: f64| {
            let (pl, pt) = pos(t);
            nodes(shape, n, pl, pt)
        };
        let (pl, pt) = pos(1.0);
        let mut v = vec![Vec2::zeros(); n];
        velocities(shape, pl, v_l, pt, v_t, heading(pl, pt).unwrap(), D, 0.0, true, &mut v);
        let (a, b) = (at(1.0 + h), at(1.0 - h));
        for j in 0..n {
            let fd = (a[j] - b[j]) / (2.0 * h);
            assert!((fd - v[j]).norm() < 1e-4, "{shape:?} j={j}: {fd:?} vs {:?}", v[j]);
        }
    }
    // Circle: leader moving round the target (radius above its floor).
    let p_t = |t: f64| vec2(10.0, 20.0) + v_t * t;
    let p_l = |t: f64| p_t(t) + vec2((0.05 * t).cos(), (0.05 * t).sin()) * (70.0 + t);
    let at = |t: f64| {
        let mut q = vec![Vec2::zeros(); 9];
        place(NodeShape::Circle { radius: 70.0 + t, through_leader: true }, p_l(t), p_t(t), vec2(1.0, 0.0), D, &mut q);
        q
    };
    let t = 3.0;
    let vl = (p_l(t + h) - p_l(t - h)) / (2.0 * h);
    let mut v = vec![Vec2::zeros(); 9];
    velocities(NodeShape::Circle { radius: 70.0 + t, through_leader: true }, p_l(t), vl, p_t(t), v_t, vec2(1.0, 0.0), D, 0.0, true, &mut v);
    let (a, b) = (at(t + h), at(t - h));
    for j in 0..9 {
        let fd = (a[j] - b[j]) / (2.0 * h);
        assert!((fd - v[j]).norm() < 1e-4, "circle j={j}: {fd:?} vs {:?}", v[j]);
    }
    // Circle at its floor: the leader at 55–58 m turning round the target. Round the
    // target (as printed) the ring of 90 m turns with the leader's bearing; through the
    // leader (`rules.ring_through_leader`) it is centred beyond the target and carried.
    let p_l = |t: f64| p_t(t) + vec2((0.05 * t).cos(), (0.05 * t).sin()) * (55.0 + t);
    for through_leader in [false, true] {
        let shape = NodeShape::Circle { radius: 90.0, through_leader };
        let at = |t: f64| {
            let mut q = vec![Vec2::zeros(); 9];
            place(shape, p_l(t), p_t(t), vec2(1.0, 0.0), D, &mut q);
            q
        };
        let vl = (p_l(t + h) - p_l(t - h)) / (2.0 * h);
        velocities(shape, p_l(t), vl, p_t(t), v_t, vec2(1.0, 0.0), D, 0.0, true, &mut v);
        let (a, b) = (at(t + h), at(t - h));
        if through_leader {
            assert!((a[0] - p_l(t + h)).norm() < 1e-9, "node 1 is the leader");
        } else {
            assert!(((a[0] - p_t(t + h)).norm() - 90.0).abs() < 1e-9, "node 1 is 90 m from the target");
        }
        for j in 0..9 {
            let fd = (a[j] - b[j]) / (2.0 * h);
            assert!((fd - v[j]).norm() < 1e-4, "circle at its floor ({through_leader}) j={j}: {fd:?} vs {:?}", v[j]);
        }
    }
}
