//! Falsification (issue 15): search a spec's uncertain values for the draw that minimises a
//! rule's robustness, to find a violation Monte Carlo sampling would rarely hit.
//!
//! The search box: a bounded distribution (`uniform`, `truncnormal`) is searched over its
//! bounds, a normal over its mean ± `sigmas` standard deviations (4 by default), a `choice`
//! over its values (the unit interval cut into equal parts, one per value). The search
//! ([`crate::search`]) runs in the unit box; each point is mapped to one draw per uncertain
//! value, the Plan made with [`Model::plan_with`] (patched, the mission seed unchanged, so
//! the counterexample written with those values flies the same bits under `sortie check`),
//! flown and checked; the objective is the rule's robustness (its verdict's margin, in the
//! verdict's unit), or the smallest over every rule. A draw the compiler refuses (outside the
//! area, past a speed limit) counts as an evaluation with no value and is reported.
//!
//! Determinism: the points of one iteration are flown in parallel (rayon) and their values
//! kept in order; the search is sequential; so the result is the same for any thread count.

use serde::Serialize;
use sortie_checker::Outcome;
use sortie_plan::{Distribution, Plan};

use crate::draw::Drawn;
use crate::model::Model;
use crate::search::{self, Iteration, Method};

/// One searched value: its path and its interval (SI), or the number of a `choice`'s values.
#[derive(Debug, Clone, Serialize)]
pub struct Dimension {
    pub path: String,
    pub lo: f64,
    pub hi: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub choices: Option<usize>,
    #[serde(skip)]
    values: Vec<f64>,
}

impl Dimension {
    /// The draw at `u ∈ [0, 1]`.
    pub fn at(&self, u: f64) -> Drawn {
        match self.choices {
            Some(n) => {
                let k = ((u * n as f64) as usize).min(n - 1);
                Drawn {
                    value: self.values[k],
                    choice: Some(k),
                }
            }
            None => Drawn {
                value: (self.lo + (self.hi - self.lo) * u).clamp(self.lo, self.hi),
                choice: None,
            },
        }
    }
}

/// The search box of `plan`'s uncertain values, normals at ± `sigmas` sd.
pub fn search_box(plan: &Plan, sigmas: f64) -> Vec<Dimension> {
    plan.uncertainty
        .values
        .iter()
        .map(|u| {
            let (lo, hi, values) = match &u.dist {
                Distribution::Normal { mean, sd } => {
                    (mean - sigmas * sd, mean + sigmas * sd, vec![])
                }
                Distribution::Uniform { lo, hi } | Distribution::TruncNormal { lo, hi, .. } => {
                    (*lo, *hi, vec![])
                }
                Distribution::Choice { values } => (
                    values.iter().copied().fold(f64::INFINITY, f64::min),
                    values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                    values.clone(),
                ),
            };
            Dimension {
                path: u.path.clone(),
                lo,
                hi,
                choices: (!values.is_empty()).then_some(values.len()),
                values,
            }
        })
        .collect()
}

/// The robustness of one flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Eval {
    /// The smallest margin over the rules searched (NaN: the draw was refused or no margin).
    pub robustness: f64,
    /// The rule with that margin, and its margin's unit.
    pub rule: Option<String>,
    pub unit: String,
    /// When the rule was first violated.
    pub first_violation_s: Option<f64>,
    /// The compiler refused the draw.
    pub refused: bool,
}

/// Fly `plan` and take the smallest margin over the rules `rules` (indices into `plan.rules`).
/// A vacuous pass counts as +∞; a verdict without a margin (not evaluable) as NaN.
pub fn robustness(plan: &Plan, rules: &[usize]) -> Result<Eval, String> {
    let flight = sortie_engine::fly(plan).map_err(|e| e.to_string())?;
    let mut best = Eval {
        robustness: f64::NAN,
        rule: None,
        unit: String::new(),
        first_violation_s: None,
        refused: false,
    };
    for &i in rules {
        let v = sortie_checker::check_rule(plan, &flight, &plan.rules[i]);
        let m = match (v.margin, v.outcome) {
            (Some(m), _) => m,
            (None, Outcome::Pass) => f64::INFINITY,
            (None, _) => f64::NAN,
        };
        if best.rule.is_none() || m < best.robustness || (best.robustness.is_nan() && !m.is_nan()) {
            best = Eval {
                robustness: m,
                rule: Some(v.name.clone()),
                unit: v.unit.clone(),
                first_violation_s: v.first_violation_s,
                refused: false,
            };
        }
    }
    Ok(best)
}

