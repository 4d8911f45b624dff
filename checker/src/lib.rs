//! # sortie-checker — judges a flight against its spec
//!
//! What it is: the verifier behind `sortie check`. Given a compiled `Plan` and a `Flight` (flown
//! by the engine, or recorded logs read with [`trajectory_file`]), it evaluates every `rule`
//! (bounded temporal formulas with quantitative robustness, [`stl`]) and every built-in `check`
//! ([`properties`], [`golden`]), in **continuous time** — closest approach on the linear segments
//! between samples, a certified PTEM bound between samples ([`threat_bound`]), exact
//! segment/zone tests ([`geometry`]) — and returns a [`Report`] of [`Verdict`]s with margins,
//! first-violation and worst times, witnesses and the spec location. Renderers turn reports into
//! a terminal table, JSON, JUnit XML, SARIF 2.1.0, a Markdown safety report and a
//! self-contained HTML report with an inline SVG of the paths ([`render`]).
//!
//! What it deliberately is not: it never re-runs guidance or the simulation, never parses
//! `.mission` text (the spec hash in manifests is taken from bytes the CLI passes in), and owns no
//! exit codes — the CLI maps [`Report::all_hold`] to them. It never writes a golden file unless
//! asked ([`CheckOptions::bless`]), and then atomically.
//!
//! Decisions (where the task is silent):
//! * Positions are linear between samples and hold outside a trajectory's span.
//! * A rule is evaluated at the first sample time of its vehicles, in continuous time: every
//!   sub-formula's robustness is a piecewise-linear signal ([`dense`], Donzé–Ferrère–Maler
//!   2013) built from exact atoms or certified envelopes of non-linear ones ([`rules`]), so
//!   combined atoms and nested windows are exact on the combined signal; where an envelope is
//!   needed the verdict carries the certified interval, its tolerance and the budget, and is
//!   `inconclusive` (never a pass) when the interval cannot be narrowed to the tolerance.
//!   Windows reaching past the flight cover the recorded part; a rule whose window holds no
//!   flight is `not evaluable` unless it says `vacuous ok`; a NaN or infinite signal is a
//!   `not finite` failure. `ptem(u)` excludes collision-avoidance terms; `exposure(u)` is
//!   bounded by integrating certified PTEM bounds. [`stl`] keeps the discrete-time semantics
//!   at the samples (RTAMT-style) for cross-checks.
//! * Separation and well-clear margins are the true robustness over all pairs and all of every
//!   segment, also when the check passes by far (the broad phase widens until that is proven).
//! * Margins: metres, seconds, m/s, rad as in the Plan; densities per km² (the dissertation's
//!   unit). Property codes are `P0xxx` ([`codes`], reference in `docs/properties.md`).
//!
//! Entry points for the CLI: [`check_reachability_before_flight`] (before flying),
//! [`check_flight`] (after), [`load_flight`] (for `--trajectories`), the `render_*` functions
//! over [`CheckedFile`]s, [`spec_hash`] for the manifest, and [`Report::all_hold`] for the exit
//! code. Golden files: [`write_golden_atomically`], [`compare_golden`], [`golden_from_flight`].
//!
//! Tests: unit tests beside the code; mutation tests, STL property tests (proptest; run longer
//! with `PROPTEST_CASES=100000 cargo test -p sortie-checker --test stl`) and output snapshots
//! (insta, `checker/tests/snapshots/`) in `checker/tests/`; speed targets in
//! `checker/benches/checker.rs` (`cargo bench -p sortie-checker`, figures in
//! `docs/benchmarks.md`).

pub mod codes;
pub mod dense;
pub mod geometry;
pub mod golden;
pub mod properties;
pub mod render;
pub mod rules;
pub mod stl;
pub mod threat_bound;
pub mod track;
pub mod trajectory_file;
pub mod verdict;
pub mod window;

