//! Composite obstacles: `u_shape` and `wall` expand into primitive rectangles/polygons,
//! each of which is one obstacle o for the controller.

use super::config::{Opening, UShapeConfig, WallConfig};
use crate::math::{Vec2, vec2};
use crate::world::Shape;

/// Base and two arms of a U (see `UShapeConfig`).
pub fn u_shape(u: &UShapeConfig) -> Vec<Shape> {
    let c = vec2(u.center[0], u.center[1]);
    let (hd, hw, th) = (u.depth / 2.0, u.width / 2.0, u.thickness);
    // Local frame: x' along the opening direction (the U opens towards +x'), y' across.
    // Base at x' ∈ [-hd, -hd + th]; arms at y' edges for x' ∈ [-hd + th, hd].
    let local = [(vec2(-hd, -hw), vec2(-hd + th, hw)), (vec2(-hd + th, hw - th), vec2(hd, hw)), (vec2(-hd + th, -hw), vec2(hd, -hw + th))];
    let map = |p: Vec2| -> Vec2 {
        match u.opening {
            Opening::East => c + p,
            Opening::West => c + vec2(-p.x, p.y),
            Opening::North => c + vec2(p.y, p.x),
            Opening::South => c + vec2(p.y, -p.x),
        }
    };
    local
        .iter()
        .map(|(a, b)| {
            let (p, q) = (map(*a), map(*b));
            Shape::Rectangle { min: p.inf(&q), max: p.sup(&q) }
        })
        .collect()
}

/// A thick segment: an axis-aligned rectangle when a→b is horizontal or vertical,
/// otherwise the rotated rectangle as a convex polygon.
pub fn wall(w: &WallConfig) -> Shape {
    let a = vec2(w.a[0], w.a[1]);
    let b = vec2(w.b[0], w.b[1]);
    let h = w.thickness / 2.0;
    if a.x == b.x || a.y == b.y {
        let lo = a.inf(&b) - vec2(if a.x == b.x { h } else { 0.0 }, if a.y == b.y { h } else { 0.0 });
        let hi = a.sup(&b) + vec2(if a.x == b.x { h } else { 0.0 }, if a.y == b.y { h } else { 0.0 });
        return Shape::Rectangle { min: lo, max: hi };
    }
    let t = (b - a).normalize();
    let n = vec2(-t.y, t.x) * h;
    Shape::Polygon { points: vec![a - n, b - n, b + n, a + n] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u_opening_west_has_base_east() {
        let u = UShapeConfig { center: [0.0, 0.0], width: 200.0, depth: 150.0, thickness: 20.0, opening: Opening::West };
        let s = u_shape(&u);
        assert_eq!(s.len(), 3);
        // The base is the rectangle spanning the full width, at the east side.
        match &s[0] {
            Shape::Rectangle { min, max } => {
                assert_eq!((min.x, max.x), (55.0, 75.0));
                assert_eq!((min.y, max.y), (-100.0, 100.0));
            }
            _ => panic!(),
        }
        // The cavity centre is free; a point just outside the opening is free too.
        for sh in &s {
            assert!(sh.contact(vec2(0.0, 0.0)).clearance > 0.0);
            assert!(sh.contact(vec2(-80.0, 0.0)).clearance > 0.0);
        }
    }

    #[test]
    fn diagonal_wall_is_polygon_of_thickness() {
        let w = WallConfig { a: [0.0, 0.0], b: [10.0, 10.0], thickness: 2.0 };
        let s = wall(&w);
        let c = s.contact(vec2(5.0, 5.0));
        assert!((c.clearance + 1.0).abs() < 1e-9);
    }
}
