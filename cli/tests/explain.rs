//! `sortie explain FILE --vehicle NAME`: each guidance decision with its state, factors, rule and
//! admissible ranges, over the real binary.
//!
//! Oracles, written here and not in the code under test:
//! * the state number of every gradient-search decision is Table 7.1 of [Z] applied to the
//!   decision's own F1–F4 (the table is restated below from the source);
//! * the recorded command lies inside the admissible ranges `explain` reports, which it
//!   recomputes from the vehicle's recorded speed (a wrong instant or step gives ranges the
//!   engine's clamped command falls outside);
//! * `--at T` is the decision with the largest time ≤ T in the full list;
//! * every factor a flight of a shipped spec records is in the glossary, and docs/explain.md is
//!   the glossary rendered (`SORTIE_BLESS=1` rewrites it).

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn sortie(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(root())
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn explain_json(spec: &str, vehicle: &str, extra: &[&str]) -> Value {
    let mut args = vec!["explain", spec, "--vehicle", vehicle, "--format", "json"];
    args.extend_from_slice(extra);
    let (code, out, err) = sortie(&args);
    assert_eq!(code, 0, "{spec}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{spec}: {e}: {out}"))
}

/// [Z] Table 7.1: (F1, F2, F3, F4) → state; "N/A" where the table does not ask.
fn table_7_1(f1: &str, f2: &str, f3: &str, f4: &str) -> u8 {
    match (f1, f2, f3, f4) {
        ("HIGH", _, _, _) => 9,
        ("NONE", "NO", "YES", "YES") => 1,
        ("NONE", "NO", "YES", "NO") => 2,
        ("NONE", "NO", "NO", _) => 3,
        ("NONE", "YES", _, _) => 4,
        ("LOW", "NO", "YES", "YES") => 5,
        ("LOW", "NO", "YES", "NO") => 6,
        ("LOW", "NO", "NO", _) => 7,
        ("LOW", "YES", _, _) => 8,
        other => panic!("not a row of Table 7.1: {other:?}"),
    }
}

fn factor<'a>(d: &'a Value, name: &str) -> Option<&'a str> {
    d["factors"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["name"] == name)
        .and_then(|f| f["value"].as_str())
}

/// Is heading `h` (deg) within [lo, hi] (deg, unwrapped, lo ≤ hi) modulo 360?
fn in_cone(h: f64, lo: f64, hi: f64) -> bool {
    let d = (h - lo).rem_euclid(360.0);
    d <= hi - lo + 1e-6 || (360.0 - d) < 1e-6
}

#[test]
fn gradient_states_follow_table_7_1_and_cover_4_and_9_across_the_ch7_cases() {
    let mut seen = std::collections::BTreeSet::new();
    for spec in [
        "specs/ch7-case1.mission",
        "specs/ch7-case2.mission",
        "specs/ch7-case3.mission",
    ] {
        let e = explain_json(spec, "new", &[]);
        assert_eq!(e["strategy"], "gradient");
        let ds = e["decisions"].as_array().unwrap();
        assert!(!ds.is_empty(), "{spec}: no decisions");
        let mut counted = 0usize;
        for d in ds {
            let state = d["state"].as_str().unwrap();
            if state == "no-estimate" {
                continue;
            }
            let n = d["state_number"].as_u64().unwrap() as u8;
            let f = |k| factor(d, k).unwrap_or("N/A");
            assert_eq!(
                n,
                table_7_1(f("F1"), f("F2"), f("F3"), f("F4")),
                "{spec} t = {}: state {n} from F1..F4 = {} {} {} {}",
                d["t_s"],
                f("F1"),
                f("F2"),
                f("F3"),
                f("F4")
            );
            assert!(d["rule"].as_str().unwrap().starts_with("IF F1 = "));
            seen.insert(n);
            counted += 1;
        }
        let total: u64 = e["states"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| s[0] != "no-estimate")
            .map(|s| s[1].as_u64().unwrap())
            .sum();
        assert_eq!(total as usize, counted, "{spec}: the state counts");
    }
    assert!(
        seen.contains(&4) && seen.contains(&9),
        "states seen across the Ch. 7 cases: {seen:?}"
    );
}

