//! The `sortie` command. All the work is in [`sortie_cli`]; this only guarantees that
//! a bug never escapes as a panic backtrace with a random exit code: it becomes exit 3.

use std::process::ExitCode;

fn main() -> ExitCode {
    // The hook never panics (a panic inside it aborts, exit 134): it writes with `write_all`
    // and ignores the result. A closed stdout or stderr (`sortie … | head -1`, `2>&1 | head`)
    // is not a bug: exit quietly (3, an I/O failure, with nothing printed).
    std::panic::set_hook(Box::new(|info| {
        use std::io::Write;
        let text = info.to_string();
        if text.contains("Broken pipe") || text.contains("failed printing to std") {
            std::process::exit(3);
        }
        let _ = std::io::stderr().write_all(
            format!("error: internal failure (this is a bug in sortie): {text}\n").as_bytes(),
        );
    }));
    std::panic::catch_unwind(sortie_cli::main).unwrap_or(ExitCode::from(3))
}
