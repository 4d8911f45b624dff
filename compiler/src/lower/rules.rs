//! Guidance strategies, rules (bounded temporal formulas over signals) and built-in checks.

use super::entities::orbit_direction;
use super::{Frame, Kind, Names, source_loc};
use crate::cx::{Cx, Lift, Q, head_and_params, sp};
use crate::expr::{self, Leaf, Typed};
use crate::units::Dim;
use crate::{Code, Span, error};
use sortie_dsl as ast;
use sortie_dsl::Value;
use sortie_plan as plan;

// ------------------------------------------------------------------------------------------------
// Guidance
// ------------------------------------------------------------------------------------------------

const WAYPOINT_KEYS: &[&str] = &["waypoints", "proximity", "heading points", "speed points"];
const TRACKER_KEYS: &[&str] = &["gains", "hdc", "vthres", "alpha", "ks", "ke", "kd"];

pub(super) fn guidance(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    g: &ast::Guidance,
    vmin: Option<f64>,
) -> Option<plan::Guidance> {
    use ast::Strategy as S;
    let what = format!("guidance {}", g.strategy.node.as_str());
    let span = sp(g.span);
    let target = |cx: &mut Cx<'_>, b: &crate::cx::Block<'_>| {
        cx.require(b, "track", &what, "track convoy")
            .and_then(|v| cx.ident(v, "the tracked target"))
            .and_then(|i| names.resolve(cx, i, &[Kind::Target]))
    };
    match g.strategy.node {
        S::Tps | S::Sch | S::Sim => {
            let b = cx.block(&what, span, &g.params, WAYPOINT_KEYS);
            let w = waypoints(cx, frame, &b, &what)?;
            Some(match g.strategy.node {
                S::Tps => plan::Guidance::Tps(w),
                S::Sch => plan::Guidance::Sch(w),
                _ => plan::Guidance::Sim(w),
            })
        }
        S::PointSearch => {
            let b = cx.block(
                &what,
                span,
                &g.params,
                &["track", "proximity", "hdc", "vthres", "search points"],
            );
            let t = target(cx, &b);
            let prox = cx
                .require(&b, "proximity", &what, "proximity 7.5 km")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the proximity radius"));
            let hdc = cx
                .require(&b, "hdc", &what, "hdc 45 deg")
                .and_then(|v| hdc(cx, v));
            let vthres = cx
                .require(&b, "vthres", &what, "vthres 10 m/s")
                .and_then(|v| cx.non_negative(v, Dim::SPEED, "vthres"));
            let n = match b.value("search points") {
                Some(v) => cx.integer(v, 1, 10_000, "the search points"),
                None => Some(30),
            };
            Some(plan::Guidance::PointSearch(plan::PointSearch {
                target: t?,
                proximity_m: prox?.v,
                hdc_rad: hdc?,
                v_thres_mps: vthres?.v,
                search_points: n? as u32,
            }))
        }
        S::Gradient => {
            let mut known = vec!["track", "proximity", "minimum-averaging"];
            known.extend_from_slice(TRACKER_KEYS);
            let b = cx.block(&what, span, &g.params, &known);
            let t = target(cx, &b);
            let prox = cx
                .require(&b, "proximity", &what, "proximity 1.5 km")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the proximity radius"));
            let tracker = tracker(cx, &b, &what, vmin);
            // §7.1.6 local-minimum averaging: on (the source's, default) | off (ablation).
            let averaging = match b.value("minimum-averaging") {
                None => Some(true),
                Some(v) => cx
                    .keyword(v, &["on", "off"], "minimum-averaging")
                    .map(|k| k == "on"),
            };
            Some(plan::Guidance::Gradient(plan::Gradient {
                target: t?,
                proximity_m: prox?.v,
                tracker: tracker?,
                local_minimum_averaging: averaging?,
            }))
        }
        S::VirtualTarget => {
            let mut known = vec!["goal", "cruise", "proximity"];
            known.extend_from_slice(TRACKER_KEYS);
            let b = cx.block(&what, span, &g.params, &known);
            let goal = cx
                .require(&b, "goal", &what, "goal (-4 km, 14 km)")
                .and_then(|v| {
                    let (p, s) = cx.point(v, Dim::LENGTH, "the goal")?;
                    frame.inside(cx, p, s, "the goal").then_some(p)
                });
            let cruise = cx
                .require(&b, "cruise", &what, "cruise 25 m/s")
                .and_then(|v| cx.positive(v, Dim::SPEED, "the cruise speed"));
            let prox = cx
                .require(&b, "proximity", &what, "proximity 500 m")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the proximity radius"));
            let tracker = tracker(cx, &b, &what, vmin);
            Some(plan::Guidance::VirtualTarget(plan::VirtualTarget {
                goal_m: goal?,
                cruise_mps: cruise?.v,
                proximity_m: prox?.v,
                tracker: tracker?,
            }))
        }
        S::Standoff => {
            let b = cx.block(&what, span, &g.params, &["track", "radius", "direction"]);
            let t = target(cx, &b);
            let r = cx
                .require(&b, "radius", &what, "radius 1 km")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the stand-off radius"));
            let d = orbit_direction(cx, b.value("direction"));
            Some(plan::Guidance::Standoff(plan::Standoff {
                target: t?,
                radius_m: r?.v,
                direction: d?,
            }))
        }
        S::Cmommt => {
            let b = cx.block(&what, span, &g.params, &["team"]);
            let team = cx
                .require(&b, "team", &what, "team watchers")
                .and_then(|v| cx.ident(v, "the team"))
                .and_then(|i| names.resolve(cx, i, &[Kind::Team]));
            Some(plan::Guidance::Cmommt(plan::CmommtVehicle { team: team? }))
        }
    }
}

