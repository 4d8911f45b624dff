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
