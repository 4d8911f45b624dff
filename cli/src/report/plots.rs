//! Plots over time: per vehicle (PTEM with fmax/fr, cumulative exposure, commanded vs actual
//! heading, turn rate and speed with their limits, the guidance state as a band), separation
//! per pair with its limit, and the prediction's heat maps and RMSE-vs-n curve.

use super::map::{position_at, proximity_m, tracked_target};
use super::svg::{COLOURS, Frame, HEAT, Svg, esc, f1, fd, num, ticks};
use sortie_checker::Report;
use sortie_engine::plan::{CheckKind, Plan, Selection};
use sortie_engine::predict::PredictionOutput;
use sortie_engine::trajectory::{Flight, Trajectory};
use std::fmt::Write;

/// Plot-area width of every time plot, px.
pub const PLOT_W: f64 = 620.0;
const LEFT: f64 = 70.0;
const PANEL_H: f64 = 120.0;
const PANEL_GAP: f64 = 62.0;

#[derive(Debug)]
pub struct Series {
    pub label: String,
    pub colour: String,
    pub dash: &'static str,
    pub pts: Vec<(f64, f64)>,
}

#[derive(Debug)]
pub struct Level {
    pub label: String,
    pub value: f64,
    pub colour: &'static str,
}

/// One panel: series over t ∈ [0, t_end] with horizontal reference lines and vertical
/// violation marks; y labels divided by `yscale`. Returns the panel's bottom.
#[allow(clippy::too_many_arguments)]
fn panel(
    svg: &mut Svg,
    top: f64,
    t_end: f64,
    title: &str,
    ytitle: &str,
    yscale: f64,
    series: &[Series],
    levels: &[Level],
    marks: &[(f64, String)],
    clip_id: &str,
) -> f64 {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for p in &s.pts {
            if p.1.is_finite() {
                lo = lo.min(p.1);
                hi = hi.max(p.1);
            }
        }
    }
    for l in levels {
        lo = lo.min(l.value);
        hi = hi.max(l.value);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    if hi - lo <= 0.0 {
        let d = if hi.abs() > 0.0 { hi.abs() * 0.1 } else { 1.0 };
        (lo, hi) = (lo - d, hi + d);
    }
    let pad = 0.06 * (hi - lo);
    let frame = Frame {
        left: LEFT,
        top: top + 18.0,
        width: PLOT_W,
        height: PANEL_H,
        x: (0.0, t_end.max(1e-9)),
        y: (lo - pad, hi + pad),
    };
    svg.text(LEFT, top + 12.0, "start", " font-weight=\"bold\"", title);
    frame.axes(svg, "t (s)", ytitle, 1.0, yscale);
    let clip = frame.clip(svg, clip_id);
    let _ = writeln!(svg.body, "<g{clip}>");
    for l in levels {
        let y = frame.py(l.value);
        svg.line(
            (frame.left, y),
            (frame.left + frame.width, y),
            l.colour,
            " stroke-width=\"1.2\" stroke-dasharray=\"6 3\"",
        );
    }
    for s in series {
        let pts: Vec<_> = decimate(&s.pts, 800)
            .into_iter()
            .filter(|p| p.1.is_finite())
            .map(|p| frame.p(p.0, p.1))
            .collect();
        let dash = if s.dash.is_empty() {
            String::new()
        } else {
            format!(" stroke-dasharray=\"{}\"", s.dash)
        };
        svg.polyline(&pts, &s.colour, &format!(" stroke-width=\"1.4\"{dash}"));
    }
    for (t, name) in marks {
        let x = frame.px(*t);
        let _ = writeln!(
            svg.body,
            "<line class=\"violation-time\" data-verdict=\"{}\" data-t=\"{}\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"#d00000\" stroke-width=\"1.5\"><title>{} at t = {} s</title></line>",
            esc(name),
            fd(*t, 3),
            f1(x),
            f1(frame.top),
            f1(x),
            f1(frame.top + frame.height),
            esc(name),
            num(*t)
        );
    }
    svg.body.push_str("</g>\n");
    frame.border(svg, "#333333", 1.0);
    // Legend to the right of the title.
    // Legend after the title (bold 11 px: about 7 px a character).
    let mut lx = LEFT + 24.0 + 7.0 * title.chars().count() as f64;
    let entries = series
        .iter()
        .map(|s| (s.label.as_str(), s.colour.as_str(), s.dash))
        .chain(levels.iter().map(|l| (l.label.as_str(), l.colour, "6 3")));
    for (label, colour, dash) in entries {
        let dash = if dash.is_empty() {
            String::new()
        } else {
            format!(" stroke-dasharray=\"{dash}\"")
        };
        svg.line(
            (lx, top + 8.0),
            (lx + 16.0, top + 8.0),
            colour,
            &format!(" stroke-width=\"1.6\"{dash}"),
        );
        svg.text(lx + 20.0, top + 12.0, "start", " font-size=\"10\"", label);
        lx += 30.0 + 6.0 * label.chars().count() as f64;
    }
    frame.top + frame.height
}

