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
//! Run: `cargo test -p sortie-cli --test check`.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Specs the engine refuses today (exit 3, "not flyable"), and why.
const NOT_FLYABLE_YET: &[(&str, &str)] = &[];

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
    for line in text
        .lines()
        .take_while(|l| l.starts_with("//") || l.trim().is_empty())
    {
        let Some(rest) = line.trim_start_matches('/').trim().strip_prefix("expect:") else {
            continue;
        };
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
            e.passes.extend(
                names
                    .split(',')
                    .map(|s| s.trim().to_string())
                    .filter(|s| !s.is_empty()),
            );
        }
    }
    e
}

/// The verdicts of one checked file, from `--format json`.
fn verdicts(json: &str) -> Vec<Value> {
    let v: Value = serde_json::from_str(json).expect("check --format json is JSON");
    v["missions"][0]["rules"]
        .as_array()
        .cloned()
        .unwrap_or_default()
}

#[track_caller]
fn check_against_header(file: &str) {
    let text = std::fs::read_to_string(root().join(file)).unwrap();
    let expect = expectations(&text);
    let stem = Path::new(file)
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .into_owned();
    let (code, out, err) = sortie(&["check", file, "--format", "json"], &[]);
    let ctx = format!("sortie check {file}\n--- stdout\n{out}\n--- stderr\n{err}");
    if let Some((_, why)) = NOT_FLYABLE_YET.iter().find(|(s, _)| *s == stem) {
        assert_eq!(
            code, 3,
            "{file} ({why}) is listed as not flyable yet; update NOT_FLYABLE_YET: {ctx}"
        );
        assert!(err.contains("not flyable"), "{ctx}");
        let vs = verdicts(&out);
        assert!(
            vs.iter()
                .any(|v| v["kind"] == "flight" && v["verdict"] == "error"),
            "{ctx}"
        );
        return;
    }
    let vs = verdicts(&out);
    let find = |name: &str| {
        vs.iter()
            .find(|v| v["name"] == name)
            .unwrap_or_else(|| panic!("no verdict named `{name}`: {ctx}"))
    };
    if expect.violations.is_empty() {
        let failing: Vec<_> = vs
            .iter()
            .filter(|v| v["verdict"] != "pass")
            .map(|v| v["name"].clone())
            .collect();
        assert!(
            failing.is_empty(),
            "{file} expects pass, but {failing:?} do not hold: {ctx}"
        );
        assert_eq!(code, 0, "{ctx}");
    } else {
        // The spec's `expect violation` lines make its expected outcome exit 0; the header's
        // `// expect:` comments are checked here on their own, as a second reading.
        assert_eq!(code, 0, "{ctx}");
        for (name, at) in &expect.violations {
            let v = find(name);
            assert_eq!(v["verdict"], "fail", "`{name}` should be violated: {ctx}");
            assert_eq!(
                v["expected"], true,
                "`{name}` is not marked expected: {ctx}"
            );
            assert!(
                v["margin"].as_f64().is_some_and(|m| m < 0.0),
                "`{name}` margin: {ctx}"
            );
            if let Some((t, tol)) = at {
                let first = v["first_violation_s"].as_f64().expect("first_violation_s");
                assert!(
                    (first - t).abs() <= *tol,
                    "`{name}` first violated at {first} s, expected {t} ± {tol} s: {ctx}"
                );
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
    assert!(
        files.len() >= 5,
        "the mutation corpus has {} files",
        files.len()
    );
    for file in files {
        let text = std::fs::read_to_string(root().join(&file)).unwrap();
        assert!(
            !expectations(&text).violations.is_empty(),
            "{file} states no expected violation"
        );
        check_against_header(&file);
    }
}

#[test]
fn not_flyable_list_names_real_specs() {
    let specs = missions_in("specs");
    for (stem, _) in NOT_FLYABLE_YET {
        assert!(
            specs.contains(&format!("specs/{stem}.mission")),
            "{stem} is not a spec"
        );
    }
}

/// A scratch directory of this test binary, emptied first.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("e2e-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn golden_catches_a_2_m_drift() {
    let dir = scratch("golden");
    let spec = dir.join("drift.mission");
    std::fs::copy(root().join("tests/golden/drift.mission"), &spec).unwrap();
    let spec_s = spec.to_str().unwrap();
    let golden = dir.join("drift.json");

    // Without a golden file the check cannot pass; nothing is written unless asked.
    let (code, out, _) = sortie(&["check", spec_s, "--format", "json"], &[]);
    assert_eq!(code, 1, "{out}");
    assert!(
        !golden.exists(),
        "a golden file was written without --bless"
    );

    let (code, out, err) = sortie(&["check", spec_s, "--bless"], &[]);
    assert_eq!(code, 0, "{out}{err}");
    let blessed = std::fs::read_to_string(&golden).expect("--bless wrote the golden file");
    let (code, out, _) = sortie(&["check", spec_s], &[]);
    assert_eq!(code, 0, "the run matches its own golden: {out}");

    // Move hawk by 2 m at the middle sample: the check names hawk and that time.
    let mut g: Value = serde_json::from_str(&blessed).unwrap();
    let hawk = g["entities"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|e| e["entity"] == "hawk")
        .unwrap();
    let k = hawk["t_s"].as_array().unwrap().len() / 2;
    let t = hawk["t_s"][k].as_f64().unwrap();
    let x = hawk["x_m"][k].as_f64().unwrap();
    hawk["x_m"][k] = Value::from(x + 2.0);
    std::fs::write(&golden, serde_json::to_string(&g).unwrap()).unwrap();
    let (code, out, _) = sortie(&["check", spec_s, "--format", "json"], &[]);
    assert_eq!(code, 1, "{out}");
    let v = verdicts(&out)
        .into_iter()
        .find(|v| v["kind"] == "golden")
        .expect("a golden verdict");
    assert_eq!(v["verdict"], "fail", "{v}");
    assert_eq!(v["witness"]["vehicles"][0], "hawk", "{v}");
    let worst = v["worst_s"].as_f64().unwrap();
    assert!(
        (worst - t).abs() < 1e-9,
        "largest deviation at {worst} s, perturbed sample at {t} s: {v}"
    );
    let margin = v["margin"].as_f64().unwrap();
    assert!(
        (margin - (1.0 - 2.0)).abs() < 1e-6,
        "margin = tolerance − deviation = −1 m, got {margin}"
    );
}

#[test]
fn recorded_trajectories_are_checked_like_a_flight() {
    // Fly with `run --out`, then check the files instead of flying: the same verdicts.
    let dir = scratch("trajectories");
    let spec = "tests/violations/crossing.mission";
    let (code, _, err) = sortie(&["run", spec, "--out", dir.to_str().unwrap()], &[]);
    assert_eq!(code, 0, "{err}");
    let east = dir.join("east.csv");
    let north = dir.join("north.csv");
    let text = std::fs::read_to_string(&east).unwrap();
    assert!(
        text.starts_with("t_s,x_m,y_m,z_m,heading_rad,speed_mps,heading_cmd_rad,speed_cmd_mps,ptem_per_km2,region,state,target_est_x_m,target_est_y_m"),
        "{}",
        &text[..200.min(text.len())]
    );
    let (_, flown, _) = sortie(&["check", spec, "--format", "json"], &[]);
    let (code, loaded, err) = sortie(
        &[
            "check",
            spec,
            "--format",
            "json",
            "--trajectories",
            east.to_str().unwrap(),
            north.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(
        code, 0,
        "the expected violations, on recorded flights too: {err}"
    );
    let strip = |vs: Vec<Value>| {
        vs.into_iter()
            .map(|v| {
                (
                    v["name"].clone(),
                    v["verdict"].clone(),
                    v["margin"].clone(),
                    v["first_violation_s"].clone(),
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(verdicts(&flown)), strip(verdicts(&loaded)));

    // Samples alone never come closer than 100 m: the violation is between samples.
    let rows = |p: &Path| -> Vec<(f64, f64)> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| {
                let c: Vec<&str> = l.split(',').collect();
                (c[1].parse().unwrap(), c[2].parse().unwrap())
            })
            .collect()
    };
    let (a, b) = (rows(&east), rows(&north));
    let closest = a
        .iter()
        .zip(&b)
        .map(|(p, q)| (p.0 - q.0).hypot(p.1 - q.1))
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 100.0, "sampled closest approach {closest} m");

    // A plain `t,x,y` log of another tool is accepted too; a missing vehicle is an error (exit 2).
    let plain = dir.join("plain");
    std::fs::create_dir_all(&plain).unwrap();
    for (name, pts) in [("east", &a), ("north", &b)] {
        let mut s = String::from("t,x,y\n");
        for (k, (x, y)) in pts.iter().enumerate() {
            s.push_str(&format!("{},{x},{y}\n", 3 * k));
        }
        std::fs::write(plain.join(format!("{name}.csv")), s).unwrap();
    }
    let p = |n: &str| plain.join(n).to_str().unwrap().to_string();
    let (code, out, err) = sortie(
        &[
            "check",
            spec,
            "--format",
            "json",
            "--trajectories",
            &p("east.csv"),
            &p("north.csv"),
        ],
        &[],
    );
    assert_eq!(code, 0, "{out}{err}");
    let sep = verdicts(&out)
        .into_iter()
        .find(|v| v["name"] == "separation")
        .unwrap();
    assert_eq!(sep["verdict"], "fail");
    let (code, _, err) = sortie(&["check", spec, "--trajectories", &p("east.csv")], &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("north"), "{err}");
}

#[test]
fn same_spec_same_bytes_any_thread_count() {
    let spec = "specs/ch4-tps.mission";
    let run = |threads: &str| {
        let dir = scratch(&format!("determinism-{threads}"));
        let (code, out, err) = sortie(
            &[
                "run",
                spec,
                "--out",
                dir.to_str().unwrap(),
                "--format",
                "json",
            ],
            &[("RAYON_NUM_THREADS", threads)],
        );
        assert_eq!(code, 0, "{err}");
        let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().into_owned(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect();
        files.sort();
        (out, files)
    };
    let one = run("1");
    assert!(!one.1.is_empty());
    assert_eq!(one, run("2"), "1 and 2 worker threads differ");
    assert_eq!(one, run("1"), "two runs differ");
}

#[test]
fn ch4_exposure_orders_tps_below_sch_below_sim_and_tps_finishes_first() {
    let (code, out, err) = sortie(&["run", "specs/ch4-tps.mission", "--format", "json"], &[]);
    assert_eq!(code, 0, "{err}");
    let v: Value = serde_json::from_str(&out).unwrap();
    let get = |name: &str, key: &str| {
        v["vehicles"]
            .as_array()
            .unwrap()
            .iter()
            .find(|x| x["name"] == name)
            .unwrap()[key]
            .as_f64()
            .unwrap()
    };
    let (tps, sch, sim) = (
        get("tps", "exposure"),
        get("sch", "exposure"),
        get("sim", "exposure"),
    );
    assert!(
        tps < sch && sch < sim,
        "exposure TPS {tps} < SCH {sch} < SIM {sim}"
    );
    let (t_tps, t_sch, t_sim) = (
        get("tps", "end_time_s"),
        get("sch", "end_time_s"),
        get("sim", "end_time_s"),
    );
    assert!(
        t_tps < t_sch && t_tps < t_sim,
        "TPS ends first: {t_tps} vs SCH {t_sch}, SIM {t_sim}"
    );
}

#[test]
fn the_default_job_flies_and_checks_the_demo() {
    let (code, out, err) = sortie(&[], &[]);
    assert_eq!(code, 0, "{out}{err}");
    for needle in [
        "mission \"demo\"",
        "alpha",
        "bravo",
        "no_incursion(alpha)",
        "separation",
        "hold",
    ] {
        assert!(out.contains(needle), "stdout lacks {needle:?}:\n{out}");
    }
}

#[test]
fn outputs_for_ci_are_stable() {
    // Snapshots a reviewer reads: the formats CI dashboards consume, for a passing and a failing spec.
    for (spec, stem) in [
        ("specs/demo.mission", "demo"),
        ("tests/violations/crossing.mission", "crossing"),
    ] {
        for format in ["text", "json", "junit", "sarif", "markdown"] {
            let (_, out, _) = sortie(&["check", spec, "--format", format], &[]);
            insta::assert_snapshot!(format!("{stem}-{format}"), out);
        }
    }
}

#[test]
fn the_readme_example_compiles_flies_and_holds() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let start = readme
        .find("mission \"patrol\"")
        .expect("README has the example");
    let end = start + readme[start..].find("\n}\n").expect("example ends") + 3;
    let dir = scratch("readme");
    let spec = dir.join("patrol.mission");
    std::fs::write(&spec, &readme[start..end]).unwrap();
    let (code, out, err) = sortie(&["check", spec.to_str().unwrap()], &[]);
    assert_eq!(code, 0, "{out}{err}");
}

/// A window that only the detour around a zone makes infeasible is caught before flight
/// (P0004), and the earliest arrival it reports is a lower bound within 0.5 % of the analytic
/// one: two tangents and an arc around the 2.25 km circle (radius with margin) between points
/// 5 km either side of its centre, less the 100 m proximity, at 100 m/s.
#[test]
fn a_detour_that_breaks_a_window_is_reported_before_flight() {
    let file = "tests/violations/detour-window.mission";
    let (code, out, err) = sortie(&["check", file, "--format", "json"], &[]);
    assert_eq!(code, 0, "the spec expects the violation: {out}\n{err}");
    let vs = verdicts(&out);
    let v = vs
        .iter()
        .find(|v| v["code"] == "P0004")
        .unwrap_or_else(|| panic!("no P0004 verdict: {out}"));
    assert_eq!(v["verdict"], "fail", "{v}");
    let (a, rr): (f64, f64) = (5_000.0, 2_250.0);
    let exact =
        2.0 * (a * a - rr * rr).sqrt() + rr * (std::f64::consts::PI - 2.0 * (rr / a).acos());
    let exact_s = (exact - 100.0) / 100.0;
    let msg = v["message"].as_str().unwrap();
    let earliest: f64 = msg
        .rsplit("is ")
        .next()
        .and_then(|s| s.trim_end_matches(" s").parse().ok())
        .unwrap_or_else(|| panic!("no earliest arrival in {msg:?}"));
    assert!(
        earliest <= exact_s && earliest >= 0.995 * exact_s,
        "earliest {earliest} s vs analytic {exact_s} s"
    );
    let related = v["related"].to_string();
    assert!(related.contains("zone `airfield`"), "{related}");
}

/// The prediction stays normalised at every output instant up to its own arrival (issue 12,
/// gap 6): with `output step 5 s` the last interior instant is 765 s, 2.14 s before the
/// predicted arrival at 767.14 s, where the B-(5) disk around μ(t + W) has a radius of 36 m —
/// smaller than a 50 m cell (the bug was found with the earlier terrain: 795 s, 1 s before
/// its 796 s arrival, a 17 m disk). Judging cells by their centres emptied Ω(795 s) and failed
/// the prediction's own normalisation check; every instant must now hold mass, and every cell
/// and Monte Carlo sample still lie in Ω(t) (P0010).
#[test]
fn the_prediction_is_normalised_up_to_its_arrival_at_a_5_s_output_step() {
    let text = std::fs::read_to_string(root().join("specs/bb-delivery.mission")).unwrap();
    assert!(text.contains("output step 120 s"));
    let dir = std::env::temp_dir().join(format!("sortie-bb5-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let spec = dir.join("bb5.mission");
    std::fs::write(&spec, text.replace("output step 120 s", "output step 5 s")).unwrap();
    let (code, out, err) = sortie(&["check", spec.to_str().unwrap(), "--format", "json"], &[]);
    assert_eq!(code, 0, "{out}\n{err}");
    let vs = verdicts(&out);
    let norm = vs
        .iter()
        .find(|v| v["name"] == "normalisation(delivery)")
        .expect("normalisation(delivery)");
    assert_eq!(norm["verdict"], "pass", "{norm}");
    let reach = vs
        .iter()
        .find(|v| v["name"] == "reachability(delivery)")
        .expect("reachability(delivery)");
    assert_eq!(reach["verdict"], "pass", "{reach}");
    let msg = reach["message"].as_str().unwrap();
    // 5 s .. 765 s: 153 interior instants.
    assert!(msg.contains("over 153 instants"), "{msg}");
}

/// `sortie check specs/*.mission` is green on a correct tree: every spec's expectations are met
/// (issue 14, item 5); and an expectation that does not hold fails the file with a message
/// that says which and why.
#[test]
fn the_whole_tree_checks_green_and_a_wrong_expectation_fails() {
    let mut args = vec!["check".to_string()];
    args.extend(missions_in("specs"));
    args.extend(missions_in("tests/violations"));
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, out, err) = sortie(&a, &[]);
    assert_eq!(code, 0, "{out}\n{err}");
    assert!(out.contains("expected violations)"), "{out}");

    let dir = scratch("expect");
    let text = std::fs::read_to_string(root().join("tests/violations/spike.mission")).unwrap();
    // spike.mission with its `expect violation clear …` line replaced, checked.
    let line = "expect violation clear at 150.5 s within 0.3 s";
    assert!(text.contains(line));
    let variant = |name: &str, with: &str, format: &str| {
        let path = dir.join(format!("{name}.mission"));
        std::fs::write(&path, text.replace(line, with)).unwrap();
        sortie(&["check", path.to_str().unwrap(), "--format", format], &[])
    };
    // The violation moved: the time is wrong.
    let (code, out, _) = variant("late", "expect violation clear at 160 s within 1 s", "text");
    assert_eq!(code, 1, "{out}");
    assert!(
        out.contains("expected `clear` first violated at 160 s ± 1 s, but it was at 150.5"),
        "{out}"
    );
    // A named pass contradicting an expected violation of the same verdict fails.
    let (code, out, _) = variant(
        "held",
        "expect violation clear\n  expect pass no_incursion(hawk)",
        "json",
    );
    assert_eq!(code, 1, "{out}");
    let vs = verdicts(&out);
    let pass = vs
        .iter()
        .find(|v| v["name"] == "expect pass no_incursion(hawk)")
        .unwrap();
    assert_eq!(pass["verdict"], "fail", "{pass}");
    assert!(
        pass["message"]
            .as_str()
            .unwrap()
            .contains("expected to hold, but no_incursion(hawk) do not")
    );
    // `expect pass` before the violation lines: judged after them, so it still holds.
    let (code, out, _) = variant("pass-first", &format!("expect pass\n  {line}"), "text");
    assert_eq!(code, 0, "{out}");
    // An unnamed `expect violation` would excuse any failure: refused.
    let (code, out, _) = variant("unnamed", "expect violation", "text");
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("needs the name of the verdict"), "{out}");
    // A name that is no verdict.
    let (code, out, _) = variant("typo", "expect violation cleer", "text");
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("no verdict is named `cleer`"), "{out}");
}
