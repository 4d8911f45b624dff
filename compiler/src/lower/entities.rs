//! The map, targets, UAVs (with their guidance), teams, terrain and predictions.

use super::{Frame, Kind, Names, increasing, source_loc};
use crate::cx::{Block, Cx, Lift, Q, head_and_params, sp};
use crate::expr::{self, Leaf};
use crate::limits::{Culprit, MAX_POLYGON_VERTICES, floors};
use crate::units::Dim;
use crate::{Code, Span, error};
use sortie_dsl as ast;
use sortie_dsl::{MapEntry, TargetEntry, UavEntry, Value};
use sortie_plan as plan;

// ------------------------------------------------------------------------------------------------
// Map
// ------------------------------------------------------------------------------------------------

pub(super) fn map(cx: &mut Cx<'_>, frame: &mut Frame, m: &ast::Map) -> Option<plan::ThreatMap> {
    let params: Vec<ast::Param> = m
        .entries
        .iter()
        .filter_map(|e| {
            if let MapEntry::Param(p) = e {
                Some(p.clone())
            } else {
                None
            }
        })
        .collect();
    let b = cx.block(
        "the map",
        sp(m.span),
        &params,
        &["fmax", "fr", "collision", "collision radius"],
    );
    let fr = cx
        .require(&b, "fr", "the map", "fr 0.005 /km^2")
        .and_then(|v| cx.positive(v, Dim::DENSITY, "fr"))
        .and_then(|q| cx.at_least(q, floors::DENSITY_PER_M2, "fr", "/m^2"));
    let fmax = b
        .value("fmax")
        .and_then(|v| cx.positive(v, Dim::DENSITY, "fmax"))
        .and_then(|q| cx.at_least(q, floors::DENSITY_PER_M2, "fmax", "/m^2"));
    if let (Some(fmax), Some(fr)) = (fmax, fr)
        && fmax.v >= fr.v
    {
        cx.push(
            error!(Code::Thresholds, fmax.span, "fmax must be below fr")
                .with_label(fr.span, "fr is given here")
                .with_hint("A1 is f ≤ fmax and A3 is f ≥ fr; the two levels must not cross"),
        );
    }
    frame.fr = fr.map(|q| q.v);
    frame.fmax = fmax.map(|q| q.v);

    let collision = match (b.get("collision"), b.get("collision radius")) {
        (None, None) => Some(None),
        (Some(p), _) | (None, Some(p)) => {
            let (head, sub) = head_and_params(&p.value);
            let what = "collision avoidance";
            let keys: &[&str] = if p.key.node == "collision" {
                &["radius", "form"]
            } else {
                &["form"]
            };
            let sb = cx.block(what, sp(p.span), sub, keys);
            let radius_v = if p.key.node == "collision" {
                cx.require(&sb, "radius", what, "radius 250 m")
            } else {
                head
            };
            let radius = radius_v
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the collision-avoidance radius"));
            let form = match sb.value("form") {
                Some(v) => cx.keyword(v, &["1d", "2d"], "collision form").map(|k| {
                    if k == "1d" {
                        plan::CollisionForm::OneD
                    } else {
                        plan::CollisionForm::TwoD
                    }
                }),
                None => Some(plan::CollisionForm::OneD),
            };
            match (radius, form, fr) {
                (Some(r), Some(form), Some(fr_q)) => {
                    if plan::collision_sigma_m(fr_q.v, r.v, form).is_none() {
                        cx.push(
                            error!(Code::CollisionRadius, r.span, "the collision-avoidance radius {} m is too large for fr", r.v)
                                .with_label(fr_q.span, "fr is given here")
                                .with_hint("Eq. 8.9 has no root σ: use a smaller radius or a smaller fr (docs/algorithms.md, Z-12)"),
                        );
                        None
                    } else {
                        Some(Some(plan::CollisionAvoidance {
                            radius_m: r.v,
                            form,
                        }))
                    }
                }
                _ => None,
            }
        }
    };
    frame.collision = collision.flatten();

    // Sized once: growing a 10,000-threat list by doubling touches about three times its
    // size in fresh pages (issue 16).
    let (n_threats, n_zones) = m.entries.iter().fold((0, 0), |(t, z), e| match e {
        MapEntry::Threat(_) => (t + 1, z),
        MapEntry::Zone(_) => (t, z + 1),
        MapEntry::Param(_) => (t, z),
    });
    let mut threats = Vec::with_capacity(n_threats);
    let mut zones = Vec::with_capacity(n_zones);
    let mut ok = true;
    for e in &m.entries {
        match e {
            MapEntry::Threat(t) => match threat(cx, frame, t) {
                Some(t) => threats.push(t),
                None => ok = false,
            },
            MapEntry::Zone(z) => match zone(cx, frame, z) {
                Some(z) => zones.push(z),
                None => ok = false,
            },
            MapEntry::Param(_) => {}
        }
    }
    let out = plan::ThreatMap {
        fmax_per_m2: frame.fmax,
        fr_per_m2: fr?.v,
        threats,
        zones,
        collision: collision?,
    };
    ok.then_some(out)
}

/// A fixed 2-vector, or keyframes `v at t, v at t, …`.
enum Law2 {
    Fixed([f64; 2]),
    Keys(Vec<plan::Keyframe>),
}

fn law2(
    cx: &mut Cx<'_>,
    frame: &Frame,
    v: &Value,
    dim: Dim,
    what: &str,
    positive: bool,
) -> Option<Law2> {
    let check = |cx: &mut Cx<'_>, p: [f64; 2], span: Span| {
        if positive && !(p[0] > 0.0 && p[1] > 0.0) {
            cx.push(error!(
                Code::NotPositive,
                span, "{what} must be positive in both components"
            ));
            return false;
        }
        // `positive` is a sigma: refuse subnormal and absurdly small ones (an infinite density).
        if positive && p[0].min(p[1]) < floors::SIGMA_M {
            cx.push(
                error!(
                    Code::Resolution,
                    span,
                    "{what} ({:e} m) is below the resolution floor of {:e} m",
                    p[0].min(p[1]),
                    floors::SIGMA_M
                )
                .with_hint("a sigma this small is a typo in the exponent or the unit: write e.g. `(1 km, 1 km)`"),
            );
            return false;
        }
        true
    };
    match v {
        Value::Timed(items, _) => {
            let mut keys = Vec::new();
            let mut times = Vec::new();
            let mut ok = true;
            for it in items {
                let p = cx.point(&it.value, dim, what);
                let t = cx.quantity(&it.at, Dim::TIME, "a keyframe time");
                match (p, t) {
                    (Some((p, span)), Some(t)) => {
                        ok &= check(cx, p, span);
                        ok &= frame.time_in(cx, t, "a keyframe");
                        keys.push(plan::Keyframe { t_s: t.v, value: p });
                        times.push(t);
                    }
                    _ => ok = false,
                }
            }
            ok &= increasing(cx, &times, "keyframe");
            ok.then_some(Law2::Keys(keys))
        }
        other => {
            let (p, span) = cx.point(other, dim, what)?;
            check(cx, p, span).then_some(Law2::Fixed(p))
        }
    }
}

