//! Monte Carlo in process: fly and check run after run of a mission's instances (rayon over
//! runs, results kept in run order, so the report is the same bytes for any thread count),
//! and decide each probabilistic rule from the counts ([`crate::stats`]).
//!
//! In a Monte Carlo check the rules and checks written without a probability must hold in
//! every run flown: a run that breaks one is counted, and the campaign fails (with the first
//! such run, replayable with `sortie run FILE --run-index K`). A rule a `quantile … of
//! margin(r)` reads is observed for its margin only.

use serde::Serialize;
use sortie_checker::{CheckOptions, Verdict};
use sortie_engine::FlyOptions;
use sortie_plan::{Plan, ProbEvent};

use crate::model::Model;
use crate::stats::{self, Decision};

/// How many runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Runs {
    /// Exactly this many, runs `0..n`.
    Fixed(u64),
    /// Batches of [`stats::BATCH`] until every probabilistic rule is decided, at most `max`.
    Auto { max: u64 },
}

/// One run's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    pub run: u64,
    /// The engine seed it flew with.
    pub seed: u64,
    /// Per probabilistic rule: whether the run counts as a success.
    pub success: Vec<bool>,
    /// Per probabilistic rule: its margin in this run (robustness, in the rule's SI unit;
    /// NaN when the verdict has none).
    pub score: Vec<f64>,
    /// The deterministic rules and checks this run broke.
    pub broken: Vec<String>,
}

/// Why a campaign stopped before deciding.
#[derive(Debug, Clone)]
pub enum CampaignError {
    /// A run's drawn values do not make a valid mission (exit 2).
    Instance {
        run: u64,
        diagnostics: Vec<sortie_compiler::Diagnostic>,
    },
    /// The engine refused a run (exit 3).
    Fly { run: u64, message: String },
}

/// Fly and check run `run` of `model`.
pub fn fly_run(model: &Model, run: u64) -> Result<RunOutcome, CampaignError> {
    let plan = model
        .instantiate(run)
        .map_err(|e| CampaignError::Instance {
            run,
            diagnostics: e.diagnostics,
        })?;
    evaluate_owned(plan, run)
}

/// Fly and check one instance: the probabilistic events and the deterministic verdicts.
pub fn evaluate(plan: &Plan, run: u64) -> Result<RunOutcome, CampaignError> {
    evaluate_owned(plan.clone(), run)
}

