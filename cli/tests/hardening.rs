//! The `sortie` binary against hostile use (issue 9): closed pipes, limits on the command line,
//! files it must not write, unreadable logs, NaN flights. Each test fails on the binary before.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn sortie(args: &[&str], dir: &Path) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(dir)
        .env("NO_COLOR", "1")
        .stdin(Stdio::null())
        .output()
        .expect("spawn sortie");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-cli-harden-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(d.join("specs")).unwrap();
    std::fs::write(d.join("Cargo.toml"), "").unwrap();
    d
}

const SMALL: &str = r#"mission "small" {
  area x -10 km .. 10 km, y -10 km .. 10 km
  duration 10 min
  step 3 s
  map { fr 0.005 /km^2 }
  uav hawk {
    start (0 km, 0 km) heading 0 deg speed 144 km/h
    speed 72 km/h .. 180 km/h  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s
    guidance tps { waypoints [(5 km, 0 km)] }
  }
}
"#;

fn with_golden(path: &str) -> String {
    SMALL.replacen(
        "\n}\n",
        &format!("\n  check golden \"{path}\" within 1 m\n}}\n"),
        1,
    )
}

/// `sortie … | head -1` and `2>&1 | head -1`: the reader closes the pipe; sortie exits quietly,
/// never with a panic message or an abort (134).
#[test]
fn closed_stdout_and_stderr_exit_quietly() {
    for (args, close_stderr) in [
        (vec!["explain", "E0202"], false),
        (vec!["compile", "does/not/exist.mission"], true),
    ] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_sortie"))
            .args(&args)
            .current_dir(root())
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Close the read ends before sortie writes.
        let mut keep = None;
        if close_stderr {
            drop(child.stderr.take());
            keep = child.stdout.take();
        } else {
            drop(child.stdout.take());
        }
        let mut err = String::new();
        if let Some(mut e) = child.stderr.take() {
            let _ = e.read_to_string(&mut err);
        }
        let status = child.wait().unwrap();
        drop(keep);
        assert!(
            matches!(status.code(), Some(0..=3)),
            "{args:?}: {status:?} (134 is an abort)"
        );
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.contains("internal failure"), "{args:?}: {err}");
    }
}

