//! Obstacle primitives (§0 of the controller spec): the obstacle "position" a robot sees
//! is the point of the primitive closest to it (2.2.2), moving with the obstacle velocity.

use serde::{Deserialize, Serialize};

use crate::math::{EPS, Vec2, closest_on_segment, cross, unit_from, vec2};

/// One primitive shape; a U-shape or a wall is several of these.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Shape {
    Circle {
        center: Vec2,
        radius: f64,
    },
    /// Axis-aligned box.
    Rectangle {
        min: Vec2,
        max: Vec2,
    },
    /// A segment has no interior: its clearance is the plain distance.
    Segment {
        a: Vec2,
        b: Vec2,
    },
    /// Convex polygon, vertices counter-clockwise.
    Polygon {
        points: Vec<Vec2>,
    },
}

/// What a robot sees of one obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Closest point of the obstacle boundary to the robot, `p_o`.
    pub point: Vec2,
    /// Signed clearance: positive outside, negative inside (penetration depth).
    pub clearance: f64,
    /// Unit vector pointing away from the obstacle at the robot, `n(p_r ← p_o)` outside.
    pub normal: Vec2,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Obstacle {
    pub shape: Shape,
    /// Constant velocity `v_o`; the shape is given at t = 0.
    pub velocity: Vec2,
}

impl Obstacle {
    pub fn fixed(shape: Shape) -> Self {
        Self { shape, velocity: Vec2::zeros() }
    }

    /// Closest boundary point, signed clearance and outward normal at time `t`.
    pub fn contact(&self, p: Vec2, t: f64) -> Contact {
        let shift = self.velocity * t;
        let mut c = self.shape.contact(p - shift);
        c.point += shift;
        c
    }

    pub fn clearance(&self, p: Vec2, t: f64) -> f64 {
        self.contact(p, t).clearance
    }

    /// True if `p` lies strictly inside the obstacle (never for a segment).
    pub fn contains(&self, p: Vec2, t: f64) -> bool {
        self.clearance(p, t) < 0.0
    }

    /// Axis-aligned bounds at time `t` (for drawing and spatial queries).
    pub fn bounds(&self, t: f64) -> (Vec2, Vec2) {
        let shift = self.velocity * t;
        let (lo, hi) = self.shape.bounds();
        (lo + shift, hi + shift)
    }
}

impl Shape {
    pub fn contact(&self, p: Vec2) -> Contact {
        match self {
            Shape::Circle { center, radius } => {
                let d = (p - center).norm();
                // Robot at the centre: any direction is the nearest; take +x.
                let normal = if d > EPS { (p - center) / d } else { vec2(1.0, 0.0) };
                Contact { point: center + normal * *radius, clearance: d - radius, normal }
            }
            Shape::Segment { a, b } => {
                let q = closest_on_segment(p, *a, *b);
                let d = (p - q).norm();
                let normal = if d > EPS { (p - q) / d } else { segment_normal(*a, *b) };
                Contact { point: q, clearance: d, normal }
            }
            Shape::Rectangle { min, max } => {
                let pts = [*min, vec2(max.x, min.y), *max, vec2(min.x, max.y)];
                polygon_contact(p, &pts)
            }
            Shape::Polygon { points } => polygon_contact(p, points),
        }
    }

    pub fn bounds(&self) -> (Vec2, Vec2) {
        match self {
            Shape::Circle { center, radius } => (center - vec2(*radius, *radius), center + vec2(*radius, *radius)),
            Shape::Rectangle { min, max } => (*min, *max),
            Shape::Segment { a, b } => (a.inf(b), a.sup(b)),
            Shape::Polygon { points } => {
                let mut lo = points[0];
                let mut hi = points[0];
                for q in points {
                    lo = lo.inf(q);
                    hi = hi.sup(q);
                }
                (lo, hi)
            }
        }
    }
}