/// At most `n` points, evenly strided, the last kept.
fn decimate(pts: &[(f64, f64)], n: usize) -> Vec<(f64, f64)> {
    let stride = pts.len().div_ceil(n).max(1);
    pts.iter()
        .enumerate()
        .filter(|(i, _)| i % stride == 0 || *i + 1 == pts.len())
        .map(|(_, p)| *p)
        .collect()
}

/// Unwrap angles (degrees) into a continuous curve.
fn unwrap_deg(a: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for x in a {
        let v = match out.last() {
            Some(&prev) => x + 360.0 * ((prev - x) / 360.0).round(),
            None => x,
        };
        out.push(v);
    }
    out
}

/// Cumulative exposure ∫ f dt (f in /km², t in s) by the trapezoid rule over the samples: the
/// same definition as the run summary's `exposure` (Z-4).
pub fn cumulative_exposure(tr: &Trajectory) -> Vec<(f64, f64)> {
    let mut acc = 0.0;
    let mut out = Vec::with_capacity(tr.samples.len());
    for (k, s) in tr.samples.iter().enumerate() {
        if k > 0 {
            let p = tr.samples.at(k - 1);
            acc += 0.5 * (p.ptem_per_km2 + s.ptem_per_km2) * (s.t_s - p.t_s);
        }
        out.push((s.t_s, acc));
    }
    out
}

/// Violation times of the verdicts that name `entity` in their witness (all of them when
/// `entity` is `None`).
fn marks_for(report: &Report, entity: Option<&str>) -> Vec<(f64, String)> {
    report
        .verdicts
        .iter()
        .filter(|v| !v.holds())
        .filter_map(|v| {
            let w = v.witness.as_ref()?;
            if let Some(e) = entity
                && !w.vehicles.iter().any(|n| n == e)
            {
                return None;
            }
            Some((w.t_s.or(v.first_violation_s)?, v.name.clone()))
        })
        .collect()
}

