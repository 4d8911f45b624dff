//! The map figure: the threat map at one instant as a heat map with its fmax and fr contours
//! (marching squares on [`Ptem::grid`]), hard zones with their margins, the mission area,
//! waypoints with radii and windows, every track with time ticks and start/end markers,
//! estimated target tracks, sensor and proximity circles at chosen instants, and every
//! violation at its witness.

use super::contour::{Lattice, contour};
use super::svg::{COLOURS, Frame, HEAT, HEAT_EDGES, Svg, esc, f1, fd, heat_bin, num};
use sortie_checker::Report;
use sortie_engine::plan::{Guidance, Plan, Shape};
use sortie_engine::trajectory::{EntityKind, Flight, Trajectory};
use sortie_engine::world::ptem::Ptem;
use std::fmt::Write;

/// Heat-map cells across the area's longer side.
pub const HEAT_CELLS: usize = 100;
/// Contour-grid cells across the area's longer side (the marching-squares lattice).
pub const CONTOUR_CELLS: usize = 200;
/// The frame's border colour: unique in the page, so a screenshot test can find the map.
pub const FRAME_COLOUR: &str = "#123456";

/// What one map figure shows.
#[derive(Debug)]
pub struct MapSpec<'a> {
    pub id: &'a str,
    /// The threat map's instant, s.
    pub t_s: f64,
    /// Pixel width of the plot area.
    pub width_px: f64,
    /// Draw whole tracks, ticks, estimates and violations (the main map); otherwise only each
    /// entity's position at `t_s` and its track so far (a small multiple).
    pub full: bool,
    /// Instants at which sensor and proximity circles are drawn.
    pub circles_at: &'a [f64],
}

/// Grid dimensions for `cells` across the longer side of the area.
pub fn grid_dims(plan: &Plan, cells: usize) -> (usize, usize) {
    let a = &plan.area;
    let (wx, wy) = (a.x_max_m - a.x_min_m, a.y_max_m - a.y_min_m);
    if wx >= wy {
        (cells, ((cells as f64 * wy / wx).round() as usize).max(2))
    } else {
        (((cells as f64 * wx / wy).round() as usize).max(2), cells)
    }
}

/// A contour line: its points in metres.
pub type Polyline = Vec<[f64; 2]>;

/// The fr (and fmax) contours of the map at `t`, in metres: (level name, level per m², lines).
pub fn contours(plan: &Plan, t: f64) -> Vec<(&'static str, f64, Vec<Polyline>)> {
    let ptem = Ptem::new(&plan.map);
    let (nx, ny) = grid_dims(plan, CONTOUR_CELLS);
    let vals = ptem.grid(&plan.area, nx, ny, t);
    let lat = Lattice::of_area(&plan.area, nx, ny);
    let mut out = vec![("fr", ptem.fr, contour(&vals, &lat, ptem.fr))];
    if let Some(m) = ptem.fmax {
        out.push(("fmax", m, contour(&vals, &lat, m)));
    }
    out
}

/// Whether the threat map changes over the flight: its grid differs at any of `instants`.
pub fn time_varying(plan: &Plan, instants: &[f64]) -> bool {
    let ptem = Ptem::new(&plan.map);
    let (nx, ny) = grid_dims(plan, 40);
    let first = ptem.grid(&plan.area, nx, ny, instants.first().copied().unwrap_or(0.0));
    instants
        .iter()
        .skip(1)
        .any(|&t| ptem.grid(&plan.area, nx, ny, t) != first)
}

/// Linear interpolation of an entity's position at `t` (clamped to its samples).
pub fn position_at(tr: &Trajectory, t: f64) -> Option<[f64; 2]> {
    let s = &tr.samples;
    let first = s.first()?;
    if t <= first.t_s {
        return Some([first.x_m, first.y_m]);
    }
    let k = s.ts().partition_point(|&pt| pt <= t);
    if k >= s.len() {
        let l = s.last()?;
        return Some([l.x_m, l.y_m]);
    }
    let (a, b) = (s.at(k - 1), s.at(k));
    let u = if b.t_s > a.t_s {
        (t - a.t_s) / (b.t_s - a.t_s)
    } else {
        0.0
    };
    Some([a.x_m + u * (b.x_m - a.x_m), a.y_m + u * (b.y_m - a.y_m)])
}