/// [`evaluate`] of a Plan the caller gives up (a run's instance: no copy of it is made).
///
/// The flight records no decisions ([`FlyOptions::no_decisions`]: nothing here explains it,
/// and its samples and summaries are the same bits). A probabilistic formula that repeats a
/// plain rule's formula takes that rule's verdict instead of checking it again, when its margin
/// is finite (the verdict is then the one [`sortie_checker::check_rule`] gives: the check
/// depends on the formula alone, and the report's sanitising leaves a finite margin alone).
pub fn evaluate_owned(mut plan: Plan, run: u64) -> Result<RunOutcome, CampaignError> {
    let prob = std::mem::take(&mut plan.uncertainty.rules);
    let mut prob_locs = Vec::new();
    for r in &prob {
        if let ProbEvent::Check { check } = &r.event {
            plan.checks.push(check.clone());
            prob_locs.push(check.loc);
        }
    }
    let options = FlyOptions {
        no_decisions: true,
        ..FlyOptions::default()
    };
    let flight = sortie_engine::fly_with(&plan, &options).map_err(|e| CampaignError::Fly {
        run,
        message: e.to_string(),
    })?;
    let mut report = sortie_checker::check_flight(&plan, &flight, &CheckOptions::default());
    sortie_checker::add_default_checks(&mut report, &plan, &flight);
    let margin = |v: &Verdict| v.margin.unwrap_or(f64::NAN);
    let mut success = Vec::with_capacity(prob.len());
    let mut score = Vec::with_capacity(prob.len());
    for r in &prob {
        let (ok, s) = match &r.event {
            ProbEvent::Formula { rule, negate } => {
                // check_flight gives one verdict per plain rule first, in spec order.
                let same = plan
                    .rules
                    .iter()
                    .zip(&report.verdicts)
                    .find(|(r, v)| {
                        r.formula == rule.formula
                            && r.vacuous_ok == rule.vacuous_ok
                            && v.margin.is_some_and(f64::is_finite)
                    })
                    .map(|(_, v)| (v.holds(), margin(v)));
                let (holds, m) = same.unwrap_or_else(|| {
                    let v = sortie_checker::check_rule(&plan, &flight, rule);
                    (v.holds(), margin(&v))
                });
                (holds != *negate, if *negate { -m } else { m })
            }
            ProbEvent::Check { check } => {
                let vs: Vec<&Verdict> = report
                    .verdicts
                    .iter()
                    .filter(|v| v.loc == Some(check.loc))
                    .collect();
                let ok = !vs.is_empty() && vs.iter().all(|v| v.holds());
                let m = vs.iter().map(|v| margin(v)).fold(f64::NAN, f64::min);
                (ok, m)
            }
            ProbEvent::Margin {
                rule,
                value,
                at_least,
            } => match report
                .verdicts
                .iter()
                .find(|v| v.kind == "rule" && v.name == *rule)
            {
                Some(v) => match v.margin {
                    // Margins are reported per km² (densities); the Plan's bound is per m².
                    Some(m) if *at_least => {
                        let value = value * unit_factor(&v.unit);
                        (m >= value, m - value)
                    }
                    Some(m) => {
                        let value = value * unit_factor(&v.unit);
                        (m <= value, value - m)
                    }
                    None => (v.holds() == *at_least, f64::NAN),
                },
                None => (false, f64::NAN),
            },
        };
        success.push(ok);
        score.push(s);
    }
    // Rules a quantile reads are observed for their margins, not required to hold.
    let observed: Vec<&str> = prob
        .iter()
        .filter_map(|r| match &r.event {
            ProbEvent::Margin { rule, .. } => Some(rule.as_str()),
            _ => None,
        })
        .collect();
    let broken = report
        .verdicts
        .iter()
        .filter(|v| !v.holds() && !v.loc.is_some_and(|l| prob_locs.contains(&l)))
        .filter(|v| !(v.kind == "rule" && observed.contains(&v.name.as_str())))
        .map(|v| v.name.clone())
        .collect();
    Ok(RunOutcome {
        run,
        seed: plan.seed,
        success,
        score,
        broken,
    })
}

/// The factor from the Plan's SI value to a verdict's margin unit.
fn unit_factor(unit: &str) -> f64 {
    if unit.starts_with("/km^2") { 1e6 } else { 1.0 }
}

/// Fly runs `runs` in parallel on `pool` (or the global pool), in run order.
pub fn fly_runs(
    model: &Model,
    runs: std::ops::Range<u64>,
    pool: Option<&rayon::ThreadPool>,
) -> Result<Vec<RunOutcome>, CampaignError> {
    fly_runs_with(model, runs, pool, &|| ())
}

/// [`fly_runs`], calling `on_run` (from any thread) after each run (the CLI's progress bar).
pub fn fly_runs_with(
    model: &Model,
    runs: std::ops::Range<u64>,
    pool: Option<&rayon::ThreadPool>,
    on_run: &(dyn Fn() + Sync),
) -> Result<Vec<RunOutcome>, CampaignError> {
    use rayon::prelude::*;
    let job = || {
        runs.into_par_iter()
            .map(|r| {
                let outcome = fly_run(model, r);
                on_run();
                outcome
            })
            .collect::<Vec<_>>()
    };
    let out = match pool {
        Some(p) => p.install(job),
        None => job(),
    };
    out.into_iter().collect()
}

/// Fly the runs `runs` (any set, e.g. a shard's) in parallel, in the order given.
pub fn fly_list(
    model: &Model,
    runs: &[u64],
    pool: Option<&rayon::ThreadPool>,
) -> Result<Vec<RunOutcome>, CampaignError> {
    fly_list_with(model, runs, pool, &|| ())
}

