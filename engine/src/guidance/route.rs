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
//!
//! Every exact test is behind a prefilter: each zone's bounding box grown by its margin, built
//! once per plan ([`Router::new`], [`Pursuit::new`]); a segment or point whose box misses it is
//! clear of that zone without an exact query (the decision is the same, only cheaper).
//!
//! **Tracking strategies** (point search, stand-off) pursue a target that may drive over the
//! zones: [`Pursuit`] keeps the source's law wherever the straight way to its aim keeps every
//! margin, and otherwise gives the route to the aim or to its nearest admissible stand-in (for
//! the stand-off orbit, the first admissible orbit point ahead in the orbit direction).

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

/// A zone with its bounding box grown by its margin ([x_min, y_min, x_max, y_max]): the cheap
/// prefilter before the exact tests. A segment or point whose own box is disjoint from it lies
/// more than the margin away on some axis, so the exact test would find it clear: skipping it
/// changes no decision.
#[derive(Debug, Clone, Copy)]
struct Keep<'a> {
    zone: &'a Zone,
    bb: [f64; 4],
}

/// The bounding box of the shape grown by the margin.
fn inflated_box(z: &Zone) -> [f64; 4] {
    let m = z.margin_m;
    match &z.shape {
        Shape::Circle {
            center_m: c,
            radius_m: r,
        } => [c[0] - r - m, c[1] - r - m, c[0] + r + m, c[1] + r + m],
        Shape::Polygon { vertices_m } => {
            let mut bb = [
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for v in vertices_m {
                bb = [
                    bb[0].min(v[0]),
                    bb[1].min(v[1]),
                    bb[2].max(v[0]),
                    bb[3].max(v[1]),
                ];
            }
            [bb[0] - m, bb[1] - m, bb[2] + m, bb[3] + m]
        }
    }
}

impl<'a> Keep<'a> {
    fn new(zone: &'a Zone) -> Keep<'a> {
        Keep {
            zone,
            bb: inflated_box(zone),
        }
    }
    /// Whether the box of [a, b] (grown by `extra`) misses the zone's grown box.
    fn far(&self, a: [f64; 2], b: [f64; 2], extra: f64) -> bool {
        a[0].max(b[0]) + extra < self.bb[0]
            || a[1].max(b[1]) + extra < self.bb[1]
            || a[0].min(b[0]) - extra > self.bb[2]
            || a[1].min(b[1]) - extra > self.bb[3]
    }
    /// Whether [a, b] keeps the margin (exact, after the prefilter).
    fn seg_clear(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        self.far(a, b, 0.0) || zones::segment_distance(&self.zone.shape, a, b) >= self.zone.margin_m
    }
    /// Whether p is at least the margin plus `extra` away (exact, after the prefilter).
    fn point_clear(&self, p: [f64; 2], extra: f64) -> bool {
        self.far(p, p, extra) || zones::distance(&self.zone.shape, p) >= self.zone.margin_m + extra
    }
}

fn keeps<'a>(zs: &[&'a Zone]) -> Vec<Keep<'a>> {
    zs.iter().map(|z| Keep::new(z)).collect()
}