/// The guidance's proximity radius of a vehicle (tracking disk, waypoint-free strategies), m.
pub fn proximity_m(g: &Guidance) -> Option<f64> {
    match g {
        Guidance::PointSearch(p) => Some(p.proximity_m),
        Guidance::Gradient(p) => Some(p.proximity_m),
        Guidance::VirtualTarget(p) => Some(p.proximity_m),
        Guidance::Standoff(p) => Some(p.radius_m),
        _ => None,
    }
}

/// The tracked target of a vehicle, where its guidance has one.
pub fn tracked_target(g: &Guidance) -> Option<&str> {
    match g {
        Guidance::PointSearch(p) => Some(&p.target),
        Guidance::Gradient(p) => Some(&p.target),
        Guidance::Standoff(p) => Some(&p.target),
        _ => None,
    }
}

/// Where a failed verdict is marked: the witness position, or else the first witness vehicle's
/// position at the witness time. (name, t, position, whether the position was interpolated).
#[derive(Debug)]
pub struct Mark {
    pub name: String,
    pub t_s: Option<f64>,
    pub at: [f64; 2],
    pub from_track: bool,
    pub expected: bool,
}

pub fn violation_marks(report: &Report, flight: Option<&Flight>) -> Vec<Mark> {
    let mut out = Vec::new();
    for v in report.verdicts.iter().filter(|v| !v.holds()) {
        let Some(w) = &v.witness else { continue };
        let t = w.t_s.or(v.first_violation_s);
        let (at, from_track) = match (w.position_m, t, flight) {
            (Some(p), _, _) => (Some(p), false),
            (None, Some(t), Some(f)) => (
                w.vehicles
                    .first()
                    .and_then(|n| f.trajectory(n))
                    .and_then(|tr| position_at(tr, t)),
                true,
            ),
            _ => (None, false),
        };
        if let Some(at) = at {
            out.push(Mark {
                name: v.name.clone(),
                t_s: t,
                at,
                from_track,
                expected: v.expected,
            });
        }
    }
    out
}