fn threat(cx: &mut Cx<'_>, frame: &Frame, t: &ast::Threat) -> Option<plan::Threat> {
    let name = &t.name.node;
    let what = format!("threat `{name}`");
    let span = sp(t.span);
    let (kind, active) = match t.kind.node {
        ast::ThreatKind::Gaussian => {
            let b = cx.block(
                &what,
                span,
                &t.params,
                &["mean", "sigma", "rotation", "velocity", "active"],
            );
            let mean = cx
                .require(&b, "mean", &what, "mean (0 km, 0 km)")
                .and_then(|v| law2(cx, frame, v, Dim::LENGTH, "the mean", false));
            let sigma = cx
                .require(&b, "sigma", &what, "sigma (1.9 km, 1.8 km)")
                .and_then(|v| law2(cx, frame, v, Dim::LENGTH, "sigma", true));
            let rotation = match b.value("rotation") {
                Some(v) => cx
                    .quantity(v, Dim::ANGLE, "the rotation")
                    .and_then(|q| cx.at_most(q, floors::ANGLE_MAX_RAD, "the rotation", "rad"))
                    .map(|q| q.v),
                None => Some(0.0),
            };
            let velocity = b
                .value("velocity")
                .map(|v| cx.point(v, Dim::SPEED, "the velocity").map(|p| p.0));
            let mean = match (mean?, velocity) {
                (Law2::Fixed(at_m), None) => plan::MeanLaw::Fixed { at_m },
                (Law2::Fixed(at_m), Some(vel)) => plan::MeanLaw::Velocity {
                    at_m,
                    velocity_mps: vel?,
                },
                (Law2::Keys(keys), None) => plan::MeanLaw::Keyframes { keys },
                (Law2::Keys(_), Some(_)) => {
                    let p = b.get("velocity")?;
                    cx.push(error!(Code::DuplicateSetting, sp(p.key.span), "{what} has both mean keyframes and a velocity"; hint: "use one: keyframes, or a fixed mean with a velocity"));
                    return None;
                }
            };
            let sigma = match sigma? {
                Law2::Fixed(sigma_m) => plan::SigmaLaw::Fixed { sigma_m },
                Law2::Keys(keys) => plan::SigmaLaw::Keyframes { keys },
            };
            let active = b
                .value("active")
                .map(|v| frame.window(cx, v, "the activity window"));
            (
                plan::ThreatKind::Gaussian {
                    mean,
                    sigma,
                    rotation_rad: rotation?,
                },
                active,
            )
        }
        ast::ThreatKind::Uniform => {
            let b = cx.block(&what, span, &t.params, &["x", "y", "active"]);
            let x = cx
                .require(&b, "x", &what, "x 5 km .. 8 km")
                .and_then(|v| cx.range(v, Dim::LENGTH, "the x range", false));
            let y = cx
                .require(&b, "y", &what, "y -2 km .. 1 km")
                .and_then(|v| cx.range(v, Dim::LENGTH, "the y range", false));
            let active = b
                .value("active")
                .map(|v| frame.window(cx, v, "the activity window"));
            let ((x0, x1), (y0, y1)) = (x?, y?);
            (
                plan::ThreatKind::Uniform {
                    x_min_m: x0.v,
                    x_max_m: x1.v,
                    y_min_m: y0.v,
                    y_max_m: y1.v,
                },
                active,
            )
        }
    };
    Some(plan::Threat {
        name: name.clone(),
        kind,
        active: active.lift()?,
    })
}

fn zone(cx: &mut Cx<'_>, frame: &Frame, z: &ast::Zone) -> Option<plan::Zone> {
    let name = &z.name.node;
    let what = format!("zone `{name}`");
    let span = sp(z.span);
    let (shape, active) = match z.shape.node {
        ast::ZoneShape::Polygon => {
            let b = cx.block(&what, span, &z.params, &["vertices", "margin", "active"]);
            let verts = cx
                .require(
                    &b,
                    "vertices",
                    &what,
                    "[(0 km, 0 km), (1 km, 0 km), (0 km, 1 km)]",
                )
                .and_then(|v| {
                    let items = cx.list(v, "the vertices")?;
                    let pts: Vec<Option<([f64; 2], Span)>> = items
                        .iter()
                        .map(|i| cx.point(i, Dim::LENGTH, "a vertex"))
                        .collect();
                    let pts: Vec<([f64; 2], Span)> = pts.into_iter().collect::<Option<_>>()?;
                    polygon_is_simple(cx, &pts, sp(v.span()))
                        .then(|| pts.into_iter().map(|p| p.0).collect())
                });
            let active = b
                .value("active")
                .map(|v| frame.window(cx, v, "the activity window"));
            (
                verts.map(|vertices_m| plan::Shape::Polygon { vertices_m }),
                active,
            )
        }
        ast::ZoneShape::Circle => {
            let b = cx.block(
                &what,
                span,
                &z.params,
                &["center", "centre", "radius", "margin", "active"],
            );
            let center_v = b.value("center").or(b.value("centre"));
            if center_v.is_none() {
                cx.push(error!(Code::Missing, span, "{what} needs `center`"; hint: "add e.g. `center (1 km, 2 km)`"));
            }
            let center = center_v.and_then(|v| cx.point(v, Dim::LENGTH, "the center"));
            let radius = cx
                .require(&b, "radius", &what, "radius 500 m")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the radius"));
            let active = b
                .value("active")
                .map(|v| frame.window(cx, v, "the activity window"));
            let shape = match (center, radius) {
                (Some((c, _)), Some(r)) => Some(plan::Shape::Circle {
                    center_m: c,
                    radius_m: r.v,
                }),
                _ => None,
            };
            (shape, active)
        }
    };
    let margin = match Block::quiet(&z.params).value("margin") {
        Some(v) => cx
            .non_negative(v, Dim::LENGTH, "the zone margin")
            .map(|q| q.v),
        None => Some(plan::DEFAULT_ZONE_MARGIN_M),
    };
    Some(plan::Zone {
        name: name.clone(),
        shape: shape?,
        active: active.lift()?,
        margin_m: margin?,
    })
}