/// ψ*_HDC in (0°, 180°].
fn hdc(cx: &mut Cx<'_>, v: &Value) -> Option<f64> {
    let q = cx.quantity(v, Dim::ANGLE, "hdc")?;
    if q.v > 0.0 && q.v <= std::f64::consts::PI + 1e-12 {
        Some(q.v)
    } else {
        cx.push(error!(
            Code::OutOfRange,
            q.span, "hdc must lie in (0°, 180°], found {:.4} rad", q.v
        ));
        None
    }
}

/// The Ch. 7 tracker's gains. `gains ch7` states the Ch. 7 values explicitly ([Z] §7.2,
/// Table 7.2: vthres 0.2·Vmin .. Vmin (Z-10), alpha 0.05 .. 0.2, ks 0.5, ke 0.0004,
/// kd towards 10 away 60); any gain written next to it overrides. Without `gains`, every gain
/// is required.
fn tracker(
    cx: &mut Cx<'_>,
    b: &crate::cx::Block<'_>,
    what: &str,
    vmin: Option<f64>,
) -> Option<plan::GradientParams> {
    let preset = match b.value("gains") {
        Some(v) => Some(cx.keyword(v, &["ch7"], "gain preset")?),
        None => None,
    };
    let hdc = cx
        .require(b, "hdc", what, "hdc 45 deg")
        .and_then(|v| hdc(cx, v));
    let need = |cx: &mut Cx<'_>, key: &str, ex: &str| -> Option<&Value> {
        if preset.is_some() {
            b.value(key).map(Some).unwrap_or(None)
        } else {
            cx.require(b, key, what, ex)
        }
    };
    let vthres = match need(cx, "vthres", "vthres 4 m/s .. 20 m/s") {
        Some(v) => vthres(cx, v),
        // Without a valid speed range (already reported) there is nothing to derive from.
        None if preset.is_some() => vmin.and_then(|v| {
            if v > 0.0 {
                return Some((0.2 * v, v));
            }
            cx.push(error!(Code::Missing, b.span, "{what}: `gains ch7` derives vthres from a positive minimum speed; write `vthres a .. b`"));
            None
        }),
        None => None,
    };
    let alpha = match need(cx, "alpha", "alpha 0.05 .. 0.2") {
        Some(v) => alpha(cx, v),
        None if preset.is_some() => Some((0.05, 0.2)),
        None => None,
    };
    let scalar = |cx: &mut Cx<'_>, key: &str, dflt: f64| -> Option<f64> {
        match need(cx, key, &format!("{key} {dflt}")) {
            Some(v) => cx.non_negative(v, Dim::NONE, key).map(|q| q.v),
            None if preset.is_some() => Some(dflt),
            None => None,
        }
    };
    let ks = scalar(cx, "ks", 0.5);
    let ke = scalar(cx, "ke", 0.0004);
    let kd = match need(cx, "kd", "kd towards 10 away 60") {
        Some(v) => {
            let (_, sub) = head_and_params(v);
            let kb = cx.block("kd", sp(v.span()), sub, &["towards", "away"]);
            let t = cx
                .require(&kb, "towards", "kd", "towards 10")
                .and_then(|x| cx.non_negative(x, Dim::NONE, "kd towards"));
            let a = cx
                .require(&kb, "away", "kd", "away 60")
                .and_then(|x| cx.non_negative(x, Dim::NONE, "kd away"));
            t.zip(a).map(|(t, a)| (t.v, a.v))
        }
        None if preset.is_some() => Some((10.0, 60.0)),
        None => None,
    };
    let ((v1, v2), (atg, atemp), (kdt, kda)) = (vthres?, alpha?, kd?);
    Some(plan::GradientParams {
        hdc_rad: hdc?,
        v_thres1_mps: v1,
        v_thres2_mps: v2,
        alpha_tg: atg,
        alpha_temp: atemp,
        k_s: ks?,
        k_e: ke?,
        k_d_towards: kdt,
        k_d_away: kda,
    })
}