/// The per-vehicle figure.
pub fn vehicle_figure(
    plan: &Plan,
    flight: &Flight,
    report: &Report,
    k: usize,
    id: &str,
) -> Option<String> {
    let veh = plan.vehicles.get(k)?;
    let tr = flight.trajectory(&veh.name)?;
    let t_end = plan
        .duration_s
        .max(tr.samples.last().map_or(0.0, |s| s.t_s));
    let colour = COLOURS[k % COLOURS.len()].to_string();
    let marks = marks_for(report, Some(&veh.name));
    let mut svg = Svg::new(LEFT + PLOT_W + 20.0, 100.0);
    svg.text(
        LEFT,
        18.0,
        "start",
        " font-weight=\"bold\" font-size=\"13\"",
        &format!(
            "{} — {} guidance; red lines: violations at their witness times",
            veh.name,
            veh.guidance.strategy_name()
        ),
    );
    let mut y = 28.0;
    let ptem: Vec<_> = tr.samples.iter().map(|s| (s.t_s, s.ptem_per_km2)).collect();
    let mut levels = vec![Level {
        label: format!("fr {}", num(plan.map.fr_per_m2 * 1e6)),
        value: plan.map.fr_per_m2 * 1e6,
        colour: "#67001f",
    }];
    if let Some(m) = plan.map.fmax_per_m2 {
        levels.push(Level {
            label: format!("fmax {}", num(m * 1e6)),
            value: m * 1e6,
            colour: "#08519c",
        });
    }
    y = panel(
        &mut svg,
        y,
        t_end,
        "threat density at the vehicle",
        "f (/km²)",
        1.0,
        &[Series {
            label: "PTEM".into(),
            colour: colour.clone(),
            dash: "",
            pts: ptem,
        }],
        &levels,
        &marks,
        &format!("{id}-c1"),
    ) + PANEL_GAP;
    y = panel(
        &mut svg,
        y,
        t_end,
        "cumulative exposure ∫ f dt",
        "exposure (s/km²)",
        1.0,
        &[Series {
            label: "exposure".into(),
            colour: colour.clone(),
            dash: "",
            pts: cumulative_exposure(tr),
        }],
        &[],
        &marks,
        &format!("{id}-c2"),
    ) + PANEL_GAP;
    let head = unwrap_deg(tr.samples.iter().map(|s| s.heading_rad.to_degrees()));
    let head_pts: Vec<_> = tr
        .samples
        .iter()
        .zip(&head)
        .map(|(s, h)| (s.t_s, *h))
        .collect();
    let cmd_pts: Vec<_> = tr
        .samples
        .iter()
        .zip(&head)
        .filter_map(|(s, h)| {
            let c = s.heading_cmd_rad?.to_degrees();
            Some((s.t_s, c + 360.0 * ((h - c) / 360.0).round()))
        })
        .collect();
    y = panel(
        &mut svg,
        y,
        t_end,
        "heading (from +x, counter-clockwise, unwrapped)",
        "heading (deg)",
        1.0,
        &[
            Series {
                label: "actual".into(),
                colour: colour.clone(),
                dash: "",
                pts: head_pts.clone(),
            },
            Series {
                label: "commanded".into(),
                colour: "#000000".into(),
                dash: "3 2",
                pts: cmd_pts,
            },
        ],
        &[],
        &marks,
        &format!("{id}-c3"),
    ) + PANEL_GAP;
    let rate: Vec<_> = head_pts
        .windows(2)
        .filter(|w| w[1].0 > w[0].0)
        .map(|w| (w[1].0, (w[1].1 - w[0].1) / (w[1].0 - w[0].0)))
        .collect();
    let lim = veh.limits.turn_rate_radps.to_degrees();
    y = panel(
        &mut svg,
        y,
        t_end,
        "turn rate between samples",
        "rate (deg/s)",
        1.0,
        &[Series {
            label: "actual".into(),
            colour: colour.clone(),
            dash: "",
            pts: rate,
        }],
        &[
            Level {
                label: format!("+limit {}", num(lim)),
                value: lim,
                colour: "#555555",
            },
            Level {
                label: "-limit".into(),
                value: -lim,
                colour: "#555555",
            },
        ],
        &marks,
        &format!("{id}-c4"),
    ) + PANEL_GAP;
    y = panel(
        &mut svg,
        y,
        t_end,
        "speed",
        "speed (m/s)",
        1.0,
        &[
            Series {
                label: "actual".into(),
                colour: colour.clone(),
                dash: "",
                pts: tr.samples.iter().map(|s| (s.t_s, s.speed_mps)).collect(),
            },
            Series {
                label: "commanded".into(),
                colour: "#000000".into(),
                dash: "3 2",
                pts: tr
                    .samples
                    .iter()
                    .filter_map(|s| Some((s.t_s, s.speed_cmd_mps?)))
                    .collect(),
            },
        ],
        &[
            Level {
                label: format!("Vmin {}", num(veh.limits.speed_min_mps)),
                value: veh.limits.speed_min_mps,
                colour: "#555555",
            },
            Level {
                label: format!("Vmax {}", num(veh.limits.speed_max_mps)),
                value: veh.limits.speed_max_mps,
                colour: "#555555",
            },
        ],
        &marks,
        &format!("{id}-c5"),
    ) + PANEL_GAP;
    y = state_band(&mut svg, y, t_end, tr);
    svg.h = y + 10.0;
    Some(svg.finish(id, &format!("{}: plots over time", veh.name)))
}

