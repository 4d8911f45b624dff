//! The ui corpus: every `*.mission` file here holds one mistake, and says which diagnostic it
//! expects inline, on the line the diagnostic points at (typst style):
//!
//! ```text
//!     speed 72 km .. 180 km/h  // error: E0202 expected speed, found length
//! ```
//!
//! The text after the code must occur in the diagnostic's message. Every diagnostic must be
//! expected and every expectation met. The rendered output of each file is snapshotted in
//! `snapshots/` (named after the file stem); accept changes with `cargo insta review` or
//! `INSTA_UPDATE=always cargo test -p sortie-compiler --test ui`.

use std::path::Path;

#[derive(Debug, PartialEq, Eq, PartialOrd, Ord, Clone)]
struct Expect {
    line: usize,
    severity: &'static str,
    code: String,
    text: String,
}

fn expectations(src: &str) -> Vec<Expect> {
    let mut out = Vec::new();
    for (i, line) in src.lines().enumerate() {
        for (marker, severity) in [("// error:", "error"), ("// warning:", "warning")] {
            for part in line.split(marker).skip(1) {
                let part = part.split("// ").next().unwrap_or("").trim();
                let (code, text) = part.split_once(' ').unwrap_or((part, ""));
                out.push(Expect {
                    line: i + 1,
                    severity,
                    code: code.to_string(),
                    text: text.trim().to_string(),
                });
            }
        }
    }
    out.sort();
    out
}

/// Compile one ui file and compare its diagnostics with its inline expectations.
#[track_caller]
fn check(path: &Path) -> Result<String, String> {
    let src = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let name = format!("tests/ui/{}", path.file_name().unwrap().to_string_lossy());
    let compiled = sortie_compiler::compile(&src);
    let want = expectations(&src);
    if want.is_empty() {
        return Err(format!(
            "{name}: no `// error:` or `// warning:` expectation"
        ));
    }
    let mut problems = Vec::new();
    let mut matched = vec![false; want.len()];
    for d in &compiled.diagnostics {
        let (line, _) = sortie_compiler::line_column(&src, d.span.start);
        let sev = if d.is_error() { "error" } else { "warning" };
        let hit = want.iter().enumerate().position(|(k, w)| {
            !matched[k]
                && w.line == line
                && w.severity == sev
                && w.code == d.code.as_str()
                && d.message.contains(&w.text)
        });
        match hit {
            Some(k) => matched[k] = true,
            None => problems.push(format!(
                "  unexpected {sev} at line {line}: {} {}",
                d.code, d.message
            )),
        }
    }
    for (w, m) in want.iter().zip(&matched) {
        if !m {
            problems.push(format!(
                "  missing {} at line {}: {} {}",
                w.severity, w.line, w.code, w.text
            ));
        }
    }
    // A file that expects errors must not compile; one that expects only warnings must.
    let expects_error = want.iter().any(|w| w.severity == "error");
    if expects_error && compiled.plan.is_some() {
        problems.push("  the file compiled to a Plan".into());
    }
    if !expects_error && compiled.plan.is_none() {
        problems.push("  the file expects only warnings but did not compile".into());
    }
    let rendered = sortie_compiler::render(&compiled.diagnostics, &name, &src);
    if problems.is_empty() {
        Ok(rendered)
    } else {
        Err(format!("{name}:\n{}\n{rendered}", problems.join("\n")))
    }
}

#[test]
fn ui() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/ui");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .collect();
    files.sort();
    assert!(
        files.len() >= 40,
        "the ui corpus shrank to {} files",
        files.len()
    );
    let filter = std::env::var("UI_FILTER").unwrap_or_default();
    let mut failures = Vec::new();
    let mut snapshots = Vec::new();
    for f in &files {
        let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
        if !stem.contains(&filter) {
            continue;
        }
        match check(f) {
            Ok(rendered) => snapshots.push((stem, rendered)),
            Err(e) => failures.push(e),
        }
    }
    assert!(
        failures.is_empty(),
        "{} ui file(s) failed:\n\n{}",
        failures.len(),
        failures.join("\n")
    );
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(dir.join("snapshots"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        for (stem, rendered) in snapshots {
            insta::assert_snapshot!(stem, rendered);
        }
    });
}
