//! Routing around hard zones: the shortest path over a visibility graph of the inflated zones.
//!
//! Nodes are the start, the goal and, for every zone considered, points just outside its margin:
//! each convex vertex of a polygon moved out along its bisector to `INFLATE` × margin + `INFLATE_M` from both
//! edge lines (then its chords to the neighbouring nodes run at that distance from the edges),
//! and the vertices of a 16-gon circumscribing a circle's margin. Reflex vertices are never on a
//! shortest path and are skipped. A node within a margin of another zone, or outside the area,
//! is dropped (a gap narrower than the two margins is closed). Two nodes are joined when the
//! segment between them keeps every considered zone's margin (exact segment/shape distance) —
//! the area is convex, so a segment between two nodes inside it stays inside. The shortest path
//! is found by A* with the Euclidean heuristic, edges tested lazily as nodes are expanded.
//!
//! Which zones: those active at some time between now and the time the straight leg would take
//! twice over at the cruise speed (a zone that opens during the leg is routed around, one that
//! has closed is not). The TPS re-plans at each new waypoint, whenever the next route segment
//! becomes blocked, and when the set of zones considered changes.

use crate::plan::{self, Shape, Zone};
use crate::world::zones;

/// Nodes sit at this multiple of the margin (plus [`INFLATE_M`]) from the zone: beyond the
/// guard's buffer for vehicles up to 50 m/s with τ_ψ = 0.5 s.
const INFLATE: f64 = 1.1;
const INFLATE_M: f64 = 30.0;
/// Sides of the polygon circumscribing a circle's margin.
const CIRCLE_SIDES: usize = 16;

/// Signed area (positive counter-clockwise).
fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum::<f64>()
        * 0.5
}

/// The nodes around one zone.
pub fn zone_nodes(z: &Zone, out: &mut Vec<[f64; 2]>) {
    let d = INFLATE * z.margin_m + INFLATE_M;
    match &z.shape {
        Shape::Circle { center_m, radius_m } => {
            let r = (radius_m + d) / (std::f64::consts::PI / CIRCLE_SIDES as f64).cos();
            for k in 0..CIRCLE_SIDES {
                let a = 2.0 * std::f64::consts::PI * k as f64 / CIRCLE_SIDES as f64;
                out.push([center_m[0] + r * a.cos(), center_m[1] + r * a.sin()]);
            }
        }
        Shape::Polygon { vertices_m: v } => {
            let n = v.len();
            let ccw = signed_area(v) > 0.0;
            for i in 0..n {
                let (a, b, c) = (v[(i + n - 1) % n], v[i], v[(i + 1) % n]);
                let e1 = [b[0] - a[0], b[1] - a[1]];
                let e2 = [c[0] - b[0], c[1] - b[1]];
                let cross = e1[0] * e2[1] - e1[1] * e2[0];
                // Convex when the turn has the polygon's orientation.
                if (cross > 0.0) != ccw || cross == 0.0 {
                    continue;
                }
                let norm = |e: [f64; 2]| {
                    let l = e[0].hypot(e[1]).max(1e-12);
                    // Outward normal: right of the edge for a ccw polygon.
                    if ccw {
                        [e[1] / l, -e[0] / l]
                    } else {
                        [-e[1] / l, e[0] / l]
                    }
                };
                let (n1, n2) = (norm(e1), norm(e2));
                let m = [n1[0] + n2[0], n1[1] + n2[1]];
                let ml = m[0].hypot(m[1]).max(1e-12);
                let u = [m[0] / ml, m[1] / ml];
                let cos_half = (u[0] * n1[0] + u[1] * n1[1]).max(1e-3);
                let k = d / cos_half;
                out.push([b[0] + k * u[0], b[1] + k * u[1]]);
            }
        }
    }
}

/// A planned route: the points to fly through, the goal last.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub points: Vec<[f64; 2]>,
}

fn clear(zs: &[&Zone], a: [f64; 2], b: [f64; 2]) -> bool {
    zs.iter()
        .all(|z| zones::segment_distance(&z.shape, a, b) >= z.margin_m)
}

