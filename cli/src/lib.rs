//! The `sortie` command line: clap derive, one module per subcommand.
//!
//! Every subcommand returns a [`std::process::ExitCode`] built from [`Exit`](sortie_compiler::Exit):
//! `0` ok, `1` "would change" (`fmt --check`) or a violated rule (`check`), `2` the spec or the
//! command line is wrong (clap's usage errors keep clap's own code, 2), `3` I/O or internal
//! failure.
//!
//! Adding a subcommand (`run`, `check`): write `cli/run.rs` with `pub struct RunArgs` (clap
//! `Args`) and `pub fn run(args: RunArgs) -> ExitCode`, add a `Run(run::RunArgs)` variant to
//! [`Command`] and one arm to [`dispatch`]. Load the mission with
//! [`sortie_compiler::load_and_compile`], which prints diagnostics and gives the exit code on failure:
//!
//! ```text
//! let (source, plan) = match sortie_compiler::load_and_compile(&args.file) {
//!     Ok(ok) => ok,
//!     Err(code) => return code,
//! };
//! ```

pub mod check;
pub mod compile;
pub mod decisions;
pub mod explain;
pub mod falsify;
pub mod fmt;
pub mod interrupt;
pub mod merge;
pub mod montecarlo;
pub mod predict;
pub mod progress;
pub mod report;
pub mod run;
pub mod shrink;
pub mod sweep;

use clap::{Parser, Subcommand};
use sortie_compiler::Exit;
use std::process::ExitCode;

/// Sortie: declarative UAV missions in adversarial airspace — compile, fly, verify.
///
/// With no subcommand, flies and checks the built-in demo mission and prints its safety report.
#[derive(Debug, Parser)]
#[command(name = "sortie", version, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Refuse missions whose estimated peak memory passes this (e.g. `8G`, `512M`; default 4G).
    #[arg(long, global = true, value_name = "SIZE", value_parser = parse_size)]
    pub limit_memory: Option<u64>,
    /// Refuse missions whose estimated work passes this many samples (default 2e10).
    #[arg(long, global = true, value_name = "N", value_parser = parse_count)]
    pub limit_samples: Option<u64>,
    /// No progress bars (they are drawn only when stderr is a terminal anyway).
    #[arg(short = 'q', long, global = true)]
    pub quiet: bool,
}

fn parse_size(s: &str) -> Result<u64, String> {
    sortie_compiler::limits::parse_size(s)
        .ok_or_else(|| format!("`{s}` is not a size (e.g. 4G, 512M, 1000000)"))
}

fn parse_count(s: &str) -> Result<u64, String> {
    sortie_compiler::limits::parse_count(s)
        .ok_or_else(|| format!("`{s}` is not a count (e.g. 2e10, 1000000)"))
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Compile a .mission file: report every mistake, optionally print the Plan.
    Compile(compile::CompileArgs),
    /// Rewrite .mission files in canonical form (or just check with --check).
    Fmt(fmt::FmtArgs),
    /// Print the documentation of a code (`sortie explain E0202`), or why a vehicle's guidance did
    /// what it did (`sortie explain FILE --vehicle NAME`).
    Explain(explain::ExplainArgs),
    /// Fly a mission: write one trajectory file per entity and print a summary.
    Run(run::RunArgs),
    /// Compile, fly and check missions against their rules and properties (exit 1 on a violation).
    Check(check::CheckArgs),
    /// Predict the 4-D position distribution of every `predict` block (Brownian bridge, [B]).
    Predict(predict::PredictArgs),
    /// Fly a parameter sweep: every combination of `--set` values × seeds, per run and per point.
    Sweep(sweep::SweepArgs),
    /// Combine the parts written by `--shard K/N` into the single-machine output.
    Merge(merge::MergeArgs),
    /// Search the uncertain values for the lowest robustness of a rule (CEM, CMA-ES, random).
    Falsify(falsify::FalsifyArgs),
    /// Reduce a failing mission while a rule still fails.
    Shrink(shrink::ShrinkArgs),
}

/// Parse the process arguments and run; the whole of `main`.
pub fn main() -> ExitCode {
    match Cli::try_parse() {
        Ok(cli) => dispatch(cli),
        Err(e) => {
            // --help and --version are "errors" with exit code 0; usage errors exit 2.
            let _ = e.print();
            ExitCode::from(u8::try_from(e.exit_code()).unwrap_or(2))
        }
    }
}

