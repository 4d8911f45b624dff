//! A spec that does not compile still gives CI something to show: every compile diagnostic is
//! in `check --format json|junit|sarif` (code, message, file, line, column, the SARIF region
//! and rule with an absolute `helpUri`), `compile --format json` prints them as data, and
//! `sortie explain` documents property codes (P0xxx) as well as compile codes.
//!
//! The oracle for every line and column is the test's own search for the offending text in the
//! file (1-based, columns in characters), not the compiler's position code.

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

/// Two independent mistakes: a duration in metres (E0202) and a time step in metres (E0202).
const BAD: &str = "// two mistakes, both reported
mission \"two-mistakes\" {
  area x -10 km .. 10 km, y -10 km .. 10 km
  duration 30 m
  step 3 m
  map {
    fr 0.025 /km^2
  }
  uav hawk {
    start (2 km, 2 km) heading 60 deg speed 144 km/h
    speed 72 km/h .. 180 km/h
    accel -2 m/s^2 .. 2 m/s^2
    turn rate 10 deg/s
    guidance tps { waypoints [(5 km, 5 km)] }
  }
}
";

/// The bad spec's path, in a directory of the test's own (tests run in parallel threads),
/// removed with it when the test ends.
struct BadSpec {
    dir: PathBuf,
    file: PathBuf,
}

impl std::ops::Deref for BadSpec {
    type Target = std::path::Path;
    fn deref(&self) -> &std::path::Path {
        &self.file
    }
}

