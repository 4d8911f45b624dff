//! Shrinking a failing mission (issue 15): make a deterministic mission smaller while a named
//! rule still fails, so the person reading the counterexample sees only what matters.
//!
//! Every candidate is a text edit of the current (canonically formatted) mission, formatted,
//! compiled, flown and checked; it is kept when the named rule still fails (outcome `fail`).
//! The passes, in order, repeated until a round changes nothing or the budget (candidates
//! tried) is spent:
//!
//! 1. **entities**: threats, zones, targets, intruders, vehicles, teams, terrain, predictions,
//!    the other rules, checks and `expect` lines, removed by greedy delta debugging (Zeller &
//!    Hildebrandt 2002, the complement-free variant): chunks of half the remaining units,
//!    then quarters, … then one at a time; a removed chunk that keeps the failure stays removed;
//! 2. **params**: every entry of every block (a vehicle's `sensor`, a threat's `velocity`, a
//!    target's later phase, a mission setting with a default) the same way; the compiler
//!    refuses the ones a block needs, which costs a compile and no flight;
//! 3. **duration**: cut to one step past the step after the first violation;
//! 4. **laws**: each motion law `speed(t) = …` / `heading(t) = …` replaced by one of its own
//!    literal quantities (a constant law), the first that keeps the failure;
//! 5. **numbers**: each number outside the named rule rounded to 1, 2, … significant digits,
//!    the shortest that keeps the failure.
//!
//! The named rule is never edited. Oracle: `campaign/tests/shrink.rs` generates a 40-threat,
//! 4-vehicle mission where only two threats and one vehicle can matter and checks that the
//! result keeps exactly those.

use serde::Serialize;
use sortie_checker::Outcome;
use sortie_dsl::{Item, MapEntry, Mission, Span, TargetEntry, UavEntry};

/// What to shrink for.
#[derive(Debug, Clone)]
pub struct Options {
    pub rule: String,
    /// The most candidates tried (each compiled; those that compile are flown and checked).
    pub budget: u64,
    /// Where the mission came from, for the result's header (e.g. its file name); the header
    /// replaces the comments before `mission`, which describe the unshrunk mission.
    pub origin: String,
}

/// One kept edit.
#[derive(Debug, Clone, Serialize)]
pub struct Step {
    pub pass: &'static str,
    pub what: String,
    /// The size after it, bytes.
    pub bytes: usize,
}

/// The size of a mission.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Size {
    pub bytes: usize,
    pub lines: usize,
    pub threats: usize,
    pub zones: usize,
    pub vehicles: usize,
    pub targets: usize,
    pub teams: usize,
    pub rules: usize,
    pub checks: usize,
}

/// The result.
#[derive(Debug, Clone, Serialize)]
pub struct Shrunk {
    pub rule: String,
    pub before: Size,
    pub after: Size,
    /// The rule's margin before and after (in its verdict's unit).
    pub margin_before: f64,
    pub margin_after: f64,
    pub unit: String,
    pub first_violation_s: Option<f64>,
    pub candidates: u64,
    pub flights: u64,
    pub budget: u64,
    pub budget_spent: bool,
    pub steps: Vec<Step>,
    /// The shrunk mission, canonically formatted.
    #[serde(skip)]
    pub source: String,
}

/// Why a mission cannot be shrunk.
#[derive(Debug, Clone)]
pub enum ShrinkError {
    /// It does not compile (exit 2).
    Spec(Vec<sortie_compiler::Diagnostic>),
    /// It has uncertain values: shrinking needs one deterministic mission.
    Uncertain(usize),
    UnknownRule {
        name: String,
        known: Vec<String>,
    },
    /// The rule does not fail (its outcome, margin and unit).
    Passes {
        outcome: String,
        margin: Option<f64>,
        unit: String,
    },
    /// The engine cannot fly it (exit 3).
    Fly(String),
}