fn clear(ks: &[Keep<'_>], a: [f64; 2], b: [f64; 2]) -> bool {
    ks.iter().all(|k| k.seg_clear(a, b))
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
    zs.iter()
        .all(|z| zones::segment_distance(&z.shape, a, b) >= z.margin_m)
}

/// The shortest route from `from` to `to` around the zones `zs` inside `area`; `None` when the
/// goal cannot be reached on the graph (or the start or goal is within a margin).
pub fn plan_route(zs: &[&Zone], area: &plan::Area, from: [f64; 2], to: [f64; 2]) -> Option<Route> {
    route_keeping(&keeps(zs), area, from, to)
}

fn route_keeping(
    ks: &[Keep<'_>],
    area: &plan::Area,
    from: [f64; 2],
    to: [f64; 2],
) -> Option<Route> {
    let zs = ks;
    if clear(zs, from, to) {
        return Some(Route { points: vec![to] });
    }
    let mut nodes = vec![from, to];
    let mut raw = vec![];
    for k in zs {
        zone_nodes(k.zone, &mut raw);
    }
    for q in raw {
        if area.contains(q) && zs.iter().all(|k| k.point_clear(q, 0.0)) {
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
    /// Each zone's box grown by its margin, built once per plan (the prefilter of [`Keep`]).
    boxes: std::sync::Arc<[[f64; 4]]>,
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
            boxes: zones.iter().map(inflated_box).collect(),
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
        // Shared handles (no copy), so that the zones are borrowed apart from `self`.
        let (zones, boxes) = (self.zones.clone(), self.boxes.clone());
        let ks: Vec<Keep<'_>> = ids
            .iter()
            .map(|&i| Keep {
                zone: &zones[i],
                bb: boxes[i],
            })
            .collect();
        let replan = match &mut self.planned {
            Some((i, set, route)) if *i == index && *set == ids => {
                // Shortcut: drop route points while the one after is in sight.
                while route.points.len() > 1 && clear(&ks, p, route.points[1]) {
                    route.points.remove(0);
                }
                !clear(&ks, p, route.points[0])
            }
            _ => true,
        };
        // Never plan from inside a margin: the guard takes the vehicle out first.
        let inside = ks.iter().any(|k| !k.point_clear(p, 0.0));
        if replan && inside {
            return goal;
        }
        if replan {
            self.plans += 1;
            let route =
                route_keeping(&ks, &self.area, p, goal).unwrap_or(Route { points: vec![goal] });
            self.planned = Some((index, ids, route));
        }
        self.planned.as_ref().map_or(goal, |(_, _, r)| r.points[0])
    }
}

/// Distance kept from a zone by a point a pursuit aims at: where the route's nodes sit.
fn node_distance(z: &Zone) -> f64 {
    INFLATE * z.margin_m + INFLATE_M
}

/// Whether q is inside the area and at least the node distance from every zone.
fn admissible(ks: &[Keep<'_>], area: &plan::Area, q: [f64; 2]) -> bool {
    area.contains(q)
        && ks
            .iter()
            .all(|k| k.point_clear(q, node_distance(k.zone) - k.zone.margin_m))
}

/// The nearest admissible point to q: q itself when admissible, else q pushed straight out of
/// each zone whose grown margin holds it (to the node distance), else the nearest route node.
fn project(ks: &[Keep<'_>], area: &plan::Area, q: [f64; 2]) -> Option<[f64; 2]> {
    if admissible(ks, area, q) {
        return Some(q);
    }
    let mut cands = vec![];
    for k in ks {
        let d = node_distance(k.zone);
        if k.point_clear(q, d - k.zone.margin_m) {
            continue;
        }
        match &k.zone.shape {
            Shape::Circle {
                center_m: c,
                radius_m: r,
            } => {
                let (dx, dy) = (q[0] - c[0], q[1] - c[1]);
                let l = dx.hypot(dy);
                let u = if l > 0.0 {
                    [dx / l, dy / l]
                } else {
                    [1.0, 0.0]
                };
                cands.push([c[0] + (r + d) * u[0], c[1] + (r + d) * u[1]]);
            }
            Shape::Polygon { vertices_m: v } => {
                // The nearest boundary point, then out along the outward direction.
                let n = v.len();
                let mut best: Option<(f64, [f64; 2])> = None;
                for i in 0..n {
                    let (a, b) = (v[i], v[(i + 1) % n]);
                    let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
                    let l2 = ex * ex + ey * ey;
                    let s = if l2 > 0.0 {
                        (((q[0] - a[0]) * ex + (q[1] - a[1]) * ey) / l2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let e = [a[0] + s * ex, a[1] + s * ey];
                    let dist = (q[0] - e[0]).hypot(q[1] - e[1]);
                    if best.is_none_or(|(bd, _)| dist < bd) {
                        best = Some((dist, e));
                    }
                }
                if let Some((dist, e)) = best {
                    let inside = zones::contains(&k.zone.shape, q);
                    let u = if dist > 1e-9 {
                        let s = if inside { -1.0 } else { 1.0 };
                        [s * (q[0] - e[0]) / dist, s * (q[1] - e[1]) / dist]
                    } else {
                        [0.0, 0.0]
                    };
                    if u != [0.0, 0.0] {
                        cands.push([e[0] + d * u[0], e[1] + d * u[1]]);
                    }
                }
            }
        }
    }
    for k in ks {
        zone_nodes(k.zone, &mut cands);
    }
    cands
        .into_iter()
        .filter(|c| admissible(ks, area, *c))
        .min_by(|a, b| {
            (a[0] - q[0])
                .hypot(a[1] - q[1])
                .total_cmp(&(b[0] - q[0]).hypot(b[1] - q[1]))
        })
}

/// Orbit points (5° apart) checked ahead of the vehicle by [`Pursuit::orbit`].
const AHEAD_STEPS: usize = 6;

/// A detour a tracking strategy flies instead of its own law: steer for `via`, the first point
/// of the route around the zones to `goal` (the admissible stand-in for what it aims at).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detour {
    pub via: [f64; 2],
    pub goal: [f64; 2],
    /// Length of the route from the vehicle to `goal`.
    pub length_m: f64,
}

/// The way to a moving aim for a tracking strategy (point search, stand-off), whose target is
/// free to drive over the zones. The source's law applies whenever the straight way to its aim
/// keeps every margin; otherwise the strategy flies a [`Detour`]: the visibility-graph route
/// (as [`plan_route`]) to the aim, or, where the aim itself is within a zone's margin, to the
/// nearest admissible point (the node distance from every zone, inside the area). Re-planned at
/// every update (the aim moves): a route over the few zones near the way costs tens of µs.
#[derive(Debug, Clone)]
pub struct Pursuit {
    zones: std::sync::Arc<[Zone]>,
    boxes: std::sync::Arc<[[f64; 4]]>,
    area: plan::Area,
    /// Detours flown so far (updates that were not the source's law).
    pub detours: u32,
}

impl Pursuit {
    /// `None` without zones: nothing to pursue around.
    pub fn new(zones: &[Zone], area: plan::Area) -> Option<Pursuit> {
        (!zones.is_empty()).then(|| Pursuit {
            zones: zones.into(),
            boxes: zones.iter().map(inflated_box).collect(),
            area,
            detours: 0,
        })
    }

    fn keeps<'a>(zones: &'a [Zone], boxes: &[[f64; 4]], t: f64, horizon_s: f64) -> Vec<Keep<'a>> {
        (0..zones.len())
            .filter(|&i| match zones[i].active {
                None => true,
                Some(w) => w.end_s >= t && w.start_s <= t + horizon_s,
            })
            .map(|i| Keep {
                zone: &zones[i],
                bb: boxes[i],
            })
            .collect()
    }

    fn route(&mut self, ks: &[Keep<'_>], p: [f64; 2], goal: [f64; 2]) -> Option<Detour> {
        let r = route_keeping(ks, &self.area, p, goal)?;
        let mut length_m = 0.0;
        let mut a = p;
        for q in &r.points {
            length_m += (q[0] - a[0]).hypot(q[1] - a[1]);
            a = *q;
        }
        self.detours += 1;
        Some(Detour {
            via: r.points[0],
            goal,
            length_m,
        })
    }

    /// Point pursuit at `t` from `p` of `aim`, zones considered over `horizon_s`: `None` when the
    /// straight way keeps every margin (the source's law applies), when the vehicle is within a
    /// margin (the guard takes it out first), or within `near_m` of the admissible stand-in of
    /// an inadmissible aim (as close as the zones allow: the source's law, under the guard).
    pub fn towards(
        &mut self,
        t: f64,
        p: [f64; 2],
        aim: [f64; 2],
        horizon_s: f64,
        near_m: f64,
    ) -> Option<Detour> {
        let (zones, boxes) = (self.zones.clone(), self.boxes.clone());
        let ks = Self::keeps(&zones, &boxes, t, horizon_s);
        if ks.is_empty() || ks.iter().any(|k| !k.point_clear(p, 0.0)) || clear(&ks, p, aim) {
            return None;
        }
        let goal = project(&ks, &self.area, aim)?;
        if goal != aim && (goal[0] - p[0]).hypot(goal[1] - p[1]) <= near_m {
            return None;
        }
        self.route(&ks, p, goal)
    }

    /// Orbit pursuit ([D] §3.2 stand-off): the orbit of radius `radius` about `centre`, flown in
    /// direction `beta` (±1). The aim is the orbit point nearest the vehicle. `None` when that
    /// point is admissible and in sight (the vector field applies) or the vehicle is within a
    /// margin (the guard takes it out). Otherwise the route to it, or — where the orbit there or
    /// over the next 30° ahead crosses a zone's margin — to the first admissible orbit point
    /// beyond, ahead in the orbit direction (5° steps: fly the admissible part, re-acquire beyond the zone); with no
    /// admissible orbit point, to the nearest admissible point to the centre.
    pub fn orbit(
        &mut self,
        t: f64,
        p: [f64; 2],
        centre: [f64; 2],
        radius: f64,
        beta: f64,
        horizon_s: f64,
    ) -> Option<Detour> {
        let (zones, boxes) = (self.zones.clone(), self.boxes.clone());
        let ks = Self::keeps(&zones, &boxes, t, horizon_s);
        if ks.is_empty() || ks.iter().any(|k| !k.point_clear(p, 0.0)) {
            return None;
        }
        let (dx, dy) = (p[0] - centre[0], p[1] - centre[1]);
        let phi0 = if dx == 0.0 && dy == 0.0 {
            0.0
        } else {
            libm::atan2(dy, dx)
        };
        let at = |phi: f64| {
            let (sn, cs) = libm::sincos(phi);
            [centre[0] + radius * cs, centre[1] + radius * sn]
        };
        let q = at(phi0);
        let step = 5f64.to_radians();
        let ahead = |k: usize| at(phi0 + beta * step * k as f64);
        // The orbit ahead over the next 30° (about the guard's look-ahead at the orbit speed):
        // blocked there, leave the orbit now for the shortest way round, before the guard has
        // to deflect the field's heading off the orbit.
        let blocked = (0..=AHEAD_STEPS).find(|&k| !admissible(&ks, &self.area, ahead(k)));
        let goal = match blocked {
            None => {
                if clear(&ks, p, q) {
                    return None;
                }
                q
            }
            Some(k0) => match (k0 + 1..72)
                .map(ahead)
                .find(|c| admissible(&ks, &self.area, *c))
            {
                Some(c) => c,
                None => project(&ks, &self.area, centre)?,
            },
        };
        self.route(&ks, p, goal)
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
    fn the_box_prefilter_never_changes_a_clearance_answer() {
        // Random squares, circles and segments (a small LCG): the prefiltered tests answer as
        // the exact ones, which run every zone through the shape distance.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut u = move || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut differ = 0;
        let mut blocked = 0;
        for _ in 0..2_000 {
            let c = [u() * 4_000.0, u() * 4_000.0];
            let h = 50.0 + u() * 500.0;
            let m = u() * 300.0;
            let z = if u() < 0.5 {
                square(c[0] - h, c[1] - h, c[0] + h, c[1] + h, m)
            } else {
                Zone {
                    name: "c".into(),
                    shape: Shape::Circle {
                        center_m: c,
                        radius_m: h,
                    },
                    active: None,
                    margin_m: m,
                }
            };
            let a = [u() * 4_000.0, u() * 4_000.0];
            let b = [u() * 4_000.0, u() * 4_000.0];
            let k = Keep::new(&z);
            let exact = zones::segment_distance(&z.shape, a, b) >= m;
            blocked += usize::from(!exact);
            differ += usize::from(k.seg_clear(a, b) != exact);
            let exact_p = zones::distance(&z.shape, a) >= m + 40.0;
            differ += usize::from(k.point_clear(a, 40.0) != exact_p);
        }
        assert_eq!(differ, 0);
        assert!(
            blocked > 200,
            "the cases must include blocked segments: {blocked}"
        );
    }

    #[test]
    fn a_walled_goal_has_no_route() {
        // A wall across the whole area (with its margin).
        let z = square(4_000.0, -6_000.0, 5_000.0, 6_000.0, 100.0);
        assert!(plan_route(&[&z], &AREA, [0.0, 0.0], [10_000.0, 0.0]).is_none());
    }
}
