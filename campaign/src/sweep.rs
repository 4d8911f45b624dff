//! Parameter sweeps (issue 11): `sortie sweep FILE --set PATH=V1,V2 … --seeds N`.
//!
//! A sweep is the cartesian product of the `--set` values (the first `--set` varies slowest)
//! times `N` seeds. Point *p* is the spec with each set value written in place of the value at
//! its path (the source text at the value's span is replaced, so a point is exactly the spec a
//! person would write by hand, and goes through every check of the compiler); its runs fly
//! with the seeds `s, s + 1, …, s + N − 1` (`s` the point's mission seed). Run *r* = *p*·N + *k*.
//! Runs are flown in parallel (rayon) and kept in run order, and every statistic is summed in
//! run order, so every output is the same bytes for any thread count.

use serde::{Deserialize, Serialize};
use sortie_compiler::{Code, Diagnostic, Span, paths, units};
use sortie_plan::Plan;

use crate::stats;

/// One `--set PATH=V1,V2,…`, resolved against the spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SetSpec {
    pub path: String,
    /// The values as written on the command line.
    pub values: Vec<String>,
    /// The byte span of the value at `path` in the spec's source.
    pub span: (usize, usize),
}

/// A diagnostic about a command-line argument: rendered against the argument's text.
#[derive(Debug, Clone)]
pub struct ArgDiagnostic {
    /// The argument, as the diagnostic's source (`--set map.fr=…`).
    pub arg: String,
    pub diagnostic: Diagnostic,
}

/// Split `PATH=V1,V2,…` at the top-level commas (a tuple's commas are inside parentheses).
fn split_values(s: &str, base: usize) -> Vec<(String, usize, usize)> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    for (i, c) in s.char_indices() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            ',' if depth == 0 => {
                out.push((s[start..i].trim().to_string(), base + start, base + i));
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push((s[start..].trim().to_string(), base + start, base + s.len()));
    out
}

/// The number and the unit of a scalar as written (`0.005 /km^2`, `80m/s`, `-3`).
fn number_and_unit(text: &str) -> Option<(f64, &str)> {
    let t = text.trim();
    let end = t
        .char_indices()
        .find(|&(i, c)| {
            !(c.is_ascii_digit()
                || c == '.'
                || c == '_'
                || ((c == '-' || c == '+') && (i == 0 || t[..i].ends_with(['e', 'E'])))
                || ((c == 'e' || c == 'E') && i > 0))
        })
        .map_or(t.len(), |(i, _)| i);
    let (num, unit) = t.split_at(end);
    let x: f64 = num.replace('_', "").parse().ok()?;
    Some((x, unit.trim()))
}

/// The dimension of a written scalar, or why it is not one.
fn dim_of_written(text: &str) -> Result<units::Dim, String> {
    let (_, unit) = number_and_unit(text).ok_or_else(|| format!("`{text}` is not a number"))?;
    if unit.is_empty() {
        return Ok(units::Dim::NONE);
    }
    units::parse_unit(unit)
        .map(|u| u.dim)
        .map_err(|_| format!("unknown unit `{unit}`"))
}

