//! The trajectory files are the same bytes since trajectories are stored column-wise (issue 16).
//!
//! - `tests/fixtures/*.json`, `*.csv`: trajectories of real spec flights (the first vehicle of
//!   `ch7-case1`, `ch8-coop` and `indect-standoff`: every 10th sample and decision, written by
//!   `write_json` / `write_csv` from the row form `Vec<Sample>`, `Vec<Decision>` before the
//!   change, then cut to the first 25 samples and 6 decisions by removing whole array elements
//!   and CSV rows, so every remaining line is the old writer's). Each is read back and written
//!   again: the bytes must not move.
//! - Every shipped spec's flight: each trajectory's JSON is the JSON of its row form (the derived
//!   serde of `Vec<Sample>` and `Vec<Decision>`, the form the files had), and reading that JSON
//!   back gives the same trajectory.
use serde::Serialize;
use sortie_checker::trajectory_file::{csv_string, parse_csv, read_json};
use sortie_engine::trajectory::{Decision, EntityKind, Sample, Trajectory};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// What `write_json` writes.
fn json_text(tr: &Trajectory) -> String {
    serde_json::to_string_pretty(tr).unwrap() + "\n"
}

#[track_caller]
fn same_bytes(what: &str, got: &str, want: &str) {
    if got != want {
        let line = got
            .lines()
            .zip(want.lines())
            .position(|(a, b)| a != b)
            .map_or(got.lines().count().min(want.lines().count()), |k| k);
        panic!(
            "{what}: bytes differ at line {}: got {:?}, want {:?}",
            line + 1,
            got.lines().nth(line),
            want.lines().nth(line)
        );
    }
}

#[test]
fn pre_change_files_are_written_back_byte_for_byte() {
    let mut n = 0;
    for stem in ["ch7-case1-new", "ch8-coop-hawk", "indect-standoff-s1"] {
        let json = fixtures().join(format!("{stem}.json"));
        let csv = fixtures().join(format!("{stem}.csv"));
        let want_json = std::fs::read_to_string(&json).unwrap();
        let want_csv = std::fs::read_to_string(&csv).unwrap();
        let tr = read_json(&json).unwrap();
        assert!(!tr.samples.is_empty() && !tr.decisions.is_empty(), "{stem}");
        same_bytes(&format!("{stem}.json"), &json_text(&tr), &want_json);
        same_bytes(&format!("{stem}.csv"), &csv_string(&tr), &want_csv);
        // The CSV read back (it has no decisions) writes the same CSV.
        let from_csv = parse_csv(&csv, &want_csv, EntityKind::Vehicle).unwrap();
        same_bytes(
            &format!("{stem}.csv again"),
            &csv_string(&from_csv),
            &want_csv,
        );
        n += 1;
    }
    assert_eq!(n, 3);
}

/// The row form, as `Trajectory` was before issue 16.
#[derive(Serialize)]
struct RowForm<'a> {
    entity: &'a str,
    kind: EntityKind,
    samples: Vec<Sample>,
    decisions: Vec<Decision>,
}

#[test]
fn every_spec_flight_serialises_as_its_row_form() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut specs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .collect();
    specs.sort();
    assert!(specs.len() >= 20, "{} specs", specs.len());
    let mut checked = 0;
    for p in &specs {
        let plan = sortie_compiler::compile(&std::fs::read_to_string(p).unwrap())
            .plan
            .unwrap_or_else(|| panic!("{} does not compile", p.display()));
        let Ok(flight) = sortie_engine::fly(&plan) else {
            continue;
        };
        for tr in &flight.trajectories {
            let rows = RowForm {
                entity: &tr.entity,
                kind: tr.kind,
                samples: tr.samples.iter().map(|s| s.to_sample()).collect(),
                decisions: tr.decisions.iter().map(|d| d.to_decision()).collect(),
            };
            let want = serde_json::to_string_pretty(&rows).unwrap() + "\n";
            let got = json_text(tr);
            same_bytes(&format!("{} {}", p.display(), tr.entity), &got, &want);
            let back: Trajectory = serde_json::from_str(&got).unwrap();
            assert!(
                back == *tr,
                "{} {}: JSON round trip",
                p.display(),
                tr.entity
            );
            checked += 1;
        }
    }
    assert!(checked >= 40, "{checked} trajectories");
}