/// Indices of the zones to route around for a leg from `from` to `to` starting at `t` at
/// `speed`.
pub fn considered(zs: &[Zone], from: [f64; 2], to: [f64; 2], t: f64, speed: f64) -> Vec<usize> {
    let leg = 2.0 * (to[0] - from[0]).hypot(to[1] - from[1]) / speed.max(1.0);
    (0..zs.len())
        .filter(|&i| match zs[i].active {
            None => true,
            Some(w) => w.end_s >= t && w.start_s <= t + leg,
        })
        .collect()
}

/// Whether the straight segment keeps every considered zone's margin.
pub fn segment_clear(zs: &[&Zone], a: [f64; 2], b: [f64; 2]) -> bool {
    clear(zs, a, b)
}

/// The shortest route from `from` to `to` around the zones `zs` inside `area`; `None` when the
/// goal cannot be reached on the graph (or the start or goal is within a margin).
pub fn plan_route(zs: &[&Zone], area: &plan::Area, from: [f64; 2], to: [f64; 2]) -> Option<Route> {
    if clear(zs, from, to) {
        return Some(Route { points: vec![to] });
    }
    let mut nodes = vec![from, to];
    let mut raw = vec![];
    for z in zs {
        zone_nodes(z, &mut raw);
    }
    for q in raw {
        if area.contains(q)
            && zs
                .iter()
                .all(|z| zones::distance(&z.shape, q) >= z.margin_m)
        {
            nodes.push(q);
        }
    }
    let n = nodes.len();
    let h = |i: usize| (nodes[i][0] - to[0]).hypot(nodes[i][1] - to[1]);
    let mut g = vec![f64::INFINITY; n];
    let mut prev = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    g[0] = 0.0;
    loop {
        // The open node of least g + h (n is small: a linear scan, deterministic ties by index).
        let mut cur = None;
        for i in 0..n {
            if !closed[i]
                && g[i].is_finite()
                && cur.is_none_or(|c: usize| g[i] + h(i) < g[c] + h(c))
            {
                cur = Some(i);
            }
        }
        let c = cur?;
        if c == 1 {
            break;
        }
        closed[c] = true;
        for j in 0..n {
            if closed[j] || j == c {
                continue;
            }
            let d = (nodes[j][0] - nodes[c][0]).hypot(nodes[j][1] - nodes[c][1]);
            if g[c] + d < g[j] && clear(zs, nodes[c], nodes[j]) {
                g[j] = g[c] + d;
                prev[j] = c;
            }
        }
    }
    let mut points = vec![];
    let mut k = 1;
    while k != 0 {
        points.push(nodes[k]);
        k = prev[k];
    }
    points.reverse();
    Some(Route { points })
}

/// A waypoint strategy's route to its current waypoint, re-planned as the module docs say.
#[derive(Debug, Clone)]
pub struct Router {
    /// Shared so that cloning a strategy does not copy the map.
    zones: std::sync::Arc<[Zone]>,
    area: plan::Area,
    /// (waypoint index, zones considered, route) of the last plan.
    planned: Option<(usize, Vec<usize>, Route)>,
    /// Plans made so far (for the explanation and tests).
    pub plans: u32,
}

impl Router {
    pub fn new(zones: &[Zone], area: plan::Area) -> Router {
        Router {
            zones: zones.into(),
            area,
            planned: None,
            plans: 0,
        }
    }

    /// The point to steer for: the next route point towards waypoint `index` at `goal`.
    pub fn aim(
        &mut self,
        t: f64,
        p: [f64; 2],
        index: usize,
        goal: [f64; 2],
        speed: f64,
    ) -> [f64; 2] {
        if self.zones.is_empty() {
            return goal;
        }
        let ids = considered(&self.zones, p, goal, t, speed);
        let zs: Vec<&Zone> = ids.iter().map(|&i| &self.zones[i]).collect();
        let replan = match &mut self.planned {
            Some((i, set, route)) if *i == index && *set == ids => {
                // Shortcut: drop route points while the one after is in sight.
                while route.points.len() > 1 && segment_clear(&zs, p, route.points[1]) {
                    route.points.remove(0);
                }
                !segment_clear(&zs, p, route.points[0])
            }
            _ => true,
        };
        // Never plan from inside a margin: the guard takes the vehicle out first.
        let inside = zs.iter().any(|z| zones::distance(&z.shape, p) < z.margin_m);
        if replan && inside {
            return goal;
        }
        if replan {
            self.plans += 1;
            let route =
                plan_route(&zs, &self.area, p, goal).unwrap_or(Route { points: vec![goal] });
            self.planned = Some((index, ids, route));
        }
        self.planned.as_ref().map_or(goal, |(_, _, r)| r.points[0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, x1: f64, y1: f64, margin: f64) -> Zone {
        Zone {
            name: "z".into(),
            shape: Shape::Polygon {
                vertices_m: vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]],
            },
            active: None,
            margin_m: margin,
        }
    }

