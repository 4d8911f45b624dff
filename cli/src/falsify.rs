//! `sortie falsify FILE [--rule NAME] [--budget N] [--method cem|cmaes|random] [-j THREADS]
//! [--seed S] [--first] [--population N] [--sigmas K] [--format text|json] [--plot OUT.svg]
//! [--emit-counterexample OUT.mission]`: search the spec's uncertain values for the lowest
//! robustness of a rule (issue 15), by `sortie_campaign::falsify`.
//!
//! Progress: the shared bar of [`crate::progress`] (stderr, terminals only).
//!
//! Exit codes: 0 no violation found within the budget, 1 a violation found, 2 a bad spec or
//! command line (an unknown `--rule`, a spec without uncertain values or rules), 3 an I/O
//! failure or a point the engine cannot fly.

use sortie_campaign::counterexample;
use sortie_campaign::falsify::{self, Config, Falsification, FalsifyError};
use sortie_campaign::search::{Method, Options};
use sortie_compiler::{Exit, SourceFile};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// The cross-entropy method.
    Cem,
    /// CMA-ES (covariance matrix adaptation).
    Cmaes,
    /// Uniform random sampling of the search box (the baseline).
    Random,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FalsifyFormat {
    Text,
    Json,
}

#[derive(Debug, clap::Args)]
pub struct FalsifyArgs {
    /// The .mission file (with uncertain values: `normal(…)`, `uniform(…)`, …).
    #[arg(value_name = "FILE")]
    pub file: String,
    /// The rule to falsify (default: every rule, the smallest margin).
    #[arg(long, value_name = "NAME")]
    pub rule: Option<String>,
    /// The most flights.
    #[arg(long, value_name = "N", default_value_t = 200)]
    pub budget: u64,
    #[arg(long, value_enum, default_value_t = MethodArg::Cem)]
    pub method: MethodArg,
    /// Points per iteration (default: 20 for cem and random, 4 + 3 ln d, at least 8, for cmaes).
    #[arg(long, value_name = "N")]
    pub population: Option<usize>,
    /// The search's seed (default: the mission's seed).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Stop after the first iteration that finds a violation.
    #[arg(long)]
    pub first: bool,
    /// Normal distributions are searched within mean ± this many standard deviations.
    #[arg(long, value_name = "K", default_value_t = 4.0)]
    pub sigmas: f64,
    /// Threads (default: all cores). The result is the same for any count.
    #[arg(short = 'j', long = "jobs", value_name = "THREADS")]
    pub jobs: Option<usize>,
    #[arg(long, value_enum, default_value_t = FalsifyFormat::Text)]
    pub format: FalsifyFormat,
    /// Also write the best-robustness curve as an SVG plot.
    #[arg(long, value_name = "OUT.svg")]
    pub plot: Option<PathBuf>,
    /// Write the violation found (if any) as a deterministic mission that fails `sortie check`.
    #[arg(long, value_name = "OUT.mission")]
    pub emit_counterexample: Option<PathBuf>,
}

/// Write `text` to `path` atomically ([`crate::fmt::write_atomically`]: a temporary file
/// beside it, removed on SIGINT/SIGTERM, then a rename).
pub fn write_file(path: &Path, text: &str) -> Exit {
    match crate::fmt::write_atomically(path, text.as_bytes()) {
        Ok(()) => Exit::Ok,
        Err(e) => {
            eprintln!("error: cannot write {}: {e}", path.display());
            Exit::Io
        }
    }
}

/// The model of a compiled spec (diagnostics printed on failure).
pub fn model(
    source: &SourceFile,
    plan: sortie_engine::plan::Plan,
) -> Result<sortie_campaign::Model, Exit> {
    let ast = match sortie_compiler::frontend::parse(&source.text) {
        Ok(a) => a,
        Err(d) => {
            sortie_compiler::render_to_stderr(&d, &source.name, &source.text);
            return Err(Exit::Spec);
        }
    };
    sortie_campaign::Model::from_parts(&source.text, ast, plan).map_err(|d| {
        sortie_compiler::render_to_stderr(&d, &source.name, &source.text);
        Exit::Io
    })
}

pub fn run(args: FalsifyArgs) -> ExitCode {
    go(args).into()
}