#[test]
fn limits_are_set_on_the_command_line() {
    let d = scratch("limits");
    let spec = d.join("specs/long.mission");
    std::fs::write(&spec, SMALL.replace("duration 10 min", "duration 1e9 s")).unwrap();
    let (code, _, err) = sortie(&["compile", "specs/long.mission"], &d);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("E0501") && err.contains("--limit-samples"),
        "{err}"
    );
    let (code, _, err) = sortie(
        &[
            "compile",
            "specs/long.mission",
            "--limit-samples",
            "1e13",
            "--limit-memory",
            // 3.3e8 steps × 4 KiB per vehicle sample ≈ 1272 GiB
            "2T",
        ],
        &d,
    );
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = sortie(
        &["compile", "specs/long.mission", "--limit-memory", "lots"],
        &d,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is not a size"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_missing_trajectory_file_exits_3_like_a_missing_spec() {
    let d = scratch("traj");
    std::fs::write(d.join("specs/small.mission"), SMALL).unwrap();
    let (code, _, err) = sortie(
        &[
            "check",
            "specs/small.mission",
            "--trajectories",
            "nowhere/hawk.csv",
        ],
        &d,
    );
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("cannot read"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_report_that_is_an_input_is_refused() {
    let d = scratch("report");
    std::fs::write(d.join("specs/small.mission"), SMALL).unwrap();
    let (code, _, err) = sortie(
        &[
            "check",
            "specs/small.mission",
            "--report",
            "specs/small.mission",
        ],
        &d,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("is an input of this run"), "{err}");
    assert_eq!(
        std::fs::read_to_string(d.join("specs/small.mission")).unwrap(),
        SMALL
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn two_specs_blessing_one_golden_is_an_error() {
    let d = scratch("dup");
    std::fs::write(
        d.join("specs/a.mission"),
        with_golden("../golden/same.json"),
    )
    .unwrap();
    std::fs::write(
        d.join("specs/b.mission"),
        with_golden("../golden/same.json"),
    )
    .unwrap();
    let (code, _, err) = sortie(
        &["check", "--bless", "specs/a.mission", "specs/b.mission"],
        &d,
    );
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("names too"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_golden_outside_the_project_needs_allow_outside() {
    let d = scratch("outside");
    let outside = std::env::temp_dir().join(format!("sortie-outside-{}.json", std::process::id()));
    let _ = std::fs::remove_file(&outside);
    std::fs::write(
        d.join("specs/a.mission"),
        with_golden(outside.to_str().unwrap()),
    )
    .unwrap();
    let (code, out, err) = sortie(&["check", "--bless", "specs/a.mission"], &d);
    assert_ne!(code, 0, "{out}{err}");
    assert!(out.contains("P0021"), "{out}");
    assert!(!outside.exists());
    let (code, out, err) = sortie(
        &["check", "--bless", "--allow-outside", "specs/a.mission"],
        &d,
    );
    assert_eq!(code, 0, "{out}{err}");
    assert!(outside.exists());
    let _ = std::fs::remove_file(&outside);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_failed_golden_write_exits_3() {
    let d = scratch("gwrite");
    std::fs::write(d.join("golden"), "a file where the directory should be").unwrap();
    std::fs::write(d.join("specs/a.mission"), with_golden("../golden/a.json")).unwrap();
    let (code, out, err) = sortie(&["check", "--bless", "specs/a.mission"], &d);
    assert_eq!(code, 3, "{out}{err}");
    assert!(out.contains("P0020"), "{out}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The issue's NaN target: the compiler refuses its law (E0506); a recorded NaN is refused by
/// the trajectory reader; a flight never carries NaN into a verdict.
#[test]
fn the_nan_heading_law_is_refused_at_compile_time() {
    let d = scratch("nan");
    let spec = SMALL.replace(
        "  uav hawk {",
        "  target truck {\n    start (1 km, 1 km) heading 90 deg\n    speed(t) = 10 m/s\n    heading(t) = 90 deg * sqrt(1 - t / 100 s)\n  }\n  uav hawk {",
    );
    std::fs::write(d.join("specs/nan.mission"), spec).unwrap();
    let (code, _, err) = sortie(&["check", "specs/nan.mission"], &d);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("E0506") && err.contains("sqrt"), "{err}");
    let _ = std::fs::remove_dir_all(&d);
}

#[cfg(unix)]
#[test]
fn fmt_keeps_links_and_permissions_and_refuses_read_only_files() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    let d = scratch("fmt");
    let messy = SMALL.replace("  duration 10 min", "  duration   10 min");
    // A hard link: both names see the new text.
    let a = d.join("specs/a.mission");
    std::fs::write(&a, &messy).unwrap();
    std::fs::set_permissions(&a, std::fs::Permissions::from_mode(0o640)).unwrap();
    std::fs::hard_link(&a, d.join("specs/a-link.mission")).unwrap();
    let (code, _, err) = sortie(&["fmt", "specs/a.mission"], &d);
    assert_eq!(code, 0, "{err}");
    let link = std::fs::read_to_string(d.join("specs/a-link.mission")).unwrap();
    assert!(link.contains("  duration 10 min"), "{link}");
    assert_eq!(std::fs::metadata(&a).unwrap().nlink(), 2);
    assert_eq!(
        std::fs::metadata(&a).unwrap().permissions().mode() & 0o777,
        0o640
    );
    // A symlink: the target is rewritten, the link stays a link.
    let b = d.join("specs/b.mission");
    std::fs::write(&b, &messy).unwrap();
    std::os::unix::fs::symlink(&b, d.join("specs/b-link.mission")).unwrap();
    let (code, _, err) = sortie(&["fmt", "specs/b-link.mission"], &d);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::read_to_string(&b)
            .unwrap()
            .contains("  duration 10 min")
    );
    assert!(
        std::fs::symlink_metadata(d.join("specs/b-link.mission"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    // Read-only: refused, untouched.
    let c = d.join("specs/c.mission");
    std::fs::write(&c, &messy).unwrap();
    std::fs::set_permissions(&c, std::fs::Permissions::from_mode(0o444)).unwrap();
    let (code, _, err) = sortie(&["fmt", "specs/c.mission"], &d);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("read-only"), "{err}");
    assert_eq!(std::fs::read_to_string(&c).unwrap(), messy);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn stdout_write_does_not_leave_pipe_errors_unhandled() {
    // `fmt --check` over many files into a closed pipe (`| head -1`).
    let mut child = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args([
            "fmt",
            "--check",
            "specs/demo.mission",
            "specs/ch4-tps.mission",
        ])
        .current_dir(root())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    let _ = child.stderr.take().unwrap().read_to_string(&mut err);
    let status = child.wait().unwrap();
    assert!(matches!(status.code(), Some(0..=3)), "{status:?}");
    assert!(!err.contains("panicked"), "{err}");
    let _ = std::io::stdout().flush();
}

/// `run --out` writes its manifest last: a directory without one is an incomplete run, and a
/// rerun removes the old manifest before writing anything.
#[test]
fn run_out_writes_the_manifest_last() {
    let d = scratch("runout");
    std::fs::write(d.join("specs/small.mission"), SMALL).unwrap();
    std::fs::create_dir_all(d.join("out")).unwrap();
    std::fs::write(d.join("out/manifest.json"), "stale").unwrap();
    let (code, _, err) = sortie(&["run", "specs/small.mission", "--out", "out"], &d);
    assert_eq!(code, 0, "{err}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["complete"], true);
    assert_eq!(m["files"][0], "hawk.csv");
    assert!(d.join("out/hawk.csv").exists());
    let _ = std::fs::remove_dir_all(&d);
}

/// A Plan the compiler did not vet (built or edited by hand) with a target law that goes NaN at
/// 100 s: the engine stops the flight there, naming the law, instead of flying NaN positions.
#[test]
fn the_engine_stops_a_target_whose_law_goes_nan() {
    use sortie_engine::plan::{BinOp, Expr, Func, TargetMotion};
    let src = SMALL.replace(
        "  uav hawk {",
        "  target truck {\n    start (1 km, 1 km) heading 90 deg\n    speed(t) = 10 m/s\n    heading(t) = 90 deg\n  }\n  uav hawk {",
    );
    let mut plan = sortie_compiler::compile(&src).plan.expect("compiles");
    let TargetMotion::Laws { phases } = &mut plan.targets[0].motion else {
        panic!()
    };
    // heading(t) = sqrt(1 - t / 100 s)
    phases[0].heading = Expr::Call(
        Func::Sqrt,
        vec![Expr::Bin(
            BinOp::Sub,
            Box::new(Expr::Const(1.0)),
            Box::new(Expr::Bin(
                BinOp::Div,
                Box::new(Expr::Time),
                Box::new(Expr::Const(100.0)),
            )),
        )],
    );
    let e = sortie_engine::fly(&plan).expect_err("a NaN flight must not be returned");
    let text = e.to_string();
    assert!(
        text.contains("`truck`") && text.contains("heading law"),
        "{text}"
    );
    assert!(
        matches!(e, sortie_engine::EngineError::NotFinite { t_s, .. } if (100.0..=100.2).contains(&t_s)),
        "{e:?}"
    );
}
