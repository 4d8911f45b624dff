//! `lower_to_plan`: the spanned AST (`sortie_dsl::Mission`) to the typed [`Plan`].
//!
//! Order: collect every declared name (duplicates), read the mission settings (area, duration,
//! step — later checks need them), then the map, targets, UAVs, teams, terrain, predictions,
//! rules and checks. Each reader reports into the shared [`Cx`] and goes on, so one run finds
//! every mistake; the Plan is only returned when nothing was wrong.

mod entities;
mod rules;
mod uncertain;
mod zones;

use crate::cx::{Cx, Q, head_and_params, sp};
use crate::limits::{Culprit, floors};
use crate::units::{Dim, did_you_mean};
use crate::{Code, Diagnostic, Span, error};
use sortie_dsl as ast;
use sortie_dsl::{Ident, Item, MapEntry, Value};
use sortie_plan as plan;
use std::collections::HashMap;

/// What a declared name is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Target,
    Intruder,
    Uav,
    Team,
    Threat,
    Zone,
    Prediction,
    Rule,
}

impl Kind {
    fn noun(self) -> &'static str {
        match self {
            Kind::Target => "a target",
            Kind::Intruder => "an intruder",
            Kind::Uav => "a UAV",
            Kind::Team => "a team",
            Kind::Threat => "a threat",
            Kind::Zone => "a zone",
            Kind::Prediction => "a prediction",
            Kind::Rule => "a rule",
        }
    }
}

/// Declared names and what they are. The names are borrowed from the tree; a rule's name is
/// keyed apart (`true`): rules have their own namespace.
#[derive(Debug, Default)]
pub(crate) struct Names<'a> {
    map: HashMap<(bool, &'a str), (Kind, Span)>,
    order: Vec<(bool, &'a str)>,
}

impl<'a> Names<'a> {
    fn declare(&mut self, cx: &mut Cx<'_>, id: &'a Ident, kind: Kind) {
        // Rules have their own namespace; everything else shares one.
        let key = (kind == Kind::Rule, id.node.as_str());
        if let Some((k, first)) = self.map.get(&key) {
            cx.push(
                error!(
                    Code::DuplicateName,
                    sp(id.span),
                    "`{}` is declared twice",
                    id.node
                )
                .with_label(*first, format!("first declared here as {}", k.noun()))
                .with_hint("give each declaration its own name"),
            );
            return;
        }
        self.map.insert(key, (kind, sp(id.span)));
        self.order.push(key);
    }

    pub fn kind(&self, name: &str) -> Option<Kind> {
        self.map.get(&(false, name)).map(|x| x.0)
    }

    /// Resolve a reference that must be one of `want`.
    pub fn resolve(&self, cx: &mut Cx<'_>, id: &Ident, want: &[Kind]) -> Option<String> {
        let wanted = want
            .iter()
            .map(|k| k.noun())
            .collect::<Vec<_>>()
            .join(" or ");
        match self.map.get(&(false, id.node.as_str())) {
            Some((k, _)) if want.contains(k) => Some(id.node.clone()),
            Some((k, decl)) => {
                cx.push(
                    error!(
                        Code::WrongKind,
                        sp(id.span),
                        "`{}` is {}, but {wanted} is needed here",
                        id.node,
                        k.noun()
                    )
                    .with_label(*decl, "declared here"),
                );
                None
            }
            None => {
                let cands = self
                    .order
                    .iter()
                    .filter(|n| self.map.get(*n).is_some_and(|(k, _)| want.contains(k)))
                    .map(|n| n.1);
                let bare = want
                    .iter()
                    .map(|k| k.noun().split_once(' ').map_or(k.noun(), |x| x.1))
                    .collect::<Vec<_>>()
                    .join(" or ");
                let mut d = error!(
                    Code::UnknownName,
                    sp(id.span),
                    "unknown {bare}: `{}`",
                    id.node
                );
                d = match did_you_mean(&id.node, cands) {
                    Some(s) => d.with_hint(format!("did you mean `{s}`?")),
                    None => d.with_hint(format!(
                        "declare it, or use one of the names declared as {wanted}"
                    )),
                };
                cx.push(d);
                None
            }
        }
    }
}

/// Mission-wide facts later checks need.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Frame {
    pub area: Option<plan::Area>,
    pub duration: Option<f64>,
    pub step: Option<f64>,
    pub fr: Option<f64>,
    pub fmax: Option<f64>,
    pub collision: Option<plan::CollisionAvoidance>,
}

