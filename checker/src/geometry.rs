//! Exact continuous-time geometry on the linear segments between samples: closest approach of
//! two moving points, entry into a disc, and segment/polygon tests for hard zones (the engine's
//! allocation-free crossing-number kernel and parry2d-f64's `segments_intersection2d`).

use parry2d_f64::math::Vector2;
use parry2d_f64::utils::{SegmentsIntersection, segments_intersection2d};
use sortie_engine::plan::{Shape, Vec2};
use sortie_engine::world::zones::polygon_contains;

/// Euclidean norm, `sqrt(x² + y²)` (faster than `hypot`; no overflow concern at mission scales).
#[inline]
pub fn norm(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// Closest approach of relative motion `r(s) = r0 + s (r1 − r0)`, `s ∈ [0, 1]`: the parameter
/// and the distance there.
pub fn closest_approach(r0: Vec2, r1: Vec2) -> (f64, f64) {
    let d = [r1[0] - r0[0], r1[1] - r0[1]];
    let dd = d[0] * d[0] + d[1] * d[1];
    let s = if dd > 0.0 {
        (-(r0[0] * d[0] + r0[1] * d[1]) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let p = [r0[0] + s * d[0], r0[1] + s * d[1]];
    (s, norm(p[0], p[1]))
}

/// The first `s ∈ [0, 1]` at which `|r(s)| <= radius`, if any (exact root of the quadratic).
pub fn first_within(r0: Vec2, r1: Vec2, radius: f64) -> Option<f64> {
    if r0[0].hypot(r0[1]) <= radius {
        return Some(0.0);
    }
    let d = [r1[0] - r0[0], r1[1] - r0[1]];
    let a = d[0] * d[0] + d[1] * d[1];
    let b = 2.0 * (r0[0] * d[0] + r0[1] * d[1]);
    let c = r0[0] * r0[0] + r0[1] * r0[1] - radius * radius;
    if a == 0.0 {
        return None;
    }
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return None;
    }
    // Numerically stable smaller root.
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (x1, x2) = (q / a, if q != 0.0 { c / q } else { f64::INFINITY });
    let s = x1.min(x2);
    (0.0..=1.0).contains(&s).then_some(s)
}

fn v(p: Vec2) -> Vector2 {
    Vector2::new(p[0], p[1])
}

/// Distance from point `p` to segment `a–b`.
pub fn point_segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let (s, d) = closest_approach([a[0] - p[0], a[1] - p[1]], [b[0] - p[0], b[1] - p[1]]);
    let _ = s;
    d
}

fn segment_segment_distance(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    if segments_intersection2d(v(a), v(b), v(c), v(d), 1e-12).is_some() {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// Whether a point lies inside (or on) a shape.
pub fn inside(shape: &Shape, p: Vec2) -> bool {
    match shape {
        Shape::Circle { center_m, radius_m } => {
            (p[0] - center_m[0]).hypot(p[1] - center_m[1]) <= *radius_m
        }
        // The crossing number over the edges (the arithmetic of parry's `point_in_poly2d`), the
        // on-edge test only for a point found outside and only on edges whose box holds it; no
        // allocation (`sortie_engine::world::zones` states the convention).
        Shape::Polygon { vertices_m } => polygon_contains(vertices_m, p),
    }
}

fn boundary_distance(vertices: &[Vec2], p: Vec2) -> f64 {
    let n = vertices.len();
    (0..n)
        .map(|i| point_segment_distance(p, vertices[i], vertices[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

/// How a segment `a → b` meets a hard zone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneContact {
    /// First parameter `s ∈ [0, 1]` at which the segment is inside the zone, if it enters.
    pub entry: Option<f64>,
    /// Signed clearance: smallest distance to the zone when outside throughout (positive), or
    /// minus the deepest penetration found inside (negative).
    pub clearance_m: f64,
    /// Parameter of the clearance (or deepest point).
    pub at: f64,
}

/// Exact entry test of segment `a → b` against a shape; the penetration depth (only a margin
/// magnitude) is the largest boundary distance over the entry point, the endpoints inside and
/// 64 evenly spaced points.
pub fn segment_vs_zone(shape: &Shape, a: Vec2, b: Vec2) -> ZoneContact {
    let lerp = |s: f64| [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
    match shape {
        Shape::Circle { center_m, radius_m } => {
            let r0 = [a[0] - center_m[0], a[1] - center_m[1]];
            let r1 = [b[0] - center_m[0], b[1] - center_m[1]];
            let (s, d) = closest_approach(r0, r1);
            ZoneContact {
                entry: first_within(r0, r1, *radius_m),
                clearance_m: d - radius_m,
                at: s,
            }
        }
        Shape::Polygon { vertices_m } => {
            let n = vertices_m.len();
            let mut entry = if inside(shape, a) { Some(0.0) } else { None };
            if entry.is_none() {
                for i in 0..n {
                    let (c, d) = (vertices_m[i], vertices_m[(i + 1) % n]);
                    let hit = segments_intersection2d(v(a), v(b), v(c), v(d), 1e-12);
                    let s = match hit {
                        Some(SegmentsIntersection::Point { loc1, .. }) => Some(loc_param(loc1)),
                        Some(SegmentsIntersection::Segment {
                            first_loc1,
                            second_loc1,
                            ..
                        }) => Some(loc_param(first_loc1).min(loc_param(second_loc1))),
                        None => None,
                    };
                    if let Some(s) = s {
                        entry = Some(entry.map_or(s, |e: f64| e.min(s)));
                    }
                }
            }
            match entry {
                None => {
                    let mut best = (f64::INFINITY, 0.0);
                    for i in 0..n {
                        let d =
                            segment_segment_distance(a, b, vertices_m[i], vertices_m[(i + 1) % n]);
                        if d < best.0 {
                            best = (
                                d,
                                closest_param_to_segment(
                                    a,
                                    b,
                                    vertices_m[i],
                                    vertices_m[(i + 1) % n],
                                ),
                            );
                        }
                    }
                    ZoneContact {
                        entry: None,
                        clearance_m: best.0,
                        at: best.1,
                    }
                }
                Some(e) => {
                    let mut deepest = (0.0, e);
                    let candidates = std::iter::once(e)
                        .chain([0.0, 1.0])
                        .chain((0..=64).map(|k| f64::from(k) / 64.0));
                    for s in candidates {
                        let p = lerp(s);
                        if inside(shape, p) {
                            let depth = boundary_distance(vertices_m, p);
                            if depth > deepest.0 {
                                deepest = (depth, s);
                            }
                        }
                    }
                    ZoneContact {
                        entry: Some(e),
                        clearance_m: -deepest.0,
                        at: deepest.1,
                    }
                }
            }
        }
    }
}

fn loc_param(loc: parry2d_f64::shape::SegmentPointLocation) -> f64 {
    match loc {
        parry2d_f64::shape::SegmentPointLocation::OnVertex(0) => 0.0,
        parry2d_f64::shape::SegmentPointLocation::OnVertex(_) => 1.0,
        parry2d_f64::shape::SegmentPointLocation::OnEdge([_, s]) => s,
    }
}

fn closest_param_to_segment(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> f64 {
    // Parameter on a–b nearest to segment c–d: check endpoints of c–d projected, and a, b.
    let mut best = (f64::INFINITY, 0.0);
    for s in [0.0, 1.0] {
        let p = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
        let dist = point_segment_distance(p, c, d);
        if dist < best.0 {
            best = (dist, s);
        }
    }
    for q in [c, d] {
        let (s, dist) = closest_approach([a[0] - q[0], a[1] - q[1]], [b[0] - q[0], b[1] - q[1]]);
        if dist < best.0 {
            best = (dist, s);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_paths_meet_between_samples() {
        // a: (−100, 0) → (100, 0); b: (0, −100) → (0, 100): relative r = a − b.
        let (s, d) = closest_approach([-100.0, 100.0], [100.0, -100.0]);
        assert_eq!((s, d), (0.5, 0.0));
        let s = first_within([-100.0, 100.0], [100.0, -100.0], 50.0).unwrap();
        let expect = 0.5 - 50.0 / (2.0 * 200.0 * std::f64::consts::FRAC_1_SQRT_2);
        assert!((s - expect).abs() < 1e-12, "{s} {expect}");
    }

    #[test]
    fn polygon_entry_is_exact() {
        let sq = Shape::Polygon {
            vertices_m: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]],
        };
        let c = segment_vs_zone(&sq, [-10.0, 5.0], [10.0, 5.0]);
        assert_eq!(c.entry, Some(0.5));
        assert!(c.clearance_m < 0.0);
        let c = segment_vs_zone(&sq, [-10.0, 12.0], [20.0, 12.0]);
        assert_eq!(c.entry, None);
        assert!((c.clearance_m - 2.0).abs() < 1e-12);
    }
}
