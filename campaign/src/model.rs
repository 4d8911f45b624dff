//! A mission with uncertain values, and its instances: `instantiate(run)` is the Plan of run
//! `run`, with every distribution replaced by that run's draw.
//!
//! An instance is made by writing the drawn values into the parsed mission (as a number in the
//! unit of the distribution's first argument, or the chosen argument of a `choice`) and lowering
//! it again, so a drawn value goes through exactly the checks a written one does (a draw outside
//! the area or the speed limits is reported like a typo). Sweeps set values the same way
//! ([`Model::with_values`]).

use sortie_compiler::{Diagnostic, paths};
use sortie_dsl::{Mission, Number, Quantity, Span, Spanned, Value};
use sortie_plan::Plan;

use crate::draw::{Drawn, draw, run_seed};
use crate::patch::{self, Instances};

/// A compiled mission kept with its syntax tree, for instances.
#[derive(Debug, Clone)]
pub struct Model {
    pub src: String,
    pub ast: Mission,
    /// The nominal Plan (distributions at their nominal values).
    pub plan: Plan,
    /// The syntax of each uncertain value (aligned with `plan.uncertainty.values`).
    dists: Vec<sortie_dsl::Dist>,
    /// How a run's Plan is made: patched into the nominal Plan, or lowered again.
    pub instances: Instances,
    /// Per uncertain value: the SI factor of its first argument's unit (`None`: a number).
    factors: Vec<Option<sortie_compiler::units::Unit>>,
}

/// Why an instance could not be made.
#[derive(Debug, Clone)]
pub struct InstanceError {
    pub diagnostics: Vec<Diagnostic>,
}

impl Model {
    /// Parse and compile `src`; the diagnostics on failure.
    pub fn new(src: &str) -> Result<Model, Vec<Diagnostic>> {
        let compiled = sortie_compiler::compile(src);
        let Some(plan) = compiled.plan else {
            return Err(compiled.diagnostics);
        };
        let ast = sortie_compiler::frontend::parse(src)?;
        Model::from_parts(src, ast, plan)
    }

    /// A model of an already compiled mission.
    pub fn from_parts(src: &str, ast: Mission, plan: Plan) -> Result<Model, Vec<Diagnostic>> {
        let mut dists = Vec::new();
        for u in &plan.uncertainty.values {
            let span = Span::new(u.loc.start as usize, u.loc.end as usize);
            match find_dist(&ast, span) {
                Some(d) => dists.push(d),
                None => {
                    return Err(vec![Diagnostic::error(
                        sortie_compiler::Code::UncertainNotHere,
                        span.into(),
                        format!("internal: no distribution found at `{}`", u.path),
                    )]);
                }
            }
        }
        let factors = dists
            .iter()
            .map(|d| match &d.args[0] {
                Value::Quantity(q) => sortie_compiler::units::parse_unit(&q.unit.node).ok(),
                _ => None,
            })
            .collect();
        let mut m = Model {
            src: src.to_string(),
            ast,
            plan,
            dists,
            instances: Instances::Lower {
                reason: "not probed yet".into(),
            },
            factors,
        };
        if m.is_uncertain() {
            let lower = |xs: &[Drawn]| {
                m.lower_draws(xs)
                    .ok()
                    .and_then(|p| serde_json::to_value(p).ok())
            };
            let q = |i: usize, x: Drawn| m.compiled(i, x);
            m.instances = patch::build(&m.plan, &q, &lower);
        }
        Ok(m)
    }

    /// The value the compiler reads for draw `x` of uncertain value `i`: the number written in
    /// the unit of the distribution's first argument, read back and converted to SI (exactly
    /// what lowering the written spec gives), or the chosen value of a `choice`.
    pub fn compiled(&self, i: usize, x: Drawn) -> f64 {
        if x.choice.is_some() {
            return x.value;
        }
        match &self.factors[i] {
            Some(u) => {
                let text = format!("{}", x.value / u.to_si(1.0));
                u.to_si(text.parse().unwrap_or(f64::NAN))
            }
            None => format!("{}", x.value).parse().unwrap_or(f64::NAN),
        }
    }

    /// Whether the mission has uncertain values.
    pub fn is_uncertain(&self) -> bool {
        !self.dists.is_empty()
    }

    /// Run `run`'s draws, one per uncertain value (pure in seed, run, path).
    pub fn draws(&self, run: u64) -> Vec<Drawn> {
        self.plan
            .uncertainty
            .values
            .iter()
            .map(|u| draw(self.plan.seed, run, &u.path, &u.dist))
            .collect()
    }

    /// The Plan of run `run`: its draws written in, and its own engine seed ([`run_seed`]).
    pub fn instantiate(&self, run: u64) -> Result<Plan, InstanceError> {
        let draws = self.draws(run);
        let patched = match &self.instances {
            Instances::Patch(p) => p.patch(&draws, &|i, x| self.compiled(i, x)),
            Instances::Lower { .. } => None,
        };
        let mut plan = match patched {
            Some(p) => p,
            None => self.with_draws(&draws)?,
        };
        plan.seed = run_seed(self.plan.seed, run);
        Ok(plan)
    }

    /// The Plan with these draws (one per uncertain value), patched into the nominal Plan where
    /// the draws lie in the verified range, else written into the spec and lowered again; the
    /// mission seed unchanged (what `sortie check` flies for the counterexample written with
    /// [`Model::written_text`]).
    pub fn plan_with(&self, draws: &[Drawn]) -> Result<Plan, InstanceError> {
        if let Instances::Patch(p) = &self.instances
            && let Some(plan) = p.patch(draws, &|i, x| self.compiled(i, x))
        {
            return Ok(plan);
        }
        self.with_draws(draws)
    }