impl Frame {
    /// Report a time outside `[0, duration]`.
    pub fn time_in(&self, cx: &mut Cx<'_>, q: Q, what: &str) -> bool {
        let Some(d) = self.duration else { return true };
        if q.v < 0.0 || q.v > d {
            cx.push(
                error!(
                    Code::OutsideDuration,
                    q.span, "{what} at {} s is outside the mission (0 s .. {d} s)", q.v
                )
                .with_hint("times are seconds from mission start and must not pass `duration`"),
            );
            return false;
        }
        true
    }

    /// Report a position outside the area.
    pub fn inside(&self, cx: &mut Cx<'_>, p: [f64; 2], span: Span, what: &str) -> bool {
        let Some(a) = self.area else { return true };
        if !a.contains(p) {
            cx.push(
                error!(
                    Code::OutsideArea,
                    span, "{what} ({} m, {} m) is outside the mission area", p[0], p[1]
                )
                .with_hint(format!(
                    "the area is x {} m .. {} m, y {} m .. {} m",
                    a.x_min_m, a.x_max_m, a.y_min_m, a.y_max_m
                )),
            );
            return false;
        }
        true
    }

    pub fn window(&self, cx: &mut Cx<'_>, v: &Value, what: &str) -> Option<plan::Window> {
        let (a, b) = cx.range(v, Dim::TIME, what, false)?;
        let ok = self.time_in(cx, a, what) & self.time_in(cx, b, what);
        ok.then_some(plan::Window {
            start_s: a.v,
            end_s: b.v,
        })
    }
}

/// Report times that do not strictly increase.
pub(crate) fn increasing(cx: &mut Cx<'_>, times: &[Q], what: &str) -> bool {
    for w in times.windows(2) {
        if w[1].v <= w[0].v {
            cx.push(
                error!(
                    Code::NotIncreasing,
                    w[1].span,
                    "{what} times must increase: {} s does not come after {} s",
                    w[1].v,
                    w[0].v
                )
                .with_label(w[0].span, "previous time"),
            );
            return false;
        }
    }
    true
}

/// Lower a parsed mission. Returns the Plan (`None` if anything essential failed) and every
/// diagnostic; [`crate::compile`] drops the Plan when any diagnostic is an error.
pub fn lower_to_plan(m: &ast::Mission, src: &str) -> (Option<plan::Plan>, Vec<Diagnostic>) {
    lower_to_plan_with(m, src, &crate::limits::Limits::default())
}

/// [`lower_to_plan`] under explicit [`crate::limits::Limits`].
pub fn lower_to_plan_with(
    m: &ast::Mission,
    src: &str,
    limits: &crate::limits::Limits,
) -> (Option<plan::Plan>, Vec<Diagnostic>) {
    let mut cx = Cx::new(src);
    cx.limits = *limits;
    let plan = lower_mission(&mut cx, m);
    (plan, cx.diags)
}

const SETTINGS: &[&str] = &[
    "seed",
    "area",
    "duration",
    "step",
    "dynamics step",
    "estimation period",
    "confidence",
];

