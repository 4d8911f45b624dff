//! The `sortie` command. All the work is in [`sortie_cli`]; this only guarantees that
//! a bug never escapes as a panic backtrace with a random exit code: it becomes exit 3.

use std::process::ExitCode;

fn main() -> ExitCode {
    std::panic::set_hook(Box::new(|info| {
        eprintln!("error: internal failure (this is a bug in sortie): {info}");
    }));
    std::panic::catch_unwind(sortie_cli::main).unwrap_or(ExitCode::from(3))
}