/// What to search.
#[derive(Debug, Clone)]
pub struct Config {
    /// One rule, or every deterministic rule of the spec.
    pub rule: Option<String>,
    pub search: search::Options,
    /// Normals are searched within mean ± this many sd.
    pub sigmas: f64,
}

/// Why a search could not run.
#[derive(Debug, Clone, PartialEq)]
pub enum FalsifyError {
    /// The spec has no uncertain values to search.
    NoUncertainValues,
    /// The spec has no (deterministic) rule.
    NoRules,
    /// `--rule NAME` names no rule; the rules there are.
    UnknownRule { name: String, known: Vec<String> },
    /// The engine refused to fly a point (exit 3).
    Fly { evaluation: u64, message: String },
}

impl std::fmt::Display for FalsifyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FalsifyError::NoUncertainValues => write!(
                f,
                "the spec has no uncertain values to search (write one as `normal(3 km, 200 m)`, `uniform(a, b)`, `truncnormal(m, sd, lo, hi)` or `choice(a, b, …)`)"
            ),
            FalsifyError::NoRules => write!(
                f,
                "the spec has no rule to falsify (`rule NAME: FORMULA`; probabilistic rules are decided by `sortie check --runs`)"
            ),
            FalsifyError::UnknownRule { name, known } => write!(
                f,
                "no rule `{name}` in the spec; its rules are: {}",
                known.join(", ")
            ),
            FalsifyError::Fly {
                evaluation,
                message,
            } => write!(f, "cannot fly evaluation {evaluation}: {message}"),
        }
    }
}

/// One value of the best point.
#[derive(Debug, Clone, Serialize)]
pub struct Value {
    pub path: String,
    /// SI: the value as the compiler reads the written text (what was flown).
    pub value: f64,
    /// As the counterexample writes it (`2734.5 m`).
    pub written: String,
}

/// The result of a search.
#[derive(Debug, Clone, Serialize)]
pub struct Falsification {
    pub mission: String,
    pub method: Method,
    pub seed: u64,
    pub budget: u64,
    pub population: usize,
    /// `null`: every rule.
    pub rule: Option<String>,
    pub sigmas: f64,
    pub search_box: Vec<Dimension>,
    /// Objective evaluations (flights, plus draws the compiler refused).
    pub evaluations: u64,
    pub flights: u64,
    pub refused: u64,
    pub iterations: usize,
    /// A point with robustness below 0 was found.
    pub violated: bool,
    /// The lowest robustness found (`null` when no point had one), its rule and unit.
    pub robustness: Option<f64>,
    pub violated_rule: Option<String>,
    pub unit: String,
    pub first_violation_s: Option<f64>,
    /// Where the best point was found: its iteration and 0-based evaluation index.
    pub best_iteration: usize,
    pub best_evaluation: u64,
    pub values: Vec<Value>,
    /// The best robustness after each iteration.
    pub curve: Vec<Iteration>,
    /// The best point's draws (for the counterexample).
    #[serde(skip)]
    pub draws: Vec<Drawn>,
}

/// The indices of the rules to search.
pub fn rule_indices(plan: &Plan, rule: Option<&str>) -> Result<Vec<usize>, FalsifyError> {
    if plan.rules.is_empty() {
        return Err(FalsifyError::NoRules);
    }
    match rule {
        None => Ok((0..plan.rules.len()).collect()),
        Some(name) => match plan.rules.iter().position(|r| r.name == name) {
            Some(i) => Ok(vec![i]),
            None => Err(FalsifyError::UnknownRule {
                name: name.into(),
                known: plan.rules.iter().map(|r| r.name.clone()).collect(),
            }),
        },
    }
}

