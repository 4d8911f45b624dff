//! End-to-end tests of `sortie check` and `sortie run` over `specs/`, `tests/violations/` and
//! `golden/`: every spec's `// expect:` header is the assertion (STYLE.md item 8).
//!
//! Header forms:
//! * `// expect: pass` — every rule and property holds (exit 0), unless `violation` lines follow.
//! * `// expect: violation NAME [at T s [± D s]] …` — verdict NAME fails (exit 1), first
//!   violated at T (default tolerance 5 s).
//! * `// expect: pass NAME, NAME, …` — these verdicts hold even though others fail.
//!
//! Specs whose strategies the engine cannot fly yet are listed in [`NOT_FLYABLE_YET`]; the test
//! fails when one of them starts flying (so the list stays true) and when any other fails to fly.
//!
//! Run: `cargo test -p sortie-compiler --test check`.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Specs the engine refuses today (exit 3, "not flyable"), and why.
const NOT_FLYABLE_YET: &[(&str, &str)] = &[
    ("bb-delivery", "Brownian-bridge prediction"),
    ("ch8-collision", "virtual-target strategy"),
    ("ch8-coop", "cooperative tracking team"),
    ("ch8-noncoop", "cooperative tracking team"),
    ("ch9-rendezvous", "rendezvous team"),
    ("ch9-virtual-target", "virtual-target strategy"),
    ("indect-cmommt", "observation team"),
    ("indect-standoff", "stand-off group"),
];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn missions_in(dir: &str) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join(dir))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .map(|p| format!("{dir}/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    v.sort();
    v
}

/// Run `sortie args…` in the workspace root: (exit code, stdout, stderr).
fn sortie(args: &[&str], envs: &[(&str, &str)]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .envs(envs.iter().copied())
        .current_dir(root())
        .env("NO_COLOR", "1")
        .output()
        .expect("spawn sortie");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[derive(Debug, Default)]
struct Expect {
    violations: Vec<(String, Option<(f64, f64)>)>,
    passes: Vec<String>,
}

fn expectations(text: &str) -> Expect {
    let mut e = Expect::default();
    for line in text.lines().take_while(|l| l.starts_with("//") || l.trim().is_empty()) {
        let Some(rest) = line.trim_start_matches('/').trim().strip_prefix("expect:") else { continue };
        let rest = rest.trim();
        if let Some(v) = rest.strip_prefix("violation") {
            let words: Vec<&str> = v.split_whitespace().collect();
            let name = words[0].trim_end_matches(',').to_string();
            let mut at = None;
            if words.get(1) == Some(&"at") {
                let t: f64 = words[2].parse().expect("time after `at`");
                let tol = match (words.get(4), words.get(5)) {
                    (Some(&"±"), Some(d)) => d.parse().expect("tolerance after ±"),
                    _ => 5.0,
                };
                at = Some((t, tol));
            }
            e.violations.push((name, at));
        } else if let Some(names) = rest.strip_prefix("pass") {
            e.passes.extend(names.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()));
        }
    }
    e
}

/// The verdicts of one checked file, from `--format json`.
fn verdicts(json: &str) -> Vec<Value> {
    let v: Value = serde_json::from_str(json).expect("check --format json is JSON");
    v["missions"][0]["rules"].as_array().cloned().unwrap_or_default()
}

#[track_caller]
fn check_against_header(file: &str) {
    let text = std::fs::read_to_string(root().join(file)).unwrap();
    let expect = expectations(&text);
    let stem = Path::new(file).file_stem().unwrap().to_string_lossy().into_owned();
    let (code, out, err) = sortie(&["check", file, "--format", "json"], &[]);
    let ctx = format!("sortie check {file}\n--- stdout\n{out}\n--- stderr\n{err}");
    if let Some((_, why)) = NOT_FLYABLE_YET.iter().find(|(s, _)| *s == stem) {
        assert_eq!(code, 3, "{file} ({why}) is listed as not flyable yet; update NOT_FLYABLE_YET: {ctx}");
        assert!(err.contains("not flyable"), "{ctx}");
        let vs = verdicts(&out);
        assert!(vs.iter().any(|v| v["kind"] == "flight" && v["verdict"] == "error"), "{ctx}");
        return;
    }
    let vs = verdicts(&out);
    let find = |name: &str| {
        vs.iter()
            .find(|v| v["name"] == name)
            .unwrap_or_else(|| panic!("no verdict named `{name}`: {ctx}"))
    };
    if expect.violations.is_empty() {
        let failing: Vec<_> = vs.iter().filter(|v| v["verdict"] != "pass").map(|v| v["name"].clone()).collect();
        assert!(failing.is_empty(), "{file} expects pass, but {failing:?} do not hold: {ctx}");
        assert_eq!(code, 0, "{ctx}");
    } else {
        assert_eq!(code, 1, "{ctx}");
        for (name, at) in &expect.violations {
            let v = find(name);
            assert_eq!(v["verdict"], "fail", "`{name}` should be violated: {ctx}");
            assert!(v["margin"].as_f64().is_some_and(|m| m < 0.0), "`{name}` margin: {ctx}");
            if let Some((t, tol)) = at {
                let first = v["first_violation_s"].as_f64().expect("first_violation_s");
                assert!((first - t).abs() <= *tol, "`{name}` first violated at {first} s, expected {t} ± {tol} s: {ctx}");
            }
        }
        for name in &expect.passes {
            assert_eq!(find(name)["verdict"], "pass", "`{name}` should hold: {ctx}");
        }
    }
}

#[test]
fn every_spec_meets_its_expect_header() {
    for file in missions_in("specs") {
        check_against_header(&file);
    }
}

#[test]
fn every_deliberate_violation_is_caught() {
    let files = missions_in("tests/violations");
    assert!(files.len() >= 5, "the mutation corpus has {} files", files.len());
    for file in files {
        let text = std::fs::read_to_string(root().join(&file)).unwrap();
        assert!(!expectations(&text).violations.is_empty(), "{file} states no expected violation");
        check_against_header(&file);
    }
}

#[test]
fn not_flyable_list_names_real_specs() {
    let specs = missions_in("specs");
    for (stem, _) in NOT_FLYABLE_YET {
        assert!(specs.contains(&format!("specs/{stem}.mission")), "{stem} is not a spec");
    }
}