pub use golden::{
    Golden, GoldenDeviation, compare_golden, golden_from_flight, read_golden,
    write_golden_atomically,
};
pub use properties::separation::{
    PairwiseResult, Positions, pairwise_separation, pairwise_well_clear,
};
pub use render::{
    render_html, render_json, render_junit, render_markdown, render_sarif, render_sarif_with,
    render_text,
};
pub use rules::check_rule;
pub use trajectory_file::{
    TrajectoryFileError, load_flight, read_csv, read_json, read_plain_csv, write_csv, write_json,
};
pub use verdict::{
    CheckedFile, Manifest, Outcome, Related, Report, SORTIE_VERSION, Verdict, Witness, spec_hash,
};

use sortie_engine::plan::{CheckKind, Plan};
use sortie_engine::trajectory::Flight;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// How [`check_flight`] treats golden files.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckOptions {
    /// Golden paths in the spec are relative to this directory (the spec's).
    pub golden_dir: PathBuf,
    /// Write golden files from this run instead of comparing (`--bless`).
    pub bless: bool,
    /// Tolerance used when a `check golden` states none (a non-positive or non-finite value).
    pub default_golden_tolerance_m: f64,
    /// Accept golden paths outside the spec's project (`--allow-outside`); the other refusals
    /// of [`golden::resolve_golden_path`] stay.
    pub allow_outside: bool,
    /// The spec file itself, so a golden path naming it is refused.
    pub spec_path: Option<PathBuf>,
}

impl Default for CheckOptions {
    fn default() -> Self {
        CheckOptions {
            golden_dir: PathBuf::from("."),
            bless: false,
            default_golden_tolerance_m: 1.0,
            allow_outside: false,
            spec_path: None,
        }
    }
}

/// Judge a flight: every rule in spec order, then every check in spec order.
pub fn check_flight(plan: &Plan, flight: &Flight, opts: &CheckOptions) -> Report {
    let mut verdicts = Vec::new();
    let mut cache = BTreeMap::new();
    for rule in &plan.rules {
        verdicts.push(rules::check_rule_with(plan, flight, rule, &mut cache));
    }
    let track = |name: &str| {
        flight
            .trajectory(name)
            .filter(|t| !t.samples.is_empty())
            .map(track::Track::from_trajectory)
    };
    for check in &plan.checks {
        match &check.kind {
            CheckKind::NoIncursion { vehicles } => {
                for name in properties::selected(plan, vehicles) {
                    match track(&name) {
                        Some(tk) => verdicts
                            .push(properties::incursion::check_vehicle(plan, &tk, check.loc)),
                        None => verdicts.push(Verdict::error(
                            &format!("no_incursion({name})"),
                            "no_incursion",
                            codes::NO_INCURSION,
                            Some(check.loc),
                            format!("no trajectory for `{name}`"),
                        )),
                    }
                }
            }
            CheckKind::Separation {
                vehicles,
                min_m,
                well_clear,
            } => {
                verdicts.extend(properties::check_separation(
                    plan,
                    flight,
                    vehicles,
                    *min_m,
                    *well_clear,
                    check.loc,
                ));
            }
            CheckKind::Reachability => {
                verdicts.extend(properties::reachability::check_before_flight(
                    plan,
                    Some(check.loc),
                ));
                verdicts.extend(properties::reachability::check_goals(
                    plan,
                    &track,
                    Some(check.loc),
                ));
                verdicts.extend(properties::reachability::check_predictions(
                    plan,
                    flight,
                    Some(check.loc),
                ));
            }
            CheckKind::Normalisation { tolerance } => {
                verdicts.push(properties::normalisation::check(
                    plan,
                    *tolerance,
                    Some(check.loc),
                ));
                verdicts.extend(properties::normalisation::check_predictions(
                    plan,
                    flight,
                    *tolerance,
                    Some(check.loc),
                ));
            }
            CheckKind::InsideArea { vehicles, margin_m } => {
                for name in properties::selected(plan, vehicles) {
                    verdicts.push(match track(&name) {
                        Some(tk) => properties::area::check_vehicle(
                            &plan.area,
                            *margin_m,
                            &tk,
                            Some(check.loc),
                            false,
                        ),
                        None => Verdict::error(
                            &format!("inside_area({name})"),
                            "inside_area",
                            codes::AREA_EXIT,
                            Some(check.loc),
                            format!("no trajectory for `{name}`"),
                        ),
                    });
                }
            }
            CheckKind::WellClear {
                vehicles,
                well_clear,
            } => {
                verdicts.extend(properties::intruders::check(
                    plan, flight, vehicles, well_clear, check.loc,
                ));
            }
            CheckKind::Golden { path, tolerance_m } => {
                let tol = if *tolerance_m > 0.0 && tolerance_m.is_finite() {
                    *tolerance_m
                } else {
                    opts.default_golden_tolerance_m
                };
                let full = match golden::resolve_golden_path(
                    &opts.golden_dir,
                    path,
                    opts.spec_path.as_deref(),
                    opts.allow_outside,
                ) {
                    Ok(p) => p,
                    Err(e) => {
                        verdicts.push(Verdict::error(
                            &format!("golden({path})"),
                            "golden",
                            codes::GOLDEN_PATH_REFUSED,
                            Some(check.loc),
                            e,
                        ));
                        continue;
                    }
                };
                verdicts.push(golden::check_golden(
                    flight,
                    &full,
                    path,
                    tol,
                    opts.bless,
                    Some(check.loc),
                ));
            }
        }
    }
    // No non-finite number leaves the checker (a NaN margin is a failure, never a pass).
    for v in &mut verdicts {
        v.sanitize();
    }
    Report {
        mission: plan.name.clone(),
        seed: flight.seed,
        verdicts,
    }
}

