//! `sortie explain CODE`: the documentation of a compile diagnostic (E/W codes, from the
//! compiler) or of a property verdict (P codes, from the checker).

use sortie_compiler::{Code, Exit};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct ExplainArgs {
    /// A diagnostic code such as E0202, or a property code such as P0004.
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
        None if sortie_checker::codes::explain(&args.code).is_some() => {
            let doc = sortie_checker::codes::explain(&args.code).unwrap_or_default();
            super::print_stdout(&doc).into()
        }
        None => {
            eprintln!(
                "error: unknown code `{}` (compile codes look like E0202, see docs/diagnostics.md; property codes like P0004, see docs/properties.md)",
                args.code
            );
            Exit::Spec.into()
        }
    }
}