/// The guidance state as a band: one colour per state, runs of equal state as rectangles.
fn state_band(svg: &mut Svg, top: f64, t_end: f64, tr: &Trajectory) -> f64 {
    let mut states: Vec<&str> = tr.samples.iter().filter_map(|s| s.state).collect();
    states.sort_unstable();
    states.dedup();
    let frame = Frame {
        left: LEFT,
        top: top + 18.0,
        width: PLOT_W,
        height: 22.0,
        x: (0.0, t_end.max(1e-9)),
        y: (0.0, 1.0),
    };
    svg.text(
        LEFT,
        top + 12.0,
        "start",
        " font-weight=\"bold\"",
        "guidance state at each update",
    );
    let palette = [
        "#8dd3c7", "#ffffb3", "#bebada", "#fb8072", "#80b1d3", "#fdb462", "#b3de69", "#fccde5",
        "#d9d9d9", "#bc80bd", "#ccebc5", "#ffed6f",
    ];
    let colour = |s: &str| {
        states
            .iter()
            .position(|x| *x == s)
            .map_or("#ffffff", |k| palette[k % palette.len()])
    };
    let _ = writeln!(
        svg.body,
        "<g class=\"state-band\" shape-rendering=\"crispEdges\">"
    );
    let s = &tr.samples;
    let t = s.ts();
    let mut i = 0;
    while i < s.len() {
        let st = s.at(i).state;
        let mut k = i + 1;
        while k < s.len() && s.at(k).state == st {
            k += 1;
        }
        let t0 = t[i];
        let t1 = if k < s.len() { t[k] } else { t[k - 1] };
        if let Some(st) = st {
            let x0 = frame.px(t0);
            let x1 = frame.px(t1);
            let _ = writeln!(
                svg.body,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"><title>state {} from {} s to {} s</title></rect>",
                f1(x0),
                f1(frame.top),
                f1((x1 - x0).max(0.3)),
                f1(frame.height),
                colour(st),
                esc(st),
                num(t0),
                num(t1)
            );
        }
        i = k;
    }
    svg.body.push_str("</g>\n");
    frame.border(svg, "#333333", 1.0);
    let (xt, xd) = ticks(0.0, t_end, 8);
    for t in xt {
        let x = frame.px(t);
        svg.line(
            (x, frame.top + frame.height),
            (x, frame.top + frame.height + 4.0),
            "#333333",
            "",
        );
        svg.text(x, frame.top + frame.height + 15.0, "middle", "", &fd(t, xd));
    }
    let mut ly = frame.top + frame.height + 34.0;
    svg.text(LEFT, ly, "start", " font-size=\"10\"", "t (s); states:");
    let mut lx = LEFT + 80.0;
    for st in &states {
        if lx > LEFT + PLOT_W - 60.0 {
            lx = LEFT + 80.0;
            ly += 14.0;
        }
        svg.rect(
            lx,
            ly - 9.0,
            12.0,
            10.0,
            &format!(
                " fill=\"{}\" stroke=\"#666666\" stroke-width=\"0.5\"",
                colour(st)
            ),
        );
        svg.text(lx + 16.0, ly, "start", " font-size=\"10\"", st);
        lx += 32.0 + 6.0 * st.chars().count() as f64;
    }
    if states.is_empty() {
        svg.text(
            lx,
            ly,
            "start",
            " font-size=\"10\"",
            "(this strategy records no state)",
        );
    }
    ly + 6.0
}

