//! End-to-end tests of the `sortie` binary: exit codes, stdout and stderr. Every test goes
//! through [`check`], so a change of the command line edits one function.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn specs() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(root().join("specs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mission"))
        .map(|p| format!("specs/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    v.sort();
    v
}

/// What a run must show.
#[derive(Debug, Default)]
struct Expect<'a> {
    code: i32,
    stdout: &'a [&'a str],
    stderr: &'a [&'a str],
}

/// Run `sortie args…` in the workspace root (feeding `stdin` if given) and compare.
#[track_caller]
fn check(args: &[&str], stdin: Option<&str>, expect: Expect<'_>) -> (String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(args)
        .current_dir(root())
        .env("NO_COLOR", "1")
        .stdin(if stdin.is_some() {
            Stdio::piped()
        } else {
            Stdio::null()
        })
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn sortie");
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
    }
    let out = child.wait_with_output().unwrap();
    let (so, se) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    );
    let ctx = format!(
        "sortie {}\n--- stdout\n{so}\n--- stderr\n{se}",
        args.join(" ")
    );
    assert_eq!(out.status.code(), Some(expect.code), "exit code of {ctx}");
    for s in expect.stdout {
        assert!(so.contains(s), "stdout lacks {s:?}: {ctx}");
    }
    for s in expect.stderr {
        assert!(se.contains(s), "stderr lacks {s:?}: {ctx}");
    }
    (so, se)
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

#[test]
fn every_spec_compiles() {
    let files = specs();
    let mut args = vec!["compile"];
    args.extend(files.iter().map(String::as_str));
    check(
        &args,
        None,
        Expect {
            code: 0,
            stdout: &["mission \""],
            ..Default::default()
        },
    );
}

#[test]
fn emit_plan_is_si_json() {
    let (so, _) = check(
        &["compile", "--emit", "plan", "-"],
        Some(SMALL),
        Expect {
            code: 0,
            stdout: &["\"speed_mps\": 40.0"],
            ..Default::default()
        },
    );
    let v: serde_json::Value = serde_json::from_str(&so).expect("stdout is JSON");
    assert_eq!(v["map"]["fr_per_m2"].as_f64(), Some(0.005e-6));
    assert_eq!(
        v["vehicles"][0]["limits"]["speed_max_mps"].as_f64(),
        Some(50.0)
    );
}

#[test]
fn stdin_is_dash() {
    check(
        &["compile", "-"],
        Some(SMALL),
        Expect {
            code: 0,
            stdout: &["<stdin>: mission \"small\": 1 UAV"],
            ..Default::default()
        },
    );
}

#[test]
fn bad_spec_exits_2_with_line_and_column() {
    let bad = SMALL.replace("speed 72 km/h ..", "speed 72 km ..");
    check(
        &["compile", "-"],
        Some(&bad),
        Expect {
            code: 2,
            stderr: &[
                "error[E0202]",
                "<stdin>:8:11",
                "expected speed, found length",
            ],
            ..Default::default()
        },
    );
    check(
        &["compile", "-"],
        Some("mission \"x\" {"),
        Expect {
            code: 2,
            stderr: &["error[E0001]", "<stdin>:1:"],
            ..Default::default()
        },
    );
}

#[test]
fn usage_errors_exit_2() {
    check(
        &["frobnicate"],
        None,
        Expect {
            code: 2,
            stderr: &["unrecognized subcommand"],
            ..Default::default()
        },
    );
    check(
        &["compile"],
        None,
        Expect {
            code: 2,
            stderr: &["FILE"],
            ..Default::default()
        },
    );
    check(
        &["compile", "--emit", "bogus", "x"],
        None,
        Expect {
            code: 2,
            ..Default::default()
        },
    );
}

#[test]
fn unreadable_file_exits_3() {
    check(
        &["compile", "does/not/exist.mission"],
        None,
        Expect {
            code: 3,
            stderr: &["cannot read does/not/exist.mission"],
            ..Default::default()
        },
    );
}

#[test]
fn fmt_check_passes_on_specs() {
    let files = specs();
    let mut args = vec!["fmt", "--check"];
    args.extend(files.iter().map(String::as_str));
    check(
        &args,
        None,
        Expect {
            code: 0,
            ..Default::default()
        },
    );
}