impl Drop for BadSpec {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn write_bad(test: &str) -> BadSpec {
    let dir = std::env::temp_dir().join(format!("sortie-ci-formats-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("two-mistakes.mission");
    std::fs::write(&file, BAD).unwrap();
    BadSpec { dir, file }
}

/// (line, column) of the first occurrence of `needle`, counted here.
fn at(needle: &str) -> (u64, u64) {
    let off = BAD.find(needle).expect("needle in the spec");
    let before = &BAD[..off];
    let line = before.matches('\n').count() as u64 + 1;
    let col = before.rsplit('\n').next().unwrap().chars().count() as u64 + 1;
    (line, col)
}

fn sortie(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .env("NO_COLOR", "1")
        .env_remove("SORTIE_DOCS_URL")
        .output()
        .expect("spawn sortie");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

fn expected() -> Vec<(&'static str, (u64, u64))> {
    vec![("E0202", at("30 m")), ("E0202", at("3 m\n"))]
}

#[test]
fn check_json_carries_every_compile_diagnostic() {
    let p = write_bad("check_json_c");
    let (code, out) = sortie(&["check", p.to_str().unwrap(), "--format", "json"]);
    assert_eq!(code, 2, "{out}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let m = &v["missions"][0];
    assert_eq!(m["mission"], "two-mistakes");
    assert_eq!(m["all_hold"], false);
    let rules = m["rules"].as_array().unwrap();
    let got: Vec<(String, (u64, u64))> = rules
        .iter()
        .map(|r| {
            assert_eq!(r["kind"], "compile");
            assert_eq!(r["verdict"], "error");
            assert!(!r["message"].as_str().unwrap().is_empty());
            (
                r["code"].as_str().unwrap().to_string(),
                (r["line"].as_u64().unwrap(), r["column"].as_u64().unwrap()),
            )
        })
        .collect();
    let want: Vec<(String, (u64, u64))> = expected()
        .into_iter()
        .map(|(c, a)| (c.to_string(), a))
        .collect();
    assert_eq!(got, want, "{out}");
}

#[test]
fn check_junit_counts_the_diagnostics_as_errors() {
    let p = write_bad("check_junit_");
    let (code, out) = sortie(&["check", p.to_str().unwrap(), "--format", "junit"]);
    assert_eq!(code, 2);
    assert!(
        out.contains("tests=\"2\" failures=\"0\" errors=\"2\""),
        "{out}"
    );
    for (c, (line, _)) in expected() {
        assert!(
            out.contains(&format!("line=\"{line}\"")),
            "{c} at {line}: {out}"
        );
        assert!(out.contains(&format!("type=\"{c}\"")), "{out}");
    }
}

#[test]
fn check_sarif_has_a_result_region_and_rule_per_diagnostic() {
    let p = write_bad("check_sarif_");
    let (code, out) = sortie(&["check", p.to_str().unwrap(), "--format", "sarif"]);
    assert_eq!(code, 2);
    let v: Value = serde_json::from_str(&out).unwrap();
    let run = &v["runs"][0];
    let results = run["results"].as_array().unwrap();
    assert_eq!(results.len(), 2, "{out}");
    for (r, (c, (line, col))) in results.iter().zip(expected()) {
        assert_eq!(r["ruleId"], c);
        assert_eq!(r["level"], "error");
        let loc = &r["locations"][0]["physicalLocation"];
        assert!(
            loc["artifactLocation"]["uri"]
                .as_str()
                .unwrap()
                .ends_with("two-mistakes.mission")
        );
        assert_eq!(loc["region"]["startLine"].as_u64(), Some(line));
        assert_eq!(loc["region"]["startColumn"].as_u64(), Some(col));
    }
    let rules = run["tool"]["driver"]["rules"].as_array().unwrap();
    assert_eq!(rules.len(), 1);
    let help = rules[0]["helpUri"].as_str().unwrap();
    assert!(
        help.starts_with("https://") && help.ends_with("/docs/diagnostics.md#e0202"),
        "{help}"
    );
    // The base is configurable; the anchor exists in the generated reference.
    let (_, out) = sortie(&[
        "check",
        p.to_str().unwrap(),
        "--format",
        "sarif",
        "--docs-url",
        "https://docs.example.org/sortie/",
    ]);
    assert!(out.contains("\"https://docs.example.org/sortie/diagnostics.md#e0202\""));
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let reference = std::fs::read_to_string(root.join("docs/diagnostics.md")).unwrap();
    assert!(reference.contains("\n## E0202\n"));
}

#[test]
fn property_help_uris_land_on_an_anchor_of_the_reference() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let (_, out) = sortie(&[
        "check",
        root.join("tests/violations/early-window.mission")
            .to_str()
            .unwrap(),
        "--format",
        "sarif",
    ]);
    let v: Value = serde_json::from_str(&out).unwrap();
    let reference = std::fs::read_to_string(root.join("docs/properties.md")).unwrap();
    let rules = v["runs"][0]["tool"]["driver"]["rules"].as_array().unwrap();
    assert!(!rules.is_empty());
    for r in rules {
        let help = r["helpUri"].as_str().unwrap();
        let anchor = help.rsplit('#').next().unwrap();
        assert!(help.contains("/docs/properties.md#"), "{help}");
        assert!(
            reference.contains(&format!("<a id=\"{anchor}\"></a>")),
            "no anchor {anchor} in docs/properties.md"
        );
    }
}

#[test]
fn compile_json_prints_diagnostics_as_data() {
    let p = write_bad("compile_json");
    let (code, out) = sortie(&["compile", p.to_str().unwrap(), "--format", "json"]);
    assert_eq!(code, 2);
    let v: Value = serde_json::from_str(&out).unwrap();
    let f = &v["files"][0];
    assert_eq!(f["compiled"], false);
    let ds = f["diagnostics"].as_array().unwrap();
    assert_eq!(ds.len(), 2, "{out}");
    for (d, (c, (line, col))) in ds.iter().zip(expected()) {
        assert_eq!(d["code"], c);
        assert_eq!(d["severity"], "error");
        assert_eq!(
            (d["line"].as_u64(), d["column"].as_u64()),
            (Some(line), Some(col))
        );
        let (s, e) = (d["start"].as_u64().unwrap(), d["end"].as_u64().unwrap());
        let text = &BAD[s as usize..e as usize];
        assert!(
            text.starts_with('3') && text.ends_with('m'),
            "span {text:?}"
        );
        assert!(!d["hints"].as_array().unwrap().is_empty());
    }
    // A spec that compiles: its summary, no diagnostics.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let (code, out) = sortie(&[
        "compile",
        root.join("specs/demo.mission").to_str().unwrap(),
        "--format",
        "json",
    ]);
    assert_eq!(code, 0);
    let v: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["files"][0]["compiled"], true);
    assert!(
        v["files"][0]["summary"]
            .as_str()
            .unwrap()
            .starts_with("mission \"")
    );
}

#[test]
fn explain_documents_every_property_code() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let reference = std::fs::read_to_string(root.join("docs/properties.md")).unwrap();
    let codes: Vec<&str> = reference
        .lines()
        .filter_map(|l| l.strip_prefix("## "))
        .filter_map(|h| h.split_whitespace().next())
        .filter(|c| c.starts_with('P'))
        .collect();
    assert!(codes.len() >= 10, "{codes:?}");
    for c in codes {
        let (code, out) = sortie(&["explain", c]);
        assert_eq!(code, 0, "explain {c}");
        assert!(out.starts_with(&format!("## {c} ")), "explain {c}: {out}");
        assert!(out.contains("### What it does"), "explain {c}");
    }
    let (code, _) = sortie(&["explain", "P9999"]);
    assert_eq!(code, 2);
}
