//! A **lower bound** on the length of any admissible path between two discs around the hard
//! zones, for reachability before flight (P0004): a waypoint whose window the detour around a
//! zone makes infeasible is reported before the vehicle flies, not after.
//!
//! Every strategy except the map-blind SCH/SIM baselines keeps out of each active zone's margin
//! (the open set of points nearer the shape than `margin`), so any path it flies avoids the
//! margins of the zones that are active during the whole flight (`active` windows are left out:
//! a zone that opens later may be crossed while it is closed). The bound is the shortest path
//! around **obstacles inscribed in those margins**, so it is never longer than a real path:
//! - a circle of radius r and margin m: the regular 24-gon with its vertices on the circle of
//!   radius r + m (inside the disc, which is the circle with its margin);
//! - a convex polygon: the convex hull of its vertices each moved out by m along the outward
//!   bisector (each moved point is at distance m from the polygon, so it lies in the closed
//!   inflated set, which is convex, and so does the hull);
//! - any other polygon: the polygon itself.
//!
//! The shortest path around polygonal obstacles runs over their vertices (the visibility graph);
//! Dijkstra over the start, the goal and every obstacle vertex, with a segment between two nodes
//! **blocked** only when a point of it lies strictly inside an obstacle (the midpoints between
//! its successive contacts with the obstacle's boundary are tested), so an uncertain segment is
//! treated as free and the bound stays a lower bound.
//!
//! The discs: a leg from a point within `r_from` of `from` to a point within `r_to` of `to`. Zones
//! whose margin reaches into either disc are left out; then any admissible path between the
//! discs, extended by the two radii to the centres, avoids the remaining obstacles, so the leg is
//! at least `shortest(from, to) − r_from − r_to`. With more than [`MAX_NODES`] vertices the bound
//! falls back to the straight line (still a lower bound; stated in the verdict's message only
//! when it binds).

use sortie_engine::plan::{Shape, Vec2, Zone};

/// Sides of the polygon inscribed in a circle's margin.
const CIRCLE_SIDES: usize = 24;
/// Above this many obstacle vertices the visibility graph is not built (the straight line is
/// the bound): Dijkstra over n nodes costs n² segment tests of O(vertices) each.
pub const MAX_NODES: usize = 400;

