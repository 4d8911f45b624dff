//! Hard zones against the tasks, before flight: a waypoint (virtual-target goal, rendezvous point)
//! that the zones make unreachable is an error (E0601, the point and the zone underlined), and an
//! SCH/SIM vehicle in a mission with zones or intruders gets a warning at its guidance line
//! (W0601: the baselines are map-blind by definition).
//!
//! The reachability test is **conservative** (it never reports a point that can be reached):
//! - a point is inside a zone when the whole disk of its proximity radius lies within the zone's
//!   stand-off margin, `signed_distance(p) + proximity < margin`;
//! - a wall is decided on a grid of at most 256 × 256 cells over the mission area: a cell is a
//!   wall only when every point of it is within an always-active zone's margin
//!   (`signed_distance(centre) + half-diagonal ≤ margin`, the signed distance being
//!   1-Lipschitz), and cells connect to their eight neighbours. Any admissible path from the
//!   start passes only through non-wall cells, each touching the next, so a point is reported
//!   only when no such chain of cells reaches its proximity disk.
//!
//! Zones with an `active` window are never walls here (they open at some time); the start cell
//! being a wall (the vehicle starts inside a margin and leaves by the shortest way) skips the
//! wall test for that vehicle.

use crate::cx::{Cx, sp};
use crate::{Code, Diagnostic, Span};
use sortie_dsl as ast;
use sortie_plan as plan;

/// Cells along the longer side of the area.
const GRID: usize = 256;

fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// Signed distance to the shape: negative inside (the engine's `zones::signed_distance`,
/// written again here because the compiler does not link the engine).
pub(crate) fn signed_distance(shape: &plan::Shape, p: [f64; 2]) -> f64 {
    match shape {
        plan::Shape::Circle { center_m, radius_m } => {
            (p[0] - center_m[0]).hypot(p[1] - center_m[1]) - radius_m
        }
        plan::Shape::Polygon { vertices_m: v } => {
            let n = v.len();
            let mut inside = false;
            let mut d = f64::INFINITY;
            for i in 0..n {
                let (a, b) = (v[i], v[(i + 1) % n]);
                if (a[1] > p[1]) != (b[1] > p[1]) {
                    let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
                    if p[0] < x {
                        inside = !inside;
                    }
                }
                d = d.min(seg_dist(p, a, b));
            }
            if inside { -d } else { d }
        }
    }
}

fn loc_span(l: &plan::SourceLoc) -> Span {
    Span::new(l.start as usize, l.end as usize)
}

fn zone_span(m: &ast::Mission, name: &str) -> Option<Span> {
    m.items.iter().find_map(|i| match i {
        ast::Item::Map(mp) => mp.entries.iter().find_map(|e| match e {
            ast::MapEntry::Zone(z) if z.name.node == name => Some(sp(z.span)),
            _ => None,
        }),
        _ => None,
    })
}

fn guidance_of<'a>(m: &'a ast::Mission, uav: &str) -> Option<&'a ast::Guidance> {
    m.items.iter().find_map(|i| match i {
        ast::Item::Uav(u) if u.name.node == uav => u.entries.iter().find_map(|e| match e {
            ast::UavEntry::Guidance(g) => Some(g),
            _ => None,
        }),
        _ => None,
    })
}

/// The wall grid of the always-active zones over the area.
struct Walls {
    x0: f64,
    y0: f64,
    h: f64,
    nx: usize,
    ny: usize,
    /// Per cell: the index of a zone whose margin holds the whole cell.
    wall: Vec<Option<usize>>,
}

impl Walls {
    fn new(area: &plan::Area, zones: &[plan::Zone]) -> Walls {
        let (w, ht) = (area.x_max_m - area.x_min_m, area.y_max_m - area.y_min_m);
        let h = w.max(ht) / GRID as f64;
        let nx = ((w / h).ceil() as usize).clamp(1, GRID);
        let ny = ((ht / h).ceil() as usize).clamp(1, GRID);
        let half_diag = h * std::f64::consts::FRAC_1_SQRT_2;
        let mut wall = vec![None; nx * ny];
        for (k, cell) in wall.iter_mut().enumerate() {
            let c = [
                area.x_min_m + (k % nx) as f64 * h + 0.5 * h,
                area.y_min_m + (k / nx) as f64 * h + 0.5 * h,
            ];
            *cell = zones.iter().position(|z| {
                z.active.is_none() && signed_distance(&z.shape, c) + half_diag <= z.margin_m
            });
        }
        Walls {
            x0: area.x_min_m,
            y0: area.y_min_m,
            h,
            nx,
            ny,
            wall,
        }
    }