fn segment_normal(a: Vec2, b: Vec2) -> Vec2 {
    let t = unit_from(b, a);
    if t == Vec2::zeros() { vec2(1.0, 0.0) } else { vec2(-t.y, t.x) }
}

/// Convex CCW polygon: nearest boundary point over all edges; inside when left of all edges.
fn polygon_contact(p: Vec2, pts: &[Vec2]) -> Contact {
    let n = pts.len();
    let mut best_q = pts[0];
    let mut best_d2 = f64::INFINITY;
    let mut best_edge = 0;
    let mut inside = true;
    for i in 0..n {
        let a = pts[i];
        let b = pts[(i + 1) % n];
        if cross(b - a, p - a) <= 0.0 {
            inside = false;
        }
        let q = closest_on_segment(p, a, b);
        let d2 = (p - q).norm_squared();
        if d2 < best_d2 {
            best_d2 = d2;
            best_q = q;
            best_edge = i;
        }
    }
    let d = best_d2.sqrt();
    let edge_out = {
        let a = pts[best_edge];
        let b = pts[(best_edge + 1) % n];
        // CCW polygon: the outward normal of edge a→b is the edge direction turned clockwise.
        let t = unit_from(b, a);
        vec2(t.y, -t.x)
    };
    if inside {
        Contact { point: best_q, clearance: -d, normal: edge_out }
    } else {
        let normal = if d > EPS { (p - best_q) / d } else { edge_out };
        Contact { point: best_q, clearance: d, normal }
    }
}

/// Signed area (positive for counter-clockwise vertices).
pub fn signed_area(points: &[Vec2]) -> f64 {
    let n = points.len();
    (0..n).map(|i| cross(points[i], points[(i + 1) % n])).sum::<f64>() * 0.5
}

/// True if the vertices form a strictly convex counter-clockwise polygon.
pub fn is_convex_ccw(points: &[Vec2]) -> bool {
    let n = points.len();
    if n < 3 {
        return false;
    }
    (0..n).all(|i| {
        let a = points[i];
        let b = points[(i + 1) % n];
        let c = points[(i + 2) % n];
        cross(b - a, c - b) > EPS
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_contact() {
        let o = Obstacle::fixed(Shape::Circle { center: vec2(0.0, 0.0), radius: 2.0 });
        let c = o.contact(vec2(5.0, 0.0), 0.0);
        assert!((c.point - vec2(2.0, 0.0)).norm() < 1e-12);
        assert!((c.clearance - 3.0).abs() < 1e-12);
        assert!(o.contains(vec2(1.0, 0.0), 0.0));
    }

    #[test]
    fn rectangle_inside_is_negative() {
        let o = Obstacle::fixed(Shape::Rectangle { min: vec2(0.0, 0.0), max: vec2(10.0, 4.0) });
        let c = o.contact(vec2(5.0, 1.0), 0.0);
        assert!((c.clearance + 1.0).abs() < 1e-12);
        assert!((c.normal - vec2(0.0, -1.0)).norm() < 1e-12);
        let c = o.contact(vec2(12.0, 6.0), 0.0);
        assert!((c.point - vec2(10.0, 4.0)).norm() < 1e-12);
    }

    #[test]
    fn moving_obstacle_translates() {
        let o = Obstacle { shape: Shape::Circle { center: vec2(0.0, 0.0), radius: 1.0 }, velocity: vec2(1.0, 0.0) };
        let c = o.contact(vec2(10.0, 0.0), 4.0);
        assert!((c.point - vec2(5.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn convexity_check() {
        let sq = [vec2(0.0, 0.0), vec2(1.0, 0.0), vec2(1.0, 1.0), vec2(0.0, 1.0)];
        assert!(is_convex_ccw(&sq));
        let cw: Vec<_> = sq.iter().rev().cloned().collect();
        assert!(!is_convex_ccw(&cw));
        assert!(signed_area(&sq) > 0.0);
    }
}