/// Resolve the `--set` arguments against the spec: every path must name a number of the spec,
/// every value must be a number of the same dimension.
pub fn resolve(src: &str, args: &[String]) -> Result<Vec<SetSpec>, Vec<ArgDiagnostic>> {
    let ast = match sortie_compiler::frontend::parse(src) {
        Ok(a) => a,
        Err(_) => return Ok(Vec::new()), // the caller compiled the spec already
    };
    let all = paths::value_paths(&ast);
    let mut diags = Vec::new();
    let mut out: Vec<SetSpec> = Vec::new();
    for arg in args {
        let shown = format!("--set {arg}");
        let base = "--set ".len();
        let mut bad = |d: Diagnostic| {
            diags.push(ArgDiagnostic {
                arg: shown.clone(),
                diagnostic: d,
            })
        };
        let Some(eq) = arg.find('=') else {
            bad(Diagnostic::error(
                Code::UnknownPath,
                Span::new(base, base + arg.len()),
                format!("`--set {arg}`: expected PATH=V1,V2,…"),
            )
            .with_hint("e.g. `--set map.fr=0.005/km^2,0.01/km^2`"));
            continue;
        };
        let path = arg[..eq].trim().to_string();
        let path_span = Span::new(base, base + eq);
        let found = all.iter().find(|(p, _)| *p == path);
        let Some((_, span)) = found else {
            let mut d = Diagnostic::error(
                Code::UnknownPath,
                path_span,
                format!("no value of the spec has the path `{path}`"),
            );
            // Only the paths of numbers are candidates.
            let numbers: Vec<&str> = all
                .iter()
                .filter(|(_, s)| scalar_at(src, *s).is_some())
                .map(|(p, _)| p.as_str())
                .collect();
            d = match units::did_you_mean(&path, numbers.iter().copied()) {
                Some(m) => d.with_hint(format!("did you mean `{m}`?")),
                None => d.with_hint(format!(
                    "paths use the spec's own names, e.g. {}",
                    numbers
                        .iter()
                        .take(4)
                        .map(|p| format!("`{p}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            };
            bad(d);
            continue;
        };
        if out.iter().any(|s| s.path == path) {
            bad(Diagnostic::error(
                Code::UnknownPath,
                path_span,
                format!("`{path}` is set twice"),
            )
            .with_hint("give every value of a parameter in one `--set PATH=V1,V2,…`"));
            continue;
        }
        let (want, want_text) = match scalar_at(src, *span) {
            Some(w) => w,
            None => {
                bad(Diagnostic::error(
                    Code::UnknownPath,
                    path_span,
                    format!("`{path}` is not a single number"),
                )
                .with_hint(format!(
                    "set one number of it, e.g. `{path}.x` or `{path}.min`"
                )));
                continue;
            }
        };
        let mut values = Vec::new();
        let mut ok = true;
        for (v, a, b) in split_values(&arg[eq + 1..], base + eq + 1) {
            let at = Span::new(a, b.max(a + 1));
            match dim_of_written(&v) {
                Ok(d) if d == want => values.push(v),
                Ok(d) => {
                    ok = false;
                    bad(Diagnostic::error(
                        Code::DimensionMismatch,
                        at,
                        format!(
                            "`{v}` is {}, but `{path}` is {} (written `{want_text}` in the spec)",
                            article(d),
                            article(want)
                        ),
                    )
                    .with_hint(format!("write a value such as `{want_text}`")));
                }
                Err(e) => {
                    ok = false;
                    bad(Diagnostic::error(Code::UnknownUnit, at, e)
                        .with_hint(format!("write a value such as `{want_text}`")));
                }
            }
        }
        if ok {
            out.push(SetSpec {
                path,
                values,
                span: (span.start as usize, span.end as usize),
            });
        }
    }
    if diags.is_empty() {
        Ok(out)
    } else {
        Err(diags)
    }
}

fn article(d: units::Dim) -> String {
    let t = d.to_string();
    if t.starts_with("a ") {
        t
    } else {
        format!("a {t}")
    }
}

/// The dimension of the scalar written at `span` and its text, if it is one (a number, or a
/// number and a unit).
fn scalar_at(src: &str, span: sortie_dsl::Span) -> Option<(units::Dim, String)> {
    let text = src.get(span.start as usize..span.end as usize)?.trim();
    let (_, unit) = number_and_unit(text)?;
    let dim = if unit.is_empty() {
        units::Dim::NONE
    } else {
        units::parse_unit(unit).ok()?.dim
    };
    Some((dim, text.to_string()))
}

/// A sweep: the spec and its sets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// The spec's name as given (`specs/demo.mission`).
    pub file: String,
    pub source: String,
    pub sets: Vec<SetSpec>,
    pub seeds: u64,
}

impl Sweep {
    pub fn points(&self) -> usize {
        self.sets.iter().map(|s| s.values.len()).product()
    }
    pub fn runs(&self) -> u64 {
        self.points() as u64 * self.seeds
    }
    /// The value index of each set at point `p` (the first set varies slowest).
    pub fn coords(&self, p: usize) -> Vec<usize> {
        let mut out = vec![0; self.sets.len()];
        let mut rest = p;
        for (i, s) in self.sets.iter().enumerate().rev() {
            out[i] = rest % s.values.len();
            rest /= s.values.len();
        }
        out
    }
    /// The set values of point `p`, as written.
    pub fn values(&self, p: usize) -> Vec<String> {
        self.coords(p)
            .iter()
            .zip(&self.sets)
            .map(|(&k, s)| s.values[k].clone())
            .collect()
    }
    /// The source of point `p`: every set value written at its span.
    pub fn point_source(&self, p: usize) -> String {
        let mut edits: Vec<((usize, usize), String)> = self
            .sets
            .iter()
            .zip(self.values(p))
            .map(|(s, v)| (s.span, v))
            .collect();
        edits.sort_by_key(|e| std::cmp::Reverse(e.0.0));
        let mut src = self.source.clone();
        for ((a, b), v) in edits {
            src.replace_range(a..b, &v);
        }
        src
    }
}

/// One vehicle's figures in a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VehicleMetrics {
    pub name: String,
    /// ∫ f dt, km⁻²·s.
    pub exposure: f64,
    pub length_m: f64,
    pub end_time_s: f64,
    pub time_in_proximity_s: Option<f64>,
}

/// One rule's or check's outcome in a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RuleMetric {
    pub name: String,
    pub holds: bool,
    /// In the verdict's unit; `None` when it has none (or it is not finite).
    pub margin: Option<f64>,
    pub unit: String,
}

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub run: u64,
    pub point: usize,
    pub seed: u64,
    pub pass: bool,
    pub vehicles: Vec<VehicleMetrics>,
    pub rules: Vec<RuleMetric>,
}

/// Why a sweep stopped.
#[derive(Debug, Clone)]
pub enum SweepError {
    /// Point `point`'s spec does not compile (exit 2): its source and diagnostics.
    Point {
        point: usize,
        source: String,
        diagnostics: Vec<Diagnostic>,
    },
    /// The engine refused a run (exit 3).
    Fly { run: u64, message: String },
}

/// Compile every point (in parallel).
pub fn compile_points(sweep: &Sweep) -> Result<Vec<Plan>, SweepError> {
    use rayon::prelude::*;
    (0..sweep.points())
        .into_par_iter()
        .map(|p| {
            let source = sweep.point_source(p);
            let c = sortie_compiler::compile_with(&source, &sortie_compiler::process_limits());
            match c.plan {
                Some(plan) if !c.has_errors() => Ok(plan),
                _ => Err(SweepError::Point {
                    point: p,
                    source,
                    diagnostics: c.diagnostics,
                }),
            }
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

/// Fly and check run `run` (its point's Plan given).
pub fn fly_run(
    sweep: &Sweep,
    plans: &[Plan],
    run: u64,
    golden_dir: &std::path::Path,
) -> Result<RunRecord, SweepError> {
    let point = (run / sweep.seeds) as usize;
    let k = run % sweep.seeds;
    let mut plan = plans[point].clone();
    plan.seed += k;
    // Nothing here reads the decisions (the same samples and summaries either way).
    let options = sortie_engine::FlyOptions {
        no_decisions: true,
        ..Default::default()
    };
    let flight = sortie_engine::fly_with(&plan, &options).map_err(|e| SweepError::Fly {
        run,
        message: e.to_string(),
    })?;
    let opts = sortie_checker::CheckOptions {
        golden_dir: golden_dir.to_path_buf(),
        ..Default::default()
    };
    let mut report = sortie_checker::check_flight(&plan, &flight, &opts);
    sortie_checker::add_default_checks(&mut report, &plan, &flight);
    let vehicles = flight
        .summaries
        .iter()
        .map(|s| VehicleMetrics {
            name: s.name.clone(),
            exposure: s.exposure,
            length_m: s.length_m,
            end_time_s: s.end_time_s,
            time_in_proximity_s: s.time_in_proximity_s,
        })
        .collect();
    let rules = report
        .verdicts
        .iter()
        .map(|v| RuleMetric {
            name: v.name.clone(),
            holds: v.holds(),
            margin: v.margin.filter(|m| m.is_finite()),
            unit: v.unit.clone(),
        })
        .collect();
    Ok(RunRecord {
        run,
        point,
        seed: plan.seed,
        pass: report.all_hold(),
        vehicles,
        rules,
    })
}

/// Fly the runs `runs` (in parallel, kept in order). `progress` is called after each run.
pub fn fly_runs(
    sweep: &Sweep,
    plans: &[Plan],
    runs: &[u64],
    golden_dir: &std::path::Path,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<RunRecord>, SweepError> {
    use rayon::prelude::*;
    runs.par_iter()
        .map(|&r| {
            let out = fly_run(sweep, plans, r, golden_dir);
            progress();
            out
        })
        .collect::<Vec<_>>()
        .into_iter()
        .collect()
}

/// Mean, sd, min and max of one metric over a point's seeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Stat {
    pub name: String,
    /// How many runs had the metric.
    pub n: u64,
    pub mean: Option<f64>,
    pub sd: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// One point's summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointSummary {
    pub point: usize,
    pub values: Vec<String>,
    pub runs: u64,
    pub passes: u64,
    pub p_pass: f64,
    /// Clopper–Pearson at 0.95.
    pub interval: [f64; 2],
    pub metrics: Vec<Stat>,
}

/// The metrics of a run, by name, in a stable order: per vehicle exposure, length, end time,
/// time in proximity; then each rule's margin.
pub fn metrics(r: &RunRecord) -> Vec<(String, Option<f64>)> {
    let mut out = Vec::new();
    for v in &r.vehicles {
        out.push((format!("{}.exposure", v.name), Some(v.exposure)));
        out.push((format!("{}.length_m", v.name), Some(v.length_m)));
        out.push((format!("{}.end_time_s", v.name), Some(v.end_time_s)));
        out.push((
            format!("{}.time_in_proximity_s", v.name),
            v.time_in_proximity_s,
        ));
    }
    for rule in &r.rules {
        out.push((format!("{}.margin", rule.name), rule.margin));
    }
    out
}

/// Summarise the runs (all of them, in run order) per point.
pub fn summarise(sweep: &Sweep, runs: &[RunRecord]) -> Vec<PointSummary> {
    (0..sweep.points())
        .map(|p| {
            let rs: Vec<&RunRecord> = runs.iter().filter(|r| r.point == p).collect();
            let n = rs.len() as u64;
            let k = rs.iter().filter(|r| r.pass).count() as u64;
            let (lo, hi) = stats::clopper_pearson(k, n, 0.95);
            let names: Vec<String> = rs.first().map_or(Vec::new(), |r| {
                metrics(r).into_iter().map(|(name, _)| name).collect()
            });
            let per_run: Vec<Vec<(String, Option<f64>)>> = rs.iter().map(|r| metrics(r)).collect();
            let metrics = names
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    let xs: Vec<f64> = per_run
                        .iter()
                        .filter_map(|m| m.get(i).filter(|(n, _)| n == name).and_then(|(_, x)| *x))
                        .collect();
                    stat(name, &xs)
                })
                .collect();
            PointSummary {
                point: p,
                values: sweep.values(p),
                runs: n,
                passes: k,
                p_pass: if n == 0 {
                    f64::NAN
                } else {
                    k as f64 / n as f64
                },
                interval: [lo, hi],
                metrics,
            }
        })
        .collect()
}

fn stat(name: &str, xs: &[f64]) -> Stat {
    let n = xs.len();
    if n == 0 {
        return Stat {
            name: name.into(),
            n: 0,
            mean: None,
            sd: None,
            min: None,
            max: None,
        };
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        Some((xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt())
    } else {
        None
    };
    Stat {
        name: name.into(),
        n: n as u64,
        mean: Some(mean),
        sd,
        min: Some(xs.iter().copied().fold(f64::INFINITY, f64::min)),
        max: Some(xs.iter().copied().fold(f64::NEG_INFINITY, f64::max)),
    }
}

/// The output formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Table,
    Csv,
    Json,
}

/// Per run or per point (CSV).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Per {
    Run,
    Point,
}

fn num(x: Option<f64>) -> String {
    x.map_or(String::new(), |x| format!("{x}"))
}

fn fixed(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| {
        if x != 0.0 && (x.abs() < 1e-3 || x.abs() >= 1e6) {
            format!("{x:.4e}")
        } else {
            format!("{x:.4}")
        }
    })
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Render the sweep's output.
pub fn render(sweep: &Sweep, runs: &[RunRecord], format: Format, per: Per) -> String {
    let points = summarise(sweep, runs);
    match format {
        Format::Json => {
            #[derive(Serialize)]
            struct Out<'a> {
                file: &'a str,
                sets: Vec<(&'a str, &'a [String])>,
                seeds: u64,
                points: &'a [PointSummary],
                runs: &'a [RunRecord],
            }
            let out = Out {
                file: &sweep.file,
                sets: sweep
                    .sets
                    .iter()
                    .map(|s| (s.path.as_str(), &s.values[..]))
                    .collect(),
                seeds: sweep.seeds,
                points: &points,
                runs,
            };
            let mut s = serde_json::to_string_pretty(&out).expect("a sweep serialises");
            s.push('\n');
            s
        }
        Format::Csv => match per {
            Per::Run => render_runs_csv(sweep, runs),
            Per::Point => render_points_csv(sweep, &points),
        },
        Format::Table => render_table(sweep, runs, &points),
    }
}