/// Search `model`'s uncertain values for a violation.
pub fn falsify(
    model: &Model,
    cfg: &Config,
    pool: Option<&rayon::ThreadPool>,
    progress: &mut dyn FnMut(&Iteration),
) -> Result<Falsification, FalsifyError> {
    use rayon::prelude::*;
    if !model.is_uncertain() {
        return Err(FalsifyError::NoUncertainValues);
    }
    let rules = rule_indices(&model.plan, cfg.rule.as_deref())?;
    let dims = search_box(&model.plan, cfg.sigmas);
    let mut log: Vec<Eval> = Vec::new();
    let mut error: Option<FalsifyError> = None;
    let mut eval = |points: &[Vec<f64>]| -> Vec<f64> {
        if error.is_some() {
            log.extend(points.iter().map(|_| Eval {
                robustness: f64::NAN,
                rule: None,
                unit: String::new(),
                first_violation_s: None,
                refused: false,
            }));
            return vec![f64::NAN; points.len()];
        }
        let job = || {
            points
                .par_iter()
                .map(|u| {
                    let draws: Vec<Drawn> = dims.iter().zip(u).map(|(d, &u)| d.at(u)).collect();
                    match model.plan_with(&draws) {
                        Ok(plan) => robustness(&plan, &rules),
                        Err(_) => Ok(Eval {
                            robustness: f64::NAN,
                            rule: None,
                            unit: String::new(),
                            first_violation_s: None,
                            refused: true,
                        }),
                    }
                })
                .collect::<Vec<_>>()
        };
        let results = match pool {
            Some(p) => p.install(job),
            None => job(),
        };
        let start = log.len() as u64;
        let mut out = Vec::with_capacity(results.len());
        for (k, r) in results.into_iter().enumerate() {
            match r {
                Ok(e) => {
                    out.push(e.robustness);
                    log.push(e);
                }
                Err(message) => {
                    if error.is_none() {
                        error = Some(FalsifyError::Fly {
                            evaluation: start + k as u64,
                            message,
                        });
                    }
                    out.push(f64::NAN);
                    log.push(Eval {
                        robustness: f64::NAN,
                        rule: None,
                        unit: String::new(),
                        first_violation_s: None,
                        refused: false,
                    });
                }
            }
        }
        out
    };
    let trace = search::minimise(dims.len(), &cfg.search, &mut eval, progress);
    if let Some(e) = error {
        return Err(e);
    }
    let refused = log.iter().filter(|e| e.refused).count() as u64;
    let draws: Vec<Drawn> = if trace.best_x.is_empty() {
        Vec::new()
    } else {
        dims.iter()
            .zip(&trace.best_x)
            .map(|(d, &u)| d.at(u))
            .collect()
    };
    let best = log
        .get(trace.best_evaluation as usize)
        .filter(|e| !e.robustness.is_nan());
    let values = dims
        .iter()
        .zip(&draws)
        .enumerate()
        .map(|(i, (d, x))| Value {
            path: d.path.clone(),
            value: model.compiled(i, *x),
            written: model.written_text(i, *x),
        })
        .collect();
    let robustness = best.map(|e| e.robustness).filter(|m| m.is_finite());
    Ok(Falsification {
        mission: model.plan.name.clone(),
        method: cfg.search.method,
        seed: cfg.search.seed,
        budget: cfg.search.budget,
        population: cfg.search.population,
        rule: cfg.rule.clone(),
        sigmas: cfg.sigmas,
        search_box: dims,
        evaluations: trace.evaluations,
        flights: trace.evaluations - refused,
        refused,
        iterations: trace.curve.len(),
        violated: robustness.is_some_and(|m| m < 0.0),
        robustness,
        violated_rule: best.and_then(|e| e.rule.clone()),
        unit: best.map(|e| e.unit.clone()).unwrap_or_default(),
        first_violation_s: best.and_then(|e| e.first_violation_s),
        best_iteration: trace.best_iteration,
        best_evaluation: trace.best_evaluation,
        values,
        curve: trace.curve,
        draws,
    })
}

/// The JSON report.
pub fn render_json(f: &Falsification) -> String {
    let mut s = serde_json::to_string_pretty(f).expect("a falsification serialises");
    s.push('\n');
    s
}

