//! Hard, geometry-exact restricted zones (polygon, circle), checked with parry2d-f64.
//!
//! Zones are never smoothed into the PTEM: these tests are exact up to floating rounding. A point
//! on the boundary counts as inside. Polygons may be non-convex (simple, either orientation);
//! containment is the even-odd crossing test ([`PreparedPolygon`] for many queries against one
//! polygon, [`polygon_contains`] for one), distances and segment tests go through parry's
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

/// Crossing-number contribution of edge `a → b` for a ray from `p` towards +x (the half-open
/// rule: an edge counts when `min(a.y, b.y) <= p.y < max(a.y, b.y)` and `p` lies strictly on the
/// ray's side of it, decided by the sign of the cross product `(p − a) × (b − a)`; no division).
/// The same arithmetic as parry2d's `point_in_poly2d`.
#[inline(always)]
fn crosses(ax: f64, ay: f64, dx: f64, dy: f64, by: f64, p: [f64; 2]) -> bool {
    let (ux, uy) = (p[0] - ax, p[1] - ay);
    let perp = ux * dy - uy * dx;
    match (uy >= 0.0, by > p[1]) {
        (true, true) => perp < 0.0,
        (false, false) => perp > 0.0,
        _ => false,
    }
}

/// Distance from `p` to segment `a–b`, exactly zero when `p` is on it (closest point by the
/// clamped projection of the relative motion, the checker's `closest_approach`).
#[inline]
fn segment_point_distance(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let r0 = [a[0] - p[0], a[1] - p[1]];
    let d = [(b[0] - p[0]) - r0[0], (b[1] - p[1]) - r0[1]];
    let dd = d[0] * d[0] + d[1] * d[1];
    let s = if dd > 0.0 {
        (-(r0[0] * d[0] + r0[1] * d[1]) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = [r0[0] + s * d[0], r0[1] + s * d[1]];
    (q[0] * q[0] + q[1] * q[1]).sqrt()
}

/// Half-width of the slack added to an edge's bounding box before the on-edge test: a point
/// farther than this outside the box has a nonzero rounded distance to the edge (the rounding
/// of the distance arithmetic is a few ulps of the coordinates' and the edge's magnitude, far
/// below 1e−9 of the edge's extent plus 1e−12 of the coordinates).
#[inline]
fn slack(a: [f64; 2], b: [f64; 2]) -> f64 {
    1e-9 * ((b[0] - a[0]).abs() + (b[1] - a[1]).abs())
        + 1e-12 * (a[0].abs() + a[1].abs() + b[0].abs() + b[1].abs())
        + f64::MIN_POSITIVE
}

#[inline]
fn near_box(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    let e = slack(a, b);
    p[0] >= a[0].min(b[0]) - e
        && p[0] <= a[0].max(b[0]) + e
        && p[1] >= a[1].min(b[1]) - e
        && p[1] <= a[1].max(b[1]) + e
}

/// Point in (or on) a polygon given by its vertices, without allocating: the crossing number
/// over the edges, then, only for a point it finds outside, the exact on-edge test
/// (distance 0) on the edges whose slackened bounding box holds the point. See
/// [`PreparedPolygon`] for the convention; this is the same arithmetic, unprepared.
pub fn polygon_contains(vertices: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = vertices.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (vertices[i], vertices[(i + 1) % n]);
        inside ^= crosses(a[0], a[1], b[0] - a[0], b[1] - a[1], b[1], p);
    }
    inside
        || (0..n).any(|i| {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            near_box(a, b, p) && on_edge(a, b, p)
        })
}

/// The on-edge test for a point already near the edge's box: the rounded cross product
/// `(p − a) × (b − a)` is 0 with `p` in the edge's closed box (exact whenever the arithmetic is,
/// e.g. small dyadic coordinates), or the rounded distance to the edge is 0 (the test the
/// checker used before; kept so no point that was inside becomes outside).
#[inline]
fn on_edge(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    let (ux, uy) = (p[0] - a[0], p[1] - a[1]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    (ux * dy - uy * dx == 0.0
        && p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1]))
        || segment_point_distance(a, b, p) == 0.0
}

