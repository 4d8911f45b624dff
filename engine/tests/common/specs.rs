//! The shipped specs as the tests' one source of truth: a test flies `specs/NAME.mission`
//! compiled by `sortie_compiler` (the same Plan `sortie compile --emit plan` writes), so a
//! fixture cannot drift from the spec it claims to be.
#![allow(dead_code)]

use sortie_engine::plan::Plan;
use std::path::PathBuf;

pub fn spec_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../specs/{name}.mission"))
}

/// The text of `specs/NAME.mission`.
pub fn spec_text(name: &str) -> String {
    std::fs::read_to_string(spec_path(name)).unwrap_or_else(|e| panic!("specs/{name}: {e}"))
}

/// The Plan of `specs/NAME.mission`.
pub fn spec_plan(name: &str) -> Plan {
    let out = sortie_compiler::compile(&spec_text(name));
    match out.plan {
        Some(p) => p,
        None => panic!(
            "specs/{name}.mission does not compile: {:?}",
            out.diagnostics
        ),
    }
}

/// The names of every shipped spec (`specs/*.mission`, without the extension), sorted.
pub fn spec_names() -> Vec<String> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| {
            let n = e.ok()?.file_name().into_string().ok()?;
            n.strip_suffix(".mission").map(str::to_owned)
        })
        .collect();
    names.sort();
    names
}
