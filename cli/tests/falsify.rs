//! `sortie falsify`, `--emit-counterexample` and `sortie shrink` through the binary (issue 15).

use std::path::PathBuf;
use std::process::Command;

fn sortie(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const SPEC: &str = "tests/falsify/offset-radar.mission";

fn tmp(name: &str) -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("falsify");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn json(s: &str) -> serde_json::Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("{e}: {s}"))
}

/// The rule's margin in `sortie check FILE --format json`.
fn check_margin(file: &str, rule: &str) -> (i32, f64) {
    let (code, out, err) = sortie(&["check", file, "--format", "json"]);
    let v = json(&out);
    let verdicts = v["missions"][0]["rules"]
        .as_array()
        .unwrap_or_else(|| panic!("no verdicts: {out} {err}"));
    let m = verdicts
        .iter()
        .find(|x| x["name"] == rule)
        .and_then(|x| x["margin"].as_f64())
        .unwrap_or_else(|| panic!("no margin for {rule}: {out}"));
    (code, m)
}

/// A violation found by `falsify` is written as a mission that fails plain `sortie check`
/// with the margin the falsifier reported (to 1e-9 relative), is in canonical form, and says
/// where it came from; the output is the same bytes for -j 1 and -j 2; `shrink` reduces it.
#[test]
fn falsify_emits_a_counterexample_that_check_fails_with_the_same_margin() {
    let ce1 = tmp("ce-j1.mission");
    let ce2 = tmp("ce-j2.mission");
    let svg = tmp("curve.svg");
    let run = |j: &str, ce: &PathBuf| {
        sortie(&[
            "falsify",
            SPEC,
            "--rule",
            "clear",
            "--method",
            "cmaes",
            "--budget",
            "200",
            "-j",
            j,
            "--format",
            "json",
            "--plot",
            svg.to_str().unwrap(),
            "--emit-counterexample",
            ce.to_str().unwrap(),
        ])
    };
    let (c1, out1, err1) = run("1", &ce1);
    let (c2, out2, _) = run("2", &ce2);
    assert_eq!(c1, 1, "{out1}{err1}");
    assert_eq!((c2, &out1), (1, &out2));
    let text = std::fs::read_to_string(&ce1).unwrap();
    assert_eq!(text, std::fs::read_to_string(&ce2).unwrap());
    let v = json(&out1);
    assert_eq!(v["violated"], true);
    assert_eq!(v["flights"], 200);
    assert_eq!(v["curve"].as_array().unwrap().len(), 25); // 200 / 8 per iteration
    let r = v["robustness"].as_f64().unwrap();
    assert!(r < 0.0);
    // Provenance: the spec's hash (FNV-1a 64 of its bytes, computed here independently), the
    // seed and the iteration.
    let src = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../tests/falsify/offset-radar.mission"
    ))
    .unwrap();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in &src {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    assert!(
        text.contains(&format!("spec hash fnv1a64:{h:016x}")),
        "{text}"
    );
    assert!(text.contains("seed 11, iteration"), "{text}");
    assert!(!text.contains("uniform("), "{text}");
    let ce = ce1.to_str().unwrap();
    let (code, m) = check_margin(ce, "clear");
    assert_eq!(code, 1);
    assert!(
        (m - r).abs() <= 1e-9 * r.abs(),
        "check margin {m}, falsify {r}"
    );
    let (code, _, err) = sortie(&["fmt", "--check", ce]);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    // Shrinking keeps the failure and gives a fixed point of `sortie fmt`.
    let small = tmp("small.mission");
    let (code, report, err) = sortie(&[
        "shrink",
        ce,
        "--rule",
        "clear",
        "-o",
        small.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{report}{err}");
    assert!(
        report.contains("before:") && report.contains("after:"),
        "{report}"
    );
    let small = small.to_str().unwrap();
    assert_eq!(sortie(&["check", small]).0, 1);
    assert_eq!(sortie(&["fmt", "--check", small]).0, 0);
    assert!(std::fs::metadata(small).unwrap().len() < text.len() as u64);
}

/// A failing Monte Carlo run becomes a mission too: its draws and its engine seed written in.
#[test]
fn a_failing_monte_carlo_run_is_emitted_as_a_mission() {
    let spec = std::path::Path::new("tests/falsify/near-radar.mission");
    let ce = tmp("mc-ce.mission");
    let (code, out, err) = sortie(&[
        "check",
        spec.to_str().unwrap(),
        "--runs",
        "20",
        "--format",
        "json",
        "--emit-counterexample",
        ce.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{out}{err}");
    let v = json(&out);
    let first = v["broken"][0]["first_run"].as_u64().unwrap();
    let text = std::fs::read_to_string(&ce).unwrap();
    assert!(
        text.contains(&format!("Monte Carlo run {first} of")),
        "{text}"
    );
    assert_eq!(sortie(&["check", ce.to_str().unwrap()]).0, 1);
    assert_eq!(sortie(&["fmt", "--check", ce.to_str().unwrap()]).0, 0);
}

#[test]
fn bad_input_gets_a_clear_error_and_exit_2() {
    let (code, _, err) = sortie(&["falsify", SPEC, "--rule", "nope", "--budget", "5"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("no rule `nope`") && err.contains("clear"),
        "{err}"
    );
    let (code, _, err) = sortie(&["falsify", "specs/demo.mission", "--budget", "5"]);
    assert_eq!(code, 2);
    assert!(err.contains("no uncertain values"), "{err}");
    let (code, _, err) = sortie(&["shrink", "specs/demo.mission", "--rule", "clear"]);
    assert_eq!(code, 2);
    assert!(err.contains("does not fail"), "{err}");
    let (code, _, err) = sortie(&["shrink", "specs/demo.mission", "--rule", "nope"]);
    assert_eq!(code, 2);
    assert!(err.contains("no rule `nope`"), "{err}");
    let (code, _, err) = sortie(&["shrink", SPEC, "--rule", "clear"]);
    assert_eq!(code, 2);
    assert!(err.contains("uncertain value"), "{err}");
    let (code, _, _) = sortie(&["falsify", SPEC, "--budget", "0"]);
    assert_eq!(code, 2);
    // No violation within a tiny random budget: exit 0, and no counterexample written.
    let ce = tmp("none.mission");
    let (code, out, err) = sortie(&[
        "falsify",
        SPEC,
        "--method",
        "random",
        "--budget",
        "3",
        "--emit-counterexample",
        ce.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("no violation found"), "{out}");
    assert!(!ce.exists());
}

/// Every `$ command` in docs/falsify.md's examples prints what the doc shows (stdout), run in
/// a scratch directory where `tests/` is the repository's.
#[test]
fn the_examples_in_docs_falsify_md_are_true() {
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let doc = std::fs::read_to_string(root.join("docs/falsify.md")).unwrap();
    let dir = tmp("docs");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(root.join("tests"), dir.join("tests")).unwrap();
    #[cfg(not(unix))]
    return;
    let mut checked = 0;
    for block in doc.split("```").skip(1).step_by(2) {
        let body = block
            .trim_start_matches(|c| c != '\n')
            .trim_start_matches('\n');
        if !body.starts_with("$ ") {
            continue;
        }
        let mut cmds: Vec<(String, String)> = Vec::new();
        for line in body.lines() {
            match line.strip_prefix("$ ") {
                Some(c) => cmds.push((c.to_string(), String::new())),
                None => {
                    let out = &mut cmds.last_mut().unwrap().1;
                    out.push_str(line);
                    out.push('\n');
                }
            }
        }
        for (cmd, want) in cmds {
            let words: Vec<&str> = cmd.split_whitespace().collect();
            let got = match words[0] {
                "sortie" => {
                    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
                        .args(&words[1..])
                        .current_dir(&dir)
                        .output()
                        .unwrap();
                    String::from_utf8_lossy(&out.stdout).into_owned()
                }
                "head" => {
                    let n: usize = words[1].trim_start_matches('-').parse().unwrap();
                    let text = std::fs::read_to_string(dir.join(words[2])).unwrap();
                    text.lines().take(n).map(|l| format!("{l}\n")).collect()
                }
                other => panic!("docs/falsify.md: unknown command {other}"),
            };
            assert_eq!(got, want, "docs/falsify.md: `{cmd}`");
            checked += 1;
        }
    }
    assert!(checked >= 8, "{checked} commands checked");
}
