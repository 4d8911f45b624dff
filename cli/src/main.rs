//! The `sortie` command. All the work is in [`sortie_cli`]; this only guarantees that
//! a bug never escapes as a panic backtrace with a random exit code: it becomes exit 3.

use std::process::ExitCode;

// mimalloc instead of glibc's malloc: the checker builds each atom's robustness as a fresh
// column of up to one value per sample (8 MB per 1e6 samples), and glibc hands blocks of that
// size back to the kernel on free and page-faults them in again on the next rule or run (≈ 40 %
// of a 3-atom rule over 1e6 samples, perf). With mimalloc the 3-atom benchmark runs 1.7–4×
// faster (docs/benchmarks.md, `dense/always_3_atoms_or_and_1e6`, both allocators in one run).
// The allocator changes no result: nothing in Sortie depends on addresses.
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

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
