//! Hard, geometry-exact restricted zones (polygon, circle), checked with parry2d-f64.
//!
//! Zones are never smoothed into the PTEM: these tests are exact up to floating rounding. A point
//! on the boundary counts as inside. Polygons may be non-convex (simple, either orientation);
//! containment is the even-odd crossing test, distances and segment tests go through parry's
//! segment queries edge by edge.

use crate::plan::{Shape, Zone};
use parry2d_f64::math::{Pose, Vector};
use parry2d_f64::query::PointQuery;
use parry2d_f64::query::details::distance_segment_segment;
use parry2d_f64::shape::Segment;

fn v(p: [f64; 2]) -> Vector {
    Vector::new(p[0], p[1])
}

fn edges(vertices: &[[f64; 2]]) -> impl Iterator<Item = Segment> + '_ {
    (0..vertices.len())
        .map(move |i| Segment::new(v(vertices[i]), v(vertices[(i + 1) % vertices.len()])))
}

fn polygon_contains(vertices: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut inside = false;
    let n = vertices.len();
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside || edges(vertices).any(|e| e.distance_to_local_point(v(p), true) == 0.0)
}

/// Whether the zone applies at time t.
pub fn is_active(zone: &Zone, t: f64) -> bool {
    zone.active.is_none_or(|w| w.contains(t))
}

/// Point in (or on the boundary of) the shape.
pub fn contains(shape: &Shape, p: [f64; 2]) -> bool {
    match shape {
        Shape::Polygon { vertices_m } => polygon_contains(vertices_m, p),
        Shape::Circle { center_m, radius_m } => {
            (p[0] - center_m[0]).hypot(p[1] - center_m[1]) <= *radius_m
        }
    }
}

/// Distance from p to the shape (0 inside or on the boundary).
pub fn distance(shape: &Shape, p: [f64; 2]) -> f64 {
    match shape {
        Shape::Polygon { vertices_m } => {
            if polygon_contains(vertices_m, p) {
                0.0
            } else {
                edges(vertices_m)
                    .map(|e| e.distance_to_local_point(v(p), true))
                    .fold(f64::INFINITY, f64::min)
            }
        }
        Shape::Circle { center_m, radius_m } => {
            ((p[0] - center_m[0]).hypot(p[1] - center_m[1]) - radius_m).max(0.0)
        }
    }
}

/// Signed distance: positive outside (distance to the shape), negative inside (minus the distance
/// to the boundary). A robustness margin for "stay outside".
pub fn signed_distance(shape: &Shape, p: [f64; 2]) -> f64 {
    match shape {
        Shape::Polygon { vertices_m } => {
            let d = edges(vertices_m)
                .map(|e| e.distance_to_local_point(v(p), true))
                .fold(f64::INFINITY, f64::min);
            if polygon_contains(vertices_m, p) {
                -d
            } else {
                d
            }
        }
        Shape::Circle { center_m, radius_m } => {
            (p[0] - center_m[0]).hypot(p[1] - center_m[1]) - radius_m
        }
    }
}

/// Smallest distance between the segment [a, b] and the shape (0 if they meet).
pub fn segment_distance(shape: &Shape, a: [f64; 2], b: [f64; 2]) -> f64 {
    let seg = Segment::new(v(a), v(b));
    match shape {
        Shape::Polygon { vertices_m } => {
            if polygon_contains(vertices_m, a) || polygon_contains(vertices_m, b) {
                return 0.0;
            }
            edges(vertices_m)
                .map(|e| distance_segment_segment(&Pose::IDENTITY, &seg, &e))
                .fold(f64::INFINITY, f64::min)
        }
        Shape::Circle { center_m, radius_m } => {
            (seg.distance_to_local_point(v(*center_m), true) - radius_m).max(0.0)
        }
    }
}

/// Whether the segment [a, b] touches the shape.
pub fn segment_intersects(shape: &Shape, a: [f64; 2], b: [f64; 2]) -> bool {
    segment_distance(shape, a, b) == 0.0
}

/// Point in an active zone.
pub fn point_in_zone(zone: &Zone, p: [f64; 2], t: f64) -> bool {
    is_active(zone, t) && contains(&zone.shape, p)
}

/// Segment meets an active zone.
pub fn segment_intersects_zone(zone: &Zone, a: [f64; 2], b: [f64; 2], t: f64) -> bool {
    is_active(zone, t) && segment_intersects(&zone.shape, a, b)
}

/// Distance to the zone's shape (regardless of activity).
pub fn distance_to_zone(zone: &Zone, p: [f64; 2]) -> f64 {
    distance(&zone.shape, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nonconvex_polygon_and_circle() {
        // An L shape.
        let l = Shape::Polygon {
            vertices_m: vec![
                [0.0, 0.0],
                [2.0, 0.0],
                [2.0, 1.0],
                [1.0, 1.0],
                [1.0, 2.0],
                [0.0, 2.0],
            ],
        };
        assert!(contains(&l, [0.5, 0.5]));
        assert!(contains(&l, [0.5, 1.5]));
        assert!(!contains(&l, [1.5, 1.5]));
        assert!(contains(&l, [2.0, 0.5])); // boundary
        assert!((distance(&l, [1.5, 1.5]) - 0.5).abs() < 1e-12);
        assert!((signed_distance(&l, [0.5, 0.5]) + 0.5).abs() < 1e-12);
        assert!(segment_intersects(&l, [1.5, 1.5], [1.5, 0.5]));
        assert!(!segment_intersects(&l, [1.5, 1.5], [3.0, 1.5]));
        // Crossing through without an endpoint inside.
        assert!(segment_intersects(&l, [-1.0, 0.5], [3.0, 0.5]));
        let c = Shape::Circle {
            center_m: [0.0, 0.0],
            radius_m: 1.0,
        };
        assert!(segment_intersects(&c, [-2.0, 0.5], [2.0, 0.5]));
        assert!((segment_distance(&c, [-2.0, 2.0], [2.0, 2.0]) - 1.0).abs() < 1e-12);
    }
}