fn render_runs_csv(sweep: &Sweep, runs: &[RunRecord]) -> String {
    let mut s = String::from("run,point");
    for set in &sweep.sets {
        s.push(',');
        s.push_str(&csv_field(&set.path));
    }
    s.push_str(",seed,pass");
    if let Some(r) = runs.first() {
        for v in &r.vehicles {
            for m in ["exposure", "length_m", "end_time_s", "time_in_proximity_s"] {
                s.push_str(&format!(",{}", csv_field(&format!("{}.{m}", v.name))));
            }
        }
        for rule in &r.rules {
            s.push_str(&format!(
                ",{},{}",
                csv_field(&format!("{}.holds", rule.name)),
                csv_field(&format!("{}.margin", rule.name))
            ));
        }
    }
    s.push('\n');
    for r in runs {
        s.push_str(&format!("{},{}", r.run, r.point));
        for v in sweep.values(r.point) {
            s.push(',');
            s.push_str(&csv_field(&v));
        }
        s.push_str(&format!(",{},{}", r.seed, r.pass));
        for v in &r.vehicles {
            s.push_str(&format!(
                ",{},{},{},{}",
                v.exposure,
                v.length_m,
                v.end_time_s,
                num(v.time_in_proximity_s)
            ));
        }
        for rule in &r.rules {
            s.push_str(&format!(",{},{}", rule.holds, num(rule.margin)));
        }
        s.push('\n');
    }
    s
}