fn lower_mission(cx: &mut Cx<'_>, m: &ast::Mission) -> Option<plan::Plan> {
    // 0. The path of every value that may be uncertain (issue 11).
    cx.dist_paths = crate::paths::dist_paths(m)
        .into_iter()
        .map(|(p, s)| (s, p))
        .collect();
    // 1. Names.
    // Sized once: a large map would otherwise rehash the table a dozen times.
    let declarations = m.items.len()
        + m.items
            .iter()
            .map(|i| match i {
                Item::Map(map) => map.entries.len(),
                _ => 0,
            })
            .sum::<usize>();
    let mut names = Names {
        map: HashMap::with_capacity(declarations),
        order: Vec::with_capacity(declarations),
    };
    for item in &m.items {
        match item {
            Item::Map(map) => {
                for e in &map.entries {
                    match e {
                        MapEntry::Threat(t) => names.declare(cx, &t.name, Kind::Threat),
                        MapEntry::Zone(z) => names.declare(cx, &z.name, Kind::Zone),
                        MapEntry::Param(_) => {}
                    }
                }
            }
            Item::Target(t) => names.declare(cx, &t.name, Kind::Target),
            Item::Intruder(t) => names.declare(cx, &t.name, Kind::Intruder),
            Item::Uav(u) => names.declare(cx, &u.name, Kind::Uav),
            Item::Team(t) => names.declare(cx, &t.name, Kind::Team),
            Item::Predict(p) => names.declare(cx, &p.name, Kind::Prediction),
            Item::Rule(r) => names.declare(cx, &r.name, Kind::Rule),
            Item::ProbRule(r) => names.declare(cx, &r.name, Kind::Rule),
            Item::Setting(_) | Item::Terrain(_) | Item::Check(_) | Item::Expect(_) => {}
        }
    }

    // 2. Mission settings.
    let settings: Vec<ast::Param> = m
        .items
        .iter()
        .filter_map(|i| {
            if let Item::Setting(p) = i {
                Some(p.clone())
            } else {
                None
            }
        })
        .collect();
    let head = sp(m.name.span);
    let b = cx.block("the mission", head, &settings, SETTINGS);
    let confidence = match b.value("confidence") {
        Some(v) => uncertain::confidence(cx, v),
        None => Some(0.95),
    };
    let seed = match b.value("seed") {
        Some(v) => cx.integer(v, 0, u64::MAX >> 11, "the seed"),
        None => Some(0),
    };
    let area = cx
        .require(
            &b,
            "area",
            "the mission",
            "area x -10 km .. 10 km, y -10 km .. 10 km",
        )
        .and_then(|v| area(cx, v, "the area"));
    let duration = cx
        .require(&b, "duration", "the mission", "duration 60 min")
        .and_then(|v| cx.positive(v, Dim::TIME, "the duration"));
    let step = cx
        .require(&b, "step", "the mission", "step 3 s")
        .and_then(|v| cx.positive(v, Dim::TIME, "the step"))
        .and_then(|q| cx.at_least(q, floors::TIME_STEP_S, "the step", "s"));
    for (key, q) in [("duration", duration), ("step", step)] {
        if let Some(q) = q {
            cx.culprits.insert(Culprit::Mission(key), q.span);
        }
    }
    if let (Some(s), Some(d)) = (step, duration)
        && s.v > d.v
    {
        cx.push(error!(
            Code::OutOfRange,
            s.span, "the step ({} s) is longer than the duration ({} s)", s.v, d.v
        ));
    }
    let dynamics_step = match (b.value("dynamics step"), step) {
        (Some(v), st) => cx.positive(v, Dim::TIME, "the dynamics step").and_then(|q| {
            let q = cx.at_least(q, floors::TIME_STEP_S, "the dynamics step", "s")?;
            cx.culprits.insert(Culprit::Mission("dynamics step"), q.span);
            let st = st?;
            let ratio = st.v / q.v;
            if q.v > st.v || (ratio - ratio.round()).abs() > 1e-9 * ratio.max(1.0) {
                cx.push(
                    error!(Code::OutOfRange, q.span, "the dynamics step ({} s) must divide the step ({} s)", q.v, st.v)
                        .with_hint("guidance runs every `step`; the dynamics integrate a whole number of times in between"),
                );
                return None;
            }
            Some(q.v)
        }),
        (None, Some(st)) => Some(st.v / (st.v / 0.1).ceil().max(1.0)),
        (None, None) => None,
    };
    let estimation = match (b.value("estimation period"), step) {
        (Some(v), _) => cx
            .positive(v, Dim::TIME, "the estimation period")
            .and_then(|q| cx.at_least(q, floors::TIME_STEP_S, "the estimation period", "s"))
            .map(|q| q.v),
        (None, st) => st.map(|q| q.v),
    };

    let mut frame = Frame {
        area,
        duration: duration.map(|q| q.v),
        step: step.map(|q| q.v),
        fr: None,
        fmax: None,
        collision: None,
    };

    // 3. The map.
    let maps: Vec<&ast::Map> = m
        .items
        .iter()
        .filter_map(|i| if let Item::Map(x) = i { Some(x) } else { None })
        .collect();
    for extra in maps.iter().skip(1) {
        cx.push(
            error!(
                Code::DuplicateSetting,
                sp(extra.span),
                "the mission has more than one `map`"
            )
            .with_label(sp(maps[0].span), "first map here")
            .with_hint("put every threat and zone in one map"),
        );
    }
    let map = match maps.first() {
        Some(mp) => entities::map(cx, &mut frame, mp),
        None => {
            cx.push(error!(Code::Missing, head, "the mission needs a `map` with at least `fr`"; hint: "add `map {{ fr 0.005 /km^2 }}`"));
            None
        }
    };

    // 4. Entities.
    let mut targets = Vec::new();
    let mut intruders = Vec::new();
    let mut vehicles = Vec::new();
    let mut teams = Vec::new();
    let mut predictions = Vec::new();
    let mut terrain: Option<plan::Terrain> = None;
    let mut ok = true;
    for item in &m.items {
        match item {
            Item::Target(t) => push(&mut targets, entities::target(cx, &frame, t), &mut ok),
            Item::Intruder(t) => push(&mut intruders, entities::target(cx, &frame, t), &mut ok),
            Item::Uav(u) => push(&mut vehicles, entities::uav(cx, &frame, &names, u), &mut ok),
            Item::Team(t) => push(&mut teams, entities::team(cx, &frame, &names, t), &mut ok),
            Item::Predict(p) => push(&mut predictions, entities::predict(cx, &frame, p), &mut ok),
            Item::Terrain(t) => match (&terrain, entities::terrain(cx, t)) {
                (Some(_), _) => {
                    cx.push(error!(
                        Code::DuplicateSetting,
                        sp(t.span),
                        "the mission has more than one `terrain`"
                    ));
                }
                (None, Some(tr)) => terrain = Some(tr),
                (None, None) => ok = false,
            },
            _ => {}
        }
    }
    entities::cross_check(cx, &names, m, &vehicles, &teams);
    entities::hierarchy_links(cx, &frame, m, &vehicles, &mut teams);
    if let (Some(mp), Some(ar)) = (&map, &area) {
        zones::check(cx, m, ar, mp, &vehicles, &teams, !intruders.is_empty());
    }

    // 5. Rules and checks.
    let mut rules_out = Vec::new();
    let mut checks = Vec::new();
    let mut expectations = Vec::new();
    for item in &m.items {
        match item {
            Item::Rule(r) => push(&mut rules_out, rules::rule(cx, &frame, &names, r), &mut ok),
            Item::Check(c) if c.probability.is_none() => {
                push(&mut checks, rules::check(cx, &frame, &names, c), &mut ok)
            }
            Item::Expect(e) => push(&mut expectations, rules::expect(cx, e), &mut ok),
            _ => {}
        }
    }
    let mut prob_rules = Vec::new();
    for item in &m.items {
        let r = match item {
            Item::ProbRule(r) => uncertain::prob_rule(cx, &frame, &names, &rules_out, r),
            Item::Check(c) => match &c.probability {
                Some(pb) => uncertain::prob_check(cx, &frame, &names, c, pb),
                None => continue,
            },
            _ => continue,
        };
        push(&mut prob_rules, r, &mut ok);
    }
    let mut values: Vec<plan::UncertainValue> = std::mem::take(&mut cx.uncertain)
        .into_iter()
        .map(|(span, dist, nominal)| plan::UncertainValue {
            path: cx.dist_paths.get(&span).cloned().unwrap_or_default(),
            dist,
            nominal,
            loc: source_loc(cx, span),
        })
        .collect();
    values.sort_by_key(|v| v.loc.start);
    let uncertainty = plan::Uncertainty {
        values,
        confidence: confidence?,
        rules: prob_rules,
    };

    let plan = plan::Plan {
        format_version: plan::PLAN_FORMAT_VERSION,
        name: m.name.node.clone(),
        seed: seed?,
        area: area?,
        duration_s: duration?.v,
        step_s: step?.v,
        dynamics_step_s: dynamics_step?,
        estimation_period_s: estimation?,
        map: map?,
        terrain,
        targets,
        intruders,
        vehicles,
        teams,
        predictions,
        rules: rules_out,
        checks,
        expectations,
        uncertainty,
    };
    if !ok || cx.diags.iter().any(Diagnostic::is_error) {
        return None;
    }
    enforce_limits(cx, &plan, m, head).then_some(plan)
}