impl std::fmt::Display for ShrinkError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ShrinkError::Spec(_) => write!(f, "the mission does not compile"),
            ShrinkError::Uncertain(n) => write!(
                f,
                "the mission has {n} uncertain value{}; shrink takes a deterministic mission (write one with `sortie falsify FILE --emit-counterexample OUT.mission` or `sortie check FILE --runs N --emit-counterexample OUT.mission`)",
                if *n == 1 { "" } else { "s" }
            ),
            ShrinkError::UnknownRule { name, known } => write!(
                f,
                "no rule `{name}` in the mission; its rules are: {}",
                known.join(", ")
            ),
            ShrinkError::Passes {
                outcome,
                margin,
                unit,
            } => write!(
                f,
                "rule does not fail (outcome {outcome}{}): there is nothing to shrink",
                margin
                    .map(|m| format!(", margin {m:e} {unit}"))
                    .unwrap_or_default()
            ),
            ShrinkError::Fly(m) => write!(f, "cannot fly the mission: {m}"),
        }
    }
}

#[derive(Debug, Clone, Copy)]
struct Failure {
    margin: f64,
    first_violation_s: Option<f64>,
}

struct Oracle<'a> {
    rule: &'a str,
    candidates: u64,
    flights: u64,
    budget: u64,
    unit: String,
}

impl Oracle<'_> {
    fn spent(&self) -> bool {
        self.candidates >= self.budget
    }

    /// Format, compile, fly and check `text`: the formatted text and the failure when the
    /// rule still fails.
    fn test(&mut self, text: &str) -> Option<(String, Failure)> {
        if self.spent() {
            return None;
        }
        self.candidates += 1;
        let text = sortie_dsl::format_source(text).ok()?;
        let plan = sortie_compiler::compile(&text).plan?;
        if !plan.uncertainty.values.is_empty() {
            return None;
        }
        let rule = plan.rules.iter().find(|r| r.name == self.rule)?;
        self.flights += 1;
        let flight = sortie_engine::fly(&plan).ok()?;
        let v = sortie_checker::check_rule(&plan, &flight, rule);
        (v.outcome == Outcome::Fail).then(|| {
            (
                text,
                Failure {
                    margin: v.margin.unwrap_or(f64::NAN),
                    first_violation_s: v.first_violation_s,
                },
            )
        })
    }
}

fn parse(text: &str) -> Mission {
    sortie_dsl::parse(text)
        .ast
        .expect("the current mission is formatted and parses")
}

/// The size of a mission's text.
pub fn size(text: &str) -> Size {
    let ast = sortie_dsl::parse(text).ast;
    let mut s = Size {
        bytes: text.len(),
        lines: text.lines().count(),
        threats: 0,
        zones: 0,
        vehicles: 0,
        targets: 0,
        teams: 0,
        rules: 0,
        checks: 0,
    };
    for item in ast.iter().flat_map(|a| &a.items) {
        match item {
            Item::Map(m) => {
                for e in &m.entries {
                    match e {
                        MapEntry::Threat(_) => s.threats += 1,
                        MapEntry::Zone(_) => s.zones += 1,
                        MapEntry::Param(_) => {}
                    }
                }
            }
            Item::Uav(_) => s.vehicles += 1,
            Item::Target(_) | Item::Intruder(_) => s.targets += 1,
            Item::Team(_) => s.teams += 1,
            Item::Rule(_) | Item::ProbRule(_) => s.rules += 1,
            Item::Check(_) => s.checks += 1,
            _ => {}
        }
    }
    s
}