fn render_points_csv(sweep: &Sweep, points: &[PointSummary]) -> String {
    let mut s = String::from("point");
    for set in &sweep.sets {
        s.push(',');
        s.push_str(&csv_field(&set.path));
    }
    s.push_str(",runs,passes,p_pass,p_lo,p_hi");
    if let Some(p) = points.first() {
        for m in &p.metrics {
            for k in ["mean", "sd", "min", "max"] {
                s.push_str(&format!(",{}", csv_field(&format!("{}.{k}", m.name))));
            }
        }
    }
    s.push('\n');
    for p in points {
        s.push_str(&p.point.to_string());
        for v in &p.values {
            s.push(',');
            s.push_str(&csv_field(v));
        }
        s.push_str(&format!(
            ",{},{},{},{},{}",
            p.runs, p.passes, p.p_pass, p.interval[0], p.interval[1]
        ));
        for m in &p.metrics {
            s.push_str(&format!(
                ",{},{},{},{}",
                num(m.mean),
                num(m.sd),
                num(m.min),
                num(m.max)
            ));
        }
        s.push('\n');
    }
    s
}

fn pad(rows: &[Vec<String>]) -> String {
    let n = rows.iter().map(Vec::len).max().unwrap_or(0);
    let widths: Vec<usize> = (0..n)
        .map(|i| {
            rows.iter()
                .filter_map(|r| r.get(i))
                .map(|c| c.chars().count())
                .max()
                .unwrap_or(0)
        })
        .collect();
    let mut s = String::new();
    for r in rows {
        let line: Vec<String> = r
            .iter()
            .enumerate()
            .map(|(i, c)| format!("{c:<w$}", w = widths[i]))
            .collect();
        s.push_str(line.join("  ").trim_end());
        s.push('\n');
    }
    s
}

