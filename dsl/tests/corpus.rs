//! Every `specs/*.mission` parses with zero errors, is already canonical (`sortie fmt --check`
//! would pass), and `format` round-trips it (same tree modulo spans, idempotent).

use std::path::PathBuf;

fn spec_files() -> Vec<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("specs/ exists")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .collect();
    files.sort();
    files
}

#[track_caller]
fn check(path: &PathBuf) {
    let src = std::fs::read_to_string(path).expect("readable");
    let parsed = sortie_dsl::parse(&src);
    assert!(
        parsed.errors.is_empty(),
        "{}: {:#?}",
        path.display(),
        parsed.errors
    );
    let ast = parsed.ast.expect("ast when no errors");
    let formatted =
        sortie_dsl::format_source(&src).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut a = ast.clone();
    let mut b = sortie_dsl::parse(&formatted).ast.expect("formatted parses");
    assert_eq!(
        a.comments.len(),
        b.comments.len(),
        "{}: comments",
        path.display()
    );
    a.erase_spans();
    b.erase_spans();
    a.comments.clear();
    b.comments.clear();
    assert_eq!(a, b, "{}: round trip", path.display());
    assert_eq!(
        sortie_dsl::format_source(&formatted).unwrap(),
        formatted,
        "{}: idempotent",
        path.display()
    );
    if std::env::var_os("SORTIE_FMT_SPECS").is_some() {
        std::fs::write(path, &formatted).expect("write");
    } else {
        assert_eq!(
            src,
            formatted,
            "{}: not canonical (SORTIE_FMT_SPECS=1 rewrites)",
            path.display()
        );
    }
}

#[test]
fn every_spec_parses_and_is_canonical() {
    let files = spec_files();
    assert!(!files.is_empty(), "no specs found");
    for f in &files {
        check(f);
    }
}