fn vthres(cx: &mut Cx<'_>, v: &Value) -> Option<(f64, f64)> {
    let Value::Range(a, b, span) = v else {
        cx.push(error!(
            Code::DimensionMismatch,
            sp(v.span()),
            "vthres: expected a range `vthres1 .. vthres2`"
        ));
        return None;
    };
    let lo = cx.non_negative(a, Dim::SPEED, "vthres1");
    let hi = cx.non_negative(b, Dim::SPEED, "vthres2");
    let (lo, hi) = (lo?, hi?);
    if lo.v >= hi.v {
        cx.push(
            error!(Code::Thresholds12, sp(*span), "vthres1 ({} m/s) must be below vthres2 ({} m/s)", lo.v, hi.v)
                .with_hint("the source lists them swapped; read V_thres1 = 0.2·Vmin, V_thres2 = Vmin (docs/algorithms.md, Z-10)"),
        );
        return None;
    }
    Some((lo.v, hi.v))
}

fn alpha(cx: &mut Cx<'_>, v: &Value) -> Option<(f64, f64)> {
    let Value::Range(a, b, span) = v else {
        cx.push(error!(
            Code::DimensionMismatch,
            sp(v.span()),
            "alpha: expected a range `alpha_tg .. alpha_temp`"
        ));
        return None;
    };
    let lo = cx.number_in(a, 0.0, 1.0, "alpha_tg");
    let hi = cx.number_in(b, 0.0, 1.0, "alpha_temp");
    let (lo, hi) = (lo?, hi?);
    if lo.v >= hi.v {
        cx.push(error!(Code::EmptyRange, sp(*span), "alpha_tg ({}) must be below alpha_temp ({})", lo.v, hi.v; hint: "Eq. 7.24 ramps between them"));
        return None;
    }
    Some((lo.v, hi.v))
}

/// `waypoints [(x, y) within 500 m between 10 min .. 20 min, …]` for tps, sch and sim.
fn waypoints(
    cx: &mut Cx<'_>,
    frame: &Frame,
    b: &crate::cx::Block<'_>,
    what: &str,
) -> Option<plan::Waypoints> {
    let list = waypoint_list(
        cx,
        frame,
        b,
        what,
        "waypoints",
        "waypoints [(10 km, 5 km), (20 km, 0 km)]",
    );
    let hp = match b.value("heading points") {
        Some(v) => cx
            .integer(v, 1, 10_000, "the heading points")
            .map(|n| n as u32),
        None => Some(11),
    };
    let spts = match b.value("speed points") {
        Some(v) => cx
            .integer(v, 1, 10_000, "the speed points")
            .map(|n| n as u32),
        None => Some(5),
    };
    Some(plan::Waypoints {
        waypoints: list?,
        heading_points: hp?,
        speed_points: spts?,
    })
}