fn render_table(sweep: &Sweep, runs: &[RunRecord], points: &[PointSummary]) -> String {
    let mut s = format!(
        "sweep of {}: {} point{} x {} seed{} = {} runs\n\n",
        sweep.file,
        sweep.points(),
        if sweep.points() == 1 { "" } else { "s" },
        sweep.seeds,
        if sweep.seeds == 1 { "" } else { "s" },
        runs.len()
    );
    // Per point: the values, P(pass), and each metric's mean ± sd [min, max].
    let mut rows = vec![{
        let mut h = vec!["point".to_string()];
        h.extend(sweep.sets.iter().map(|x| x.path.clone()));
        h.extend(["runs", "P(pass)", "95% interval"].map(String::from));
        h
    }];
    for p in points {
        let mut r = vec![p.point.to_string()];
        r.extend(p.values.iter().cloned());
        r.push(p.runs.to_string());
        r.push(format!("{:.3}", p.p_pass));
        r.push(format!("[{:.3}, {:.3}]", p.interval[0], p.interval[1]));
        rows.push(r);
    }
    s.push_str(&pad(&rows));
    s.push_str("\nper point, over seeds: mean  sd  [min, max]\n");
    let mut rows = Vec::new();
    for p in points {
        for m in &p.metrics {
            rows.push(vec![
                p.point.to_string(),
                m.name.clone(),
                fixed(m.mean),
                fixed(m.sd),
                format!("[{}, {}]", fixed(m.min), fixed(m.max)),
            ]);
        }
    }
    s.push_str(&pad(&rows));
    s.push_str("\nper run:\n");
    let mut rows = vec![{
        let mut h = vec!["run".to_string(), "point".to_string()];
        h.extend(sweep.sets.iter().map(|x| x.path.clone()));
        h.extend(["seed", "pass"].map(String::from));
        if let Some(r) = runs.first() {
            for v in &r.vehicles {
                h.push(format!("{}.exposure", v.name));
                h.push(format!("{}.length_m", v.name));
                h.push(format!("{}.end_time_s", v.name));
            }
            for rule in &r.rules {
                h.push(format!("{}.margin", rule.name));
            }
        }
        h
    }];
    for r in runs {
        let mut row = vec![r.run.to_string(), r.point.to_string()];
        row.extend(sweep.values(r.point));
        row.push(r.seed.to_string());
        row.push(if r.pass { "pass" } else { "FAIL" }.into());
        for v in &r.vehicles {
            row.push(fixed(Some(v.exposure)));
            row.push(fixed(Some(v.length_m)));
            row.push(fixed(Some(v.end_time_s)));
        }
        for rule in &r.rules {
            row.push(format!(
                "{}{}",
                fixed(rule.margin),
                if rule.holds { "" } else { "!" }
            ));
        }
        rows.push(row);
    }
    s.push_str(&pad(&rows));
    s
}

