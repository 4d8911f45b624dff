//! `sortie explain CODE`: the documentation of a diagnostic code.

use sortie_compiler::{Code, Exit};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// A diagnostic code such as E0202.
    pub code: String,
}

pub fn run(args: ExplainArgs) -> ExitCode {
    match Code::from_code(&args.code) {
        Some(code) => {
            let body: Vec<&str> = code
                .doc()
                .lines()
                .map(|l| l.strip_prefix(' ').unwrap_or(l))
                .collect();
            let text = format!("# {code}: {}\n\n{}\n", code.summary(), body.join("\n"));
            super::print_stdout(&text).into()
        }
        None => {
            eprintln!(
                "error: unknown diagnostic code `{}` (codes look like E0202; see docs/diagnostics.md)",
                args.code
            );
            Exit::Spec.into()
        }
    }
}
