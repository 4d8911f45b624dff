//! The `sortie` command line: clap derive, one module per subcommand.
//!
//! Every subcommand returns a [`std::process::ExitCode`] built from [`Exit`](crate::Exit):
//! `0` ok, `1` "would change" (`fmt --check`) or a violated rule (`check`), `2` the spec or the
//! command line is wrong (clap's usage errors keep clap's own code, 2), `3` I/O or internal
//! failure.
//!
//! Adding a subcommand (`run`, `check`): write `cli/run.rs` with `pub struct RunArgs` (clap
//! `Args`) and `pub fn run(args: RunArgs) -> ExitCode`, add a `Run(run::RunArgs)` variant to
//! [`Command`] and one arm to [`dispatch`]. Load the mission with
//! [`crate::load_and_compile`], which prints diagnostics and gives the exit code on failure:
//!
//! ```ignore
//! let (source, plan) = match sortie_compiler::load_and_compile(&args.file) {
//!     Ok(ok) => ok,
//!     Err(code) => return code,
//! };
//! ```

pub mod compile;
pub mod explain;
pub mod fmt;

use crate::Exit;
use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Sortie: declarative UAV missions in adversarial airspace — compile, fly, verify.
///
/// With no subcommand, compiles the built-in demo mission and prints a summary.
#[derive(Debug, Parser)]
#[command(name = "sortie", version, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Compile a .mission file: report every mistake, optionally print the Plan.
    Compile(compile::CompileArgs),
    /// Rewrite .mission files in canonical form (or just check with --check).
    Fmt(fmt::FmtArgs),
    /// Print the documentation of a diagnostic code (e.g. `sortie explain E0202`).
    Explain(explain::ExplainArgs),
    // Run(run::RunArgs),       — added with the engine
    // Check(check::CheckArgs), — added with the checker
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
    match cli.command {
        None => default_job(),
        Some(Command::Compile(args)) => compile::run(args),
        Some(Command::Fmt(args)) => fmt::run(args),
        Some(Command::Explain(args)) => explain::run(args),
    }
}

/// The built-in demo mission (`specs/demo.mission`), compiled into the binary.
pub const DEMO_SOURCE: &str = include_str!("../../../specs/demo.mission");
/// The file name diagnostics quote for the demo.
pub const DEMO_NAME: &str = "specs/demo.mission";

/// What `sortie` does with no arguments: compile the built-in demo and print a one-line summary.
/// (The lead extends this to fly and check the demo.)
pub fn default_job() -> ExitCode {
    let compiled = crate::compile(DEMO_SOURCE);
    if !compiled.diagnostics.is_empty() {
        crate::render_to_stderr(&compiled.diagnostics, DEMO_NAME, DEMO_SOURCE);
    }
    match compiled.plan {
        Some(plan) => print_stdout(&format!("{}\n", crate::summary(&plan))).into(),
        None => Exit::Spec.into(),
    }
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
