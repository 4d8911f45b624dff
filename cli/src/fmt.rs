//! `sortie fmt [--check] FILE…`: canonical formatting.
//!
//! Files are rewritten atomically (a temporary file in the same directory, then a rename), so a
//! file is never half-written; a file with syntax errors is left untouched and its errors are
//! reported (exit 2). `--check` writes nothing and exits 1 if any file would change, naming it.
//! `-` formats standard input to standard output.

use sortie_compiler::frontend::FormatFailure;
use sortie_compiler::{Exit, SourceFile};
use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct FmtArgs {
    /// .mission files to format; `-` formats standard input to standard output.
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<String>,
    /// Write nothing; exit 1 and list the files that are not in canonical form.
    #[arg(long)]
    pub check: bool,
}

pub fn run(args: FmtArgs) -> ExitCode {
    if !args.check {
        super::interrupt::install();
    }
    let mut worst = Exit::Ok;
    for path in &args.files {
        worst = worst.max(format_one(path, args.check));
    }
    worst.into()
}

fn format_one(path: &str, check: bool) -> Exit {
    let source = match SourceFile::read(path) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: {e}");
            return Exit::Io;
        }
    };
    if let Some(d) = source.utf8_diagnostic() {
        sortie_compiler::render_to_stderr(&[d], &source.name, &source.text);
        return Exit::Spec;
    }
    let formatted = match sortie_compiler::frontend::format(&source.text) {
        Ok(f) => f,
        Err(FormatFailure::Syntax(diagnostics)) => {
            sortie_compiler::render_to_stderr(&diagnostics, &source.name, &source.text);
            return Exit::Spec;
        }
        Err(FormatFailure::Internal(why)) => {
            eprintln!(
                "error: internal: cannot format {} ({why}); the file is left as it is",
                source.name
            );
            return Exit::Io;
        }
    };
    let changed = formatted != source.text;
    if check {
        if changed {
            println!("would reformat {}", source.name);
            return Exit::Violation;
        }
        return Exit::Ok;
    }
    if path == "-" {
        return super::print_stdout(&formatted);
    }
    if !changed {
        return Exit::Ok;
    }
    match rewrite(Path::new(path), formatted.as_bytes()) {
        Ok(()) => {
            eprintln!("formatted {}", source.name);
            Exit::Ok
        }
        Err(e) => {
            eprintln!("error: cannot write {path}: {e}");
            Exit::Io
        }
    }
}

/// Rewrite a spec the way a user expects of a formatter: a read-only file is refused (the error
/// says so); a symbolic link is followed and its target rewritten (the link stays a link); a file
/// with several hard links is rewritten in place so every link sees the new text (not atomic:
/// a rename would split the links); any other file is replaced atomically, keeping its
/// permissions ([`write_atomically`]).
pub fn rewrite(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let target = std::fs::canonicalize(path)?;
    let meta = std::fs::metadata(&target)?;
    if meta.permissions().readonly() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::PermissionDenied,
            "the file is read-only; it is left as it is (make it writable to format it)",
        ));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if meta.nlink() > 1 {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .truncate(true)
                .open(&target)?;
            f.write_all(bytes)?;
            return f.sync_all();
        }
    }
    write_atomically(&target, bytes)
}

/// Replace `path` with `bytes` so that readers see either the old or the new content: write a
/// sibling temporary file, flush it to disk, keep the original's permissions, rename over.
/// The temporary file is registered with [`super::interrupt`], so SIGINT or SIGTERM removes it.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.sortie-{}.tmp", std::process::id()));
    let mut f = super::interrupt::create_temp(&tmp)?;
    let result = (|| {
        f.write_all(bytes)?;
        f.sync_all()?;
        if let Ok(meta) = std::fs::metadata(path) {
            std::fs::set_permissions(&tmp, meta.permissions())?;
        }
        super::interrupt::commit_temp(&tmp, path)
    })();
    if result.is_err() {
        super::interrupt::discard_temp(&tmp);
    }
    result
}