/// The separation limit a spec sets for a pair of vehicles: the smallest `check separation`
/// minimum (or the collision-avoidance radius it defaults to) whose selection holds both.
pub fn separation_limit(plan: &Plan, a: &str, b: &str) -> Option<f64> {
    let holds = |s: &Selection| match s {
        Selection::All => true,
        Selection::Named { names } => names.iter().any(|n| n == a) && names.iter().any(|n| n == b),
    };
    plan.checks
        .iter()
        .filter_map(|c| match &c.kind {
            CheckKind::Separation {
                vehicles,
                min_m,
                well_clear,
            } if holds(vehicles) => min_m
                .or(plan.map.collision.map(|c| c.radius_m))
                .or(well_clear.map(|w| w.dmod_m)),
            _ => None,
        })
        .reduce(f64::min)
}

/// Distance between two tracks over the first one's sample times.
fn distance_series(a: &Trajectory, b: &Trajectory) -> Vec<(f64, f64)> {
    a.samples
        .iter()
        .filter_map(|s| {
            let q = position_at(b, s.t_s)?;
            Some((s.t_s, (s.x_m - q[0]).hypot(s.y_m - q[1])))
        })
        .collect()
}

/// Separation over time for every vehicle pair (with the spec's limit), and each tracking
/// vehicle's distance to its target (with its proximity radius). `None` with fewer than one
/// pair.
pub fn separation_figure(
    plan: &Plan,
    flight: &Flight,
    report: &Report,
    id: &str,
) -> Option<String> {
    // (pair's title, distance curve, levels, event marks)
    type Panel = (String, Vec<(f64, f64)>, Vec<Level>, Vec<(f64, String)>);
    let mut panels: Vec<Panel> = Vec::new();
    for (i, a) in plan.vehicles.iter().enumerate() {
        for b in &plan.vehicles[i + 1..] {
            let (Some(ta), Some(tb)) = (flight.trajectory(&a.name), flight.trajectory(&b.name))
            else {
                continue;
            };
            let limit = separation_limit(plan, &a.name, &b.name);
            let levels = limit
                .map(|m| Level {
                    label: format!("separation limit {} m", num(m)),
                    value: m,
                    colour: "#d00000",
                })
                .into_iter()
                .collect();
            let title = match limit {
                Some(_) => format!("separation {} – {}", a.name, b.name),
                None => format!(
                    "separation {} – {} (no `check separation` covers this pair)",
                    a.name, b.name
                ),
            };
            let marks = marks_for(report, Some(&a.name))
                .into_iter()
                .filter(|(_, n)| {
                    report.verdicts.iter().any(|v| {
                        v.name == *n
                            && v.witness
                                .as_ref()
                                .is_some_and(|w| w.vehicles.contains(&b.name))
                    })
                })
                .collect();
            panels.push((title, distance_series(ta, tb), levels, marks));
        }
    }
    for veh in &plan.vehicles {
        let (Some(target), Some(r)) = (tracked_target(&veh.guidance), proximity_m(&veh.guidance))
        else {
            continue;
        };
        let (Some(ta), Some(tb)) = (flight.trajectory(&veh.name), flight.trajectory(target)) else {
            continue;
        };
        panels.push((
            format!("distance {} – tracked target {}", veh.name, target),
            distance_series(ta, tb),
            vec![Level {
                label: format!("proximity {} m", num(r)),
                value: r,
                colour: "#555555",
            }],
            Vec::new(),
        ));
    }
    if panels.is_empty() {
        return None;
    }
    let t_end = plan.duration_s;
    let mut svg = Svg::new(LEFT + PLOT_W + 20.0, 100.0);
    let mut y = 4.0;
    for (k, (title, pts, levels, marks)) in panels.into_iter().enumerate() {
        y = panel(
            &mut svg,
            y,
            t_end,
            &title,
            "distance (km)",
            1000.0,
            &[Series {
                label: "distance".into(),
                colour: COLOURS[k % COLOURS.len()].into(),
                dash: "",
                pts,
            }],
            &levels,
            &marks,
            &format!("{id}-c{k}"),
        ) + PANEL_GAP;
    }
    svg.h = y - PANEL_GAP + 44.0;
    Some(svg.finish(id, "separation over time"))
}

