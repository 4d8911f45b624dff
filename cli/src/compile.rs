//! `sortie compile FILE… [--emit plan]`.

use sortie_compiler::{Exit, SourceFile};
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct CompileArgs {
    /// .mission files to compile; `-` reads standard input.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// What to print on success: a one-line `summary` per file, the `plan` as pretty JSON
    /// (one file only), or `nothing`.
    #[arg(long, value_enum, default_value_t = Emit::Summary)]
    pub emit: Emit,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Emit {
    Summary,
    Plan,
    Nothing,
}

pub fn run(args: CompileArgs) -> ExitCode {
    if args.emit == Emit::Plan && args.files.len() != 1 {
        eprintln!("error: `--emit plan` takes exactly one FILE");
        return Exit::Spec.into();
    }
    let mut worst = Exit::Ok;
    let mut stdout = String::new();
    for path in &args.files {
        let source = match SourceFile::read(path) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                worst = worst.max(Exit::Io);
                continue;
            }
        };
        let Some(plan) = sortie_compiler::compile_and_report(&source) else {
            worst = worst.max(Exit::Spec);
            continue;
        };
        match args.emit {
            Emit::Summary => stdout.push_str(&format!(
                "{}: {}\n",
                source.name,
                sortie_compiler::summary(&plan)
            )),
            Emit::Plan => match serde_json::to_string_pretty(&plan) {
                Ok(json) => {
                    stdout.push_str(&json);
                    stdout.push('\n');
                }
                Err(e) => {
                    eprintln!("error: internal: cannot serialise the plan: {e}");
                    worst = worst.max(Exit::Io);
                }
            },
            Emit::Nothing => {}
        }
    }
    worst.max(super::print_stdout(&stdout)).into()
}