    fn cell(&self, p: [f64; 2]) -> usize {
        let i = (((p[0] - self.x0) / self.h).floor().max(0.0) as usize).min(self.nx - 1);
        let j = (((p[1] - self.y0) / self.h).floor().max(0.0) as usize).min(self.ny - 1);
        j * self.nx + i
    }

    /// Cells reachable from `start` through non-wall cells (8-connected); `None` when the start
    /// cell is itself a wall.
    fn reach(&self, start: [f64; 2]) -> Option<Vec<bool>> {
        let s = self.cell(start);
        if self.wall[s].is_some() {
            return None;
        }
        let mut seen = vec![false; self.wall.len()];
        let mut stack = vec![s];
        seen[s] = true;
        while let Some(c) = stack.pop() {
            let (i, j) = ((c % self.nx) as i64, (c / self.nx) as i64);
            for (di, dj) in [
                (-1, -1),
                (0, -1),
                (1, -1),
                (-1, 0),
                (1, 0),
                (-1, 1),
                (0, 1),
                (1, 1),
            ] {
                let (a, b) = (i + di, j + dj);
                if a < 0 || b < 0 || a >= self.nx as i64 || b >= self.ny as i64 {
                    continue;
                }
                let n = b as usize * self.nx + a as usize;
                if !seen[n] && self.wall[n].is_none() {
                    seen[n] = true;
                    stack.push(n);
                }
            }
        }
        Some(seen)
    }

    /// Whether a reached cell touches the disk (p, r).
    fn touches(&self, seen: &[bool], p: [f64; 2], r: f64) -> bool {
        seen.iter().enumerate().any(|(k, &s)| {
            if !s {
                return false;
            }
            let x = self.x0 + (k % self.nx) as f64 * self.h;
            let y = self.y0 + (k / self.nx) as f64 * self.h;
            let dx = (x - p[0]).max(p[0] - x - self.h).max(0.0);
            let dy = (y - p[1]).max(p[1] - y - self.h).max(0.0);
            dx.hypot(dy) <= r
        })
    }

    /// Zones walling off the reached region (wall cells next to a reached cell), in zone order.
    fn boundary_zones(&self, seen: &[bool]) -> Vec<usize> {
        let mut out = vec![];
        for (k, w) in self.wall.iter().enumerate() {
            let Some(z) = *w else { continue };
            if out.contains(&z) {
                continue;
            }
            let (i, j) = ((k % self.nx) as i64, (k / self.nx) as i64);
            let near = (-1..=1).any(|di| {
                (-1..=1).any(|dj| {
                    let (a, b) = (i + di, j + dj);
                    a >= 0
                        && b >= 0
                        && a < self.nx as i64
                        && b < self.ny as i64
                        && seen[b as usize * self.nx + a as usize]
                })
            });
            if near {
                out.push(z);
            }
        }
        out.sort_unstable();
        out
    }
}

/// A point a vehicle must reach: where, within what, and where it is written.
struct Goal {
    at: [f64; 2],
    proximity: f64,
    span: Option<Span>,
    what: String,
}