    /// The source span of uncertain value `i`'s distribution.
    pub fn dist_span(&self, i: usize) -> Span {
        self.dists[i].span
    }

    /// Draw `x` of uncertain value `i` as the spec would write it: the number in the unit of
    /// the distribution's first argument (`2734.5 m`), or the chosen argument of a `choice`
    /// as written.
    pub fn written_text(&self, i: usize, x: Drawn) -> String {
        let d = &self.dists[i];
        if let Some(k) = x.choice {
            return self.src[d.args[k].span().range()].to_string();
        }
        match written(d, x) {
            Value::Quantity(q) => format!("{} {}", q.number.text, q.unit.node),
            Value::Number(n) => n.text,
            other => self.src[other.span().range()].to_string(),
        }
    }

    /// The Plan with these draws written in and lowered again, the slow way (the mission seed
    /// unchanged): the oracle of the patched instances, and the path of draws outside the
    /// verified range.
    pub fn with_draws(&self, draws: &[Drawn]) -> Result<Plan, InstanceError> {
        self.lower_draws(draws)
    }

    fn lower_draws(&self, draws: &[Drawn]) -> Result<Plan, InstanceError> {
        let mut ast = self.ast.clone();
        for (d, x) in self.dists.iter().zip(draws) {
            let v = written(d, *x);
            paths::replace_at(&mut ast, d.span, &v);
        }
        self.lower(&ast)
    }

    /// The Plan with the values at these paths replaced (sweeps); `Err` names the first path
    /// that is not in the spec.
    pub fn with_values(
        &self,
        sets: &[(String, Value)],
    ) -> Result<Result<Plan, InstanceError>, String> {
        let mut ast = self.ast.clone();
        for (path, v) in sets {
            if !paths::replace(&mut ast, path, v) {
                return Err(path.clone());
            }
        }
        Ok(self.lower(&ast))
    }

    fn lower(&self, ast: &Mission) -> Result<Plan, InstanceError> {
        let (plan, diagnostics) = sortie_compiler::lower_to_plan(ast, &self.src);
        match plan {
            Some(p) if !diagnostics.iter().any(Diagnostic::is_error) => Ok(p),
            _ => Err(InstanceError { diagnostics }),
        }
    }
}

fn find_dist(ast: &Mission, span: Span) -> Option<sortie_dsl::Dist> {
    let mut out = None;
    visit_dists(ast, &mut |d| {
        if d.span == span {
            out = Some(d.clone());
        }
    });
    out
}

fn visit_dists(ast: &Mission, f: &mut dyn FnMut(&sortie_dsl::Dist)) {
    fn value(v: &Value, f: &mut dyn FnMut(&sortie_dsl::Dist)) {
        match v {
            Value::Dist(d) => f(d),
            Value::Tuple(xs, _) | Value::List(xs, _) => xs.iter().for_each(|x| value(x, f)),
            Value::Range(a, b, _) => {
                value(a, f);
                value(b, f);
            }
            Value::Timed(ks, _) => ks.iter().for_each(|k| {
                value(&k.value, f);
                value(&k.at, f);
            }),
            Value::With(h, ps, _) => {
                value(h, f);
                ps.iter().for_each(|p| value(&p.value, f));
            }
            Value::Params(ps, _) | Value::Block(ps, _) => {
                ps.iter().for_each(|p| value(&p.value, f))
            }
            _ => {}
        }
    }
    use sortie_dsl::{Item, MapEntry, TargetEntry, UavEntry};
    for item in &ast.items {
        match item {
            Item::Setting(p) => value(&p.value, f),
            Item::Map(m) => {
                for e in &m.entries {
                    match e {
                        MapEntry::Param(p) => value(&p.value, f),
                        MapEntry::Threat(t) => t.params.iter().for_each(|p| value(&p.value, f)),
                        MapEntry::Zone(z) => z.params.iter().for_each(|p| value(&p.value, f)),
                    }
                }
            }
            Item::Target(t) | Item::Intruder(t) => {
                for e in &t.entries {
                    if let TargetEntry::Param(p) = e {
                        value(&p.value, f);
                    }
                }
            }
            Item::Uav(u) => {
                for e in &u.entries {
                    match e {
                        UavEntry::Param(p) => value(&p.value, f),
                        UavEntry::Guidance(g) => g.params.iter().for_each(|p| value(&p.value, f)),
                    }
                }
            }
            Item::Team(t) => t.params.iter().for_each(|p| value(&p.value, f)),
            Item::Terrain(t) => t.params.iter().for_each(|p| value(&p.value, f)),
            Item::Predict(p) => p.params.iter().for_each(|q| value(&q.value, f)),
            _ => {}
        }
    }
}

/// A drawn value as the spec would write it: the chosen argument of a `choice`, else the number
/// in the unit of the first argument.
fn written(d: &sortie_dsl::Dist, x: Drawn) -> Value {
    if let Some(i) = x.choice {
        let mut v = d.args[i].clone();
        set_span(&mut v, d.span);
        return v;
    }
    match &d.args[0] {
        Value::Quantity(q) => {
            let factor = sortie_compiler::units::parse_unit(&q.unit.node)
                .map(|u| u.to_si(1.0))
                .unwrap_or(1.0);
            Value::Quantity(Quantity {
                number: Number {
                    text: format!("{}", x.value / factor),
                    span: d.span,
                },
                unit: Spanned::new(q.unit.node.clone(), d.span),
                span: d.span,
            })
        }
        _ => Value::Number(Number {
            text: format!("{}", x.value),
            span: d.span,
        }),
    }
}

fn set_span(v: &mut Value, span: Span) {
    match v {
        Value::Number(n) => n.span = span,
        Value::Quantity(q) => {
            q.span = span;
            q.number.span = span;
            q.unit.span = span;
        }
        _ => {}
    }
}