#[test]
fn fmt_rewrites_and_check_reports() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-fmt");
    std::fs::create_dir_all(&dir).unwrap();
    let messy = dir.join("messy.mission");
    let ugly = SMALL.replace("  duration 10 min", "      duration   10 min");
    std::fs::write(&messy, &ugly).unwrap();
    let p = messy.to_str().unwrap();
    check(
        &["fmt", "--check", p],
        None,
        Expect {
            code: 1,
            stdout: &["would reformat", "messy.mission"],
            ..Default::default()
        },
    );
    assert_eq!(
        std::fs::read_to_string(&messy).unwrap(),
        ugly,
        "--check must not write"
    );
    check(
        &["fmt", p],
        None,
        Expect {
            code: 0,
            ..Default::default()
        },
    );
    let formatted = std::fs::read_to_string(&messy).unwrap();
    assert!(formatted.contains("\n  duration 10 min\n"), "{formatted}");
    check(
        &["fmt", "--check", p],
        None,
        Expect {
            code: 0,
            ..Default::default()
        },
    );
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".tmp")
        })
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn fmt_leaves_a_broken_file_untouched() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli-fmt-broken");
    std::fs::create_dir_all(&dir).unwrap();
    let broken = dir.join("broken.mission");
    let text = "mission \"b\" {\n  duration 10 min\n  speed 72 km/h ..\n";
    std::fs::write(&broken, text).unwrap();
    check(
        &["fmt", broken.to_str().unwrap()],
        None,
        Expect {
            code: 2,
            stderr: &["error[E0001]", "broken.mission:"],
            ..Default::default()
        },
    );
    assert_eq!(std::fs::read_to_string(&broken).unwrap(), text);
}

#[test]
fn fmt_stdin_to_stdout() {
    check(
        &["fmt", "-"],
        Some(SMALL),
        Expect {
            code: 0,
            stdout: &["mission \"small\" {"],
            ..Default::default()
        },
    );
}

#[test]
fn explain_prints_the_reference() {
    check(
        &["explain", "E0202"],
        None,
        Expect {
            code: 0,
            stdout: &["E0202", "## What it does", "## Use instead"],
            ..Default::default()
        },
    );
    check(
        &["explain", "E9999"],
        None,
        Expect {
            code: 2,
            stderr: &["unknown code `E9999`"],
            ..Default::default()
        },
    );
}

#[test]
fn no_arguments_runs_the_demo() {
    check(
        &[],
        None,
        Expect {
            code: 0,
            stdout: &["mission \"demo\""],
            ..Default::default()
        },
    );
}

#[test]
fn a_file_that_is_not_utf8_exits_2_at_its_first_invalid_byte() {
    // SMALL with a UTF-8 "ü" in its name and a Latin-1 no-break space (0xA0) on line 3: the
    // first invalid byte is at line 3, column 11, byte offset 73 (the ü is two bytes). Every
    // command that reads a spec says so and exits 2 (a bad spec), not 3 (I/O).
    let text = SMALL
        .replace("\"small\"", "\"smüll\"")
        .replace("duration 10 min", "duration@10 min");
    let mut bytes = text.into_bytes();
    let at = bytes.iter().position(|&b| b == b'@').unwrap();
    assert_eq!(at, 73);
    bytes[at] = 0xA0;
    let dir = std::env::temp_dir().join(format!("sortie-cli-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("latin1.mission");
    std::fs::write(&path, &bytes).unwrap();
    let p = path.to_str().unwrap();
    for args in [
        vec!["compile", p],
        vec!["check", p],
        vec!["run", p],
        vec!["fmt", "--check", p],
    ] {
        check(
            &args,
            None,
            Expect {
                code: 2,
                stderr: &[
                    "error[E0001]",
                    "is not valid UTF-8: byte 0xa0 at line 3, column 11 (byte offset 73)",
                    "latin1.mission:3:11",
                    "re-save it as UTF-8",
                ],
                ..Default::default()
            },
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `--emit plan` names, per uncertain value, the Plan fields a Monte Carlo run patches: each
/// pointer resolves in the emitted document to the nominal value (a·nominal + b), and the radar's
/// mean x lands in the radar threat's mean (the spec's first threat), nowhere else.
#[test]
fn emit_plan_shows_patch_locations() {
    let spec = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/demo-uncertain.mission"
    );
    let (so, _) = check(
        &["compile", "--emit", "plan", spec],
        None,
        Expect {
            code: 0,
            stdout: &["\"locations\"", "\"verified_range\""],
            ..Default::default()
        },
    );
    let v: serde_json::Value = serde_json::from_str(&so).expect("stdout is JSON");
    let values = v["uncertainty"]["values"]
        .as_array()
        .expect("uncertain values");
    assert_eq!(values.len(), 3);
    for u in values {
        let nominal = u["nominal"].as_f64().unwrap();
        let locs = u["patch"]["locations"]
            .as_array()
            .expect("patched, not lowered");
        assert!(!locs.is_empty(), "{u}");
        for l in locs {
            let at = v
                .pointer(l["pointer"].as_str().unwrap())
                .and_then(|x| x.as_f64());
            let (a, b) = (l["a"].as_f64().unwrap(), l["b"].as_f64().unwrap());
            assert_eq!(at, Some(a * nominal + b), "{l}");
        }
        let r = u["patch"]["verified_range"].as_array().unwrap();
        assert!(r[0].as_f64().unwrap() <= nominal && nominal <= r[1].as_f64().unwrap());
    }
    let radar_x = values
        .iter()
        .find(|u| u["path"] == "map.threat.radar.mean.x")
        .expect("radar mean x");
    let ptrs: Vec<&str> = radar_x["patch"]["locations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["pointer"].as_str().unwrap())
        .collect();
    assert!(
        ptrs.iter().all(|p| p.starts_with("/map/threats/0/")),
        "{ptrs:?}"
    );
}