/// [`fly_list`], calling `on_run` (from any thread) after each run.
pub fn fly_list_with(
    model: &Model,
    runs: &[u64],
    pool: Option<&rayon::ThreadPool>,
    on_run: &(dyn Fn() + Sync),
) -> Result<Vec<RunOutcome>, CampaignError> {
    use rayon::prelude::*;
    let job = || {
        runs.par_iter()
            .map(|&r| {
                let outcome = fly_run(model, r);
                on_run();
                outcome
            })
            .collect::<Vec<_>>()
    };
    let out = match pool {
        Some(p) => p.install(job),
        None => job(),
    };
    out.into_iter().collect()
}

/// A probabilistic rule's result.
#[derive(Debug, Clone, Serialize)]
pub struct RuleResult {
    pub name: String,
    pub text: String,
    /// P(success) must be at least this.
    pub threshold: f64,
    pub successes: u64,
    pub runs: u64,
    pub interval: [f64; 2],
    pub decision: Decision,
    /// The worst run: the failing run with the smallest margin (else the smallest margin).
    pub worst_run: Option<u64>,
    pub worst_seed: Option<u64>,
    pub worst_margin: Option<f64>,
}

/// A deterministic rule or check broken in some runs.
#[derive(Debug, Clone, Serialize)]
pub struct Broken {
    pub name: String,
    pub runs: u64,
    pub first_run: u64,
}

/// The result of a Monte Carlo check.
#[derive(Debug, Clone, Serialize)]
pub struct Campaign {
    pub mission: String,
    pub seed: u64,
    pub runs: u64,
    /// `fixed` or `auto`.
    pub mode: String,
    /// The confidence written in the spec.
    pub confidence: f64,
    /// The confidence of the reported intervals (per look for `auto`).
    pub interval_confidence: f64,
    pub uncertain_values: usize,
    pub rules: Vec<RuleResult>,
    pub broken: Vec<Broken>,
}

impl Campaign {
    /// PASS for every probabilistic rule and no deterministic rule broken.
    pub fn passed(&self) -> bool {
        self.broken.is_empty() && self.rules.iter().all(|r| r.decision == Decision::Pass)
    }
}

/// Summarise outcomes `0..n` at `conf`.
pub fn summarise(plan: &Plan, outcomes: &[RunOutcome], conf: f64, mode: &str) -> Campaign {
    let n = outcomes.len() as u64;
    let rules = plan
        .uncertainty
        .rules
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let k = outcomes.iter().filter(|o| o.success[i]).count() as u64;
            let interval = stats::clopper_pearson(k, n, conf);
            let key = |o: &&RunOutcome| (o.success[i], o.score[i]);
            let worst = outcomes
                .iter()
                .filter(|o| !o.score[i].is_nan() || !o.success[i])
                .min_by(|a, b| {
                    let (sa, ma) = key(a);
                    let (sb, mb) = key(b);
                    sa.cmp(&sb).then(ma.total_cmp(&mb)).then(a.run.cmp(&b.run))
                });
            RuleResult {
                name: r.name.clone(),
                text: r.text.clone(),
                threshold: r.threshold,
                successes: k,
                runs: n,
                interval: [interval.0, interval.1],
                decision: stats::decide(interval, r.threshold),
                worst_run: worst.map(|o| o.run),
                worst_seed: worst.map(|o| o.seed),
                worst_margin: worst.map(|o| o.score[i]).filter(|m| !m.is_nan()),
            }
        })
        .collect();
    let mut broken: Vec<Broken> = Vec::new();
    for o in outcomes {
        for name in &o.broken {
            match broken.iter_mut().find(|b| b.name == *name) {
                Some(b) => b.runs += 1,
                None => broken.push(Broken {
                    name: name.clone(),
                    runs: 1,
                    first_run: o.run,
                }),
            }
        }
    }
    Campaign {
        mission: plan.name.clone(),
        seed: plan.seed,
        runs: n,
        mode: mode.into(),
        confidence: plan.uncertainty.confidence,
        interval_confidence: conf,
        uncertain_values: plan.uncertainty.values.len(),
        rules,
        broken,
    }
}