fn sub(a: Vec2, b: Vec2) -> Vec2 {
    [a[0] - b[0], a[1] - b[1]]
}
fn cross(a: Vec2, b: Vec2) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}
fn dist(a: Vec2, b: Vec2) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Convex hull, counter-clockwise (Andrew's monotone chain).
fn hull(mut p: Vec<Vec2>) -> Vec<Vec2> {
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let mut h: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while h.len() >= start + 2
                && cross(sub(h[h.len() - 1], h[h.len() - 2]), sub(q, h[h.len() - 2])) <= 0.0
            {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

fn convex(v: &[Vec2]) -> Option<bool> {
    let n = v.len();
    let mut sign = 0.0f64;
    for i in 0..n {
        let c = cross(
            sub(v[(i + 1) % n], v[i]),
            sub(v[(i + 2) % n], v[(i + 1) % n]),
        );
        if c != 0.0 {
            if sign != 0.0 && c.signum() != sign {
                return None;
            }
            sign = c.signum();
        }
    }
    (sign != 0.0).then_some(sign > 0.0)
}

/// The obstacle inscribed in a zone's margin (see the module docs).
pub fn obstacle(z: &Zone) -> Vec<Vec2> {
    let m = z.margin_m.max(0.0);
    match &z.shape {
        Shape::Circle { center_m, radius_m } => (0..CIRCLE_SIDES)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / CIRCLE_SIDES as f64;
                let r = radius_m + m;
                [center_m[0] + r * a.cos(), center_m[1] + r * a.sin()]
            })
            .collect(),
        Shape::Polygon { vertices_m: v } => match convex(v) {
            Some(ccw) if m > 0.0 => {
                let n = v.len();
                let outward = |e: Vec2| {
                    let l = e[0].hypot(e[1]);
                    // The right normal of a counter-clockwise edge points out.
                    let s = if ccw { 1.0 } else { -1.0 };
                    [s * e[1] / l, -s * e[0] / l]
                };
                let moved = (0..n)
                    .map(|i| {
                        let (a, b, c) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
                        let (n1, n2) = (outward(sub(b, a)), outward(sub(c, b)));
                        let s = [n1[0] + n2[0], n1[1] + n2[1]];
                        let l = s[0].hypot(s[1]);
                        if l < 1e-12 {
                            b
                        } else {
                            [b[0] + m * s[0] / l, b[1] + m * s[1] / l]
                        }
                    })
                    .collect();
                hull(moved)
            }
            _ => v.clone(),
        },
    }
}

/// Strictly inside the polygon, by more than `tol` from its boundary.
fn strictly_inside(poly: &[Vec2], p: Vec2, tol: f64) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
        let e = sub(b, a);
        let l2 = e[0] * e[0] + e[1] * e[1];
        let t = if l2 > 0.0 {
            (((p[0] - a[0]) * e[0] + (p[1] - a[1]) * e[1]) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        if dist(p, [a[0] + t * e[0], a[1] + t * e[1]]) <= tol {
            return false;
        }
    }
    inside
}

/// Whether some point of the segment `a`–`b` lies strictly inside the polygon.
fn blocked(poly: &[Vec2], a: Vec2, b: Vec2) -> bool {
    let d = sub(b, a);
    let len = d[0].hypot(d[1]);
    if len == 0.0 {
        return false;
    }
    let tol = 1e-6 * (1.0 + len);
    let mut ts = vec![0.0, 1.0];
    let n = poly.len();
    for i in 0..n {
        let (c, e) = (poly[i], sub(poly[(i + 1) % n], poly[i]));
        let den = cross(d, e);
        if den.abs() > 1e-12 * len * e[0].hypot(e[1]) {
            let t = cross(sub(c, a), e) / den;
            if (0.0..=1.0).contains(&t) {
                ts.push(t);
            }
        }
        // Vertices on (or next to) the segment also split it.
        let t = ((c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1]) / (len * len);
        if (0.0..=1.0).contains(&t) {
            ts.push(t);
        }
    }
    ts.sort_by(f64::total_cmp);
    ts.windows(2).any(|w| {
        let t = 0.5 * (w[0] + w[1]);
        (w[1] - w[0]) * len > tol && strictly_inside(poly, [a[0] + t * d[0], a[1] + t * d[1]], tol)
    })
}

/// Shortest path from `s` to `g` around the obstacles (Dijkstra over the visibility graph).
fn shortest(obs: &[Vec<Vec2>], s: Vec2, g: Vec2) -> f64 {
    let mut nodes = vec![s, g];
    for (k, o) in obs.iter().enumerate() {
        for &v in o {
            // A vertex strictly inside another obstacle is never on a shortest path.
            if !obs
                .iter()
                .enumerate()
                .any(|(j, p)| j != k && strictly_inside(p, v, 1e-6))
            {
                nodes.push(v);
            }
        }
    }
    let clear = |a: Vec2, b: Vec2| obs.iter().all(|o| !blocked(o, a, b));
    let n = nodes.len();
    let mut best = vec![f64::INFINITY; n];
    let mut done = vec![false; n];
    best[0] = 0.0;
    loop {
        let Some(u) = (0..n)
            .filter(|&i| !done[i] && best[i].is_finite())
            .min_by(|&i, &j| best[i].total_cmp(&best[j]))
        else {
            return f64::INFINITY;
        };
        if u == 1 {
            return best[1];
        }
        done[u] = true;
        for v in 0..n {
            let w = best[u] + dist(nodes[u], nodes[v]);
            // Lazy edges: test visibility only when it could improve the node.
            if !done[v] && w < best[v] && clear(nodes[u], nodes[v]) {
                best[v] = w;
            }
        }
    }
}

/// The least length of an admissible leg (see the module docs), and the zones that make it
/// longer than the straight line between the discs (empty when the straight line binds).
/// `at_s` is unused for the always-active test; zones with an `active` window never count.
pub fn leg_lower_bound(
    zones: &[Zone],
    from: Vec2,
    r_from: f64,
    to: Vec2,
    r_to: f64,
) -> (f64, Vec<usize>) {
    let straight = (dist(from, to) - r_from - r_to).max(0.0);
    let touches = |z: &Zone, c: Vec2, r: f64| {
        sortie_engine::world::zones::signed_distance(&z.shape, c) < z.margin_m + r
    };
    let kept: Vec<usize> = (0..zones.len())
        .filter(|&k| {
            let z = &zones[k];
            z.active.is_none() && !touches(z, from, r_from) && !touches(z, to, r_to)
        })
        .collect();
    let obs: Vec<Vec<Vec2>> = kept.iter().map(|&k| obstacle(&zones[k])).collect();
    let vertices: usize = obs.iter().map(Vec::len).sum();
    if obs.is_empty() || vertices > MAX_NODES {
        return (straight, vec![]);
    }
    let around = shortest(&obs, from, to);
    if !around.is_finite() {
        // Walled off: E0601 at compile time reports it; here the straight line stands.
        return (straight, vec![]);
    }
    let l = (around - r_from - r_to).max(0.0);
    if l <= straight + 1e-9 {
        return (straight, vec![]);
    }
    let involved = kept
        .iter()
        .zip(&obs)
        .filter(|(_, o)| blocked(o, from, to))
        .map(|(&k, _)| k)
        .collect();
    (l, involved)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sortie_engine::plan::Shape;

    fn circle(c: Vec2, r: f64, m: f64) -> Zone {
        Zone {
            name: "c".into(),
            shape: Shape::Circle {
                center_m: c,
                radius_m: r,
            },
            active: None,
            margin_m: m,
        }
    }

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64, m: f64) -> Zone {
        Zone {
            name: "r".into(),
            shape: Shape::Polygon {
                vertices_m: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
            },
            active: None,
            margin_m: m,
        }
    }

    /// The analytic shortest path between two points symmetric about a disc of radius R
    /// centred between them (distance 2a apart): two tangents and an arc.
    fn around_disc(a: f64, rr: f64) -> f64 {
        let tangent = (a * a - rr * rr).sqrt();
        let arc = rr * (std::f64::consts::PI - 2.0 * (rr / a).acos());
        2.0 * tangent + arc
    }

    #[test]
    fn a_disc_bound_lies_below_the_analytic_path_and_within_half_a_percent() {
        for (r, m) in [(500.0, 250.0), (2_000.0, 100.0), (50.0, 0.0)] {
            let a = 5_000.0;
            let z = circle([0.0, 0.0], r, m);
            let (l, involved) = leg_lower_bound(&[z], [-a, 0.0], 0.0, [a, 0.0], 0.0);
            let exact = around_disc(a, r + m);
            assert!(l <= exact, "r {r}: bound {l} above the exact {exact}");
            assert!(l >= 0.995 * exact, "r {r}: bound {l} too loose ({exact})");
            assert_eq!(involved, vec![0]);
        }
    }

    #[test]
    fn a_square_bound_lies_below_the_path_around_the_rounded_square() {
        // Square [−1, 1] km², margin 200 m, from (−5, 0) km to (5, 0) km. The exact shortest
        // path around the rounded square: tangent to the corner arc at (−1, −1) km, along the
        // bottom at y = −1.2 km, tangent from the (1, −1) km corner arc — bounded above by the
        // polyline through the squared-off corners (−1.2, −1.2) and (1.2, −1.2) km.
        let z = rect(-1_000.0, -1_000.0, 1_000.0, 1_000.0, 200.0);
        let (l, _) = leg_lower_bound(&[z], [-5_000.0, 0.0], 0.0, [5_000.0, 0.0], 0.0);
        let upper = 2.0 * (3_800.0f64).hypot(1_200.0) + 2_400.0;
        let straight = 10_000.0;
        assert!(
            l > straight + 100.0 && l <= upper,
            "{l} vs ({straight}, {upper}]"
        );
    }

    #[test]
    fn discs_and_zones_touching_them_are_handled_conservatively() {
        let z = circle([0.0, 0.0], 1_000.0, 250.0);
        // Goal disc reaching into the margin: the zone is left out, the straight line stands.
        let (l, inv) = leg_lower_bound(
            std::slice::from_ref(&z),
            [-5_000.0, 0.0],
            0.0,
            [0.0, 1_300.0],
            100.0,
        );
        assert!((l - ((5_000.0f64).hypot(1_300.0) - 100.0)).abs() < 1e-9);
        assert!(inv.is_empty());
        // A zone with an activity window never counts.
        let mut w = z;
        w.active = Some(sortie_engine::plan::Window {
            start_s: 0.0,
            end_s: 1e9,
        });
        let (l, _) = leg_lower_bound(&[w], [-5_000.0, 0.0], 0.0, [5_000.0, 0.0], 0.0);
        assert_eq!(l, 10_000.0);
    }

    #[test]
    fn blocked_sees_a_chord_through_vertices() {
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        // The diagonal enters and leaves at vertices only.
        assert!(blocked(&sq, [-1.0, -1.0], [2.0, 2.0]));
        // Along an edge is free, so is touching a corner.
        assert!(!blocked(&sq, [-1.0, 0.0], [2.0, 0.0]));
        assert!(!blocked(&sq, [-1.0, 1.0], [1.0, -1.0]));
    }
}