/// A list of points `key [(x, y) within 500 m between 10 min .. 20 min, …]` (the waypoints of
/// tps/sch/sim, the tasks of a hierarchy team); `proximity` in `b` is the default radius.
pub(super) fn waypoint_list(
    cx: &mut Cx<'_>,
    frame: &Frame,
    b: &crate::cx::Block<'_>,
    what: &str,
    key: &str,
    example: &str,
) -> Option<Vec<plan::Waypoint>> {
    let default_prox = match b.value("proximity") {
        Some(v) => cx
            .positive(v, Dim::LENGTH, "the proximity radius")
            .map(|q| q.v),
        None => Some(100.0),
    };
    cx.require(b, key, what, example).and_then(|v| {
        let items = cx.list(v, &format!("the {key}"))?;
        if items.is_empty() {
            cx.push(error!(
                Code::Missing,
                sp(v.span()),
                "{what} needs at least one {}",
                key.trim_end_matches('s')
            ));
            return None;
        }
        let mut out = Vec::new();
        let mut ok = true;
        let mut windows: Vec<Q> = Vec::new();
        for it in items {
            let (head, sub) = head_and_params(it);
            let wb = cx.block("a waypoint", sp(it.span()), sub, &["within", "between"]);
            let at = head.and_then(|h| cx.point(h, Dim::LENGTH, "a waypoint"));
            let prox = match wb.value("within") {
                Some(x) => cx
                    .positive(x, Dim::LENGTH, "the waypoint radius")
                    .map(|q| q.v),
                None => default_prox,
            };
            let window = wb.value("between").map(|x| {
                let w = frame.window(cx, x, "the arrival window")?;
                if let Value::Range(a, _, _) = x {
                    windows.push(Q {
                        v: w.start_s,
                        span: sp(a.span()),
                    });
                }
                Some(w)
            });
            match (at, prox, window.lift()) {
                (Some((p, s)), Some(prox), Some(window)) => {
                    ok &= frame.inside(cx, p, s, "a waypoint");
                    out.push(plan::Waypoint {
                        at_m: p,
                        proximity_m: prox,
                        window,
                        loc: Some(source_loc(cx, sortie_dsl::Span::new(s.start, s.end))),
                    });
                }
                _ => ok = false,
            }
        }
        ok &= super::increasing(cx, &windows, "waypoint window");
        ok.then_some(out)
    })
}

// ------------------------------------------------------------------------------------------------
// Rules
// ------------------------------------------------------------------------------------------------

const SIGNALS: &[&str] = &[
    "ptem", "region", "dist", "speed", "heading", "exposure", "x", "y", "alt",
];

pub(super) fn rule(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    r: &ast::Rule,
) -> Option<plan::Rule> {
    lint_start_only(cx, &r.formula);
    let formula = formula(cx, frame, names, &r.formula)?;
    Some(plan::Rule {
        name: r.name.node.clone(),
        formula,
        loc: source_loc(cx, r.span),
        vacuous_ok: r.vacuous_ok.is_some(),
    })
}

fn is_temporal(f: &ast::Formula) -> bool {
    matches!(
        f,
        ast::Formula::Always { .. }
            | ast::Formula::Eventually { .. }
            | ast::Formula::Until { .. }
            | ast::Formula::Historically { .. }
            | ast::Formula::Once { .. }
            | ast::Formula::Since { .. }
    )
}

fn contains_temporal(f: &ast::Formula) -> bool {
    use ast::Formula as F;
    match f {
        F::Compare { .. } => false,
        F::Not(a, _) => contains_temporal(a),
        F::And(a, b, _) | F::Or(a, b, _) | F::Implies(a, b, _) => {
            contains_temporal(a) || contains_temporal(b)
        }
        F::Always { .. }
        | F::Eventually { .. }
        | F::Until { .. }
        | F::Historically { .. }
        | F::Once { .. }
        | F::Since { .. } => true,
    }
}

/// W0401: outside every temporal operator, a comparison beside a temporal operand is evaluated
/// only at the start of the flight, almost always a precedence slip
/// (`always a < b and c < d` reads `(always a < b) and c < d`).
fn lint_start_only(cx: &mut Cx<'_>, f: &ast::Formula) {
    use ast::Formula as F;
    match f {
        F::And(a, b, _) | F::Or(a, b, _) | F::Implies(a, b, _) => {
            for (this, other) in [(a, b), (b, a)] {
                if is_temporal(other) && !contains_temporal(this) {
                    cx.push(
                        crate::diagnostic::Diagnostic::warning(
                            Code::StartOnlyComparison,
                            this.span().into(),
                            "this comparison is evaluated only at the start of the flight",
                        )
                        .with_label(other.span().into(), "the temporal operator ends here")
                        .with_hint(
                            "temporal operators bind tighter than `and`/`or`/`implies`: \
                             parenthesise the body, e.g. `always (a < b and c < d)`",
                        ),
                    );
                }
            }
            lint_start_only(cx, a);
            lint_start_only(cx, b);
        }
        F::Not(a, _) => lint_start_only(cx, a),
        _ => {}
    }
}