/// The text report.
pub fn render_text(f: &Falsification, file: &str) -> String {
    let mut s = format!(
        "mission \"{}\": falsify {} by {} (seed {}), {} of {} evaluations in {} iteration{} of {}, {} uncertain value{}\n",
        f.mission,
        f.rule
            .as_ref()
            .map_or("every rule".to_string(), |r| format!("rule `{r}`")),
        f.method.as_str(),
        f.seed,
        f.evaluations,
        f.budget,
        f.iterations,
        if f.iterations == 1 { "" } else { "s" },
        f.population,
        f.search_box.len(),
        if f.search_box.len() == 1 { "" } else { "s" },
    );
    s.push_str(&format!(
        "  flights: {}{}\n",
        f.flights,
        if f.refused > 0 {
            format!(" ({} draws refused by the compiler)", f.refused)
        } else {
            String::new()
        }
    ));
    match f.robustness {
        Some(m) => s.push_str(&format!(
            "  lowest robustness: {m:e} {} (rule `{}`, iteration {}, evaluation {})\n",
            f.unit,
            f.violated_rule.as_deref().unwrap_or("?"),
            f.best_iteration,
            f.best_evaluation
        )),
        None => s.push_str("  lowest robustness: none (no evaluation gave a finite margin)\n"),
    }
    for v in &f.values {
        s.push_str(&format!("    {} = {}\n", v.path, v.written));
    }
    s.push_str(&format!(
        "{}\n",
        if f.violated {
            format!(
                "VIOLATED: `sortie falsify {file} … --emit-counterexample OUT.mission` writes it as a mission"
            )
        } else {
            "no violation found within the budget".to_string()
        }
    ));
    s
}

/// The best-robustness curve as an SVG line plot (fixed float formatting: the same bytes
/// for the same curve).
pub fn render_svg(f: &Falsification) -> String {
    let (w, h, pad) = (640.0, 360.0, 50.0);
    let pts: Vec<(f64, f64)> = f
        .curve
        .iter()
        .filter(|i| i.best.is_finite())
        .map(|i| (i.evaluations as f64, i.best))
        .collect();
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    );
    s.push_str(&format!(
        "<text x=\"{pad}\" y=\"20\" font-family=\"sans-serif\" font-size=\"13\">{}: best robustness ({}) per iteration, {}</text>\n",
        xml(&f.mission),
        xml(&f.unit),
        f.method.as_str()
    ));
    if !pts.is_empty() {
        let x1 = pts.iter().map(|p| p.0).fold(1.0, f64::max);
        let ylo = pts.iter().map(|p| p.1).fold(0.0, f64::min);
        let yhi = pts.iter().map(|p| p.1).fold(0.0, f64::max);
        let yspan = if yhi > ylo { yhi - ylo } else { 1.0 };
        let sx = |x: f64| pad + (w - 2.0 * pad) * x / x1;
        let sy = |y: f64| h - pad - (h - 2.0 * pad) * (y - ylo) / yspan;
        s.push_str(&format!(
            "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"#c00\" stroke-dasharray=\"4 3\"/>\n",
            sx(0.0),
            sy(0.0),
            sx(x1),
            sy(0.0)
        ));
        let line: Vec<String> = pts
            .iter()
            .map(|&(x, y)| format!("{:.2},{:.2}", sx(x), sy(y)))
            .collect();
        s.push_str(&format!(
            "<polyline fill=\"none\" stroke=\"#036\" stroke-width=\"2\" points=\"{}\"/>\n",
            line.join(" ")
        ));
        s.push_str(&format!(
            "<text x=\"{pad}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"11\">{yhi:.6e}</text>\n<text x=\"{pad}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"11\">{ylo:.6e}</text>\n<text x=\"{:.2}\" y=\"{:.2}\" font-family=\"sans-serif\" font-size=\"11\" text-anchor=\"end\">{x1} evaluations</text>\n",
            pad - 6.0,
            h - pad + 14.0,
            w - pad,
            h - pad + 28.0
        ));
    }
    s.push_str("</svg>\n");
    s
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