/// A prediction's figure: the probability heat map at up to three instants (cell mass relative
/// to that instant's largest, log scale) with the planned path, and the RMSE-vs-n curve.
pub fn prediction_figure(p: &PredictionOutput, id: &str) -> String {
    let g = &p.grid;
    let cell_w = 180.0;
    let cell_h = cell_w;
    let picks: Vec<usize> = match p.instants.len() {
        0 => vec![],
        1 => vec![0],
        2 => vec![0, 1],
        n => vec![0, n / 2, n - 1],
    };
    let mut svg = Svg::new(LEFT + PLOT_W + 20.0, 100.0);
    svg.text(
        LEFT,
        16.0,
        "start",
        " font-weight=\"bold\" font-size=\"13\"",
        &format!(
            "prediction {} — arrival {} s (scheduled {} s)",
            p.name,
            num(p.arrival_s),
            num(p.scheduled_arrival_s)
        ),
    );
    for (c, &k) in picks.iter().enumerate() {
        let inst = &p.instants[k];
        // Zoomed on the instant's support window (the pdf spans a few σ, far less than the
        // grid), made square around its centre.
        let [i0, j0, i1, j1] = inst.window;
        let (wx0, wx1) = (
            g.x_min_m + i0 as f64 * g.dx_m,
            g.x_min_m + (i1 + 1) as f64 * g.dx_m,
        );
        let (wy0, wy1) = (
            g.y_min_m + j0 as f64 * g.dy_m,
            g.y_min_m + (j1 + 1) as f64 * g.dy_m,
        );
        let half = 0.5 * (wx1 - wx0).max(wy1 - wy0).max(1.0);
        let (cx, cy) = (0.5 * (wx0 + wx1), 0.5 * (wy0 + wy1));
        let frame = Frame {
            left: 50.0 + c as f64 * (cell_w + 50.0),
            top: 40.0,
            width: cell_w,
            height: cell_h,
            x: (cx - half, cx + half),
            y: (cy - half, cy + half),
        };
        let clip = frame.clip(&mut svg, &format!("{id}-w{c}"));
        svg.text(
            frame.left,
            frame.top - 6.0,
            "start",
            "",
            &format!("t = {} s, σ = {} m", num(inst.t_s), num(inst.sigma_m)),
        );
        let max = inst.cells.iter().map(|m| m.mass).fold(0.0, f64::max);
        let _ = writeln!(
            svg.body,
            "<g class=\"pdf\" shape-rendering=\"crispEdges\"{clip}>"
        );
        for m in &inst.cells {
            if !(max > 0.0 && m.mass > 0.0) {
                continue;
            }
            let r = (m.mass / max).log10(); // ≤ 0
            let b = ((r + 4.0) / 4.0 * HEAT.len() as f64).floor();
            if b < 0.0 {
                continue;
            }
            let b = (b as usize).min(HEAT.len() - 1);
            let x0 = frame.px(g.x_min_m + m.i as f64 * g.dx_m);
            let x1 = frame.px(g.x_min_m + (m.i + 1) as f64 * g.dx_m);
            let y0 = frame.py(g.y_min_m + (m.j + 1) as f64 * g.dy_m);
            let y1 = frame.py(g.y_min_m + m.j as f64 * g.dy_m);
            svg.rect(
                x0,
                y0,
                (x1 - x0).max(0.3),
                (y1 - y0).max(0.3),
                &format!(" fill=\"{}\"", HEAT[b]),
            );
        }
        svg.body.push_str("</g>\n");
        let path: Vec<_> = p.path.iter().map(|q| frame.p(q.x_m, q.y_m)).collect();
        svg.polyline(&path, "#1f77b4", &format!(" stroke-width=\"1\"{clip}"));
        svg.circle(
            frame.p(inst.mu_m[0], inst.mu_m[1]),
            2.5,
            " fill=\"#000000\"",
        );
        frame.border(&mut svg, "#333333", 1.0);
        let (xt, xd) = ticks(frame.x.0 / 1000.0, frame.x.1 / 1000.0, 3);
        for t in xt {
            let x = frame.px(t * 1000.0);
            svg.text(
                x,
                frame.top + frame.height + 13.0,
                "middle",
                " font-size=\"9\"",
                &fd(t, xd),
            );
        }
    }
    let mut y = 40.0 + cell_h + 22.0;
    svg.text(
        LEFT,
        y,
        "start",
        " font-size=\"10\"",
        "x (km), each panel zoomed on its support window; line: planned path; dot: μ(t)",
    );
    y += 14.0;
    svg.text(
        LEFT,
        y,
        "start",
        " font-size=\"10\"",
        "colour: cell probability relative to the instant's largest, 10⁻⁴ (pale) … 1 (dark)",
    );
    y += 16.0;
    if !p.rmse.is_empty() {
        let lx: Vec<_> = p.rmse.iter().map(|r| (r.n as f64).log10()).collect();
        let series = vec![
            Series {
                label: "RMSE (measured)".into(),
                colour: "#1f77b4".into(),
                dash: "",
                pts: p
                    .rmse
                    .iter()
                    .zip(&lx)
                    .filter(|(r, _)| r.rmse > 0.0)
                    .map(|(r, x)| (*x, r.rmse.log10()))
                    .collect(),
            },
            Series {
                label: "multinomial expectation".into(),
                colour: "#000000".into(),
                dash: "3 2",
                pts: p
                    .rmse
                    .iter()
                    .zip(&lx)
                    .filter(|(r, _)| r.expected > 0.0)
                    .map(|(r, x)| (*x, r.expected.log10()))
                    .collect(),
            },
        ];
        let x_hi = lx.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let x_lo = lx.iter().copied().fold(f64::INFINITY, f64::min);
        let mut lo = f64::INFINITY;
        let mut hi = f64::NEG_INFINITY;
        for s in &series {
            for q in &s.pts {
                lo = lo.min(q.1);
                hi = hi.max(q.1);
            }
        }
        if lo.is_finite() && x_hi > x_lo {
            let frame = Frame {
                left: LEFT,
                top: y + 18.0,
                width: PLOT_W,
                height: PANEL_H,
                x: (x_lo, x_hi),
                y: (lo - 0.1, hi + 0.1),
            };
            svg.text(
                LEFT,
                y + 12.0,
                "start",
                " font-weight=\"bold\"",
                "RMSE of the Monte Carlo histogram vs samples n (log–log)",
            );
            frame.axes(&mut svg, "log10 n", "log10 RMSE", 1.0, 1.0);
            for s in &series {
                let pts: Vec<_> = s.pts.iter().map(|q| frame.p(q.0, q.1)).collect();
                let dash = if s.dash.is_empty() {
                    String::new()
                } else {
                    format!(" stroke-dasharray=\"{}\"", s.dash)
                };
                svg.polyline(&pts, &s.colour, &format!(" stroke-width=\"1.4\"{dash}"));
            }
            frame.border(&mut svg, "#333333", 1.0);
            let ly = frame.top + frame.height + 44.0;
            let mut lx = LEFT;
            for s in &series {
                let dash = if s.dash.is_empty() {
                    String::new()
                } else {
                    format!(" stroke-dasharray=\"{}\"", s.dash)
                };
                svg.line((lx, ly - 4.0), (lx + 16.0, ly - 4.0), &s.colour, &dash);
                svg.text(lx + 20.0, ly, "start", " font-size=\"10\"", &s.label);
                lx += 180.0;
            }
            y = ly + 10.0;
        }
    }
    svg.h = y + 10.0;
    svg.finish(id, &format!("prediction {}", p.name))
}