fn formula(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    f: &ast::Formula,
) -> Option<plan::Formula> {
    use ast::Formula as F;
    let bx = |f: plan::Formula| Box::new(f);
    Some(match f {
        F::Compare { lhs, op, rhs, span } => {
            let a = signal(cx, frame, names, lhs);
            let b = signal(cx, frame, names, rhs);
            let (a, b) = (a?, b?);
            if !crate::cx::compatible(a.dim, b.dim) {
                cx.push(
                    error!(
                        Code::DimensionMismatch,
                        b.span, "cannot compare {} with {}", a.dim, b.dim
                    )
                    .with_label(a.span, format!("this is {}", a.dim))
                    .with_label(b.span, format!("this is {}", b.dim))
                    .with_hint("both sides of a comparison need the same dimension"),
                );
                return None;
            }
            let _ = span;
            let dim = if a.node.is_const() { b.dim } else { a.dim };
            plan::Formula::Compare {
                lhs: a.node,
                op: cmp(op.node),
                rhs: b.node,
                unit: unit_of(dim),
            }
        }
        F::Not(a, _) => plan::Formula::Not(bx(formula(cx, frame, names, a)?)),
        F::And(a, b, _) => {
            let (a, b) = (formula(cx, frame, names, a), formula(cx, frame, names, b));
            plan::Formula::And(bx(a?), bx(b?))
        }
        F::Or(a, b, _) => {
            let (a, b) = (formula(cx, frame, names, a), formula(cx, frame, names, b));
            plan::Formula::Or(bx(a?), bx(b?))
        }
        F::Implies(a, b, _) => {
            let (a, b) = (formula(cx, frame, names, a), formula(cx, frame, names, b));
            plan::Formula::Implies(bx(a?), bx(b?))
        }
        F::Always { window, body, .. } => {
            let w = window.as_ref().map(|w| rule_window(cx, frame, w)).lift();
            let body = formula(cx, frame, names, body);
            plan::Formula::Always {
                window: w?,
                body: bx(body?),
            }
        }
        F::Eventually { window, body, .. } => {
            let w = window.as_ref().map(|w| rule_window(cx, frame, w)).lift();
            let body = formula(cx, frame, names, body);
            plan::Formula::Eventually {
                window: w?,
                body: bx(body?),
            }
        }
        F::Until {
            lhs, window, rhs, ..
        } => {
            let w = window.as_ref().map(|w| rule_window(cx, frame, w)).lift();
            let (a, b) = (
                formula(cx, frame, names, lhs),
                formula(cx, frame, names, rhs),
            );
            plan::Formula::Until {
                window: w?,
                lhs: bx(a?),
                rhs: bx(b?),
            }
        }
        F::Historically { window, body, .. } | F::Once { window, body, .. } => {
            let w = window.as_ref().map(|w| rule_window(cx, frame, w)).lift();
            let body = formula(cx, frame, names, body);
            let (window, body) = (w?, bx(body?));
            if matches!(f, F::Historically { .. }) {
                plan::Formula::Historically { window, body }
            } else {
                plan::Formula::Once { window, body }
            }
        }
        F::Since {
            lhs, window, rhs, ..
        } => {
            let w = window.as_ref().map(|w| rule_window(cx, frame, w)).lift();
            let (a, b) = (
                formula(cx, frame, names, lhs),
                formula(cx, frame, names, rhs),
            );
            plan::Formula::Since {
                window: w?,
                lhs: bx(a?),
                rhs: bx(b?),
            }
        }
    })
}

trait IsConst {
    fn is_const(&self) -> bool;
}
impl IsConst for plan::Signal {
    fn is_const(&self) -> bool {
        matches!(self, plan::Signal::Const(_))
    }
}

fn rule_window(cx: &mut Cx<'_>, frame: &Frame, w: &ast::Window) -> Option<plan::Window> {
    let a = cx.quantity(&w.start, Dim::TIME, "a window start");
    let b = cx.quantity(&w.end, Dim::TIME, "a window end");
    let (a, b) = (a?, b?);
    if a.v > b.v {
        cx.push(error!(
            Code::EmptyRange,
            sp(w.span),
            "the window [{} s, {} s] ends before it starts",
            a.v,
            b.v
        ));
        return None;
    }
    let ok = frame.time_in(cx, a, "the window start") & frame.time_in(cx, b, "the window end");
    ok.then_some(plan::Window {
        start_s: a.v,
        end_s: b.v,
    })
}

fn cmp(op: ast::CmpOp) -> plan::CmpOp {
    match op {
        ast::CmpOp::Lt => plan::CmpOp::Lt,
        ast::CmpOp::Le => plan::CmpOp::Le,
        ast::CmpOp::Gt => plan::CmpOp::Gt,
        ast::CmpOp::Ge => plan::CmpOp::Ge,
    }
}

