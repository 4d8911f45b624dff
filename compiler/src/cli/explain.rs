//! `sortie explain CODE`: the documentation of a diagnostic code.

use crate::{Code, Exit};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// A diagnostic code such as E0202.
    pub code: String,
}

pub fn run(args: ExplainArgs) -> ExitCode {
    match Code::from_code(&args.code) {
        Some(code) => {
            let text = format!("# {code}: {}\n\n{}", code.summary(), code.doc().replace("\n ", "\n"));
            super::print_stdout(text.trim_start_matches(' ')).into()
        }
        None => {
            eprintln!("error: unknown diagnostic code `{}` (codes look like E0202; see docs/diagnostics.md)", args.code);
            Exit::Spec.into()
        }
    }
}
