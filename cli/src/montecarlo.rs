//! `sortie check FILE --runs N|auto [--max-runs N] [-j T] [--format text|json]` and
//! `sortie run FILE --run-index K`: Monte Carlo over a spec's uncertain values (issue 11), by
//! `sortie-campaign`. Exit 0 when every probabilistic rule is PASS and the other rules held in
//! every run, 1 on FAIL or INCONCLUSIVE, 2 for a bad spec or command line (or a draw that makes
//! an invalid mission), 3 when the engine cannot fly a run.

use crate::check::{CheckArgs, CheckFormat};
use sortie_campaign::{CampaignError, Model, Runs};
use sortie_compiler::{Exit, SourceFile};
use sortie_engine::plan::Plan;

/// Say on stderr that a spec with distributions flies its nominal values, and that its
/// probabilistic rules need `--runs`.
pub fn nominal_note(name: &str, plan: &Plan) {
    let u = &plan.uncertainty;
    if !u.values.is_empty() {
        eprintln!(
            "note: {name}: {} uncertain value{} flown at {} nominal value{} (means, midpoints, first choices); use `--runs N|auto` for Monte Carlo",
            u.values.len(),
            if u.values.len() == 1 { "" } else { "s" },
            if u.values.len() == 1 { "its" } else { "their" },
            if u.values.len() == 1 { "" } else { "s" },
        );
    }
    if !u.rules.is_empty() {
        eprintln!(
            "note: {name}: {} probabilistic rule{} not decided by one run; use `sortie check --runs N|auto`",
            u.rules.len(),
            if u.rules.len() == 1 { "" } else { "s" },
        );
    }
}

fn model(source: &SourceFile, plan: Plan) -> Result<Model, Exit> {
    let ast = match sortie_compiler::frontend::parse(&source.text) {
        Ok(a) => a,
        Err(d) => {
            sortie_compiler::render_to_stderr(&d, &source.name, &source.text);
            return Err(Exit::Spec);
        }
    };
    Model::from_parts(&source.text, ast, plan).map_err(|d| {
        sortie_compiler::render_to_stderr(&d, &source.name, &source.text);
        Exit::Io
    })
}

/// Load and compile `file`, then take run `k`'s Plan when `run_index` is given, else the
/// nominal Plan (saying so on stderr when the spec has distributions): what `sortie run`
/// and `sortie explain --vehicle` fly.
pub fn load_run(
    file: &str,
    run_index: Option<u64>,
) -> Result<(SourceFile, Plan), std::process::ExitCode> {
    let (source, plan) = sortie_compiler::load_and_compile(file)?;
    let plan = match run_index {
        Some(k) => instance(&source, plan, k)?,
        None => {
            nominal_note(&source.name, &plan);
            plan
        }
    };
    Ok((source, plan))
}

/// The Plan of run `k` (`sortie run --run-index K`).
pub fn instance(source: &SourceFile, plan: Plan, k: u64) -> Result<Plan, Exit> {
    let m = model(source, plan)?;
    m.instantiate(k).map_err(|e| {
        eprintln!(
            "error: {}: run {k}'s draws do not make a valid mission:",
            source.name
        );
        sortie_compiler::render_to_stderr(&e.diagnostics, &source.name, &source.text);
        Exit::Spec
    })
}

fn parse_runs(s: &str, max: u64) -> Result<Runs, String> {
    if s == "auto" {
        if max == 0 {
            return Err("`--max-runs` must be at least 1".into());
        }
        return Ok(Runs::Auto { max });
    }
    match s.parse::<u64>() {
        Ok(n) if n >= 1 => Ok(Runs::Fixed(n)),
        _ => Err(format!(
            "`--runs {s}`: expected a positive number of runs or `auto`"
        )),
    }
}