fn unit_of(d: Dim) -> plan::Unit {
    match (Dim { angle: 0, ..d }) {
        Dim::LENGTH => plan::Unit::Metre,
        Dim::TIME => plan::Unit::Second,
        Dim::SPEED => plan::Unit::MetrePerSecond,
        Dim::DENSITY => plan::Unit::PerSquareMetre,
        Dim::EXPOSURE => plan::Unit::PerSquareMetreSecond,
        Dim::NONE if d.angle == 1 => plan::Unit::Radian,
        _ => plan::Unit::Dimensionless,
    }
}

/// A rule signal: math over `t`, constants, `fr`/`fmax`, `A1`–`A3`, and the signal calls.
fn signal(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    e: &ast::Expr,
) -> Option<Typed<plan::Signal>> {
    let mut leaf = |cx: &mut Cx<'_>, e: &ast::Expr| -> Leaf<plan::Signal> {
        let span = sp(e.span());
        let done = |node, dim| Leaf::Done(Some(Typed { node, dim, span }));
        match e {
            ast::Expr::Ident(i) => match i.node.as_str() {
                "fr" => match frame.fr {
                    Some(v) => done(plan::Signal::Const(v), Dim::DENSITY),
                    None => Leaf::Done(None),
                },
                "fmax" => match frame.fmax {
                    Some(v) => done(plan::Signal::Const(v), Dim::DENSITY),
                    None => {
                        cx.push(error!(Code::UnknownName, span, "`fmax` is not set in the map"; hint: "add `fmax … /km^2` to the map"));
                        Leaf::Done(None)
                    }
                },
                "A1" => done(plan::Signal::Const(1.0), Dim::NONE),
                "A2" => done(plan::Signal::Const(2.0), Dim::NONE),
                "A3" => done(plan::Signal::Const(3.0), Dim::NONE),
                name if names.kind(name).is_some() => {
                    cx.push(error!(Code::WrongKind, span, "`{name}` is a name, not a value"; hint: "use a signal, e.g. `dist({name}, …)`, `speed({name})`, `ptem({name})`"));
                    Leaf::Done(None)
                }
                _ => Leaf::Pass,
            },
            ast::Expr::Call(f, args, _) if SIGNALS.contains(&f.node.as_str()) => {
                Leaf::Done(signal_call(cx, names, f, args, span))
            }
            ast::Expr::Call(f, _, _) if !expr::FUNCTIONS.iter().any(|(n, _)| *n == f.node) => {
                let all: Vec<&str> = SIGNALS
                    .iter()
                    .copied()
                    .chain(expr::FUNCTIONS.iter().map(|f| f.0))
                    .collect();
                let mut d = error!(
                    Code::UnknownKeyword,
                    sp(f.span),
                    "unknown signal or function `{}`",
                    f.node
                );
                d = match crate::units::did_you_mean(&f.node, all.iter().copied()) {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint(format!("signals: {}", SIGNALS.join(", "))),
                };
                cx.push(d);
                Leaf::Done(None)
            }
            _ => Leaf::Pass,
        }
    };
    expr::lower::<plan::Signal>(cx, e, &mut leaf, &["fr", "fmax", "A1", "A2", "A3"])
}