/// The removable entities, in source order, with a label.
fn entities(ast: &Mission, rule: &str) -> Vec<(Span, String)> {
    let mut out = Vec::new();
    for item in &ast.items {
        match item {
            Item::Setting(_) => {}
            Item::Map(m) => {
                for e in &m.entries {
                    match e {
                        MapEntry::Threat(t) => {
                            out.push((t.span, format!("threat {}", t.name.node)))
                        }
                        MapEntry::Zone(z) => out.push((z.span, format!("zone {}", z.name.node))),
                        MapEntry::Param(_) => {}
                    }
                }
            }
            Item::Rule(r) if r.name.node == rule => {}
            Item::Rule(r) => out.push((r.span, format!("rule {}", r.name.node))),
            Item::ProbRule(r) => out.push((r.span, format!("rule {}", r.name.node))),
            Item::Uav(u) => out.push((u.span, format!("uav {}", u.name.node))),
            Item::Target(t) => out.push((t.span, format!("target {}", t.name.node))),
            Item::Intruder(t) => out.push((t.span, format!("intruder {}", t.name.node))),
            Item::Team(t) => out.push((t.span, format!("team {}", t.name.node))),
            Item::Terrain(t) => out.push((t.span, "terrain".into())),
            Item::Predict(p) => out.push((p.span, format!("predict {}", p.name.node))),
            Item::Check(c) => out.push((c.span, format!("check {:?}", c.property.node))),
            Item::Expect(e) => out.push((e.span, "expect".into())),
        }
    }
    out
}

/// Every entry of every block (and the mission's settings), in source order.
fn params(ast: &Mission, _rule: &str) -> Vec<(Span, String)> {
    let mut out = Vec::new();
    let mut push = |owner: &str, span: Span, what: &str| {
        out.push((span, format!("{owner}: {what}")));
    };
    for item in &ast.items {
        match item {
            Item::Setting(p) => push("mission", p.span, &p.key.node),
            Item::Map(m) => {
                for e in &m.entries {
                    match e {
                        MapEntry::Param(p) => push("map", p.span, &p.key.node),
                        MapEntry::Threat(t) => t.params.iter().for_each(|p| {
                            push(&format!("threat {}", t.name.node), p.span, &p.key.node)
                        }),
                        MapEntry::Zone(z) => z.params.iter().for_each(|p| {
                            push(&format!("zone {}", z.name.node), p.span, &p.key.node)
                        }),
                    }
                }
            }
            Item::Uav(u) => {
                let owner = format!("uav {}", u.name.node);
                for e in &u.entries {
                    match e {
                        UavEntry::Param(p) => push(&owner, p.span, &p.key.node),
                        UavEntry::Guidance(g) => g
                            .params
                            .iter()
                            .for_each(|p| push(&owner, p.span, &p.key.node)),
                    }
                }
            }
            Item::Target(t) | Item::Intruder(t) => {
                let owner = format!("target {}", t.name.node);
                for e in &t.entries {
                    match e {
                        TargetEntry::Param(p) => push(&owner, p.span, &p.key.node),
                        TargetEntry::Law(l) => push(&owner, l.span, "a law"),
                        TargetEntry::Phase(ph) => push(&owner, ph.span, "a phase"),
                    }
                }
            }
            Item::Team(t) => t
                .params
                .iter()
                .for_each(|p| push(&format!("team {}", t.name.node), p.span, &p.key.node)),
            _ => {}
        }
    }
    out
}

/// `text` without the spans `cut`.
fn without(text: &str, cut: &[(Span, String)]) -> String {
    let mut spans: Vec<Span> = cut.iter().map(|(s, _)| *s).collect();
    spans.sort_by_key(|s| std::cmp::Reverse(s.start));
    let mut t = text.to_string();
    for s in spans {
        t.replace_range(s.range(), "");
    }
    t
}

/// The removable units of a mission (given the named rule), with labels.
type Units = dyn Fn(&Mission, &str) -> Vec<(Span, String)>;

/// Greedy delta debugging over the units `units(ast)` gives.
/// The shrink so far: the current text, its failure and the accepted steps.
struct Progress<'a> {
    oracle: Oracle<'a>,
    cur: String,
    fail: Failure,
    steps: Vec<Step>,
}

impl Progress<'_> {
    /// Test `candidate`; if the rule still fails, make it current and record the step.
    fn try_accept(
        &mut self,
        pass: &'static str,
        candidate: &str,
        what: impl FnOnce() -> String,
    ) -> bool {
        let Some((text, f)) = self.oracle.test(candidate) else {
            return false;
        };
        self.cur = text;
        self.fail = f;
        self.steps.push(Step {
            pass,
            what: what(),
            bytes: self.cur.len(),
        });
        true
    }
}

