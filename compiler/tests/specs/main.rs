//! Every `specs/*.mission` compiles without a diagnostic, and its Plan (JSON) is snapshotted in
//! `snapshots/`, named after the file stem. A spec change shows up as a snapshot diff: review it
//! with `cargo insta review` (or `INSTA_UPDATE=always cargo test -p sortie-compiler --test specs`).

use std::path::{Path, PathBuf};

fn specs() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("specs/ exists")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .collect();
    files.sort();
    files
}

/// Compile one spec; the Plan's pretty JSON, or the rendered diagnostics.
#[track_caller]
fn check(path: &Path) -> Result<String, String> {
    let src = std::fs::read_to_string(path).map_err(|e| e.to_string())?;
    let name = format!("specs/{}", path.file_name().unwrap().to_string_lossy());
    let compiled = sortie_compiler::compile(&src);
    match compiled.plan {
        Some(plan) if compiled.diagnostics.is_empty() => {
            // The Plan's JSON form is a contract (engine, checker): it must round-trip.
            let json = serde_json::to_string_pretty(&plan).map_err(|e| e.to_string())?;
            let back: sortie_plan::Plan =
                serde_json::from_str(&json).map_err(|e| format!("{name}: {e}"))?;
            if back != plan {
                return Err(format!("{name}: the Plan does not round-trip through JSON"));
            }
            Ok(json)
        }
        _ => Err(sortie_compiler::render(&compiled.diagnostics, &name, &src)),
    }
}

#[test]
fn every_spec_compiles_and_its_plan_is_snapshotted() {
    let files = specs();
    assert!(!files.is_empty(), "no specs/*.mission");
    let mut failures = Vec::new();
    let mut plans = Vec::new();
    for f in &files {
        match check(f) {
            Ok(json) => plans.push((f.file_stem().unwrap().to_string_lossy().into_owned(), json)),
            Err(e) => failures.push(e),
        }
    }
    assert!(
        failures.is_empty(),
        "{} spec(s) do not compile:\n\n{}",
        failures.len(),
        failures.join("\n")
    );
    let mut settings = insta::Settings::clone_current();
    settings.set_snapshot_path(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/specs/snapshots"));
    settings.set_prepend_module_to_snapshot(false);
    settings.bind(|| {
        for (stem, json) in plans {
            insta::assert_snapshot!(stem, json);
        }
    });
}

/// The engine's Ch. 8 fixture (`engine/tests/ch8/coop_plan.json`) is `specs/ch8-coop.mission`'s
/// Plan: one source of truth. Regenerate it with
/// `sortie compile specs/ch8-coop.mission --emit plan > engine/tests/ch8/coop_plan.json`.
#[test]
fn ch8_engine_fixture_is_the_specs_plan() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let src = std::fs::read_to_string(root.join("specs/ch8-coop.mission")).unwrap();
    let plan = sortie_compiler::compile(&src).plan.expect("compiles");
    let fixture: sortie_plan::Plan = serde_json::from_str(
        &std::fs::read_to_string(root.join("engine/tests/ch8/coop_plan.json")).unwrap(),
    )
    .unwrap();
    assert!(
        fixture == plan,
        "engine/tests/ch8/coop_plan.json is stale: regenerate it from specs/ch8-coop.mission"
    );
}

/// The engine's [B] fixture (`engine/tests/bb/plan.json`) is `specs/bb-delivery.mission`'s
/// Plan. Regenerate it with
/// `sortie compile specs/bb-delivery.mission --emit plan > engine/tests/bb/plan.json`.
#[test]
fn bb_engine_fixture_is_the_specs_plan() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let src = std::fs::read_to_string(root.join("specs/bb-delivery.mission")).unwrap();
    let plan = sortie_compiler::compile(&src).plan.expect("compiles");
    let fixture: sortie_plan::Plan = serde_json::from_str(
        &std::fs::read_to_string(root.join("engine/tests/bb/plan.json")).unwrap(),
    )
    .unwrap();
    assert!(
        fixture == plan,
        "engine/tests/bb/plan.json is stale: regenerate it from specs/bb-delivery.mission"
    );
}

/// The engine's Ch. 9 fixtures (`engine/tests/ch9/vt_plan.json`, `rv_plan.json`) are the specs'
/// Plans. Regenerate with `sortie compile specs/ch9-virtual-target.mission --emit plan >
/// engine/tests/ch9/vt_plan.json` (and `ch9-rendezvous.mission` > `rv_plan.json`).
#[test]
fn ch9_engine_fixtures_are_the_specs_plans() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    for (spec, fixture) in [
        (
            "specs/ch9-virtual-target.mission",
            "engine/tests/ch9/vt_plan.json",
        ),
        (
            "specs/ch9-rendezvous.mission",
            "engine/tests/ch9/rv_plan.json",
        ),
    ] {
        let src = std::fs::read_to_string(root.join(spec)).unwrap();
        let plan = sortie_compiler::compile(&src).plan.expect("compiles");
        let have: sortie_plan::Plan =
            serde_json::from_str(&std::fs::read_to_string(root.join(fixture)).unwrap()).unwrap();
        assert!(
            have == plan,
            "{fixture} is stale: regenerate it from {spec}"
        );
    }
}