/// Run a Monte Carlo check of `model`.
pub fn run(
    model: &Model,
    runs: Runs,
    pool: Option<&rayon::ThreadPool>,
) -> Result<Campaign, CampaignError> {
    run_with(model, runs, pool, &|| ())
}

/// [`run`], calling `on_run` (from any thread) after each run.
pub fn run_with(
    model: &Model,
    runs: Runs,
    pool: Option<&rayon::ThreadPool>,
    on_run: &(dyn Fn() + Sync),
) -> Result<Campaign, CampaignError> {
    let conf = model.plan.uncertainty.confidence;
    match runs {
        Runs::Fixed(n) => {
            let outcomes = fly_runs_with(model, 0..n, pool, on_run)?;
            Ok(summarise(&model.plan, &outcomes, conf, "fixed"))
        }
        Runs::Auto { max } => {
            let look_conf = stats::per_look_confidence(conf, max);
            let mut outcomes = Vec::new();
            loop {
                let start = outcomes.len() as u64;
                let end = (start + stats::BATCH).min(max);
                outcomes.extend(fly_runs_with(model, start..end, pool, on_run)?);
                let c = summarise(&model.plan, &outcomes, look_conf, "auto");
                let decided = c.rules.iter().all(|r| r.decision != Decision::Inconclusive);
                // A broken deterministic rule decides the campaign (FAIL) at once.
                if decided || !c.broken.is_empty() || end >= max {
                    return Ok(c);
                }
            }
        }
    }
}

fn fmt_p(x: f64) -> String {
    format!("{x:.5}")
}

/// The text report.
pub fn render_text(c: &Campaign, file: &str) -> String {
    let mut s = format!(
        "mission \"{}\" (seed {}): Monte Carlo, {} run{} ({}), {} uncertain value{}, confidence {}{}\n",
        c.mission,
        c.seed,
        c.runs,
        if c.runs == 1 { "" } else { "s" },
        if c.mode == "auto" {
            format!("--runs auto, batches of {}", stats::BATCH)
        } else {
            "--runs".to_string()
        },
        c.uncertain_values,
        if c.uncertain_values == 1 { "" } else { "s" },
        c.confidence,
        if c.mode == "auto" {
            format!(" ({} per look)", c.interval_confidence)
        } else {
            String::new()
        }
    );
    for r in &c.rules {
        s.push_str(&format!(
            "  {:<12} {}: {}\n               {} of {} runs hold, P in [{}, {}] (Clopper-Pearson), needs >= {}\n",
            r.decision.as_str(),
            r.name,
            r.text,
            r.successes,
            r.runs,
            fmt_p(r.interval[0]),
            fmt_p(r.interval[1]),
            r.threshold
        ));
        if let (Some(run), Some(seed)) = (r.worst_run, r.worst_seed) {
            s.push_str(&format!(
                "               worst run {run} (seed {seed}){}: sortie run {file} --run-index {run}\n",
                r.worst_margin
                    .map(|m| format!(", margin {m:e}"))
                    .unwrap_or_default()
            ));
        }
    }
    if c.broken.is_empty() {
        s.push_str("  rules and checks without a probability: held in every run\n");
    } else {
        for b in &c.broken {
            s.push_str(&format!(
                "  FAIL         {}: broken in {} of {} runs (first: run {}, sortie run {file} --run-index {})\n",
                b.name, b.runs, c.runs, b.first_run, b.first_run
            ));
        }
    }
    s.push_str(&format!(
        "{}\n",
        if c.passed() {
            "PASS"
        } else if c.rules.iter().any(|r| r.decision == Decision::Fail) || !c.broken.is_empty() {
            "FAIL"
        } else {
            "INCONCLUSIVE"
        }
    ));
    s
}

/// The JSON report.
pub fn render_json(c: &Campaign) -> String {
    let mut s = serde_json::to_string_pretty(c).expect("a campaign serialises");
    s.push('\n');
    s
}