/// Run a parsed command line.
pub fn dispatch(cli: Cli) -> ExitCode {
    progress::set_quiet(cli.quiet);
    let defaults = sortie_compiler::Limits::default();
    sortie_compiler::set_process_limits(sortie_compiler::Limits {
        memory_bytes: cli.limit_memory.unwrap_or(defaults.memory_bytes),
        samples: cli.limit_samples.unwrap_or(defaults.samples),
        ..defaults
    });
    match cli.command {
        None => default_job(),
        Some(Command::Compile(args)) => compile::run(args),
        Some(Command::Fmt(args)) => fmt::run(args),
        Some(Command::Explain(args)) => explain::run(args),
        Some(Command::Run(args)) => run::run(args),
        Some(Command::Check(args)) => check::run(args),
        Some(Command::Predict(args)) => predict::run(args),
        Some(Command::Sweep(args)) => sweep::run(args),
        Some(Command::Merge(args)) => merge::run(args),
        Some(Command::Falsify(args)) => falsify::run(args),
        Some(Command::Shrink(args)) => shrink::run(args),
    }
}

/// The built-in demo mission (`specs/demo.mission`), compiled into the binary.
pub const DEMO_SOURCE: &str = include_str!("../../specs/demo.mission");
/// Where the demo's `check golden` paths are resolved: the `specs/` directory of the checkout
/// this binary was built from.
pub const DEMO_GOLDEN_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs");
/// The file name diagnostics quote for the demo.
pub const DEMO_NAME: &str = "specs/demo.mission";

/// What `sortie` does with no arguments (and so `cargo run --release`): compile the built-in
/// demo, fly it, check every rule and property, and print the run summary and the safety report.
/// Exit codes as `sortie check`.
pub fn default_job() -> ExitCode {
    let compiled = sortie_compiler::compile_with(DEMO_SOURCE, &sortie_compiler::process_limits());
    if !compiled.diagnostics.is_empty() {
        sortie_compiler::render_to_stderr(&compiled.diagnostics, DEMO_NAME, DEMO_SOURCE);
    }
    let Some(plan) = compiled.plan else {
        return Exit::Spec.into();
    };
    let flight = match run::fly(&plan) {
        Ok(f) => f,
        Err(exit) => return exit.into(),
    };
    // The demo's golden file lives in the checkout the binary was built from; a binary run
    // elsewhere has none, and then skips (and says it skips) the golden comparison.
    let golden_dir = std::path::Path::new(DEMO_GOLDEN_DIR);
    let mut plan = plan;
    let mut skipped = Vec::new();
    plan.checks.retain(|c| match &c.kind {
        sortie_engine::plan::CheckKind::Golden { path, .. } if !golden_dir.join(path).exists() => {
            skipped.push(path.clone());
            false
        }
        _ => true,
    });
    let opts = sortie_checker::CheckOptions {
        golden_dir: golden_dir.to_path_buf(),
        ..sortie_checker::CheckOptions::default()
    };
    let mut report = sortie_checker::check_flight(&plan, &flight, &opts);
    // As `sortie check`: `check inside-area` (margin 0 m) runs by default.
    sortie_checker::add_default_checks(&mut report, &plan, &flight);
    let files = [sortie_checker::CheckedFile::from_source(
        DEMO_NAME,
        DEMO_SOURCE.as_bytes(),
        &report,
    )];
    let mut out = format!("{}\n\n", sortie_compiler::summary(&plan));
    out.push_str(&run::summary_text(&flight));
    out.push('\n');
    out.push_str(&sortie_checker::render_text(&files));
    for path in &skipped {
        out.push_str(&format!(
            "note: golden comparison skipped: {path} is not next to this binary's checkout\n"
        ));
    }
    out.push_str("\nNext: `sortie check FILE --format markdown` for a report to share, `sortie run FILE --out DIR`\nfor the trajectories, `sortie --help` for everything else.\n");
    let verdict = if report.all_hold() {
        Exit::Ok
    } else {
        Exit::Violation
    };
    verdict.max(print_stdout(&out)).into()
}

/// Print to stdout; a closed pipe or a write error is an I/O failure (exit 3), never a panic.
pub fn print_stdout(text: &str) -> Exit {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Exit::Ok,
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Exit::Ok,
        Err(e) => {
            eprintln!("error: cannot write to stdout: {e}");
            Exit::Io
        }
    }
}