    const AREA: plan::Area = plan::Area {
        x_min_m: -5_000.0,
        x_max_m: 15_000.0,
        y_min_m: -5_000.0,
        y_max_m: 5_000.0,
    };

    fn length(from: [f64; 2], r: &Route) -> f64 {
        let mut p = from;
        let mut l = 0.0;
        for q in &r.points {
            l += (q[0] - p[0]).hypot(q[1] - p[1]);
            p = *q;
        }
        l
    }

    /// Point–segment distance, written here as the oracle's own geometry.
    fn seg(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
    }

    #[test]
    fn the_route_around_a_square_is_the_analytic_shortest_path() {
        // Square [4, 6] × [−1, 1.5] km, margin 100 m: nodes sit at d = 1.1·100 + 30 m off both
        // edge lines, so the shortest route passes the two southern corners (nearer the leg):
        // (0,0) → (4000 − d, −1000 − d) → (6000 + d, −1000 − d) → (10000, 0).
        let z = square(4_000.0, -1_000.0, 6_000.0, 1_500.0, 100.0);
        let d: f64 = 140.0;
        let r = plan_route(&[&z], &AREA, [0.0, 0.0], [10_000.0, 0.0]).expect("a route");
        let a: [f64; 2] = [4_000.0 - d, -1_000.0 - d];
        let b: [f64; 2] = [6_000.0 + d, -1_000.0 - d];
        let want = a[0].hypot(a[1]) + (b[0] - a[0]) + (10_000.0_f64 - b[0]).hypot(b[1]);
        assert!((length([0.0, 0.0], &r) - want).abs() < 1e-6, "{r:?}");
        assert_eq!(r.points.len(), 3);
        // Every leg keeps the margin: dense samples against the square's edges.
        let v = [
            [4_000.0, -1_000.0],
            [6_000.0, -1_000.0],
            [6_000.0, 1_500.0],
            [4_000.0, 1_500.0],
        ];
        let mut p = [0.0, 0.0];
        for q in &r.points {
            for k in 0..=1000 {
                let s = k as f64 / 1000.0;
                let x = [p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])];
                let dist = (0..4)
                    .map(|i| seg(x, v[i], v[(i + 1) % 4]))
                    .fold(f64::INFINITY, f64::min);
                assert!(dist >= 100.0 - 1e-9, "{x:?} is {dist} m from the square");
            }
            p = *q;
        }
    }

    #[test]
    fn a_gap_narrower_than_two_margins_is_closed_and_a_wider_one_used() {
        // Two squares above and below the leg with a gap of 150 m (closed under 2 × 100 m) or
        // 400 m (open).
        for (gap, through) in [(150.0, false), (400.0, true)] {
            let a = square(4_000.0, 0.5 * gap, 6_000.0, 3_000.0, 100.0);
            let b = square(4_000.0, -3_000.0, 6_000.0, -0.5 * gap, 100.0);
            let r = plan_route(&[&a, &b], &AREA, [0.0, 0.0], [10_000.0, 0.0]).expect("a route");
            let max_y = r.points.iter().map(|q| q[1].abs()).fold(0.0, f64::max);
            assert_eq!(max_y < 0.5 * gap + 1.0, through, "gap {gap}: {r:?}");
        }
    }

    #[test]
    fn a_walled_goal_has_no_route() {
        // A wall across the whole area (with its margin).
        let z = square(4_000.0, -6_000.0, 5_000.0, 6_000.0, 100.0);
        assert!(plan_route(&[&z], &AREA, [0.0, 0.0], [10_000.0, 0.0]).is_none());
    }
}