/// `sortie check … --runs`.
pub fn check(args: &CheckArgs, runs: &str) -> Exit {
    let runs = match parse_runs(runs, args.max_runs) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::Spec;
        }
    };
    if !args.trajectories.is_empty() || args.bless || args.report.is_some() {
        eprintln!(
            "error: `--runs` flies the runs itself; it takes no `--trajectories`, `--bless` or `--report`"
        );
        return Exit::Spec;
    }
    let format = match args.format {
        CheckFormat::Text => CheckFormat::Text,
        CheckFormat::Json => CheckFormat::Json,
        other => {
            eprintln!("error: `--runs` reports as text or json, not {other:?}");
            return Exit::Spec;
        }
    };
    let pool = match args.jobs {
        Some(0) => {
            eprintln!("error: `-j 0`: at least one thread");
            return Exit::Spec;
        }
        Some(j) => match rayon::ThreadPoolBuilder::new().num_threads(j).build() {
            Ok(p) => Some(p),
            Err(e) => {
                eprintln!("error: cannot start {j} threads: {e}");
                return Exit::Io;
            }
        },
        None => None,
    };
    if args.emit_counterexample.is_some() && (args.files.len() != 1 || args.shard.is_some()) {
        eprintln!("error: `--emit-counterexample` takes exactly one FILE and no `--shard`");
        return Exit::Spec;
    }
    if let Some(shard) = args.shard {
        let Runs::Fixed(n) = runs else {
            eprintln!(
                "error: `--shard` needs a fixed `--runs N`: `--runs auto` decides when to stop from all the runs"
            );
            return Exit::Spec;
        };
        if args.files.len() != 1 {
            eprintln!("error: `--shard` takes exactly one FILE");
            return Exit::Spec;
        }
        return shard_part(&args.files[0], n, shard, format, pool.as_ref());
    }
    let mut worst = Exit::Ok;
    let mut out = String::new();
    for path in &args.files {
        let (source, plan) = match sortie_compiler::load_and_compile_exit(path) {
            Ok(ok) => ok,
            Err(e) => {
                worst = worst.max(e);
                continue;
            }
        };
        let m = match model(&source, plan) {
            Ok(m) => m,
            Err(e) => {
                worst = worst.max(e);
                continue;
            }
        };
        if m.plan.uncertainty.rules.is_empty() {
            eprintln!(
                "note: {}: no probabilistic rule (`rule r: P(…) >= p`, `check … with probability >= p`); the runs only count the other rules",
                source.name
            );
        }
        let max = match runs {
            Runs::Fixed(n) => n,
            Runs::Auto { max } => max,
        };
        let progress = crate::progress::Progress::bar(max, "runs");
        if matches!(runs, Runs::Auto { .. }) {
            progress.set_message("(auto: at most; stops once decided)");
        }
        let campaign = sortie_campaign::mc::run_with(&m, runs, pool.as_ref(), &|| progress.tick());
        progress.finish();
        match campaign {
            Ok(c) => {
                out.push_str(&match format {
                    CheckFormat::Json => sortie_campaign::mc::render_json(&c),
                    _ => sortie_campaign::mc::render_text(&c, &source.name),
                });
                if !c.passed() {
                    worst = worst.max(Exit::Violation);
                }
                if let Some(out) = &args.emit_counterexample {
                    worst = worst.max(emit_counterexample(&m, &source, &c, out));
                }
            }
            Err(CampaignError::Instance { run, diagnostics }) => {
                eprintln!(
                    "error: {}: run {run}'s draws do not make a valid mission:",
                    source.name
                );
                sortie_compiler::render_to_stderr(&diagnostics, &source.name, &source.text);
                worst = worst.max(Exit::Spec);
            }
            Err(CampaignError::Fly { run, message }) => {
                eprintln!("error: {}: cannot fly run {run}: {message}", source.name);
                worst = worst.max(Exit::Io);
            }
        }
    }
    worst.max(crate::print_stdout(&out))
}

/// `sortie check FILE --runs N --shard K/M`: fly shard K's runs and print the part.
fn shard_part(
    path: &str,
    n: u64,
    shard: sortie_campaign::shard::Shard,
    format: CheckFormat,
    pool: Option<&rayon::ThreadPool>,
) -> Exit {
    use sortie_campaign::shard::{Job, OutcomeRecord, Part, Records};
    let (source, plan) = match sortie_compiler::load_and_compile_exit(path) {
        Ok(ok) => ok,
        Err(e) => return e,
    };
    let m = match model(&source, plan) {
        Ok(m) => m,
        Err(e) => return e,
    };
    let runs = shard.runs(n);
    let progress = crate::progress::Progress::bar(runs.len() as u64, "runs");
    let outcomes = sortie_campaign::mc::fly_list_with(&m, &runs, pool, &|| progress.tick());
    progress.finish();
    match outcomes {
        Ok(outcomes) => {
            let part = Part {
                sortie_part: 1,
                shard,
                total_runs: n,
                job: Job::MonteCarlo {
                    file: source.name.clone(),
                    source: source.text.clone(),
                    runs: n,
                    format: if format == CheckFormat::Json {
                        "json".into()
                    } else {
                        "text".into()
                    },
                },
                records: Records::MonteCarlo(outcomes.iter().map(OutcomeRecord::from).collect()),
            };
            crate::print_stdout(&part.to_json())
        }
        Err(CampaignError::Instance { run, diagnostics }) => {
            eprintln!(
                "error: {}: run {run}'s draws do not make a valid mission:",
                source.name
            );
            sortie_compiler::render_to_stderr(&diagnostics, &source.name, &source.text);
            Exit::Spec
        }
        Err(CampaignError::Fly { run, message }) => {
            eprintln!("error: {}: cannot fly run {run}: {message}", source.name);
            Exit::Io
        }
    }
}

/// `--emit-counterexample OUT`: the first run that broke a rule without a probability, as a
/// deterministic mission (its draws and its engine seed written in).
fn emit_counterexample(
    m: &Model,
    source: &SourceFile,
    c: &sortie_campaign::Campaign,
    out: &std::path::Path,
) -> Exit {
    let Some(b) = c.broken.iter().min_by_key(|b| b.first_run) else {
        eprintln!(
            "note: {}: no run broke a rule; no counterexample written to {}",
            source.name,
            out.display()
        );
        return Exit::Ok;
    };
    let run = b.first_run;
    let seed = sortie_campaign::draw::run_seed(m.plan.seed, run);
    let header = vec![
        format!(
            "Counterexample from Monte Carlo run {run} of `sortie check --runs` (mission seed {}, engine seed {seed}).",
            m.plan.seed
        ),
        format!(
            "From {} (spec hash {}), every distribution replaced by run {run}'s draw.",
            source.name,
            sortie_campaign::counterexample::spec_hash(&source.text)
        ),
        format!(
            "`{}` is broken here; `sortie check` fails deterministically.",
            b.name
        ),
        String::new(),
        format!("expect: violation {}", b.name),
    ];
    crate::falsify::write_counterexample(m, &m.draws(run), Some(seed), &header, out)
}