/// The checks `sortie check` runs when a spec does not write them: `check inside-area(all)` with
/// margin 0 m (P0011). Each such verdict says it is the default. Appended to `report` by the CLI.
pub fn add_default_checks(report: &mut Report, plan: &Plan, flight: &Flight) {
    if plan
        .checks
        .iter()
        .any(|c| matches!(c.kind, CheckKind::InsideArea { .. }))
    {
        return;
    }
    for v in &plan.vehicles {
        if let Some(tr) = flight.trajectory(&v.name).filter(|t| !t.samples.is_empty()) {
            let tk = track::Track::from_trajectory(tr);
            report.verdicts.push(properties::area::check_vehicle(
                &plan.area, 0.0, &tk, None, true,
            ));
        }
    }
}

/// The checks that need no flight: reachability of the time windows (P0004), decided by an LP
/// before flying. Empty when the plan has no `check reachability`.
pub fn check_reachability_before_flight(plan: &Plan) -> Vec<Verdict> {
    plan.checks
        .iter()
        .filter(|c| matches!(c.kind, CheckKind::Reachability))
        .flat_map(|c| properties::reachability::check_before_flight(plan, Some(c.loc)))
        .collect()
}

/// Judge the spec's `expect` lines against `report` (P0120, see [`codes::EXPECTATION`]) and
/// append one verdict per expectation; a met `expect violation` marks the violations it names
/// `expected`, so they do not fail the file. Called by the CLI after every other check.
pub fn apply_expectations(report: &mut Report, plan: &Plan) {
    use render::fmt_num;
    let norm = |s: &str| s.replace('-', "_");
    let mut out: Vec<(usize, Verdict)> = Vec::new();
    // Violations first, so that `expect pass` sees which failures are expected, whatever the
    // order of the lines; the verdicts keep the spec's order.
    let mut order: Vec<usize> = (0..plan.expectations.len()).collect();
    order.sort_by_key(|&i| !plan.expectations[i].violation);
    for i in order {
        let e = &plan.expectations[i];
        let what = match &e.name {
            Some(n) => format!(
                "expect {} {n}",
                if e.violation { "violation" } else { "pass" }
            ),
            None => format!("expect {}", if e.violation { "violation" } else { "pass" }),
        };
        let mut v = Verdict::new(&what, "expect", codes::EXPECTATION, Some(e.loc));
        let matched: Vec<usize> = (0..report.verdicts.len())
            .filter(|&k| {
                e.name
                    .as_ref()
                    .is_none_or(|n| norm(&report.verdicts[k].name) == norm(n))
            })
            .collect();
        if let (Some(n), true) = (&e.name, matched.is_empty()) {
            let names: Vec<&str> = report.verdicts.iter().map(|v| v.name.as_str()).collect();
            v.outcome = Outcome::Fail;
            v.message = format!(
                "no verdict is named `{n}`; this check reports: {}",
                names.join(", ")
            );
            out.push((i, v));
            continue;
        }
        if e.violation && e.name.is_none() {
            // An unnamed expected violation would excuse every failure, a new one included.
            v.outcome = Outcome::Fail;
            v.message = "`expect violation` needs the name of the verdict it expects to fail \
                         (e.g. `expect violation no_incursion(hawk)`)"
                .into();
            out.push((i, v));
            continue;
        }
        if e.violation {
            let failed: Vec<usize> = matched
                .iter()
                .copied()
                .filter(|&k| report.verdicts[k].outcome == Outcome::Fail)
                .collect();
            let timely = |k: usize| match e.at_s {
                None => true,
                Some(t) => report.verdicts[k]
                    .first_violation_s
                    .is_some_and(|f| (f - t).abs() <= e.within_s),
            };
            if failed.is_empty() {
                v.outcome = Outcome::Fail;
                let how: Vec<&str> = matched
                    .iter()
                    .map(|&k| report.verdicts[k].outcome.as_str())
                    .collect();
                v.message = format!(
                    "expected a violation of `{}`, but it is {}",
                    e.name.as_deref().unwrap_or_default(),
                    how.join(", ")
                );
            } else if let Some(&k) = failed.iter().find(|&&k| !timely(k)) {
                v.outcome = Outcome::Fail;
                v.message = format!(
                    "expected `{}` first violated at {} s ± {} s, but it was at {} s",
                    report.verdicts[k].name,
                    fmt_num(e.at_s.unwrap_or_default()),
                    fmt_num(e.within_s),
                    report.verdicts[k]
                        .first_violation_s
                        .map_or_else(|| "an unknown time".to_string(), fmt_num)
                );
            } else {
                v.message = format!(
                    "expected violation seen: {}",
                    failed
                        .iter()
                        .map(|&k| {
                            let x = &report.verdicts[k];
                            match x.first_violation_s {
                                Some(f) => format!("`{}` first at {} s", x.name, fmt_num(f)),
                                None => format!("`{}`", x.name),
                            }
                        })
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                for k in failed {
                    report.verdicts[k].expected = true;
                }
            }
        } else {
            let bad: Vec<&str> = matched
                .iter()
                .map(|&k| &report.verdicts[k])
                // A named pass must really hold (even if another line expects it to fail);
                // `expect pass` alone excuses the expected violations.
                .filter(|x| !x.holds() && (e.name.is_some() || !x.expected))
                .map(|x| x.name.as_str())
                .collect();
            if bad.is_empty() {
                v.message = match &e.name {
                    Some(n) => format!("`{n}` holds, as expected"),
                    None => "every verdict holds, as expected".into(),
                };
            } else {
                v.outcome = Outcome::Fail;
                v.message = format!("expected to hold, but {} do not", bad.join(", "));
            }
        }
        out.push((i, v));
    }
    out.sort_by_key(|(i, _)| *i);
    report.verdicts.extend(out.into_iter().map(|(_, v)| v));
}
