//! Issue #9: `sortie run --out DIR` interrupted by SIGINT or SIGTERM leaves a clearly
//! incomplete output: no temporary file, no manifest, exit 128 + signal (130 / 143). The
//! signals are real: sent with the shell's `kill` to a running `sortie` (Linux: `/proc` tells when the
//! handler is installed and the write phase has begun).
#![cfg(target_os = "linux")]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-interrupt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A mission of `targets` + 1 entities over 6 h at `step`, with `threats` Gaussian threats: with
/// 300 threats and 0.5 s its flight takes seconds (TPS, 121 candidates × 301 map terms per
/// step); with 1 threat and 1 s it flies in a fraction of a second and writes 21,601 rows per
/// entity.
fn long_mission(targets: usize, threats: usize, step: &str) -> String {
    let mut s = format!(
        "mission \"long\" {{\n  area x -100 km .. 100 km, y -100 km .. 100 km\n  duration 6 h\n  step {step}\n  map {{\n    fr 0.005 /km^2\n"
    );
    for i in 0..threats {
        s.push_str(&format!(
            "    threat a{i} gaussian {{ mean ({} km, {} km) sigma (1 km, 1 km) }}\n",
            (i * 7 % 90) as i64 - 45,
            (i * 13 % 90) as i64 - 45
        ));
    }
    s.push_str("  }\n");
    for i in 0..targets {
        s.push_str(&format!(
            "  target t{i} {{\n    start ({i} km, 0 km) heading 0 deg\n    speed(t) = 1 m/s\n    heading(t) = 0 deg\n  }}\n"
        ));
    }
    s.push_str(
        "  uav hawk {\n    start (0 km, 0 km) heading 0 deg speed 20 m/s\n    speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s\n    guidance tps { waypoints [(90 km, 90 km)]  heading points 11  speed points 11 }\n  }\n}\n",
    );
    s
}

fn spawn_run(dir: &Path, spec: &str, out: &str) -> Child {
    std::fs::write(dir.join("long.mission"), spec).unwrap();
    Command::new(env!("CARGO_BIN_EXE_sortie"))
        .args(["run", "long.mission", "--out", out])
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn sortie")
}

/// The signals `pid` catches, from `/proc/PID/status` (`SigCgt`, bit n − 1 for signal n).
fn caught(pid: u32) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    s.lines()
        .find_map(|l| l.strip_prefix("SigCgt:"))
        .and_then(|h| u64::from_str_radix(h.trim(), 16).ok())
        .unwrap_or(0)
}

/// The signal number of `INT` / `TERM`.
fn number(signal: &str) -> u32 {
    match signal {
        "INT" => 2,
        "TERM" => 15,
        _ => unreachable!("{signal}"),
    }
}

/// Whether this test process ignores signal `n` (`SigIgn`), which the `sortie` it spawns
/// inherits: tests started in the background by a non-interactive shell (`nohup … &`, a
/// script's `&`) ignore SIGINT, and `sortie` then leaves it ignored on purpose
/// (`cli/src/interrupt.rs`), so it can catch SIGTERM only.
fn ignored_here(n: u32) -> bool {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find_map(|l| l.strip_prefix("SigIgn:"))
        .and_then(|h| u64::from_str_radix(h.trim(), 16).ok())
        .is_some_and(|m| m & (1 << (n - 1)) != 0)
}

/// The mask of the signals `sortie` must catch when spawned from here: SIGINT (2) and SIGTERM
/// (15), less those inherited as ignored.
fn expected_mask() -> u64 {
    [2u32, 15]
        .into_iter()
        .filter(|&n| !ignored_here(n))
        .fold(0, |m, n| m | 1 << (n - 1))
}