/// At least 3 distinct vertices, non-zero area, no two non-adjacent edges touching.
fn polygon_is_simple(cx: &mut Cx<'_>, pts: &[([f64; 2], Span)], span: Span) -> bool {
    let n = pts.len();
    if n > MAX_POLYGON_VERTICES {
        // The simplicity test below is quadratic: refuse before it runs.
        cx.push(
            error!(
                Code::TooManyVertices,
                span,
                "this polygon has {n} vertices, more than the limit of {MAX_POLYGON_VERTICES}"
            )
            .with_hint("simplify the outline, or split it into several zones"),
        );
        return false;
    }
    if n < 3 {
        cx.push(error!(
            Code::BadPolygon,
            span, "a polygon needs at least 3 vertices, found {n}"
        ));
        return false;
    }
    for i in 0..n {
        let j = (i + 1) % n;
        if pts[i].0 == pts[j].0 {
            cx.push(
                error!(
                    Code::BadPolygon,
                    pts[j].1, "this vertex repeats the one before it"
                )
                .with_label(pts[i].1, "the same point"),
            );
            return false;
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let adjacent = j == i + 1 || (i == 0 && j == n - 1);
            if adjacent {
                continue;
            }
            let (a, b) = (pts[i].0, pts[(i + 1) % n].0);
            let (c, d) = (pts[j].0, pts[(j + 1) % n].0);
            if segments_touch(a, b, c, d) {
                cx.push(
                    error!(
                        Code::BadPolygon,
                        pts[j].1,
                        "the polygon crosses itself: edge {} meets edge {}",
                        j + 1,
                        i + 1
                    )
                    .with_label(pts[i].1, "the other edge starts here")
                    .with_hint("list the vertices in order around the boundary"),
                );
                return false;
            }
        }
    }
    let area2: f64 = (0..n)
        .map(|i| {
            let (a, b) = (pts[i].0, pts[(i + 1) % n].0);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum();
    if area2 == 0.0 {
        cx.push(error!(
            Code::BadPolygon,
            span, "the polygon has zero area (its vertices are collinear)"
        ));
        return false;
    }
    true
}

fn segments_touch(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        let v = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
        if v > 0.0 {
            1
        } else if v < 0.0 {
            -1
        } else {
            0
        }
    };
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    let (o1, o2, o3, o4) = (
        orient(a, b, c),
        orient(a, b, d),
        orient(c, d, a),
        orient(c, d, b),
    );
    if o1 != o2 && o3 != o4 {
        return true;
    }
    (o1 == 0 && on(a, b, c))
        || (o2 == 0 && on(a, b, d))
        || (o3 == 0 && on(c, d, a))
        || (o4 == 0 && on(c, d, b))
}

// ------------------------------------------------------------------------------------------------
// Targets
// ------------------------------------------------------------------------------------------------

/// A motion law of `t`, dimension-checked.
fn law(cx: &mut Cx<'_>, l: &ast::Law) -> Option<plan::Expr> {
    let (want, what) = match l.var.node {
        ast::LawVar::Speed => (Dim::SPEED, "a speed law"),
        ast::LawVar::Heading => (Dim::ANGLE, "a heading law"),
    };
    if l.arg.node != "t" {
        cx.push(error!(Code::UnknownName, sp(l.arg.span), "a motion law is a function of `t`, found `{}`", l.arg.node; hint: "write `speed(t) = …`"));
        return None;
    }
    let mut leaf = |_: &mut Cx<'_>, _: &ast::Expr| Leaf::Pass;
    let typed = expr::lower::<plan::Expr>(cx, &l.expr, &mut leaf, &[])?;
    if !crate::cx::compatible(typed.dim, want) {
        let mut d = crate::cx::mismatch(typed.span, want, typed.dim, what);
        if want == Dim::SPEED {
            d = d.with_hint("multiply by a speed, e.g. `1000 m/s * (…)`");
        }
        cx.push(d);
        return None;
    }
    Some(typed.node)
}

fn laws(
    cx: &mut Cx<'_>,
    laws: &[&ast::Law],
    span: Span,
    what: &str,
) -> Option<(plan::Expr, plan::Expr)> {
    let mut speed = None;
    let mut heading = None;
    let mut ok = true;
    for l in laws {
        let slot = match l.var.node {
            ast::LawVar::Speed => &mut speed,
            ast::LawVar::Heading => &mut heading,
        };
        if slot.is_some() {
            cx.push(error!(
                Code::DuplicateSetting,
                sp(l.span),
                "{what} has two laws for the same variable"
            ));
            ok = false;
            continue;
        }
        *slot = Some(law(cx, l));
    }
    if speed.is_none() {
        cx.push(error!(
            Code::Missing,
            span, "{what} needs a `speed(t) = …` law"
        ));
    }
    if heading.is_none() {
        cx.push(error!(
            Code::Missing,
            span, "{what} needs a `heading(t) = …` law"
        ));
    }
    let (s, h) = (speed??, heading??);
    ok.then_some((s, h))
}

/// Check a phase's laws over `[t0, t1]` ([`crate::domain`]): `E0506` where one is not finite,
/// `W0501` where the speed goes negative. `false` on an error.
fn law_domains(
    cx: &mut Cx<'_>,
    ph: &plan::LawPhase,
    src: &[&ast::Law],
    t0: f64,
    t1: f64,
    what: &str,
) -> bool {
    use crate::domain::{Fault, first_fault};
    let mut ok = true;
    for l in src {
        let (law, speed, noun) = match l.var.node {
            ast::LawVar::Speed => (&ph.speed, true, "speed"),
            ast::LawVar::Heading => (&ph.heading, false, "heading"),
        };
        match first_fault(law, &l.expr, t0, t1, speed) {
            None => {}
            Some(Fault::NotFinite { t, span, what: w }) => {
                ok = false;
                cx.push(
                    error!(
                        Code::LawDomain,
                        sp(span),
                        "the {noun} law of {what} is not finite from t = {t:.6} s: {w}"
                    )
                    .with_label(
                        Span::new(l.span.start as usize, l.expr.span().end as usize),
                        format!("this law applies over {t0} s .. {t1} s"),
                    )
                    .with_hint("keep the argument in its domain over the whole phase, e.g. `sqrt(max(0, …))`, or end the phase earlier"),
                );
            }
            Some(Fault::Negative { t, value }) => cx.push(
                crate::Diagnostic::warning(
                    Code::NegativeSpeed,
                    sp(l.expr.span()),
                    format!(
                        "the speed law of {what} is negative ({value:.6} m/s) from t = {t:.6} s; the target is flown at 0 m/s there"
                    ),
                )
                .with_hint("write the floor into the law if it is meant: `max(0 m/s, …)`"),
            ),
        }
    }
    ok
}

pub(super) fn target(cx: &mut Cx<'_>, frame: &Frame, t: &ast::Target) -> Option<plan::Target> {
    let name = &t.name.node;
    let what = format!("target `{name}`");
    let span = sp(t.span);
    let params: Vec<ast::Param> = t
        .entries
        .iter()
        .filter_map(|e| {
            if let TargetEntry::Param(p) = e {
                Some(p.clone())
            } else {
                None
            }
        })
        .collect();
    let b = cx.block(&what, span, &params, &["start", "waypoints"]);
    let top: Vec<&ast::Law> = t
        .entries
        .iter()
        .filter_map(|e| {
            if let TargetEntry::Law(l) = e {
                Some(l)
            } else {
                None
            }
        })
        .collect();
    let phases: Vec<&ast::Phase> = t
        .entries
        .iter()
        .filter_map(|e| {
            if let TargetEntry::Phase(p) = e {
                Some(p)
            } else {
                None
            }
        })
        .collect();

    // start (x, y) [heading H | bearing B] [speed V]: heading and speed are informational (the
    // laws decide the motion) but still checked.
    let start = b.value("start").and_then(|v| {
        let (head, sub) = head_and_params(v);
        let sb = cx.block(
            "the start",
            sp(v.span()),
            sub,
            &["heading", "bearing", "speed"],
        );
        if sb.has("heading") || sb.has("bearing") {
            cx.heading(&sb, "the start");
        }
        if let Some(s) = sb.value("speed") {
            cx.non_negative(s, Dim::SPEED, "the start speed");
        }
        let (p, ps) = cx.point(head?, Dim::LENGTH, "the start position")?;
        frame
            .inside(cx, p, ps, &format!("the start of {what}"))
            .then_some(p)
    });

    let motion = if let Some(wv) = b.value("waypoints") {
        if !top.is_empty() || !phases.is_empty() {
            cx.push(error!(Code::DuplicateSetting, sp(b.get("waypoints")?.key.span), "{what} has both waypoints and motion laws"; hint: "use one of them"));
            return None;
        }
        let mut points = Vec::new();
        let mut times = Vec::new();
        let items: Vec<&ast::Timed> = match wv {
            Value::Timed(items, _) => items.iter().collect(),
            Value::List(items, _) => {
                let mut out = Vec::new();
                for i in items {
                    match i {
                        Value::Timed(ts, _) => out.extend(ts.iter()),
                        other => {
                            cx.push(error!(
                                Code::Missing,
                                sp(other.span()),
                                "a target waypoint needs a time: `(x, y) at t`"
                            ));
                            return None;
                        }
                    }
                }
                out
            }
            other => {
                cx.push(error!(
                    Code::DimensionMismatch,
                    sp(other.span()),
                    "expected timed waypoints `[(x, y) at t, …]`"
                ));
                return None;
            }
        };
        let mut ok = true;
        for it in items {
            let p = cx.point(&it.value, Dim::LENGTH, "a waypoint");
            let tq = cx.quantity(&it.at, Dim::TIME, "a waypoint time");
            match (p, tq) {
                (Some((p, ps)), Some(tq)) => {
                    ok &= frame.time_in(cx, tq, "a waypoint");
                    ok &= frame.inside(cx, p, ps, &format!("a waypoint of {what}"));
                    points.push(plan::TimedPoint { t_s: tq.v, at_m: p });
                    times.push(tq);
                }
                _ => ok = false,
            }
        }
        ok &= increasing(cx, &times, "waypoint");
        if points.is_empty() {
            cx.push(error!(
                Code::Missing,
                sp(wv.span()),
                "{what} needs at least one waypoint"
            ));
            ok = false;
        }
        if ok && start.is_none() && b.value("start").is_none() {
            let first = points[0].at_m;
            frame.inside(cx, first, sp(wv.span()), &format!("the start of {what}"));
        }
        ok.then_some(plan::TargetMotion::Waypoints { points })?
    } else {
        let mut out = Vec::new();
        let mut froms: Vec<Q> = Vec::new();
        let first = laws(cx, &top, span, &what);
        let mut ok = first.is_some();
        if let Some((speed, heading)) = first {
            out.push(plan::LawPhase {
                from_s: 0.0,
                speed,
                heading,
            });
        }
        froms.push(Q { v: 0.0, span });
        let mut phase_laws: Vec<Vec<&ast::Law>> = Vec::new();
        for ph in &phases {
            let from = cx.quantity(&ph.from, Dim::TIME, "a phase start");
            let ph_laws: Vec<&ast::Law> = ph.laws.iter().collect();
            phase_laws.push(ph_laws.clone());
            let l = laws(cx, &ph_laws, sp(ph.span), "a motion phase");
            match (from, l) {
                (Some(f), Some((speed, heading))) => {
                    ok &= frame.time_in(cx, f, "a motion phase");
                    froms.push(f);
                    out.push(plan::LawPhase {
                        from_s: f.v,
                        speed,
                        heading,
                    });
                }
                _ => ok = false,
            }
        }
        ok &= increasing(cx, &froms, "motion phase");
        if ok && let Some(d) = frame.duration {
            let asts: Vec<&[&ast::Law]> = std::iter::once(top.as_slice())
                .chain(phase_laws.iter().map(Vec::as_slice))
                .collect();
            for (k, (ph, src_laws)) in out.iter().zip(&asts).enumerate() {
                let t1 = out.get(k + 1).map_or(d, |n| n.from_s);
                ok &= law_domains(cx, ph, src_laws, ph.from_s, t1, &what);
            }
        }
        ok.then_some(plan::TargetMotion::Laws { phases: out })?
    };
    let start_m = match (&motion, start) {
        (_, Some(p)) => p,
        (plan::TargetMotion::Waypoints { points }, None) => points[0].at_m,
        (plan::TargetMotion::Laws { .. }, None) => {
            if b.value("start").is_none() {
                cx.push(error!(Code::Missing, span, "{what} needs `start`"; hint: "add e.g. `start (7 km, -13 km) heading 97.4 deg`"));
            }
            return None;
        }
    };
    Some(plan::Target {
        name: name.clone(),
        start_m,
        motion,
    })
}

// ------------------------------------------------------------------------------------------------
// UAVs
// ------------------------------------------------------------------------------------------------

const UAV_KEYS: &[&str] = &[
    "start",
    "speed",
    "accel",
    "turn rate",
    "response",
    "sensor",
    "link",
    "estimator",
    "lost at",
];

pub(super) fn uav(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    u: &ast::Uav,
) -> Option<plan::Vehicle> {
    let name = &u.name.node;
    let what = format!("UAV `{name}`");
    let span = sp(u.span);
    let params: Vec<ast::Param> = u
        .entries
        .iter()
        .filter_map(|e| {
            if let UavEntry::Param(p) = e {
                Some(p.clone())
            } else {
                None
            }
        })
        .collect();
    let b = cx.block(&what, span, &params, UAV_KEYS);

    let speed = cx
        .require(&b, "speed", &what, "speed 72 km/h .. 180 km/h")
        .and_then(|v| cx.range(v, Dim::SPEED, "the speed range", false));
    if let Some((lo, _)) = speed
        && lo.v < 0.0
    {
        cx.push(error!(
            Code::OutOfRange,
            lo.span, "the minimum speed must not be negative"
        ));
    }
    let accel = cx
        .require(&b, "accel", &what, "accel -2 m/s^2 .. 2 m/s^2")
        .and_then(|v| {
            let Value::Range(..) = v else {
                return cx.range(v, Dim::ACCEL, "the acceleration range", false);
            };
            let Value::Range(a, c, rs) = v else {
                unreachable!()
            };
            let lo = cx.quantity(a, Dim::ACCEL, "the acceleration range");
            let hi = cx.quantity(c, Dim::ACCEL, "the acceleration range");
            let (lo, hi) = (lo?, hi?);
            if !(lo.v < 0.0 && hi.v > 0.0) {
                cx.push(
                    error!(
                        Code::AccelRange,
                        sp(*rs),
                        "acceleration limits must satisfy amin < 0 < amax, found {} .. {} m/s^2",
                        lo.v,
                        hi.v
                    )
                    .with_hint("e.g. `accel -2 m/s^2 .. 2 m/s^2` (docs/algorithms.md, Z-3)"),
                );
                return None;
            }
            Some((lo, hi))
        });
    let turn = cx
        .require(&b, "turn rate", &what, "turn rate 10 deg/s")
        .and_then(|v| cx.positive(v, Dim::TURN_RATE, "the turn rate"));

    let start = cx
        .require(
            &b,
            "start",
            &what,
            "start (8 km, -14 km) heading 60 deg speed 144 km/h",
        )
        .and_then(|v| {
            let (head, sub) = head_and_params(v);
            let sb = cx.block(
                "the start",
                sp(v.span()),
                sub,
                &["heading", "bearing", "speed", "alt"],
            );
            let heading = cx.heading(&sb, "the start");
            let sp_q = cx
                .require(&sb, "speed", "the start", "speed 144 km/h")
                .and_then(|s| cx.non_negative(s, Dim::SPEED, "the start speed"));
            let alt = sb
                .value("alt")
                .map(|a| cx.non_negative(a, Dim::LENGTH, "the altitude").map(|q| q.v));
            let Some(head) = head else {
                cx.push(error!(
                    Code::Missing,
                    sp(v.span()),
                    "the start needs a position `(x, y)`"
                ));
                return None;
            };
            let at = cx.point(head, Dim::LENGTH, "the start position");
            let (at, ps) = at?;
            let inside = frame.inside(cx, at, ps, &format!("the start of {what}"));
            if let (Some(s), Some((lo, hi))) = (sp_q, speed)
                && (s.v < lo.v || s.v > hi.v)
            {
                cx.push(
                    error!(
                        Code::OutOfRange,
                        s.span,
                        "the start speed {} m/s is outside the speed limits {} .. {} m/s",
                        s.v,
                        lo.v,
                        hi.v
                    )
                    .with_label(lo.span.to(hi.span), "limits given here"),
                );
                return None;
            }
            inside.then_some(plan::StartState {
                at_m: at,
                alt_m: alt.lift()?,
                heading_rad: heading?,
                speed_mps: sp_q?.v,
            })
        });

    let response = match b.value("response") {
        None => Some(plan::Response {
            heading_tau_s: 0.5,
            speed_tau_s: 0.01,
        }),
        Some(v) => {
            let (_, sub) = head_and_params(v);
            let rb = cx.block("the response", sp(v.span()), sub, &["heading", "speed"]);
            let h = match rb.value("heading") {
                Some(x) => cx
                    .positive(x, Dim::TIME, "the heading time constant")
                    .map(|q| q.v),
                None => Some(0.5),
            };
            let s = match rb.value("speed") {
                Some(x) => cx
                    .positive(x, Dim::TIME, "the speed time constant")
                    .map(|q| q.v),
                None => Some(0.01),
            };
            Some(plan::Response {
                heading_tau_s: h?,
                speed_tau_s: s?,
            })
        }
    };

    let sensor = b.value("sensor").map(|v| {
        let (_, sub) = head_and_params(v);
        let sb = cx.block("the sensor", sp(v.span()), sub, &["range", "noise"]);
        let r = cx
            .require(&sb, "range", "the sensor", "range 2 km")
            .and_then(|x| cx.positive(x, Dim::LENGTH, "the sensor range"));
        let n = cx
            .require(&sb, "noise", "the sensor", "noise 50 m")
            .and_then(|x| cx.non_negative(x, Dim::LENGTH, "the sensor noise"));
        Some(plan::Sensor {
            range_m: r?.v,
            noise_m: n?.v,
        })
    });
    let link = b.value("link").map(|v| {
        let (_, sub) = head_and_params(v);
        let lb = cx.block("the link", sp(v.span()), sub, &["range", "delay"]);
        let r = cx
            .require(&lb, "range", "the link", "range 4 km")
            .and_then(|x| cx.positive(x, Dim::LENGTH, "the link range"));
        let d = match lb.value("delay") {
            None => Some(1),
            Some(x) => delay_steps(cx, frame, x),
        };
        Some(plan::Link {
            range_m: r?.v,
            delay_steps: d?,
        })
    });

    let guidances: Vec<&ast::Guidance> = u
        .entries
        .iter()
        .filter_map(|e| {
            if let UavEntry::Guidance(g) = e {
                Some(g)
            } else {
                None
            }
        })
        .collect();
    for extra in guidances.iter().skip(1) {
        cx.push(
            error!(
                Code::DuplicateSetting,
                sp(extra.span),
                "{what} has more than one guidance block"
            )
            .with_label(sp(guidances[0].span), "first here"),
        );
    }
    let vmin = speed.map(|(lo, _)| lo.v);
    let guidance = match guidances.first() {
        Some(g) => super::rules::guidance(cx, frame, names, g, vmin),
        None => {
            cx.push(error!(Code::Missing, span, "{what} needs a `guidance` block"; hint: "add e.g. `guidance gradient {{ track convoy  proximity 1.5 km  hdc 45 deg  gains ch7 }}`"));
            None
        }
    };

    let tracks = matches!(
        &guidance,
        Some(
            plan::Guidance::PointSearch(_)
                | plan::Guidance::Gradient(_)
                | plan::Guidance::Standoff(_)
                | plan::Guidance::Cmommt(_)
        )
    );
    let estimator = match b.value("estimator") {
        None => Some(if tracks {
            plan::Estimator::Position { window: 50 }
        } else {
            plan::Estimator::Truth
        }),
        Some(v) => estimator(cx, v),
    };

    let ((lo, hi), (alo, ahi)) = (speed?, accel?);
    Some(plan::Vehicle {
        name: name.clone(),
        start: start?,
        limits: plan::Limits {
            speed_min_mps: lo.v,
            speed_max_mps: hi.v,
            accel_min_mps2: alo.v,
            accel_max_mps2: ahi.v,
            turn_rate_radps: turn?.v,
        },
        response: response?,
        sensor: sensor.lift()?,
        link: link.lift()?,
        estimator: estimator?,
        guidance: guidance?,
    })
}

/// `delay 1 step`, `delay 2 steps`, `delay 0`, or a time that is a whole number of steps.
fn delay_steps(cx: &mut Cx<'_>, frame: &Frame, v: &Value) -> Option<u32> {
    if let Value::Quantity(q) = v
        && matches!(q.unit.node.as_str(), "step" | "steps")
    {
        let n = q.number.value();
        if n.fract() == 0.0 && (0.0..=1e6).contains(&n) {
            return Some(n as u32);
        }
        cx.push(error!(
            Code::OutOfRange,
            sp(q.span),
            "the link delay must be a whole number of steps"
        ));
        return None;
    }
    if let Value::Number(_) = v {
        return cx
            .integer(v, 0, 1_000_000, "the link delay (in steps)")
            .map(|n| n as u32);
    }
    let t = cx.non_negative(v, Dim::TIME, "the link delay")?;
    let step = frame.step?;
    let n = t.v / step;
    if (n - n.round()).abs() > 1e-9 * n.max(1.0) {
        cx.push(error!(Code::OutOfRange, t.span, "the link delay {} s is not a whole number of steps ({} s)", t.v, step; hint: "links deliver at guidance updates; write e.g. `delay 1 step`"));
        return None;
    }
    Some(n.round() as u32)
}

fn estimator(cx: &mut Cx<'_>, v: &Value) -> Option<plan::Estimator> {
    let (head, sub) = head_and_params(v);
    let Some(head) = head else {
        cx.push(error!(
            Code::Missing,
            sp(v.span()),
            "the estimator needs a kind: truth, heading-speed, position or bearings"
        ));
        return None;
    };
    let kind = cx.keyword(
        head,
        &["truth", "heading-speed", "position", "bearings"],
        "estimator",
    )?;
    match kind {
        "truth" => {
            cx.block("the truth estimator", sp(v.span()), sub, &[]);
            Some(plan::Estimator::Truth)
        }
        "heading-speed" => {
            let eb = cx.block("the heading-speed estimator", sp(v.span()), sub, &["batch"]);
            let n = match eb.value("batch") {
                Some(x) => cx.integer(x, 3, 100_000, "the batch size")?,
                None => 10,
            };
            Some(plan::Estimator::HeadingSpeed { batch: n as u32 })
        }
        "bearings" => {
            let eb = cx.block("the bearings estimator", sp(v.span()), sub, &["noise", "q"]);
            // Defaults: 1° of bearing noise; q = 1 m²/s³ (a target manoeuvring at about
            // 1 m/s² over a few seconds). Neither is given by [D] §3.1.
            // Both read before either error returns, so every mistake is reported.
            let noise = match eb.value("noise") {
                Some(x) => cx.positive(x, Dim::ANGLE, "the bearing noise").map(|q| q.v),
                None => Some(1f64.to_radians()),
            };
            const PSD: Dim = Dim {
                length: 2,
                time: -3,
                angle: 0,
            };
            let q = match eb.value("q") {
                Some(x) => cx
                    .positive(x, PSD, "the process noise spectral density")
                    .map(|q| q.v),
                None => Some(1.0),
            };
            Some(plan::Estimator::Bearings {
                noise_rad: noise?,
                q_m2ps3: q?,
            })
        }
        _ => {
            let eb = cx.block("the position estimator", sp(v.span()), sub, &["window"]);
            let n = match eb.value("window") {
                Some(x) => cx.integer(x, 3, 100_000, "the window size")?,
                None => 50,
            };
            Some(plan::Estimator::Position { window: n as u32 })
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Teams
// ------------------------------------------------------------------------------------------------

pub(super) fn members(
    cx: &mut Cx<'_>,
    names: &Names,
    v: &Value,
    kind: Kind,
) -> Option<Vec<String>> {
    let items = cx.list(v, "the members")?;
    let mut out = Vec::new();
    let mut ok = true;
    for i in items {
        match cx.ident(i, "a member") {
            Some(id) => match names.resolve(cx, id, &[kind]) {
                Some(n) if out.contains(&n) => {
                    cx.push(error!(
                        Code::DuplicateName,
                        sp(id.span),
                        "`{n}` is listed twice"
                    ));
                    ok = false;
                }
                Some(n) => out.push(n),
                None => ok = false,
            },
            None => ok = false,
        }
    }
    ok.then_some(out)
}

pub(super) fn orbit_direction(cx: &mut Cx<'_>, v: Option<&Value>) -> Option<plan::OrbitDirection> {
    match v {
        None => Some(plan::OrbitDirection::CounterClockwise),
        Some(v) => cx.keyword(v, &["ccw", "cw"], "orbit direction").map(|k| {
            if k == "cw" {
                plan::OrbitDirection::Clockwise
            } else {
                plan::OrbitDirection::CounterClockwise
            }
        }),
    }
}

pub(super) fn team(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    t: &ast::Team,
) -> Option<plan::Team> {
    let name = &t.name.node;
    let what = format!("team `{name}`");
    let span = sp(t.span);
    let target_of = |cx: &mut Cx<'_>, v: &Value| {
        cx.ident(v, "the target")
            .and_then(|i| names.resolve(cx, i, &[Kind::Target]))
    };
    let (members_v, kind) = match t.kind.node {
        ast::TeamKind::CooperativeTracking => {
            let b = cx.block_rep(
                &what,
                span,
                &t.params,
                &[
                    "members",
                    "track",
                    "mode",
                    "ktc",
                    "alpha",
                    "formation angle",
                    "radius step",
                    "gradient threshold",
                    "small disk",
                    "pdf subset",
                    "disk",
                ],
                &["disk"],
            );
            let track = cx
                .require(&b, "track", &what, "track convoy")
                .and_then(|v| target_of(cx, v));
            let mode = match b.value("mode") {
                None => Some(plan::CoopMode::Cooperative),
                Some(v) => cx
                    .keyword(v, &["cooperative", "centred", "side-by-side"], "mode")
                    .map(|k| match k {
                        "cooperative" => plan::CoopMode::Cooperative,
                        "centred" => plan::CoopMode::Centred,
                        _ => plan::CoopMode::SideBySide,
                    }),
            };
            let ktc = cx
                .require(&b, "ktc", &what, "ktc 0.5")
                .and_then(|v| cx.number_in(v, 0.0, 1.0, "ktc"));
            let alpha = cx
                .require(&b, "alpha", &what, "alpha 1")
                .and_then(|v| cx.positive(v, Dim::NONE, "alpha"));
            let angle = cx
                .require(&b, "formation angle", &what, "formation angle 0 deg")
                .and_then(|v| cx.quantity(v, Dim::ANGLE, "the formation angle"));
            let rstep = cx
                .require(&b, "radius step", &what, "radius step 10 m")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the radius step"));
            let gthr = cx
                .require(&b, "gradient threshold", &what, "gradient threshold 1e-6")
                .and_then(|v| {
                    let q = cx.quantity(v, Dim::NONE, "the gradient threshold")?;
                    if q.v < 0.0 {
                        cx.push(error!(
                            Code::OutOfRange,
                            q.span, "the gradient threshold must not be negative"
                        ));
                        return None;
                    }
                    Some(q)
                });
            let small = cx
                .require(&b, "small disk", &what, "small disk 50 m")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the small disk radius"));
            let subset = match b.value("pdf subset") {
                None => Some(true),
                Some(v) => cx
                    .keyword(v, &["on", "off"], "pdf subset")
                    .map(|k| k == "on"),
            };
            let mut disks = Vec::new();
            let mut ok = true;
            for p in b.all("disk") {
                match disk(cx, names, p, mode) {
                    Some(d) => disks.push(d),
                    None => ok = false,
                }
            }
            let members_v = b.value("members");
            if let Some(v) = members_v
                && let Some(ms) = members(cx, names, v, Kind::Uav)
            {
                for m in &ms {
                    if ok && !disks.iter().any(|d: &plan::CoopMember| &d.vehicle == m) {
                        cx.push(error!(Code::Missing, sp(v.span()), "member `{m}` of {what} has no `disk`"; hint: "add `disk {m} init 1.1 km min 5 m max 1.7 km overlap 5 m`"));
                        ok = false;
                    }
                }
                for d in &disks {
                    if !ms.contains(&d.vehicle) {
                        cx.push(error!(
                            Code::UnknownName,
                            sp(v.span()),
                            "`{}` has a disk but is not a member of {what}",
                            d.vehicle
                        ));
                        ok = false;
                    }
                }
            }
            let kind = (|| {
                Some(plan::TeamKind::CoopTracking(plan::CoopTracking {
                    target: track?,
                    mode: mode?,
                    k_tc: ktc?.v,
                    alpha: alpha?.v,
                    formation_angle_rad: angle?.v,
                    radius_step_m: rstep?.v,
                    gradient_threshold: gthr?.v,
                    small_disk_m: small?.v,
                    pdf_subset: subset?,
                    members: if ok { disks } else { return None },
                }))
            })();
            (
                cx.require(&b, "members", &what, "members [hawk, kite]")
                    .cloned(),
                kind,
            )
        }
        ast::TeamKind::Rendezvous => {
            let b = cx.block(
                &what,
                span,
                &t.params,
                &["members", "at", "time", "proximity", "replan"],
            );
            let at = cx
                .require(&b, "at", &what, "at (-4 km, 14 km)")
                .and_then(|v| cx.point(v, Dim::LENGTH, "the rendezvous point"))
                .filter(|(p, s)| frame.inside(cx, *p, *s, "the rendezvous point"));
            let time = cx.require(&b, "time", &what, "time 1000 s").and_then(|v| {
                let q = cx.positive(v, Dim::TIME, "the rendezvous time")?;
                frame.time_in(cx, q, "the rendezvous").then_some(q)
            });
            let prox = cx
                .require(&b, "proximity", &what, "proximity 100 m")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the proximity"));
            let replan = cx
                .require(&b, "replan", &what, "replan 75 s")
                .and_then(|v| cx.positive(v, Dim::TIME, "the replanning period"));
            let kind = (|| {
                Some(plan::TeamKind::Rendezvous(plan::Rendezvous {
                    at_m: at?.0,
                    time_s: time?.v,
                    proximity_m: prox?.v,
                    replan_s: replan?.v,
                    loc: Some(source_loc(cx, t.span)),
                }))
            })();
            (
                cx.require(&b, "members", &what, "members [a, b, c]")
                    .cloned(),
                kind,
            )
        }
        ast::TeamKind::Standoff => {
            let b = cx.block(
                &what,
                span,
                &t.params,
                &["members", "track", "radius", "direction", "phase gain"],
            );
            let track = cx
                .require(&b, "track", &what, "track convoy")
                .and_then(|v| target_of(cx, v));
            let radius = cx
                .require(&b, "radius", &what, "radius 1 km")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the stand-off radius"));
            let dir = orbit_direction(cx, b.value("direction"));
            let gain = cx
                .require(&b, "phase gain", &what, "phase gain 0.5")
                .and_then(|v| cx.positive(v, Dim::NONE, "the phase gain"));
            let kind = (|| {
                Some(plan::TeamKind::StandoffGroup(plan::StandoffGroup {
                    target: track?,
                    radius_m: radius?.v,
                    direction: dir?,
                    phase_gain: gain?.v,
                }))
            })();
            (
                cx.require(&b, "members", &what, "members [a, b]").cloned(),
                kind,
            )
        }
        ast::TeamKind::Observation => {
            let b = cx.block(
                &what,
                span,
                &t.params,
                &["members", "targets", "behaviour", "predictive range"],
            );
            let targets = cx
                .require(&b, "targets", &what, "targets [t1, t2]")
                .and_then(|v| members(cx, names, v, Kind::Target));
            let behaviour = cx
                .require(&b, "behaviour", &what, "behaviour a-cmommt")
                .and_then(|v| {
                    cx.keyword(
                        v,
                        &["a-cmommt", "b-cmommt", "assignment"],
                        "observation behaviour",
                    )
                    .map(|k| match k {
                        "a-cmommt" => plan::ObservationBehaviour::ACmommt,
                        "b-cmommt" => plan::ObservationBehaviour::BCmommt,
                        _ => plan::ObservationBehaviour::Assignment,
                    })
                });
            let range = cx
                .require(&b, "predictive range", &what, "predictive range 5 km")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the predictive range"));
            let kind = (|| {
                Some(plan::TeamKind::Observation(plan::Observation {
                    targets: targets?,
                    behaviour: behaviour?,
                    predictive_range_m: range?.v,
                }))
            })();
            (
                cx.require(&b, "members", &what, "members [a, b]").cloned(),
                kind,
            )
        }
        ast::TeamKind::Hierarchy => {
            let b = cx.block(
                &what,
                span,
                &t.params,
                &["members", "communication range", "tasks", "proximity"],
            );
            let range = cx
                .require(&b, "communication range", &what, "communication range 4 km")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the communication range"));
            let tasks = super::rules::waypoint_list(
                cx,
                frame,
                &b,
                &what,
                "tasks",
                "tasks [(2 km, 1 km), (-3 km, 4 km)]",
            );
            let kind = (|| {
                Some(plan::TeamKind::Hierarchy(plan::Hierarchy {
                    comm_range_m: range?.v,
                    tasks: tasks?,
                    losses: Vec::new(),
                }))
            })();
            (
                cx.require(&b, "members", &what, "members [a, b, c]")
                    .cloned(),
                kind,
            )
        }
    };
    let members = members_v.and_then(|v| {
        let ms = members(cx, names, &v, Kind::Uav)?;
        if ms.is_empty() {
            cx.push(error!(
                Code::Missing,
                sp(v.span()),
                "{what} needs at least one member"
            ));
            return None;
        }
        Some(ms)
    });
    Some(plan::Team {
        name: name.clone(),
        members: members?,
        kind: kind?,
    })
}

/// `disk hawk init 1.1 km min 5 m max 1.7 km overlap 5 m`
fn disk(
    cx: &mut Cx<'_>,
    names: &Names,
    p: &ast::Param,
    mode: Option<plan::CoopMode>,
) -> Option<plan::CoopMember> {
    let (head, sub) = head_and_params(&p.value);
    let Some(head) = head else {
        cx.push(error!(
            Code::Missing,
            sp(p.span),
            "a disk names its UAV: `disk hawk init … min … max … overlap …`"
        ));
        return None;
    };
    let id = cx.ident(head, "the disk's UAV")?;
    let vehicle = names.resolve(cx, id, &[Kind::Uav]);
    let what = format!("the disk of `{}`", id.node);
    let b = cx.block(&what, sp(p.span), sub, &["init", "min", "max", "overlap"]);
    let init = cx
        .require(&b, "init", &what, "init 1.1 km")
        .and_then(|v| cx.positive(v, Dim::LENGTH, "the initial radius"));
    let min = cx
        .require(&b, "min", &what, "min 5 m")
        .and_then(|v| cx.positive(v, Dim::LENGTH, "the minimum radius"));
    let max = cx
        .require(&b, "max", &what, "max 1.7 km")
        .and_then(|v| cx.positive(v, Dim::LENGTH, "the maximum radius"));
    let overlap = cx
        .require(&b, "overlap", &what, "overlap 5 m")
        .and_then(|v| cx.positive(v, Dim::LENGTH, "the overlap"));
    let (init, min, max, overlap) = (init?, min?, max?, overlap?);
    if !(min.v <= init.v && init.v <= max.v && min.v < max.v) {
        cx.push(
            error!(
                Code::EmptyRange,
                init.span, "{what} needs min < max and min ≤ init ≤ max"
            )
            .with_label(min.span, "min")
            .with_label(max.span, "max"),
        );
        return None;
    }
    if overlap.v >= 2.0 * init.v {
        cx.push(error!(
            Code::OutOfRange,
            overlap.span, "the overlap must be below twice the radius (0 < a < 2 r_p)"
        ));
        return None;
    }
    // Fig. 8.2: a_j places the disks "so that the target always lies in the intersection of the
    // disks"; cooperation may shrink r_p to `min`, where a_j ≥ 2·min leaves the target outside
    // the disk (d_min > 0 for every r_p < a_j / 2, so K_dc = 1 cannot reach the minimum).
    if mode == Some(plan::CoopMode::Cooperative) && overlap.v >= 2.0 * min.v {
        cx.push(
            error!(
                Code::DiskOverlap,
                overlap.span,
                "the overlap must be below twice the minimum radius ({} m) in cooperative mode: at the minimum radius the target would lie outside the disk",
                2.0 * min.v; hint: "write `overlap` at most the minimum radius, e.g. `overlap {} m`", min.v
            )
            .with_label(min.span, "min"),
        );
        return None;
    }
    Some(plan::CoopMember {
        vehicle: vehicle?,
        radius_init_m: init.v,
        radius_min_m: min.v,
        radius_max_m: max.v,
        overlap_m: overlap.v,
    })
}

/// Checks across declarations: a `cmommt` vehicle's team is an observation team that lists it.
pub(super) fn cross_check(
    cx: &mut Cx<'_>,
    _names: &Names,
    m: &ast::Mission,
    vehicles: &[plan::Vehicle],
    teams: &[plan::Team],
) {
    for v in vehicles {
        if let plan::Guidance::Cmommt(c) = &v.guidance {
            let Some(team) = teams.iter().find(|t| t.name == c.team) else {
                continue;
            };
            let span = m
                .items
                .iter()
                .find_map(|i| {
                    if let ast::Item::Uav(u) = i {
                        (u.name.node == v.name).then_some(sp(u.name.span))
                    } else {
                        None
                    }
                })
                .unwrap_or_default();
            if !matches!(team.kind, plan::TeamKind::Observation(_)) {
                cx.push(error!(
                    Code::WrongKind,
                    span,
                    "UAV `{}` flies cmommt with team `{}`, which is not an observation team",
                    v.name,
                    team.name
                ));
            } else if !team.members.contains(&v.name) {
                cx.push(error!(
                    Code::UnknownName,
                    span,
                    "UAV `{}` flies cmommt with team `{}` but is not one of its members",
                    v.name,
                    team.name
                ));
            }
        }
    }
}

/// The [D] §4.1 hierarchy's links across declarations: each `lost at` of a UAV becomes a loss of
/// the hierarchy team listing it (E0314 when none does), and every member of a hierarchy flies
/// waypoint guidance (E0315).
pub(super) fn hierarchy_links(
    cx: &mut Cx<'_>,
    frame: &Frame,
    m: &ast::Mission,
    vehicles: &[plan::Vehicle],
    teams: &mut [plan::Team],
) {
    for item in &m.items {
        let ast::Item::Uav(u) = item else { continue };
        let name = &u.name.node;
        let mut team = teams
            .iter_mut()
            .find(|t| matches!(t.kind, plan::TeamKind::Hierarchy(_)) && t.members.contains(name));
        for e in &u.entries {
            let UavEntry::Param(p) = e else { continue };
            if p.key.node != "lost at" {
                continue;
            }
            let Some(q) = cx.non_negative(&p.value, Dim::TIME, "the loss time") else {
                continue;
            };
            if !frame.time_in(cx, q, "the loss") {
                continue;
            }
            match team.as_deref_mut().map(|t| &mut t.kind) {
                Some(plan::TeamKind::Hierarchy(h)) => {
                    if h.losses.iter().any(|l| &l.vehicle == name) {
                        continue; // a repeated key is reported by the block
                    }
                    h.losses.push(plan::Loss {
                        vehicle: name.clone(),
                        at_s: q.v,
                    });
                }
                _ => cx.push(error!(
                    Code::LostNotMember,
                    sp(p.key.span),
                    "UAV `{name}` is lost at {} s but is no member of a hierarchy team", q.v;
                    hint: "list `{name}` in the `members` of a `hierarchy` team, whose leaders reschedule a lost member's tasks"
                )),
            }
        }
    }
    for t in teams.iter() {
        if !matches!(t.kind, plan::TeamKind::Hierarchy(_)) {
            continue;
        }
        for mname in &t.members {
            let Some(v) = vehicles.iter().find(|v| &v.name == mname) else {
                continue;
            };
            if matches!(
                v.guidance,
                plan::Guidance::Tps(_) | plan::Guidance::Sch(_) | plan::Guidance::Sim(_)
            ) {
                continue;
            }
            let span = m
                .items
                .iter()
                .find_map(|i| match i {
                    ast::Item::Uav(u) if &u.name.node == mname => Some(sp(u.name.span)),
                    _ => None,
                })
                .unwrap_or_default();
            cx.push(error!(
                Code::HierarchyGuidance,
                span,
                "UAV `{mname}` is a member of hierarchy team `{}` but does not fly waypoint guidance",
                t.name;
                hint: "give `{mname}` `guidance sch {{ waypoints [...] }}` (or tps, sim): its tasks are flown before its own waypoints"
            ));
        }
    }
}

// ------------------------------------------------------------------------------------------------
// Terrain and predictions
// ------------------------------------------------------------------------------------------------

pub(super) fn terrain(cx: &mut Cx<'_>, t: &ast::Terrain) -> Option<plan::Terrain> {
    let b = cx.block_rep("the terrain", sp(t.span), &t.params, &["peak"], &["peak"]);
    let mut peaks = Vec::new();
    let mut ok = true;
    for p in b.all("peak") {
        let (head, sub) = head_and_params(&p.value);
        let pb = cx.block("a peak", sp(p.span), sub, &["height", "extent"]);
        let at = match head {
            Some(h) => cx.point(h, Dim::LENGTH, "the peak centre"),
            None => {
                cx.push(error!(
                    Code::Missing,
                    sp(p.span),
                    "a peak needs its centre: `peak (x, y) height … extent (…, …)`"
                ));
                None
            }
        };
        let h = cx
            .require(&pb, "height", "a peak", "height 700 m")
            .and_then(|v| cx.quantity(v, Dim::LENGTH, "the height"));
        let e = cx
            .require(&pb, "extent", "a peak", "extent (1 km, 1 km)")
            .and_then(|v| cx.point(v, Dim::LENGTH, "the extent"));
        if let Some((e, es)) = e
            && !(e[0] > 0.0 && e[1] > 0.0)
        {
            cx.push(error!(Code::NotPositive, es, "the extent must be positive"));
            ok = false;
            continue;
        }
        match (at, h, e) {
            (Some((c, _)), Some(h), Some((e, _))) => peaks.push(plan::Peak {
                height_m: h.v,
                center_m: c,
                extent_m: e,
            }),
            _ => ok = false,
        }
    }
    ok.then_some(plan::Terrain { peaks })
}

const PREDICT_KEYS: &[&str] = &[
    "from",
    "to",
    "cruise",
    "accel",
    "vertical accel",
    "vmax",
    "clearance",
    "margin",
    "window",
    "grid",
    "cells",
    "band",
    "diffusion",
    "weights",
    "smoothing",
    "buffer",
    "samples",
    "output step",
];

pub(super) fn predict(
    cx: &mut Cx<'_>,
    frame: &Frame,
    p: &ast::Predict,
) -> Option<plan::Prediction> {
    let what = format!("prediction `{}`", p.name.node);
    let span = sp(p.span);
    let b = cx.block(&what, span, &p.params, PREDICT_KEYS);
    let pname = p.name.node.clone();
    cx.culprits
        .insert(Culprit::Prediction(pname.clone(), ""), span);
    for key in ["cells", "samples", "output step"] {
        if let Some(q) = b.get(key) {
            cx.culprits
                .insert(Culprit::Prediction(pname.clone(), key), sp(q.value.span()));
        }
    }
    let endpoint = |cx: &mut Cx<'_>, key: &str| -> Option<([f64; 3], Q)> {
        let v = cx.require(
            &b,
            key,
            &what,
            &format!("{key} (1000 m, 9000 m, 0 m) at 0 s"),
        )?;
        let Value::Timed(items, s) = v else {
            cx.push(error!(
                Code::Missing,
                sp(v.span()),
                "`{key}` needs a point and a time: `(x, y, z) at t`"
            ));
            return None;
        };
        if items.len() != 1 {
            cx.push(error!(Code::OutOfRange, sp(*s), "`{key}` takes one point"));
            return None;
        }
        let at = cx.point3(&items[0].value, "the point");
        let t = cx.quantity(&items[0].at, Dim::TIME, "the time");
        let (at, t) = (at?, t?);
        frame
            .time_in(cx, t, "the prediction endpoint")
            .then_some((at, t))
    };
    let from = endpoint(cx, "from");
    let to = endpoint(cx, "to");
    if let (Some((_, a)), Some((_, bq))) = (&from, &to)
        && bq.v <= a.v
    {
        cx.push(
            error!(
                Code::NotIncreasing,
                bq.span, "the prediction must end after it starts"
            )
            .with_label(a.span, "start time"),
        );
    }
    let pos = |cx: &mut Cx<'_>, key: &str, dim: Dim, ex: &str| {
        cx.require(&b, key, &what, ex)
            .and_then(|v| cx.positive(v, dim, key))
            .map(|q| q.v)
    };
    let cruise = pos(cx, "cruise", Dim::SPEED, "cruise 14 m/s");
    let accel = pos(cx, "accel", Dim::ACCEL, "accel 4 m/s^2");
    let vaccel = match b.value("vertical accel") {
        Some(v) => cx
            .positive(v, Dim::ACCEL, "the vertical acceleration")
            .map(|q| q.v),
        None => accel,
    };
    let vmax = pos(cx, "vmax", Dim::SPEED, "vmax 17 m/s");
    if let (Some(c), Some(vm)) = (cruise, vmax)
        && vm < c
    {
        let s = b.get("vmax").map(|p| sp(p.span)).unwrap_or(span);
        cx.push(error!(
            Code::OutOfRange,
            s, "vmax ({vm} m/s) must not be below the cruise speed ({c} m/s)"
        ));
    }
    let clearance = pos(cx, "clearance", Dim::LENGTH, "clearance 4 m");
    let margin = match b.value("margin") {
        Some(v) => cx.non_negative(v, Dim::LENGTH, "the margin").map(|q| q.v),
        None => Some(3.0),
    };
    let window = match b.value("window") {
        Some(v) => cx
            .positive(v, Dim::TIME, "the STRS window")
            .and_then(|q| cx.at_least(q, floors::TIME_STEP_S, "the STRS window", "s"))
            .map(|q| q.v),
        None => Some(30.0),
    };
    let grid = cx
        .require(
            &b,
            "grid",
            &what,
            "grid x 0 km .. 10 km, y 0 km .. 10 km, z 0 m .. 700 m",
        )
        .and_then(|v| {
            let (_, sub) = head_and_params(v);
            let gb = Block::quiet(sub);
            let a = super::area_keys(cx, v, "the grid", &["x", "y", "z"]);
            let z = cx
                .require(&gb, "z", "the grid", "z 0 m .. 700 m")
                .and_then(|zv| cx.range(zv, Dim::LENGTH, "the z range", false));
            Some((a?, [z?.0.v, z?.1.v]))
        });
    let cells = cx
        .require(&b, "cells", &what, "cells (200, 200, 250)")
        .and_then(|v| {
            let items = cx.tuple(v, 3, "the cells")?;
            let n: Vec<Option<u64>> = items
                .iter()
                .map(|i| cx.integer(i, 1, 100_000, "a cell count"))
                .collect();
            Some([n[0]? as u32, n[1]? as u32, n[2]? as u32])
        });
    let band = cx
        .require(&b, "band", &what, "band (3 m, 10 m)")
        .and_then(|v| {
            let (p, s) = cx.point(v, Dim::LENGTH, "the altitude band")?;
            if p[0] < 0.0 || p[1] < 0.0 {
                cx.push(error!(
                    Code::OutOfRange,
                    s, "the altitude band (h1, h2) must not be negative"
                ));
                return None;
            }
            if p[0] > p[1] {
                cx.push(
                    crate::Diagnostic::warning(
                        Code::BandSwapped,
                        s,
                        format!(
                            "the altitude band reaches {} m below the path but only {} m above it",
                            p[0], p[1]
                        ),
                    )
                    .with_hint("the band is (h1, h2) = [μ_z − h1, μ_z + h2] (B-(18)); the source's is `(3 m, 10 m)`"),
                );
            }
            if p[0] == 0.0 && p[1] == 0.0 {
                cx.push(error!(Code::NotPositive, s, "the altitude band (h1, h2) must not be empty"; hint: "write e.g. `band (3 m, 10 m)`"));
                return None;
            }
            Some(p)
        });
    let diffusion = match b.value("diffusion") {
        Some(v) => cx
            .positive(v, Dim::DIFFUSION, "the diffusion")
            .and_then(|q| cx.at_least(q, floors::DIFFUSION_MIN_M2PS, "the diffusion", "m^2/s"))
            .and_then(|q| cx.at_most(q, floors::DIFFUSION_MAX_M2PS, "the diffusion", "m^2/s"))
            .map(|q| q.v),
        None => Some(1.0),
    };
    let weights = match b.value("weights") {
        Some(v) => cx.tuple(v, 3, "the heuristic weights").and_then(|items| {
            let w: Vec<Option<Q>> = items
                .iter()
                .map(|i| cx.number_in(i, 0.0, 1e6, "a weight"))
                .collect();
            Some([w[0]?.v, w[1]?.v, w[2]?.v])
        }),
        None => Some([1.0, 1.0, 1.0]),
    };
    let smoothing = match b.value("smoothing") {
        Some(v) => {
            let (_, sub) = head_and_params(v);
            let sb = cx.block("the smoothing", sp(v.span()), sub, &["alpha", "iterations"]);
            let a = match sb.value("alpha") {
                Some(x) => cx
                    .number_in(x, 0.0, 1.0, "the smoothing alpha")
                    .map(|q| q.v),
                None => Some(0.5),
            };
            let n = match sb.value("iterations") {
                Some(x) => cx
                    .integer(x, 0, 100_000, "the smoothing iterations")
                    .map(|n| n as u32),
                None => Some(50),
            };
            a.zip(n)
        }
        None => Some((0.5, 50)),
    };
    let buffer = match b.value("buffer") {
        Some(v) => cx
            .integer(v, 0, 10_000, "the buffer (cells)")
            .map(|n| n as u32),
        None => Some(3),
    };
    let samples = match b.value("samples") {
        Some(v) => cx
            .integer(v, 1, 10_000_000, "the sample count")
            .map(|n| n as u32),
        None => Some(400),
    };
    let output_step = match b.value("output step") {
        Some(v) => cx
            .positive(v, Dim::TIME, "the output step")
            .and_then(|q| cx.at_least(q, floors::TIME_STEP_S, "the output step", "s"))
            .map(|q| q.v),
        None => Some(60.0),
    };
    let ((from_m, from_t), (to_m, to_t)) = (from?, to?);
    let (grid_area, grid_z_m) = grid?;
    // What `compile` accepts, the engine must be able to fly: both endpoints in the grid.
    let mut inside = true;
    for (key, at) in [("from", from_m), ("to", to_m)] {
        let in_xy = grid_area.contains([at[0], at[1]]);
        let in_z = at[2] >= grid_z_m[0] && at[2] <= grid_z_m[1];
        if !(in_xy && in_z) {
            let s = b.get(key).map_or(span, |q| sp(q.value.span()));
            cx.push(
                error!(
                    Code::OutsideArea,
                    s,
                    "the prediction's `{key}` ({} m, {} m, {} m) is outside its grid",
                    at[0],
                    at[1],
                    at[2]
                )
                .with_hint(format!(
                    "the grid is x {} m .. {} m, y {} m .. {} m, z {} m .. {} m",
                    grid_area.x_min_m,
                    grid_area.x_max_m,
                    grid_area.y_min_m,
                    grid_area.y_max_m,
                    grid_z_m[0],
                    grid_z_m[1]
                )),
            );
            inside = false;
        }
    }
    if !inside {
        return None;
    }
    let (smoothing_alpha, smoothing_iterations) = smoothing?;
    Some(plan::Prediction {
        name: p.name.node.clone(),
        from_m,
        from_t_s: from_t.v,
        to_m,
        to_t_s: to_t.v,
        cruise_mps: cruise?,
        accel_h_mps2: accel?,
        accel_v_mps2: vaccel?,
        vmax_mps: vmax?,
        clearance_m: clearance?,
        margin_m: margin?,
        strs_window_s: window?,
        grid_area,
        grid_z_m,
        grid_cells: cells?,
        altitude_band_m: band?,
        diffusion_m2ps: diffusion?,
        heuristic_weights: weights?,
        smoothing_alpha,
        smoothing_iterations,
        buffer_cells: buffer?,
        samples: samples?,
        output_step_s: output_step?,
    })
}