fn signal_call(
    cx: &mut Cx<'_>,
    names: &Names,
    f: &ast::Ident,
    args: &[ast::Expr],
    span: Span,
) -> Option<Typed<plan::Signal>> {
    let want = if f.node == "dist" { 2 } else { 1 };
    if args.len() != want {
        cx.push(error!(
            Code::BadArgument,
            span,
            "`{}` takes {want} argument{}, found {}",
            f.node,
            if want == 1 { "" } else { "s" },
            args.len()
        ));
        return None;
    }
    let entity = |cx: &mut Cx<'_>, e: &ast::Expr| -> Option<String> {
        match e {
            ast::Expr::Ident(i) => names.resolve(cx, i, &[Kind::Uav, Kind::Target]),
            other => {
                cx.push(error!(
                    Code::BadArgument,
                    sp(other.span()),
                    "`{}` takes the name of a UAV or target",
                    f.node
                ));
                None
            }
        }
    };
    use plan::Signal as Sg;
    let (node, dim) = match f.node.as_str() {
        "dist" => {
            let a = entity(cx, &args[0]);
            let place = match &args[1] {
                ast::Expr::Tuple(items, ts) if items.len() == 2 => {
                    let mut leaf = |_: &mut Cx<'_>, _: &ast::Expr| Leaf::Pass;
                    let xs: Vec<Option<Typed<plan::Expr>>> = items
                        .iter()
                        .map(|i| expr::lower::<plan::Expr>(cx, i, &mut leaf, &[]))
                        .collect();
                    let mut p = [0.0; 2];
                    for (k, x) in xs.into_iter().enumerate() {
                        let x = x?;
                        let (plan::Expr::Const(v), true) =
                            (&x.node, crate::cx::compatible(x.dim, Dim::LENGTH))
                        else {
                            cx.push(error!(
                                Code::DimensionMismatch,
                                x.span,
                                "a point's coordinates are constant lengths, found {}",
                                x.dim
                            ));
                            return None;
                        };
                        p[k] = *v;
                    }
                    let _ = ts;
                    Some(plan::Place::Point(p))
                }
                other => entity(cx, other).map(plan::Place::Entity),
            };
            (Sg::Dist(a?, place?), Dim::LENGTH)
        }
        name => {
            let a = entity(cx, &args[0])?;
            match name {
                "ptem" => (Sg::Ptem(a), Dim::DENSITY),
                "region" => (Sg::Region(a), Dim::NONE),
                "speed" => (Sg::Speed(a), Dim::SPEED),
                "heading" => (Sg::Heading(a), Dim::ANGLE),
                "exposure" => (Sg::Exposure(a), Dim::EXPOSURE),
                "x" => (Sg::X(a), Dim::LENGTH),
                "y" => (Sg::Y(a), Dim::LENGTH),
                _ => (Sg::Alt(a), Dim::LENGTH),
            }
        }
    };
    Some(Typed { node, dim, span })
}

// ------------------------------------------------------------------------------------------------
// Checks
// ------------------------------------------------------------------------------------------------