fn go(args: FalsifyArgs) -> Exit {
    if args.budget == 0 {
        eprintln!("error: `--budget 0`: at least one flight");
        return Exit::Spec;
    }
    if !(args.sigmas > 0.0 && args.sigmas.is_finite()) {
        eprintln!("error: `--sigmas` must be a positive number");
        return Exit::Spec;
    }
    if args.population == Some(0) || args.population == Some(1) {
        eprintln!("error: `--population` must be at least 2");
        return Exit::Spec;
    }
    let pool = match crate::sweep::pool(args.jobs) {
        Ok(p) => p,
        Err(e) => return e,
    };
    let (source, plan) = match sortie_compiler::load_and_compile_exit(&args.file) {
        Ok(ok) => ok,
        Err(e) => return e,
    };
    let m = match model(&source, plan) {
        Ok(m) => m,
        Err(e) => return e,
    };
    let method = match args.method {
        MethodArg::Cem => Method::Cem,
        MethodArg::Cmaes => Method::Cmaes,
        MethodArg::Random => Method::Random,
    };
    let dim = m.plan.uncertainty.values.len();
    let cfg = Config {
        rule: args.rule.clone(),
        search: Options {
            method,
            budget: args.budget,
            population: args
                .population
                .unwrap_or_else(|| method.default_population(dim)),
            seed: args.seed.unwrap_or(m.plan.seed),
            first: args.first,
        },
        sigmas: args.sigmas,
    };
    // The shared progress bar (`crate::progress`: stderr, only on a terminal, after a delay),
    // advanced by each iteration's flights.
    let bar = crate::progress::Progress::bar(args.budget, "flights");
    let mut seen = 0;
    let result = falsify::falsify(&m, &cfg, pool.as_ref(), &mut |it| {
        for _ in seen..it.evaluations {
            bar.tick();
        }
        seen = it.evaluations;
        bar.set_message(format!("best robustness {:e}", it.best));
    });
    bar.finish();
    let f = match result {
        Ok(f) => f,
        Err(e @ FalsifyError::Fly { .. }) => {
            eprintln!("error: {}: {e}", source.name);
            return Exit::Io;
        }
        Err(e) => {
            eprintln!("error: {}: {e}", source.name);
            return Exit::Spec;
        }
    };
    let mut exit = Exit::Ok;
    if let Some(path) = &args.plot {
        exit = exit.max(write_file(path, &falsify::render_svg(&f)));
    }
    if let Some(path) = &args.emit_counterexample {
        if f.violated {
            exit = exit.max(emit(&m, &source, &f, path));
        } else {
            eprintln!(
                "note: {}: no violation found; no counterexample written to {}",
                source.name,
                path.display()
            );
        }
    }
    let out = match args.format {
        FalsifyFormat::Json => falsify::render_json(&f),
        FalsifyFormat::Text => falsify::render_text(&f, &source.name),
    };
    exit = exit.max(crate::print_stdout(&out));
    if f.violated {
        exit = exit.max(Exit::Violation);
    }
    exit
}

fn emit(m: &sortie_campaign::Model, source: &SourceFile, f: &Falsification, path: &Path) -> Exit {
    let header = vec![
        format!(
            "Counterexample found by `sortie falsify` (method {}, seed {}, iteration {}, evaluation {} of {}).",
            f.method.as_str(),
            f.seed,
            f.best_iteration,
            f.best_evaluation,
            f.evaluations
        ),
        format!(
            "From {} (spec hash {}), every distribution replaced by the value found.",
            source.name,
            counterexample::spec_hash(&source.text)
        ),
        format!(
            "Rule `{}` has robustness {:e} {} here; `sortie check` fails deterministically.",
            f.violated_rule.as_deref().unwrap_or("?"),
            f.robustness.unwrap_or(f64::NAN),
            f.unit
        ),
        String::new(),
        format!(
            "expect: violation {}",
            f.violated_rule.as_deref().unwrap_or("?")
        ),
    ];
    write_counterexample(m, &f.draws, None, &header, path)
}

/// Write the counterexample of `draws` (and engine `seed`) with `header` to `path`.
pub fn write_counterexample(
    m: &sortie_campaign::Model,
    draws: &[sortie_campaign::draw::Drawn],
    seed: Option<u64>,
    header: &[String],
    path: &Path,
) -> Exit {
    match counterexample::source(m, draws, seed, header) {
        Ok(text) => write_file(path, &text),
        Err(e) => {
            eprintln!("error: internal: the counterexample does not format ({e})");
            Exit::Io
        }
    }
}