/// Refuse a Plan whose estimated work or memory passes the limits ([`crate::limits`]), at the
/// value responsible for the largest part of the estimate.
fn enforce_limits(cx: &mut Cx<'_>, plan: &plan::Plan, m: &ast::Mission, head: Span) -> bool {
    use crate::limits::{estimate, human_bytes, human_count};
    for (i, r) in m
        .items
        .iter()
        .filter_map(|i| if let Item::Rule(r) = i { Some(r) } else { None })
        .enumerate()
    {
        cx.culprits.insert(Culprit::Rule(i), sp(r.span));
    }
    let est = estimate(plan);
    let limits = cx.limits;
    let mut ok = true;
    type Check = (f64, f64, fn(&crate::limits::Part) -> f64, Code);
    let checks: [Check; 2] = [
        (
            est.samples(),
            limits.samples as f64,
            |p| p.samples,
            Code::WorkLimit,
        ),
        (
            est.bytes(),
            limits.memory_bytes as f64,
            |p| p.bytes,
            Code::MemoryLimit,
        ),
    ];
    for (total, limit, of, code) in checks {
        if total <= limit {
            continue;
        }
        ok = false;
        // The rules count as one part (a million small rules are one cause).
        let is_rule = |p: &&crate::limits::Part| matches!(p.culprit, Culprit::Rule(_));
        let rules_total: f64 = est.parts.iter().filter(is_rule).map(of).sum();
        let worst = est
            .parts
            .iter()
            .filter(|p| !is_rule(p))
            .max_by(|a, b| of(a).total_cmp(&of(b)));
        let (worst_what, span) = match worst {
            Some(w) if of(w) >= rules_total => {
                let c = &w.culprit;
                let span = cx
                    .culprits
                    .get(c)
                    .or_else(|| match c {
                        Culprit::Mission("dynamics step") => {
                            cx.culprits.get(&Culprit::Mission("step"))
                        }
                        Culprit::Prediction(name, _) => {
                            cx.culprits.get(&Culprit::Prediction(name.clone(), ""))
                        }
                        _ => None,
                    })
                    .copied()
                    .unwrap_or(head);
                (w.what.clone(), span)
            }
            _ => {
                // Point at the first rule past the limit, not at one of a million.
                let mut acc = total - rules_total;
                let mut at = head;
                for p in est.parts.iter().filter(is_rule) {
                    acc += of(p);
                    if acc > limit {
                        at = cx.culprits.get(&p.culprit).copied().unwrap_or(head);
                        break;
                    }
                }
                (format!("{} rules over the flight", plan.rules.len()), at)
            }
        };
        let (noun, fmt_total, fmt_limit, flag): (_, String, String, _) = if code == Code::WorkLimit
        {
            (
                "work",
                format!("{} samples", human_count(total)),
                format!("{} samples", human_count(limit)),
                "--limit-samples",
            )
        } else {
            (
                "memory",
                human_bytes(total),
                human_bytes(limit),
                "--limit-memory",
            )
        };
        cx.push(
            error!(
                code,
                span,
                "this mission needs about {fmt_total} of {noun}, more than the limit of {fmt_limit}"
            )
            .with_label(span, format!("the largest part: {worst_what}"))
            .with_hint(format!(
                "make the value here coarser, or raise the limit with `{flag}` if the work is meant"
            )),
        );
    }
    ok
}