#[test]
fn every_command_lies_in_the_admissible_ranges_explain_reports() {
    for (spec, vehicle) in [
        ("specs/ch7-case2.mission", "new"),
        ("specs/ch4-tps.mission", "tps"),
        ("specs/ch6-case1.mission", "uav"),
        ("specs/indect-standoff.mission", "s1"),
    ] {
        let (code, out, err) = sortie(&["compile", spec, "--emit", "plan"]);
        assert_eq!(code, 0, "{err}");
        let plan: Value = serde_json::from_str(&out).unwrap();
        let names: Vec<&str> = plan["vehicles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v["name"].as_str().unwrap())
            .collect();
        let vehicle = if names.contains(&vehicle) {
            vehicle
        } else {
            names[0]
        };
        let e = explain_json(spec, vehicle, &[]);
        let step = e["step_s"].as_f64().unwrap();
        let turn = e["limits"]["turn_rate_degps"].as_f64().unwrap();
        let ds = e["decisions"].as_array().unwrap();
        assert!(!ds.is_empty());
        for d in ds {
            let [hlo, hhi] = [0, 1].map(|i| d["admissible_heading_deg"][i].as_f64().unwrap());
            let [vlo, vhi] = [0, 1].map(|i| d["admissible_speed_mps"][i].as_f64().unwrap());
            // The cone is the turn rate times the step either side of the heading (Eq. 4.x).
            assert!(
                ((hhi - hlo) - 2.0 * turn * step).abs() < 1e-6,
                "{spec}: cone width"
            );
            let (h, v) = (
                d["heading_cmd_deg"].as_f64().unwrap(),
                d["speed_cmd_mps"].as_f64().unwrap(),
            );
            assert!(
                in_cone(h, hlo, hhi),
                "{spec} {vehicle} t = {}: heading {h} outside [{hlo}, {hhi}]",
                d["t_s"]
            );
            assert!(
                v >= vlo - 1e-9 && v <= vhi + 1e-9,
                "{spec} {vehicle} t = {}: speed {v} outside [{vlo}, {vhi}]",
                d["t_s"]
            );
        }
    }
}

#[test]
fn at_picks_the_decision_in_force_and_from_to_a_window() {
    let all = explain_json("specs/ch7-case1.mission", "new", &[]);
    let times: Vec<f64> = all["decisions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d["t_s"].as_f64().unwrap())
        .collect();
    for t in [0.0, 1.5, 600.0, 601.0, 1e9] {
        let arg = format!("{t}s");
        let one = explain_json("specs/ch7-case1.mission", "new", &["--at", &arg]);
        let want = times
            .iter()
            .copied()
            .filter(|&x| x <= t)
            .fold(None, |_, x| Some(x));
        let got = one["decisions"].as_array().unwrap();
        match want {
            Some(w) => {
                assert_eq!(got.len(), 1);
                assert_eq!(got[0]["t_s"].as_f64().unwrap(), w, "--at {t}");
            }
            None => assert!(got.is_empty()),
        }
    }
    let win = explain_json(
        "specs/ch7-case1.mission",
        "new",
        &["--from", "5 min", "--to", "600"],
    );
    let n = times
        .iter()
        .filter(|&&x| (300.0..=600.0).contains(&x))
        .count();
    assert_eq!(win["decisions"].as_array().unwrap().len(), n);
}

#[test]
fn an_unknown_vehicle_names_the_vehicles_and_exits_2() {
    let (code, _, err) = sortie(&["explain", "specs/ch4-tps.mission", "--vehicle", "nope"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("`nope` is not a vehicle") && err.contains("tps, sch, sim"),
        "{err}"
    );
    let (code, _, err) = sortie(&["explain", "E0202", "--at", "3"]);
    assert_eq!(code, 2);
    assert!(err.contains("--vehicle"), "{err}");
    let (code, _, err) = sortie(&[
        "explain",
        "specs/ch4-tps.mission",
        "--vehicle",
        "tps",
        "--at",
        "soon",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("not a time"), "{err}");
}

#[test]
fn every_recorded_factor_is_in_the_glossary_and_the_doc_is_the_glossary() {
    let mut unknown = vec![];
    let mut specs: Vec<PathBuf> = std::fs::read_dir(root().join("specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "mission"))
        .collect();
    specs.sort();
    for p in &specs {
        let src = std::fs::read_to_string(p).unwrap();
        let compiled = sortie_compiler::compile(&src);
        let Some(plan) = compiled.plan else {
            panic!("{}: {:?}", p.display(), compiled.diagnostics)
        };
        if plan.vehicles.is_empty() {
            continue;
        }
        let flight = sortie_engine::fly(&plan).unwrap();
        for t in &flight.trajectories {
            for d in &t.decisions {
                for (name, _) in d.factors.iter() {
                    if sortie_cli::decisions::factor(name).is_none()
                        && !unknown.iter().any(|(n, _): &(String, String)| n == name)
                    {
                        unknown.push((name.to_string(), p.display().to_string()));
                    }
                }
            }
        }
    }
    assert!(
        unknown.is_empty(),
        "factors recorded but not in cli/src/decisions.rs FACTORS: {unknown:?}"
    );
    let doc = root().join("docs/explain.md");
    let want = sortie_cli::decisions::doc();
    if std::env::var_os("SORTIE_BLESS").is_some() {
        std::fs::write(&doc, &want).unwrap();
    }
    let have = std::fs::read_to_string(&doc).unwrap_or_default();
    assert!(
        have == want,
        "docs/explain.md is stale: run SORTIE_BLESS=1 cargo test -p sortie-cli --test explain"
    );
}