/// A polygon prepared for many point-in-polygon queries: each edge's start, direction and end
/// ordinate precomputed in flat arrays, the polygon's bounding box (slackened) as a first
/// rejection, and each edge's slackened box for the on-edge test. Queries never allocate.
///
/// **Convention.** The polygon is closed: a point on an edge or a vertex is inside. Interior
/// points are decided by the crossing number (even-odd rule; for a simple polygon of either
/// orientation, the same as the winding number; the half-open rule counts an edge when
/// `min(a.y, b.y) <= p.y < max(a.y, b.y)`). "On an edge" means the rounded cross product
/// `(p − a) × (b − a)` is 0 with the point in the edge's closed bounding box, or the rounded
/// distance to the edge is 0: every point exactly on an edge or a vertex when the arithmetic is
/// exact (small dyadic coordinates, as in `engine/tests/polygon.rs`), and no point more than a
/// few ulps off one. The results are those of [`polygon_contains`] bit for bit.
#[derive(Debug, Clone)]
pub struct PreparedPolygon {
    /// Per edge: start x, start y, direction x, direction y, end y.
    ax: Vec<f64>,
    ay: Vec<f64>,
    dx: Vec<f64>,
    dy: Vec<f64>,
    by: Vec<f64>,
    /// Per edge: the slackened bounding box `[x_min, x_max, y_min, y_max]`.
    boxes: Vec<[f64; 4]>,
    /// The polygon's bounding box, slackened by the largest edge slack.
    bbox: [f64; 4],
    vertices: Vec<[f64; 2]>,
}

impl PreparedPolygon {
    pub fn new(vertices: &[[f64; 2]]) -> PreparedPolygon {
        let n = vertices.len();
        let mut pp = PreparedPolygon {
            ax: Vec::with_capacity(n),
            ay: Vec::with_capacity(n),
            dx: Vec::with_capacity(n),
            dy: Vec::with_capacity(n),
            by: Vec::with_capacity(n),
            boxes: Vec::with_capacity(n),
            bbox: [
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ],
            vertices: vertices.to_vec(),
        };
        for i in 0..n {
            let (a, b) = (vertices[i], vertices[(i + 1) % n]);
            pp.ax.push(a[0]);
            pp.ay.push(a[1]);
            pp.dx.push(b[0] - a[0]);
            pp.dy.push(b[1] - a[1]);
            pp.by.push(b[1]);
            let e = slack(a, b);
            let bx = [
                a[0].min(b[0]) - e,
                a[0].max(b[0]) + e,
                a[1].min(b[1]) - e,
                a[1].max(b[1]) + e,
            ];
            pp.boxes.push(bx);
            pp.bbox = [
                pp.bbox[0].min(bx[0]),
                pp.bbox[1].max(bx[1]),
                pp.bbox[2].min(bx[2]),
                pp.bbox[3].max(bx[3]),
            ];
        }
        pp
    }

    /// The vertices it was built from.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices
    }

    /// Strictly by the crossing number (no boundary test): whether `p` is inside by the
    /// even-odd rule. Points on the boundary may fall either way.
    #[inline]
    pub fn crossing_parity(&self, p: [f64; 2]) -> bool {
        let mut odd = false;
        for i in 0..self.ax.len() {
            odd ^= crosses(
                self.ax[i], self.ay[i], self.dx[i], self.dy[i], self.by[i], p,
            );
        }
        odd
    }

    /// Point in or on the polygon (the convention on the type).
    #[inline]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        let bb = &self.bbox;
        if !(p[0] >= bb[0] && p[0] <= bb[1] && p[1] >= bb[2] && p[1] <= bb[3]) {
            return false;
        }
        self.crossing_parity(p) || self.on_boundary(p)
    }

    /// Whether `p` is on an edge or a vertex (rounded distance exactly 0).
    pub fn on_boundary(&self, p: [f64; 2]) -> bool {
        let n = self.vertices.len();
        self.boxes.iter().enumerate().any(|(i, bx)| {
            p[0] >= bx[0]
                && p[0] <= bx[1]
                && p[1] >= bx[2]
                && p[1] <= bx[3]
                && on_edge(self.vertices[i], self.vertices[(i + 1) % n], p)
        })
    }

    /// Distance from `p` to the boundary (every edge; only where a margin is asked for).
    pub fn boundary_distance(&self, p: [f64; 2]) -> f64 {
        let n = self.vertices.len();
        (0..n)
            .map(|i| segment_point_distance(self.vertices[i], self.vertices[(i + 1) % n], p))
            .fold(f64::INFINITY, f64::min)
    }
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