/// The SI value of a written scalar (for plots).
pub fn si_value(text: &str) -> Option<f64> {
    let (x, unit) = number_and_unit(text)?;
    if unit.is_empty() {
        return Some(x);
    }
    units::parse_unit(unit).ok().map(|u| u.to_si(x))
}

/// An SVG of `metric` (each point's mean, with its min–max over seeds) against the first set's
/// value, one line per combination of the other sets. Fixed formatting: the same bytes for
/// the same sweep.
pub fn plot(sweep: &Sweep, runs: &[RunRecord], metric: &str) -> Result<String, String> {
    let points = summarise(sweep, runs);
    let names: Vec<&str> = points.first().map_or(Vec::new(), |p| {
        p.metrics.iter().map(|m| m.name.as_str()).collect()
    });
    let pick = |p: &PointSummary| -> Option<(f64, f64, f64)> {
        if metric == "pass" {
            return Some((p.p_pass, p.interval[0], p.interval[1]));
        }
        let m = p.metrics.iter().find(|m| m.name == metric)?;
        Some((m.mean?, m.min?, m.max?))
    };
    if metric != "pass" && !names.contains(&metric) {
        let hint = units::did_you_mean(metric, names.iter().copied())
            .map(|m| format!(" (did you mean `{m}`?)"))
            .unwrap_or_default();
        return Err(format!(
            "`--plot {metric}`: no such metric{hint}; the metrics are `pass`, {}",
            names
                .iter()
                .map(|n| format!("`{n}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let Some(first) = sweep.sets.first() else {
        return Err("`--plot` needs a `--set` to plot against".into());
    };
    let xs: Vec<f64> = first
        .values
        .iter()
        .map(|v| si_value(v).unwrap_or(f64::NAN))
        .collect();
    // Series: one per combination of the other sets' values.
    let n_first = first.values.len();
    let n_series = sweep.points() / n_first.max(1);
    // (x, mean, min, max) per point of a series.
    type Series = (String, Vec<(f64, f64, f64, f64)>);
    let mut series: Vec<Series> = Vec::new();
    for k in 0..n_series {
        let mut pts = Vec::new();
        let mut label = String::new();
        for (i, &x) in xs.iter().enumerate() {
            let p = i * n_series + k;
            if label.is_empty() {
                label = sweep.values(p)[1..].join(", ");
            }
            if let Some((y, lo, hi)) = pick(&points[p])
                && x.is_finite()
            {
                pts.push((x, y, lo, hi));
            }
        }
        series.push((label, pts));
    }
    let all: Vec<&(f64, f64, f64, f64)> = series.iter().flat_map(|s| &s.1).collect();
    if all.is_empty() {
        return Err(format!("`--plot {metric}`: no run has this metric"));
    }
    let (x0, x1) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
        (a.0.min(p.0), a.1.max(p.0))
    });
    let (y0, y1) = all.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, p| {
        (a.0.min(p.2), a.1.max(p.3))
    });
    let (x0, x1) = if x1 > x0 {
        (x0, x1)
    } else {
        (x0 - 1.0, x0 + 1.0)
    };
    let (y0, y1) = if y1 > y0 {
        (y0, y1)
    } else {
        (y0 - 1.0, y0 + 1.0)
    };
    let (w, h, l, r, t, b) = (640.0, 400.0, 70.0, 20.0, 30.0, 50.0);
    let sx = |x: f64| l + (x - x0) / (x1 - x0) * (w - l - r);
    let sy = |y: f64| h - b - (y - y0) / (y1 - y0) * (h - t - b);
    let colours = [
        "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
    ];
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n"
    );
    s.push_str(&format!(
        "<line x1=\"{l}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"black\"/>\n<line x1=\"{l}\" y1=\"{t}\" x2=\"{l}\" y2=\"{:.2}\" stroke=\"black\"/>\n",
        h - b,
        w - r,
        h - b,
        h - b
    ));
    for (v, anchor) in [(x0, "start"), (x1, "end")] {
        s.push_str(&format!(
            "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"{anchor}\">{}</text>\n",
            sx(v),
            h - b + 16.0,
            fixed(Some(v))
        ));
    }
    for v in [y0, y1] {
        s.push_str(&format!(
            "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"end\">{}</text>\n",
            l - 4.0,
            sy(v) + 4.0,
            fixed(Some(v))
        ));
    }
    s.push_str(&format!(
        "<text x=\"{:.2}\" y=\"{:.2}\" text-anchor=\"middle\">{} (SI)</text>\n<text x=\"{l}\" y=\"18\">{} vs {}: mean over {} seed{}, bars min–max</text>\n",
        0.5 * (l + w - r),
        h - 12.0,
        xml(&first.path),
        xml(metric),
        xml(&first.path),
        sweep.seeds,
        if sweep.seeds == 1 { "" } else { "s" }
    ));
    for (i, (label, pts)) in series.iter().enumerate() {
        let c = colours[i % colours.len()];
        let line: Vec<String> = pts
            .iter()
            .map(|p| format!("{:.2},{:.2}", sx(p.0), sy(p.1)))
            .collect();
        s.push_str(&format!(
            "<polyline fill=\"none\" stroke=\"{c}\" stroke-width=\"1.5\" points=\"{}\"/>\n",
            line.join(" ")
        ));
        for p in pts {
            s.push_str(&format!(
                "<line x1=\"{0:.2}\" y1=\"{1:.2}\" x2=\"{0:.2}\" y2=\"{2:.2}\" stroke=\"{c}\"/>\n<circle cx=\"{0:.2}\" cy=\"{3:.2}\" r=\"3\" fill=\"{c}\"/>\n",
                sx(p.0),
                sy(p.2),
                sy(p.3),
                sy(p.1)
            ));
        }
        if !label.is_empty() {
            s.push_str(&format!(
                "<text x=\"{:.2}\" y=\"{:.2}\" fill=\"{c}\" text-anchor=\"end\">{}</text>\n",
                w - r,
                t + 14.0 * (i as f64 + 1.0),
                xml(label)
            ));
        }
    }
    s.push_str("</svg>\n");
    Ok(s)
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}
