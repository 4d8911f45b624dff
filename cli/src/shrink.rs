//! `sortie shrink FILE.mission --rule NAME [--budget N] [-o OUT.mission] [--format text|json]`:
//! reduce a failing deterministic mission while the named rule still fails (issue 15), by
//! `sortie_campaign::shrink`. The shrunk mission (canonically formatted) goes to `-o` or to
//! stdout; the report of the steps and the sizes goes to stdout with `-o`, else to stderr.
//!
//! Exit codes: 0 shrunk (the rule still fails in the output), 2 a bad spec or command line
//! (an unknown rule, a mission with uncertain values, a rule that does not fail), 3 an I/O
//! failure or a mission the engine cannot fly.

use sortie_campaign::shrink::{self, Options, ShrinkError};
use sortie_compiler::{Exit, SourceFile};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ShrinkFormat {
    Text,
    Json,
}

#[derive(Debug, clap::Args)]
pub struct ShrinkArgs {
    /// The failing deterministic .mission file.
    #[arg(value_name = "FILE")]
    pub file: String,
    /// The rule that must keep failing.
    #[arg(long, value_name = "NAME")]
    pub rule: String,
    /// The most candidates tried (each compiled, and flown when it compiles).
    #[arg(long, value_name = "N", default_value_t = 2000)]
    pub budget: u64,
    /// Write the shrunk mission here (default: stdout, the report to stderr).
    #[arg(short = 'o', long = "out", value_name = "OUT.mission")]
    pub out: Option<PathBuf>,
    /// The report's form.
    #[arg(long, value_enum, default_value_t = ShrinkFormat::Text)]
    pub format: ShrinkFormat,
}

pub fn run(args: ShrinkArgs) -> ExitCode {
    go(args).into()
}

fn go(args: ShrinkArgs) -> Exit {
    let source = match SourceFile::read(&args.file) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::Io;
        }
    };
    let result = shrink::shrink(
        &source.text,
        &Options {
            rule: args.rule.clone(),
            budget: args.budget,
            origin: source.name.clone(),
        },
    );
    let s = match result {
        Ok(s) => s,
        Err(ShrinkError::Spec(d)) => {
            sortie_compiler::render_to_stderr(&d, &source.name, &source.text);
            return Exit::Spec;
        }
        Err(e @ ShrinkError::Fly(_)) => {
            eprintln!("error: {}: {e}", source.name);
            return Exit::Io;
        }
        Err(e @ ShrinkError::Passes { .. }) => {
            eprintln!("error: {}: `{}` {e}", source.name, args.rule);
            return Exit::Spec;
        }
        Err(e) => {
            eprintln!("error: {}: {e}", source.name);
            return Exit::Spec;
        }
    };
    let report = match args.format {
        ShrinkFormat::Text => shrink::render_text(&s, &source.name),
        ShrinkFormat::Json => {
            let mut j = serde_json::to_string_pretty(&s).expect("a shrink report serialises");
            j.push('\n');
            j
        }
    };
    match &args.out {
        Some(path) => {
            let e = crate::falsify::write_file(path, &s.source);
            if e != Exit::Ok {
                return e;
            }
            crate::print_stdout(&report)
        }
        None => {
            eprint!("{report}");
            crate::print_stdout(&s.source)
        }
    }
}