fn push<T>(out: &mut Vec<T>, x: Option<T>, ok: &mut bool) {
    match x {
        Some(x) => out.push(x),
        None => *ok = false,
    }
}

/// `x a .. b, y c .. d` (both required).
pub(crate) fn area(cx: &mut Cx<'_>, v: &Value, what: &str) -> Option<plan::Area> {
    area_keys(cx, v, what, &["x", "y"])
}

/// [`area`] where the block may hold further keys (`z` in a prediction grid).
pub(crate) fn area_keys(
    cx: &mut Cx<'_>,
    v: &Value,
    what: &str,
    keys: &[&str],
) -> Option<plan::Area> {
    let (_, params) = head_and_params(v);
    let b = cx.block(what, sp(v.span()), params, keys);
    let x = cx
        .require(&b, "x", what, "x -10 km .. 10 km")
        .and_then(|v| cx.range(v, Dim::LENGTH, "the x range", false));
    let y = cx
        .require(&b, "y", what, "y -10 km .. 10 km")
        .and_then(|v| cx.range(v, Dim::LENGTH, "the y range", false));
    let ((x0, x1), (y0, y1)) = (x?, y?);
    Some(plan::Area {
        x_min_m: x0.v,
        x_max_m: x1.v,
        y_min_m: y0.v,
        y_max_m: y1.v,
    })
}

/// 1-based line and column, and the byte range, of a span (for reports downstream).
pub(crate) fn source_loc(cx: &Cx<'_>, s: sortie_dsl::Span) -> plan::SourceLoc {
    let (line, column) = cx.line_column(s.start as usize);
    plan::SourceLoc {
        line: line as u32,
        column: column as u32,
        start: s.start,
        end: s.end,
    }
}