/// The map figure (a standalone SVG document).
pub fn figure(plan: &Plan, flight: Option<&Flight>, report: &Report, spec: &MapSpec) -> String {
    let a = &plan.area;
    let (wx, wy) = (a.x_max_m - a.x_min_m, a.y_max_m - a.y_min_m);
    let (left, top) = (if spec.full { 62.0 } else { 58.0 }, 24.0);
    let width = spec.width_px;
    let height = (width * wy / wx).clamp(width * 0.25, width * 4.0);
    let frame = Frame {
        left,
        top,
        width,
        height,
        x: (a.x_min_m, a.x_max_m),
        y: (a.y_min_m, a.y_max_m),
    };
    let legend_h = if spec.full { 150.0 } else { 0.0 };
    let mut svg = Svg::new(left + width + 16.0, top + height + 44.0 + legend_h);
    let ptem = Ptem::new(&plan.map);
    let t = spec.t_s;
    svg.text(
        left,
        16.0,
        "start",
        " font-weight=\"bold\"",
        &format!("{} — threat map at t = {} s", plan.name, num(t)),
    );
    let clip = frame.clip(&mut svg, &format!("{}-clip", spec.id));
    // Heat map: rows of equal-bin runs.
    let (nx, ny) = grid_dims(plan, HEAT_CELLS);
    let vals = ptem.grid(a, nx, ny, t);
    let (dx, dy) = (wx / nx as f64, wy / ny as f64);
    let _ = writeln!(
        svg.body,
        "<g class=\"heat\" shape-rendering=\"crispEdges\"{clip}>"
    );
    for j in 0..ny {
        let mut i = 0;
        while i < nx {
            let b = heat_bin(vals[j * nx + i], ptem.fr);
            let mut k = i + 1;
            while k < nx && heat_bin(vals[j * nx + k], ptem.fr) == b {
                k += 1;
            }
            if let Some(b) = b {
                let x0 = frame.px(a.x_min_m + i as f64 * dx);
                let x1 = frame.px(a.x_min_m + k as f64 * dx);
                let y0 = frame.py(a.y_min_m + (j + 1) as f64 * dy);
                let y1 = frame.py(a.y_min_m + j as f64 * dy);
                svg.rect(
                    x0,
                    y0,
                    x1 - x0 + 0.1,
                    y1 - y0 + 0.1,
                    &format!(" fill=\"{}\"", HEAT[b]),
                );
            }
            i = k;
        }
    }
    svg.body.push_str("</g>\n");
    frame.axes(&mut svg, "x (km)", "y (km)", 1000.0, 1000.0);
    // Contours.
    let _ = writeln!(
        svg.body,
        "<g class=\"contours\" fill=\"none\"{clip} data-frame=\"{} {} {} {} {} {} {} {}\">",
        fd(frame.left, 1),
        fd(frame.top, 1),
        fd(frame.width, 1),
        fd(frame.height, 1),
        fd(a.x_min_m, 3),
        fd(a.x_max_m, 3),
        fd(a.y_min_m, 3),
        fd(a.y_max_m, 3)
    );
    for (name, level, lines) in contours(plan, t) {
        let style = if name == "fr" {
            " stroke=\"#67001f\" stroke-width=\"1.6\""
        } else {
            " stroke=\"#08519c\" stroke-width=\"1.4\" stroke-dasharray=\"5 3\""
        };
        let mut d = String::new();
        for l in &lines {
            for (k, p) in l.iter().enumerate() {
                let (x, y) = frame.p(p[0], p[1]);
                let _ = write!(d, "{}{} {}", if k == 0 { "M" } else { "L" }, f1(x), f1(y));
            }
        }
        let _ = writeln!(
            svg.body,
            "<path class=\"contour\" data-level=\"{name}\" data-value-per-km2=\"{}\" data-t=\"{}\"{style} d=\"{d}\"><title>{name} = {} /km² at t = {} s</title></path>",
            num(level * 1e6),
            num(t),
            num(level * 1e6),
            num(t)
        );
    }
    svg.body.push_str("</g>\n");
    // Hard zones: the shape, and its margin as the shape grown by a disk (a round-joined stroke
    // of twice the margin).
    let scale = width / wx;
    let _ = writeln!(svg.body, "<g class=\"zones\"{clip}>");
    for z in &plan.map.zones {
        let active = z.active.is_none_or(|w| w.contains(t));
        let label = match z.active {
            Some(w) => format!(
                "zone {} (active {}–{} s), margin {} m",
                z.name,
                num(w.start_s),
                num(w.end_s),
                num(z.margin_m)
            ),
            None => format!("zone {}, margin {} m", z.name, num(z.margin_m)),
        };
        let opacity = if active { "0.55" } else { "0.2" };
        let (shape, anchor) = match &z.shape {
            Shape::Polygon { vertices_m } => {
                let pts: Vec<_> = vertices_m.iter().map(|p| frame.p(p[0], p[1])).collect();
                let c = pts.iter().fold((0.0, 0.0), |s, p| (s.0 + p.0, s.1 + p.1));
                let n = pts.len().max(1) as f64;
                (
                    format!("<polygon points=\"{}\"", super::svg::points(&pts)),
                    (c.0 / n, c.1 / n),
                )
            }
            Shape::Circle { center_m, radius_m } => {
                let c = frame.p(center_m[0], center_m[1]);
                (
                    format!(
                        "<circle cx=\"{}\" cy=\"{}\" r=\"{}\"",
                        f1(c.0),
                        f1(c.1),
                        f1(radius_m * scale)
                    ),
                    c,
                )
            }
        };
        let _ = writeln!(
            svg.body,
            "<g class=\"zone\" data-zone=\"{}\"><title>{}</title>{shape} fill=\"#6a3d9a\" fill-opacity=\"0.12\" stroke=\"#6a3d9a\" stroke-opacity=\"0.25\" stroke-width=\"{}\" stroke-linejoin=\"round\"/>{shape} fill=\"#6a3d9a\" fill-opacity=\"{opacity}\" stroke=\"#3f007d\" stroke-width=\"1.2\"/></g>",
            esc(&z.name),
            esc(&label),
            f1(2.0 * z.margin_m * scale),
        );
        svg.text(
            anchor.0,
            anchor.1 + 4.0,
            "middle",
            " font-size=\"9\" fill=\"#3f007d\"",
            &z.name,
        );
    }
    svg.body.push_str("</g>\n");
    // Waypoints with their radii and windows.
    let _ = writeln!(svg.body, "<g class=\"waypoints\"{clip}>");
    for (vk, veh) in plan.vehicles.iter().enumerate() {
        let wps = match &veh.guidance {
            Guidance::Tps(w) | Guidance::Sch(w) | Guidance::Sim(w) => &w.waypoints[..],
            _ => &[],
        };
        for (k, wp) in wps.iter().enumerate() {
            let c = frame.p(wp.at_m[0], wp.at_m[1]);
            let win = wp.window.map_or(String::new(), |w| {
                format!(" {}–{} s", num(w.start_s), num(w.end_s))
            });
            let label = format!("{} WP{}{win}", veh.name, k + 1);
            let _ = writeln!(
                svg.body,
                "<circle class=\"waypoint\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.2\" stroke-dasharray=\"2 2\"><title>{} within {} m</title></circle>",
                f1(c.0),
                f1(c.1),
                f1((wp.proximity_m * scale).max(2.0)),
                COLOURS[vk % COLOURS.len()],
                esc(&label),
                num(wp.proximity_m)
            );
            svg.line(
                (c.0 - 3.0, c.1),
                (c.0 + 3.0, c.1),
                COLOURS[vk % COLOURS.len()],
                "",
            );
            svg.line(
                (c.0, c.1 - 3.0),
                (c.0, c.1 + 3.0),
                COLOURS[vk % COLOURS.len()],
                "",
            );
            svg.text(c.0 + 5.0, c.1 - 5.0, "start", " font-size=\"9\"", &label);
        }
        if let Guidance::VirtualTarget(v) = &veh.guidance {
            let c = frame.p(v.goal_m[0], v.goal_m[1]);
            svg.circle(
                c,
                (v.proximity_m * scale).max(2.0),
                &format!(
                    " fill=\"none\" stroke=\"{}\" stroke-dasharray=\"2 2\"",
                    COLOURS[vk % COLOURS.len()]
                ),
            );
            svg.text(
                c.0 + 5.0,
                c.1 - 5.0,
                "start",
                " font-size=\"9\"",
                &format!("{} goal", veh.name),
            );
        }
    }
    svg.body.push_str("</g>\n");
    // Tracks.
    if let Some(flight) = flight {
        let _ = writeln!(svg.body, "<g class=\"tracks\"{clip}>");
        let tick_dt = super::svg::ticks(0.0, plan.duration_s, 10).0;
        let tick_dt = if tick_dt.len() > 1 {
            tick_dt[1] - tick_dt[0]
        } else {
            plan.duration_s.max(1.0)
        };
        for (k, tr) in flight.trajectories.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let upto = if spec.full { f64::INFINITY } else { t };
            let n = tr.samples.len();
            let stride = n.div_ceil(600).max(1);
            let pts: Vec<_> = tr
                .samples
                .iter()
                .enumerate()
                .filter(|(i, s)| (i % stride == 0 || *i + 1 == n) && s.t_s <= upto)
                .map(|(_, s)| frame.p(s.x_m, s.y_m))
                .collect();
            let dash = if tr.kind == EntityKind::Vehicle {
                ""
            } else {
                " stroke-dasharray=\"6 3\""
            };
            let _ = writeln!(
                svg.body,
                "<g class=\"track\" data-entity=\"{}\" data-kind=\"{}\"><title>{} ({})</title>",
                esc(&tr.entity),
                kind_word(tr.kind),
                esc(&tr.entity),
                kind_word(tr.kind)
            );
            svg.polyline(&pts, colour, &format!(" stroke-width=\"1.6\"{dash}"));
            if spec.full {
                // Estimated target track (the vehicle's estimator), where recorded.
                let est: Vec<_> = tr
                    .samples
                    .iter()
                    .enumerate()
                    .filter(|(i, _)| i % stride == 0)
                    .filter_map(|(_, s)| Some(frame.p(s.target_est_x_m?, s.target_est_y_m?)))
                    .collect();
                if est.len() > 1 {
                    let _ = writeln!(
                        svg.body,
                        "<polyline class=\"estimate\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1\" stroke-opacity=\"0.7\" stroke-dasharray=\"1 2\" points=\"{}\"><title>{}: estimated target track</title></polyline>",
                        super::svg::points(&est),
                        esc(&tr.entity)
                    );
                }
                // Time ticks.
                let mut tk = tick_dt;
                while tk < tr.samples.last().map_or(0.0, |s| s.t_s) {
                    if let Some(p) = position_at(tr, tk) {
                        let c = frame.p(p[0], p[1]);
                        svg.circle(c, 2.2, &format!(" fill=\"#ffffff\" stroke=\"{colour}\""));
                        svg.text(
                            c.0 + 4.0,
                            c.1 + 3.0,
                            "start",
                            &format!(" font-size=\"8\" fill=\"{colour}\""),
                            &format!("{} s", num(tk)),
                        );
                    }
                    tk += tick_dt;
                }
                // Start (circle) and end (square) markers.
                if let (Some(s0), Some(s1)) = (tr.samples.first(), tr.samples.last()) {
                    let c0 = frame.p(s0.x_m, s0.y_m);
                    let c1 = frame.p(s1.x_m, s1.y_m);
                    let _ = writeln!(
                        svg.body,
                        "<circle class=\"start\" cx=\"{}\" cy=\"{}\" r=\"4.5\" fill=\"{colour}\" stroke=\"#000000\"><title>{} start, t = {} s</title></circle>",
                        f1(c0.0),
                        f1(c0.1),
                        esc(&tr.entity),
                        num(s0.t_s)
                    );
                    let _ = writeln!(
                        svg.body,
                        "<rect class=\"end\" x=\"{}\" y=\"{}\" width=\"8\" height=\"8\" fill=\"{colour}\" stroke=\"#000000\"><title>{} end, t = {} s</title></rect>",
                        f1(c1.0 - 4.0),
                        f1(c1.1 - 4.0),
                        esc(&tr.entity),
                        num(s1.t_s)
                    );
                }
            } else if let Some(p) = position_at(tr, t) {
                let c = frame.p(p[0], p[1]);
                svg.circle(c, 3.5, &format!(" fill=\"{colour}\" stroke=\"#000000\""));
            }
            svg.body.push_str("</g>\n");
        }
        // Sensor and proximity circles at the chosen instants.
        let _ = writeln!(svg.body, "<g class=\"circles\">");
        for &tc in spec.circles_at {
            for (k, veh) in plan.vehicles.iter().enumerate() {
                let Some(tr) = flight.trajectory(&veh.name) else {
                    continue;
                };
                let Some(p) = position_at(tr, tc) else {
                    continue;
                };
                let c = frame.p(p[0], p[1]);
                let colour = COLOURS[k % COLOURS.len()];
                if let Some(s) = &veh.sensor {
                    let _ = writeln!(
                        svg.body,
                        "<circle class=\"sensor\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-opacity=\"0.8\" stroke-dasharray=\"1 3\"><title>{} sensor range {} m at t = {} s</title></circle>",
                        f1(c.0),
                        f1(c.1),
                        f1(s.range_m * scale),
                        esc(&veh.name),
                        num(s.range_m),
                        num(tc)
                    );
                }
                if let Some(r) = proximity_m(&veh.guidance) {
                    let centre = tracked_target(&veh.guidance)
                        .and_then(|n| flight.trajectory(n))
                        .and_then(|tt| position_at(tt, tc))
                        .unwrap_or(p);
                    let c = frame.p(centre[0], centre[1]);
                    let _ = writeln!(
                        svg.body,
                        "<circle class=\"proximity\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.2\" stroke-dasharray=\"6 2 1 2\"><title>{} proximity {} m at t = {} s</title></circle>",
                        f1(c.0),
                        f1(c.1),
                        f1(r * scale),
                        esc(&veh.name),
                        num(r),
                        num(tc)
                    );
                }
            }
        }
        svg.body.push_str("</g>\n</g>\n");
    }
    // Violations at their witnesses.
    if spec.full {
        let _ = writeln!(svg.body, "<g class=\"violations\">");
        let mut placed: Vec<(f64, f64)> = Vec::new();
        for m in violation_marks(report, flight) {
            let c = frame.p(m.at[0], m.at[1]);
            // Labels of marks at (nearly) the same place are stacked, not overprinted.
            let stack = placed
                .iter()
                .filter(|p| (p.0 - c.0).abs() < 40.0 && (p.1 - c.1).abs() < 12.0)
                .count() as f64;
            placed.push(c);
            let t_text = m.t_s.map_or("-".to_string(), |t| format!("{} s", num(t)));
            let _ = writeln!(
                svg.body,
                "<g class=\"violation\" data-verdict=\"{}\" data-t=\"{}\" data-x=\"{}\" data-y=\"{}\"><title>{}{} at t = {t_text}, ({} km, {} km){}</title>",
                esc(&m.name),
                m.t_s.map_or(String::new(), |t| fd(t, 3)),
                fd(m.at[0], 1),
                fd(m.at[1], 1),
                esc(&m.name),
                if m.expected { " (expected)" } else { "" },
                num(m.at[0] / 1000.0),
                num(m.at[1] / 1000.0),
                if m.from_track {
                    ", at the vehicle's position"
                } else {
                    ""
                }
            );
            svg.line(
                (c.0 - 6.0, c.1 - 6.0),
                (c.0 + 6.0, c.1 + 6.0),
                "#d00000",
                " stroke-width=\"2.5\"",
            );
            svg.line(
                (c.0 - 6.0, c.1 + 6.0),
                (c.0 + 6.0, c.1 - 6.0),
                "#d00000",
                " stroke-width=\"2.5\"",
            );
            svg.text(
                c.0 + 8.0,
                c.1 - 8.0 - 12.0 * stack,
                "start",
                " font-size=\"10\" font-weight=\"bold\" fill=\"#d00000\" stroke=\"#ffffff\" stroke-width=\"2.5\" paint-order=\"stroke\"",
                &format!("{} @ {t_text}", m.name),
            );
            svg.body.push_str("</g>\n");
        }
        svg.body.push_str("</g>\n");
    }
    frame.border(&mut svg, FRAME_COLOUR, 2.0);
    if spec.full {
        legend(
            &mut svg,
            plan,
            flight,
            &ptem,
            left,
            top + height + 46.0,
            width,
        );
    }
    svg.finish(
        spec.id,
        &format!("{}: threat map at t = {} s", plan.name, num(t)),
    )
}