/// With `signal` inherited as ignored: `sortie` keeps ignoring it (still running 300 ms after
/// it), and SIGTERM, when caught, still stops it with 143.
fn keeps_ignoring(signal: &str) {
    let d = scratch(&format!("ignored-{signal}"));
    let mut child = spawn_run(&d, &long_mission(0, 300, "0.5 s"), "out");
    wait_for_handler(child.id());
    kill(child.id(), signal);
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "SIG{signal}, ignored by the parent, stopped sortie"
    );
    if ignored_here(15) {
        child.kill().unwrap();
        let _ = child.wait();
    } else {
        kill(child.id(), "TERM");
        assert_eq!(child.wait().unwrap().code(), Some(143));
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// Wait (at most 60 s) until `pid` catches SIGINT (2) and SIGTERM (15), those of them this
/// process does not ignore ([`expected_mask`]).
fn wait_for_handler(pid: u32) {
    let start = Instant::now();
    let want = expected_mask();
    while caught(pid) & want != want {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "sortie never installed its SIGINT/SIGTERM handler"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn kill(pid: u32, signal: &str) {
    // The shell's `kill` builtin: no dependency on procps' /bin/kill.
    let st = Command::new("sh")
        .args(["-c", &format!("kill -{signal} {pid}")])
        .status()
        .expect("run sh -c kill");
    assert!(st.success());
}

/// Names in `dir` (none if it does not exist).
fn entries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|rd| {
            rd.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

fn is_temp(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp")
}

/// Interrupted while flying (before anything is written): exit 130 / 143 and no `DIR` at all.
#[test]
fn a_signal_during_the_flight_leaves_no_output() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        if ignored_here(number(signal)) {
            keeps_ignoring(signal);
            continue;
        }
        let d = scratch(&format!("fly-{signal}"));
        let child = spawn_run(&d, &long_mission(0, 300, "0.5 s"), "out");
        wait_for_handler(child.id());
        std::thread::sleep(Duration::from_millis(200));
        kill(child.id(), signal);
        let out = child.wait_with_output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(code),
            "SIG{signal}: {:?} {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(!d.join("out").exists(), "{:?}", entries(&d.join("out")));
        assert!(entries(&d).iter().all(|n| !is_temp(n)), "{:?}", entries(&d));
        let _ = std::fs::remove_dir_all(&d);
    }
}

/// Interrupted while writing: the signal is sent as soon as the first trajectory file (or its
/// temporary file) appears, with 20 more to write (each synced to disk). Whatever the moment,
/// the directory is consistent: no temporary file; either a manifest listing every file
/// (the run finished before the signal, exit 0) or none (exit 130 / 143). A previous run's
/// manifest is removed first. At least one of the attempts must be interrupted.
#[test]
fn a_signal_while_writing_leaves_no_temp_file_and_no_manifest() {
    for (signal, code) in [("INT", 130), ("TERM", 143)] {
        if ignored_here(number(signal)) {
            keeps_ignoring(signal);
            continue;
        }
        let mut interrupted = 0;
        for attempt in 0..3 {
            let d = scratch(&format!("write-{signal}-{attempt}"));
            std::fs::create_dir_all(d.join("out")).unwrap();
            std::fs::write(d.join("out/manifest.json"), "{\"complete\": true}").unwrap();
            let mut child = spawn_run(&d, &long_mission(20, 1, "1 s"), "out");
            wait_for_handler(child.id());
            let start = Instant::now();
            while !entries(&d.join("out"))
                .iter()
                .any(|n| n.ends_with(".csv") || is_temp(n))
            {
                assert!(start.elapsed() < Duration::from_secs(300), "no output");
                if child.try_wait().unwrap().is_some() {
                    break;
                }
                std::thread::sleep(Duration::from_micros(200));
            }
            kill(child.id(), signal);
            let out = child.wait_with_output().unwrap();
            let names = entries(&d.join("out"));
            assert!(
                names.iter().all(|n| !is_temp(n)),
                "temporary files left: {names:?}"
            );
            match out.status.code() {
                Some(0) => {
                    let m: serde_json::Value = serde_json::from_str(
                        &std::fs::read_to_string(d.join("out/manifest.json")).unwrap(),
                    )
                    .unwrap();
                    assert_eq!(m["files"].as_array().unwrap().len(), 21, "{m}");
                }
                Some(c) => {
                    assert_eq!(
                        c,
                        code,
                        "SIG{signal}: {}",
                        String::from_utf8_lossy(&out.stderr)
                    );
                    assert!(
                        !names.iter().any(|n| n == "manifest.json"),
                        "an interrupted run left a manifest: {names:?}"
                    );
                    assert!(names.len() < 21, "{names:?}");
                    interrupted += 1;
                }
                None => panic!(
                    "SIG{signal} killed sortie without its handler: {:?}",
                    out.status
                ),
            }
            let _ = std::fs::remove_dir_all(&d);
            if interrupted > 0 {
                break;
            }
        }
        assert!(
            interrupted > 0,
            "SIG{signal} never arrived during the write phase"
        );
    }
}