fn km(p: [f64; 2]) -> String {
    let f = |v: f64| {
        let s = format!("{:.3}", v / 1000.0);
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    format!("({} km, {} km)", f(p[0]), f(p[1]))
}

/// E0601 and W0601 (see the module docs).
pub(super) fn check(
    cx: &mut Cx<'_>,
    m: &ast::Mission,
    area: &plan::Area,
    map: &plan::ThreatMap,
    vehicles: &[plan::Vehicle],
    teams: &[plan::Team],
    has_intruders: bool,
) {
    // W0601: the baselines are map-blind.
    if !map.zones.is_empty() || has_intruders {
        for v in vehicles {
            if let plan::Guidance::Sch(_) | plan::Guidance::Sim(_) = &v.guidance
                && let Some(g) = guidance_of(m, &v.name)
            {
                let name = v.guidance.strategy_name();
                cx.push(
                    Diagnostic::warning(
                        Code::BaselineIgnoresZones,
                        sp(g.strategy.span),
                        format!(
                            "`{}` flies {name}, which ignores the hard zones, the area and intruders",
                            v.name
                        ),
                    )
                    .with_hint(
                        "SCH and SIM are the Ch. 4 baselines and search the PTEM only; fly `tps` \
                         to keep out of the zones (`check no-incursion` still judges this flight)",
                    ),
                );
            }
        }
    }
    if map.zones.is_empty() {
        return;
    }
    let mut walls: Option<Walls> = None;
    for v in vehicles {
        let mut goals: Vec<Goal> = vec![];
        match &v.guidance {
            plan::Guidance::Tps(w) => {
                for (k, wp) in w.waypoints.iter().enumerate() {
                    goals.push(Goal {
                        at: wp.at_m,
                        proximity: wp.proximity_m,
                        span: wp.loc.as_ref().map(loc_span),
                        what: format!("waypoint {} {} of `{}`", k + 1, km(wp.at_m), v.name),
                    });
                }
            }
            plan::Guidance::VirtualTarget(vt) => goals.push(Goal {
                at: vt.goal_m,
                proximity: vt.proximity_m,
                span: guidance_of(m, &v.name).and_then(|g| {
                    g.params
                        .iter()
                        .find(|p| p.key.node == "goal")
                        .map(|p| sp(p.span))
                }),
                what: format!("the goal {} of `{}`", km(vt.goal_m), v.name),
            }),
            _ => {}
        }
        for t in teams {
            if let plan::TeamKind::Rendezvous(r) = &t.kind
                && t.members.contains(&v.name)
            {
                goals.push(Goal {
                    at: r.at_m,
                    proximity: r.proximity_m,
                    span: r.loc.as_ref().map(loc_span),
                    what: format!("the rendezvous point {} of `{}`", km(r.at_m), t.name),
                });
            }
        }
        if goals.is_empty() {
            continue;
        }
        let mut seen: Option<Option<Vec<bool>>> = None;
        for g in &goals {
            let span = g.span.unwrap_or_else(|| sp(m.name.span));
            // Inside a zone's margin (whatever the walls).
            if let Some(z) = map.zones.iter().find(|z| {
                z.active.is_none() && signed_distance(&z.shape, g.at) + g.proximity < z.margin_m
            }) {
                let mut d = crate::error!(
                    Code::ZoneBlocksWaypoint,
                    span,
                    "{} lies inside zone `{}` or its {} m margin",
                    g.what,
                    z.name,
                    z.margin_m
                )
                .with_hint(
                    "move the point out of the zone and its margin, lower the zone's `margin`, \
                     or give the zone an `active` window",
                );
                if let Some(zs) = zone_span(m, &z.name) {
                    d = d.with_label(zs, format!("zone `{}`", z.name));
                }
                cx.push(d);
                continue;
            }
            let w = walls.get_or_insert_with(|| Walls::new(area, &map.zones));
            let reached = seen.get_or_insert_with(|| w.reach(v.start.at_m));
            let Some(reached) = reached else { continue };
            if !w.touches(reached, g.at, g.proximity) {
                let zs = w.boundary_zones(reached);
                let names: Vec<String> = zs
                    .iter()
                    .map(|&k| format!("`{}`", map.zones[k].name))
                    .collect();
                let mut d = crate::error!(
                    Code::ZoneBlocksWaypoint,
                    span,
                    "{} cannot be reached from the start of `{}`: zone{} {} wall{} it off",
                    g.what,
                    v.name,
                    if names.len() == 1 { "" } else { "s" },
                    names.join(", "),
                    if names.len() == 1 { "s" } else { "" }
                )
                .with_hint(
                    "open a gap wider than twice the margin, lower the zones' `margin`, or give \
                     a zone an `active` window",
                );
                for &k in zs.iter().take(3) {
                    if let Some(s) = zone_span(m, &map.zones[k].name) {
                        d = d.with_label(s, format!("zone `{}`", map.zones[k].name));
                    }
                }
                cx.push(d);
            }
        }
    }
}