fn reduce(pass: &'static str, units: &Units, p: &mut Progress) -> bool {
    let mut changed = false;
    let n0 = units(&parse(&p.cur), p.oracle.rule).len();
    let mut chunk = (n0 / 2).max(1);
    loop {
        let mut progressed = false;
        let mut i = 0;
        loop {
            let us = units(&parse(&p.cur), p.oracle.rule);
            if i >= us.len() || p.oracle.spent() {
                break;
            }
            let end = (i + chunk).min(us.len());
            let cut = &us[i..end];
            let what = || {
                if cut.len() == 1 {
                    format!("removed {}", cut[0].1)
                } else {
                    format!(
                        "removed {} units: {}",
                        cut.len(),
                        cut.iter()
                            .map(|c| c.1.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            };
            if p.try_accept(pass, &without(&p.cur, cut), what) {
                progressed = true;
                changed = true;
            } else {
                i += chunk;
            }
        }
        if p.oracle.spent() {
            break;
        }
        if chunk == 1 {
            if !progressed {
                break;
            }
        } else {
            chunk /= 2;
        }
    }
    changed
}

fn shorten_duration(p: &mut Progress) -> bool {
    let Some(t1) = p.fail.first_violation_s else {
        return false;
    };
    let Some(plan) = sortie_compiler::compile(&p.cur).plan else {
        return false;
    };
    let ast = parse(&p.cur);
    let Some(span) = ast.items.iter().find_map(|i| match i {
        Item::Setting(p) if p.key.node == "duration" => Some(p.value.span()),
        _ => None,
    }) else {
        return false;
    };
    let step = plan.step_s;
    for extra in 1..=3 {
        let d = ((t1 / step).floor() + 1.0 + extra as f64) * step;
        if d >= plan.duration_s {
            return false;
        }
        let mut text = p.cur.clone();
        text.replace_range(span.range(), &format!("{} s", d));
        if p.try_accept("duration", &text, || {
            format!("duration {} s -> {d} s", plan.duration_s)
        }) {
            return true;
        }
    }
    false
}

/// Literal quantities and numbers of an expression, in source order.
fn literals(e: &sortie_dsl::Expr, out: &mut Vec<Span>) {
    use sortie_dsl::Expr;
    match e {
        Expr::Number(n) => out.push(n.span),
        Expr::Quantity(q) => out.push(q.span),
        Expr::Ident(_) => {}
        Expr::Tuple(xs, _) | Expr::Call(_, xs, _) => xs.iter().for_each(|x| literals(x, out)),
        Expr::Neg(x, _) => literals(x, out),
        Expr::Bin(_, a, b, _) => {
            literals(a, out);
            literals(b, out);
        }
    }
}

/// The spans of the motion laws' expressions, with their owners.
fn laws(ast: &Mission) -> Vec<(Span, Vec<Span>, String)> {
    let mut out = Vec::new();
    for item in &ast.items {
        if let Item::Target(t) | Item::Intruder(t) = item {
            let mut add = |l: &sortie_dsl::Law| {
                let mut lits = Vec::new();
                literals(&l.expr, &mut lits);
                if !matches!(
                    l.expr,
                    sortie_dsl::Expr::Number(_) | sortie_dsl::Expr::Quantity(_)
                ) {
                    out.push((l.expr.span(), lits, format!("a law of {}", t.name.node)));
                }
            };
            for e in &t.entries {
                match e {
                    TargetEntry::Law(l) => add(l),
                    TargetEntry::Phase(p) => p.laws.iter().for_each(&mut add),
                    TargetEntry::Param(_) => {}
                }
            }
        }
    }
    out
}

fn simplify_laws(p: &mut Progress) -> bool {
    let mut changed = false;
    let mut k = 0;
    loop {
        let ls = laws(&parse(&p.cur));
        if k >= ls.len() || p.oracle.spent() {
            return changed;
        }
        let (span, lits, what) = &ls[k];
        let mut kept = false;
        for lit in lits {
            let mut text = p.cur.clone();
            let lit_text = p.cur[lit.range()].to_string();
            text.replace_range(span.range(), &lit_text);
            if p.try_accept("laws", &text, || format!("{what} -> {lit_text}")) {
                changed = true;
                kept = true;
                break;
            }
        }
        // A simplified law is a single literal and leaves the list; the next one moves up.
        if !kept {
            k += 1;
        }
    }
}

/// Every number's span outside the named rule and the seed, in source order.
fn numbers(ast: &Mission, rule: &str) -> Vec<Span> {
    let mut keep_out: Vec<Span> = Vec::new();
    for item in &ast.items {
        match item {
            Item::Rule(r) if r.name.node == rule => keep_out.push(r.span),
            Item::Setting(p) if p.key.node == "seed" => keep_out.push(p.span),
            _ => {}
        }
    }
    let mut json = serde_json::to_value(ast).expect("the AST serialises");
    if let Some(o) = json.as_object_mut() {
        o.remove("comments");
    }
    let mut out = Vec::new();
    fn walk(v: &serde_json::Value, out: &mut Vec<Span>) {
        match v {
            serde_json::Value::Object(o) => {
                if o.len() == 2
                    && let (Some(serde_json::Value::String(t)), Some(s)) =
                        (o.get("text"), o.get("span"))
                    && t.parse::<f64>().is_ok()
                    && let Ok(span) = serde_json::from_value::<Span>(s.clone())
                {
                    out.push(span);
                    return;
                }
                o.values().for_each(|x| walk(x, out));
            }
            serde_json::Value::Array(xs) => xs.iter().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    walk(&json, &mut out);
    out.retain(|s| {
        !keep_out
            .iter()
            .any(|k| k.start <= s.start && s.end <= k.end)
    });
    out.sort_by_key(|s| s.start);
    out.dedup();
    out
}

/// `v` rounded to `digits` significant digits, as the shortest decimal text.
pub fn round_text(v: f64, digits: usize) -> String {
    let r: f64 = format!("{:.*e}", digits.saturating_sub(1), v)
        .parse()
        .unwrap_or(v);
    let s = format!("{r}");
    if s == "-0" { "0".into() } else { s }
}

fn round_numbers(p: &mut Progress) -> bool {
    let mut changed = false;
    let mut k = 0;
    loop {
        let ns = numbers(&parse(&p.cur), p.oracle.rule);
        if k >= ns.len() || p.oracle.spent() {
            return changed;
        }
        let span = ns[k];
        let text = p.cur[span.range()].to_string();
        let v: f64 = text.parse().unwrap_or(f64::NAN);
        if v.is_finite() {
            for digits in 1..=6 {
                let r = round_text(v, digits);
                if r.len() >= text.len() {
                    break;
                }
                let mut cand = p.cur.clone();
                cand.replace_range(span.range(), &r);
                if p.try_accept("numbers", &cand, || format!("{text} -> {r}")) {
                    changed = true;
                    break;
                }
            }
        }
        k += 1;
    }
}

/// Shrink `src` while `opts.rule` still fails.
pub fn shrink(src: &str, opts: &Options) -> Result<Shrunk, ShrinkError> {
    let compiled = sortie_compiler::compile(src);
    let Some(plan) = compiled.plan else {
        return Err(ShrinkError::Spec(compiled.diagnostics));
    };
    if !plan.uncertainty.values.is_empty() {
        return Err(ShrinkError::Uncertain(plan.uncertainty.values.len()));
    }
    let Some(rule) = plan.rules.iter().find(|r| r.name == opts.rule) else {
        return Err(ShrinkError::UnknownRule {
            name: opts.rule.clone(),
            known: plan.rules.iter().map(|r| r.name.clone()).collect(),
        });
    };
    let flight = sortie_engine::fly(&plan).map_err(|e| ShrinkError::Fly(e.to_string()))?;
    let v = sortie_checker::check_rule(&plan, &flight, rule);
    if v.outcome != Outcome::Fail {
        return Err(ShrinkError::Passes {
            outcome: v.outcome.as_str().into(),
            margin: v.margin,
            unit: v.unit,
        });
    }
    let fail = Failure {
        margin: v.margin.unwrap_or(f64::NAN),
        first_violation_s: v.first_violation_s,
    };
    let margin_before = fail.margin;
    let oracle = Oracle {
        rule: &opts.rule,
        candidates: 0,
        flights: 1,
        budget: opts.budget,
        unit: v.unit.clone(),
    };
    // The formatted text must still fail (formatting never changes the tree).
    let cur = match sortie_dsl::format_source(src) {
        Ok(t) => t,
        Err(_) => src.to_string(),
    };
    let mut p = Progress {
        oracle,
        cur,
        fail,
        steps: Vec::new(),
    };
    for _round in 0..4 {
        let mut changed = false;
        changed |= reduce("entities", &entities, &mut p);
        changed |= reduce("params", &params, &mut p);
        changed |= shorten_duration(&mut p);
        changed |= simplify_laws(&mut p);
        changed |= round_numbers(&mut p);
        if !changed || p.oracle.spent() {
            break;
        }
    }
    let Progress {
        oracle,
        mut cur,
        fail,
        steps,
    } = p;
    let header = format!(
        "// Shrunk by `sortie shrink --rule {}` from {} (spec hash {}) in {} steps.\n// Rule `{}` fails here with margin {:e} {}.\n//\n// expect: violation {}\n",
        opts.rule,
        opts.origin,
        sortie_checker::spec_hash(src.as_bytes()),
        steps.len(),
        opts.rule,
        fail.margin,
        oracle.unit,
        opts.rule
    );
    if let Some(ast) = sortie_dsl::parse(&cur).ast {
        let keyword = cur[..ast.name.span.start as usize]
            .rfind("mission")
            .unwrap_or(0);
        if let Ok(t) = sortie_dsl::format_source(&format!("{header}{}", &cur[keyword..])) {
            cur = t;
        }
    }
    Ok(Shrunk {
        rule: opts.rule.clone(),
        before: size(src),
        after: size(&cur),
        margin_before,
        margin_after: fail.margin,
        unit: oracle.unit.clone(),
        first_violation_s: fail.first_violation_s,
        candidates: oracle.candidates,
        flights: oracle.flights,
        budget: opts.budget,
        budget_spent: oracle.spent(),
        steps,
        source: cur,
    })
}

/// The text report.
pub fn render_text(s: &Shrunk, file: &str) -> String {
    let sz = |z: &Size| {
        format!(
            "{} bytes, {} lines, {} threats, {} zones, {} vehicles, {} targets, {} teams, {} rules, {} checks",
            z.bytes, z.lines, z.threats, z.zones, z.vehicles, z.targets, z.teams, z.rules, z.checks
        )
    };
    let mut out = format!(
        "{file}: shrunk while rule `{}` fails: {} candidates tried ({} flown){}\n  before: {}\n  after:  {}\n  margin {:e} -> {:e} {}\n  steps ({}):\n",
        s.rule,
        s.candidates,
        s.flights,
        if s.budget_spent {
            format!(", budget {} spent", s.budget)
        } else {
            String::new()
        },
        sz(&s.before),
        sz(&s.after),
        s.margin_before,
        s.margin_after,
        s.unit,
        s.steps.len()
    );
    for st in &s.steps {
        out.push_str(&format!(
            "    {:<9} {} ({} bytes)\n",
            st.pass, st.what, st.bytes
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_gives_the_shortest_text() {
        assert_eq!(round_text(8.333333, 1), "8");
        assert_eq!(round_text(8.333333, 2), "8.3");
        assert_eq!(round_text(3123.456789, 3), "3120");
        assert_eq!(round_text(-0.00123456, 2), "-0.0012");
        assert_eq!(round_text(0.04, 1), "0.04");
    }
}