fn kind_word(k: EntityKind) -> &'static str {
    match k {
        EntityKind::Vehicle => "vehicle",
        EntityKind::Target => "target",
        EntityKind::Intruder => "intruder",
    }
}

#[allow(clippy::too_many_arguments)]
fn legend(
    svg: &mut Svg,
    plan: &Plan,
    flight: Option<&Flight>,
    ptem: &Ptem,
    x: f64,
    y: f64,
    width: f64,
) {
    let _ = writeln!(svg.body, "<g class=\"legend\">");
    // Colour bar of the heat map.
    svg.text(
        x,
        y,
        "start",
        " font-weight=\"bold\"",
        "threat density f (/km²)",
    );
    let bw = (width * 0.6) / HEAT.len() as f64;
    for (k, c) in HEAT.iter().enumerate() {
        svg.rect(
            x + k as f64 * bw,
            y + 6.0,
            bw,
            12.0,
            &format!(" fill=\"{c}\" stroke=\"#999999\" stroke-width=\"0.5\""),
        );
    }
    // Labels at the whole decades only (every other edge), so they never overprint.
    for (k, e) in HEAT_EDGES.iter().enumerate().filter(|(k, _)| k % 2 == 0) {
        svg.text(
            x + k as f64 * bw,
            y + 30.0,
            "middle",
            " font-size=\"8\"",
            &num(ptem.fr * 1e6 * 10f64.powf(*e)),
        );
    }
    svg.text(
        x + width * 0.6 + 8.0,
        y + 16.0,
        "start",
        " font-size=\"9\"",
        "white: below the first edge",
    );
    let y2 = y + 48.0;
    let mut items: Vec<(String, String)> = vec![(
        "<line x1=\"0\" y1=\"0\" x2=\"18\" y2=\"0\" stroke=\"#67001f\" stroke-width=\"1.6\"/>"
            .into(),
        format!("fr = {} /km² (A3 inside)", num(ptem.fr * 1e6)),
    )];
    if let Some(m) = ptem.fmax {
        items.push((
            "<line x1=\"0\" y1=\"0\" x2=\"18\" y2=\"0\" stroke=\"#08519c\" stroke-width=\"1.4\" stroke-dasharray=\"5 3\"/>".into(),
            format!("fmax = {} /km² (A1 outside)", num(m * 1e6)),
        ));
    }
    items.push((
        "<rect x=\"0\" y=\"-5\" width=\"18\" height=\"10\" fill=\"#6a3d9a\" fill-opacity=\"0.55\" stroke=\"#3f007d\"/>".into(),
        "hard zone (pale band: its margin)".into(),
    ));
    items.push((
        "<circle cx=\"9\" cy=\"0\" r=\"5\" fill=\"none\" stroke=\"#333333\" stroke-dasharray=\"2 2\"/>".into(),
        "waypoint radius (label: window)".into(),
    ));
    items.push((
        "<circle cx=\"4\" cy=\"0\" r=\"4\" fill=\"#999999\" stroke=\"#000000\"/><rect x=\"11\" y=\"-4\" width=\"8\" height=\"8\" fill=\"#999999\" stroke=\"#000000\"/>".into(),
        "start / end".into(),
    ));
    items.push((
        "<circle cx=\"9\" cy=\"0\" r=\"2.2\" fill=\"#ffffff\" stroke=\"#333333\"/>".into(),
        "time tick (label: t)".into(),
    ));
    items.push((
        "<line x1=\"0\" y1=\"0\" x2=\"18\" y2=\"0\" stroke=\"#333333\" stroke-dasharray=\"1 2\"/>"
            .into(),
        "estimated target track".into(),
    ));
    items.push((
        "<circle cx=\"9\" cy=\"0\" r=\"6\" fill=\"none\" stroke=\"#333333\" stroke-dasharray=\"1 3\"/>".into(),
        "sensor range".into(),
    ));
    items.push((
        "<circle cx=\"9\" cy=\"0\" r=\"6\" fill=\"none\" stroke=\"#333333\" stroke-dasharray=\"6 2 1 2\"/>".into(),
        "proximity disk (at the target)".into(),
    ));
    items.push((
        "<path d=\"M3 -5L15 5M3 5L15 -5\" stroke=\"#d00000\" stroke-width=\"2.5\"/>".into(),
        "violation at its witness".into(),
    ));
    if let Some(f) = flight {
        for (k, tr) in f.trajectories.iter().enumerate() {
            let dash = if tr.kind == EntityKind::Vehicle {
                ""
            } else {
                " stroke-dasharray=\"6 3\""
            };
            items.push((
                format!(
                    "<line x1=\"0\" y1=\"0\" x2=\"18\" y2=\"0\" stroke=\"{}\" stroke-width=\"1.6\"{dash}/>",
                    COLOURS[k % COLOURS.len()]
                ),
                format!("{} ({})", tr.entity, kind_word(tr.kind)),
            ));
        }
    }
    let _ = plan;
    let col_w = width / 3.0;
    for (k, (sym, text)) in items.iter().enumerate() {
        let cx = x + (k % 3) as f64 * col_w;
        let cy = y2 + (k / 3) as f64 * 16.0;
        let _ = writeln!(
            svg.body,
            "<g transform=\"translate({},{})\">{sym}</g>",
            f1(cx),
            f1(cy)
        );
        svg.text(cx + 24.0, cy + 4.0, "start", " font-size=\"10\"", text);
    }
    svg.body.push_str("</g>\n");
    let rows = items.len().div_ceil(3) as f64;
    svg.h = svg.h.max(y2 + rows * 16.0 + 8.0);
}