pub(super) fn check(
    cx: &mut Cx<'_>,
    frame: &Frame,
    names: &Names,
    c: &ast::Check,
) -> Option<plan::Check> {
    use ast::Property as P;
    let what = format!("check {}", c.property.node.as_str());
    let span = sp(c.span);
    let selection = |cx: &mut Cx<'_>| -> Option<plan::Selection> {
        match &c.selection {
            None | Some(ast::Selection::All(_)) => Some(plan::Selection::All),
            Some(ast::Selection::Named(ids, _)) => {
                let r: Vec<Option<String>> = ids
                    .iter()
                    .map(|i| names.resolve(cx, i, &[Kind::Uav]))
                    .collect();
                Some(plan::Selection::Named {
                    names: r.into_iter().collect::<Option<_>>()?,
                })
            }
        }
    };
    let no_extra = |cx: &mut Cx<'_>, sel: bool, bound: bool, path: bool| {
        if !sel && let Some(s) = &c.selection {
            let s = match s {
                ast::Selection::All(s) | ast::Selection::Named(_, s) => *s,
            };
            cx.push(error!(
                Code::UnknownKeyword,
                sp(s),
                "{what} takes no vehicle selection"
            ));
        }
        if !bound && let Some(b) = &c.bound {
            cx.push(error!(
                Code::UnknownKeyword,
                sp(b.span),
                "{what} takes no bound"
            ));
        }
        if !path && let Some(p) = &c.path {
            cx.push(error!(
                Code::UnknownKeyword,
                sp(p.span),
                "{what} takes no file"
            ));
        }
    };
    let kind = match c.property.node {
        P::NoIncursion => {
            no_extra(cx, true, false, false);
            cx.block(&what, span, &c.params, &[]);
            plan::CheckKind::NoIncursion {
                vehicles: selection(cx)?,
            }
        }
        P::Separation => {
            no_extra(cx, true, true, false);
            let b = cx.block(&what, span, &c.params, &["well-clear"]);
            let min = match &c.bound {
                Some(bd) => {
                    if !matches!(bd.op.node, ast::CmpOp::Ge | ast::CmpOp::Gt) {
                        cx.push(error!(
                            Code::OutOfRange,
                            sp(bd.op.span),
                            "separation is a lower bound: write `>= d`"
                        ));
                    }
                    cx.positive(&bd.value, Dim::LENGTH, "the separation")
                        .map(|q| Some(q.v))
                }
                None if frame.collision.is_some() => Some(None),
                None => {
                    cx.push(error!(
                        Code::Missing,
                        span,
                        "{what} needs a distance (`>= 250 m`) when the map sets no collision radius"
                    ));
                    None
                }
            };
            let wc = b.value("well-clear").map(|v| {
                let (_, sub) = head_and_params(v);
                let wb = cx.block("well-clear", sp(v.span()), sub, &["dmod", "tau", "hmd"]);
                let d = cx
                    .require(&wb, "dmod", "well-clear", "dmod 1 km")
                    .and_then(|x| cx.positive(x, Dim::LENGTH, "dmod"));
                let t = cx
                    .require(&wb, "tau", "well-clear", "tau 35 s")
                    .and_then(|x| cx.positive(x, Dim::TIME, "tau"));
                let h = cx
                    .require(&wb, "hmd", "well-clear", "hmd 1 km")
                    .and_then(|x| cx.positive(x, Dim::LENGTH, "hmd"));
                Some(plan::WellClear {
                    dmod_m: d?.v,
                    tau_s: t?.v,
                    hmd_m: h?.v,
                })
            });
            plan::CheckKind::Separation {
                vehicles: selection(cx)?,
                min_m: min?,
                well_clear: wc.lift()?,
            }
        }
        P::Reachability => {
            no_extra(cx, false, false, false);
            cx.block(&what, span, &c.params, &[]);
            plan::CheckKind::Reachability
        }
        P::Normalisation => {
            no_extra(cx, false, false, false);
            let b = cx.block(&what, span, &c.params, &["within"]);
            let tol = match b.value("within") {
                Some(v) => cx.positive(v, Dim::NONE, "the tolerance").map(|q| q.v),
                None => Some(1e-6),
            };
            plan::CheckKind::Normalisation { tolerance: tol? }
        }
        P::InsideArea => {
            no_extra(cx, true, false, false);
            let b = cx.block(&what, span, &c.params, &["margin"]);
            let margin = match b.value("margin") {
                Some(v) => cx
                    .non_negative(v, Dim::LENGTH, "the area margin")
                    .map(|q| q.v),
                None => Some(0.0),
            };
            plan::CheckKind::InsideArea {
                vehicles: selection(cx)?,
                margin_m: margin?,
            }
        }
        P::WellClear => {
            no_extra(cx, true, false, false);
            let b = cx.block(&what, span, &c.params, &["dmod", "tau", "hmd"]);
            let d0 = plan::WellClear::INTRUDER_DEFAULT;
            let get = |key: &str, dim: Dim, default: f64, cx: &mut Cx<'_>| match b.value(key) {
                Some(v) if key == "tau" => cx.non_negative(v, dim, key).map(|q| q.v),
                Some(v) => cx.positive(v, dim, key).map(|q| q.v),
                None => Some(default),
            };
            let d = get("dmod", Dim::LENGTH, d0.dmod_m, cx);
            let t = get("tau", Dim::TIME, d0.tau_s, cx);
            let h = get("hmd", Dim::LENGTH, d0.hmd_m, cx);
            plan::CheckKind::WellClear {
                vehicles: selection(cx)?,
                well_clear: plan::WellClear {
                    dmod_m: d?,
                    tau_s: t?,
                    hmd_m: h?,
                },
            }
        }
        P::Golden => {
            no_extra(cx, false, false, true);
            let b = cx.block(&what, span, &c.params, &["within"]);
            if c.path.is_none() {
                cx.push(error!(
                    Code::Missing,
                    span, "{what} needs a file: `check golden \"golden/x.json\" within 1 m`"
                ));
            }
            let tol = cx
                .require(&b, "within", &what, "within 1 m")
                .and_then(|v| cx.positive(v, Dim::LENGTH, "the tolerance"));
            plan::CheckKind::Golden {
                path: c.path.as_ref()?.node.clone(),
                tolerance_m: tol?.v,
            }
        }
    };
    Some(plan::Check {
        kind,
        loc: source_loc(cx, c.span),
    })
}

/// `expect violation NAME [at T [within TOL]]`, `expect pass [NAME]`. Names are verdict names,
/// which exist only once the checker has run, so they are matched by `sortie check`.
pub(super) fn expect(cx: &mut Cx<'_>, e: &ast::Expect) -> Option<plan::Expectation> {
    let at = match &e.at {
        Some(v) => Some(cx.quantity(v, Dim::TIME, "an expected violation time")?.v),
        None => None,
    };
    let within = match &e.within {
        Some(v) => cx.positive(v, Dim::TIME, "a tolerance")?.v,
        None => 5.0,
    };
    Some(plan::Expectation {
        violation: e.violation.node,
        name: e.name.as_ref().map(|n| n.node.clone()),
        at_s: at,
        within_s: within,
        loc: source_loc(cx, e.span),
    })
}
