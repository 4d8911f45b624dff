//! The compiler's memory estimate (`compiler/src/limits.rs`, E0502) is an upper bound of what
//! flying and checking a mission really takes: peak resident memory measured by the kernel
//! (`VmHWM` of `/proc/self/status`, an oracle outside the code under test), in a fresh process
//! per spec (this test binary re-runs itself, one spec per child, so no other test's memory
//! counts). Calibration table: docs/reliability.md, "Calibration".
#![cfg(target_os = "linux")]

use std::process::Command;

/// Peak resident set of this process so far, bytes.
fn vm_hwm() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let kib: u64 = s
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmHWM");
    kib * 1024
}

/// Cheap specs whose memory is dominated by different parts of the estimate.
fn specs() -> Vec<(&'static str, String)> {
    let uav = |name: &str, y: i32| {
        format!(
            "  uav {name} {{\n    start (-95 km, {y} km) heading 0 deg speed 30 m/s\n    speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s\n    guidance tps {{ waypoints [(95 km, {y} km)] }}\n  }}\n"
        )
    };
    let head = |duration: &str, step: &str| {
        format!(
            "mission \"m\" {{\n  area x -100 km .. 100 km, y -100 km .. 100 km\n  duration {duration}\n  step {step}\n  map {{\n    fr 0.005 /km^2\n    threat a gaussian {{ mean (0 km, 3 km) sigma (1 km, 1 km) }}\n  }}\n"
        )
    };
    // Trajectories: 4 vehicles (190 km to fly at most 50 m/s: none arrives) and 8 targets over
    // 1 h at 0.5 s (7,201 samples each).
    let mut traj = head("1 h", "0.5 s");
    for i in 0..8 {
        traj.push_str(&format!(
            "  target t{i} {{\n    start ({i} km, -9 km) heading 90 deg\n    speed(t) = 1 m/s\n    heading(t) = 90 deg\n  }}\n"
        ));
    }
    for (i, y) in [-6, -2, 2, 6].into_iter().enumerate() {
        traj.push_str(&uav(&format!("u{i}"), y));
    }
    traj.push_str("  rule r: always x(u0) < 99 km\n  check separation(all) >= 100 m\n}\n");
    // Prediction: a 120 x 120 x 60 grid (864,000 voxels).
    let bb = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/bb-delivery.mission"
    ))
    .unwrap()
    .replace("cells (200, 200, 250)", "cells (120, 120, 60)")
    .lines()
    .filter(|l| !l.contains("check golden"))
    .collect::<Vec<_>>()
    .join("\n");
    vec![("trajectories", traj), ("prediction", bb)]
}

/// Re-run this test binary as a child that runs only `test` with `var=name`, and return the
/// numbers of its `MEASURED …` line (a fresh process, so no other test's memory or time counts).
fn measured_in_child(test: &str, var: &str, name: &str) -> Vec<f64> {
    let out = Command::new(std::env::current_exe().unwrap())
        .args([test, "--exact", "--nocapture", "--test-threads=1"])
        .env(var, name)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{name}: {text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line = text
        .lines()
        .find_map(|l| l.split_once("MEASURED ").map(|(_, v)| v))
        .unwrap_or_else(|| panic!("{name}: {text}"));
    line.split(' ').map(|x| x.parse().unwrap()).collect()
}

/// In the child: compile, fly and check one spec, print the estimate and the peak growth.
fn measure(src: &str) {
    let before = vm_hwm();
    let compiled = sortie_compiler::compile(src);
    let plan = compiled
        .plan
        .unwrap_or_else(|| panic!("{:?}", compiled.diagnostics));
    let estimate = sortie_compiler::limits::estimate(&plan).bytes();
    let flight = sortie_engine::fly(&plan).expect("flies");
    let report = sortie_checker::check_flight(&plan, &flight, &Default::default());
    assert!(!report.verdicts.is_empty());
    let after = vm_hwm();
    println!("\nMEASURED {estimate} {}", after.saturating_sub(before));
}

#[test]
fn the_memory_estimate_bounds_the_measured_peak() {
    if let Ok(which) = std::env::var("SORTIE_ESTIMATE_CHILD") {
        let (_, src) = specs().into_iter().find(|(n, _)| *n == which).unwrap();
        measure(&src);
        return;
    }
    for (name, _) in specs() {
        let v = measured_in_child(
            "the_memory_estimate_bounds_the_measured_peak",
            "SORTIE_ESTIMATE_CHILD",
            name,
        );
        let (estimate, peak) = (v[0], v[1]);
        eprintln!("{name}: estimate {estimate:.3e} B, measured peak growth {peak:.3e} B");
        assert!(
            peak <= estimate,
            "{name}: the estimate ({estimate:.3e} B) is below the measured peak ({peak:.3e} B)"
        );
        assert!(
            estimate <= MAX_OVER_ESTIMATE * peak.max(FLOOR_BYTES),
            "{name}: the estimate ({estimate:.3e} B) is more than {MAX_OVER_ESTIMATE}x the measured peak ({peak:.3e} B)"
        );
    }
}

/// CPU time of this process so far (user + system, all threads), seconds, from the kernel
/// (`/proc/self/stat` fields 14 and 15, in clock ticks of 1/100 s on Linux).
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").expect("/proc/self/stat");
    // The command name (field 2) may hold spaces; the fields after its closing ')' are fixed.
    let rest = &s[s.rfind(')').expect("stat") + 2..];
    let f: Vec<&str> = rest.split(' ').collect();
    let ticks: f64 = f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap();
    ticks / 100.0
}

/// Specs whose work is dominated by different strategies: TPS over 1,000 threats, the Ch. 7
/// tracker, and the Ch. 8 cooperative and non-cooperative teams (the last two were counted as
/// 64 candidates per member, and took 40–80× more time per estimated sample than TPS).
fn work_specs() -> Vec<(&'static str, String)> {
    let spec = |f: &str| {
        std::fs::read_to_string(format!("{}/../specs/{f}", env!("CARGO_MANIFEST_DIR")))
            .unwrap()
            .lines()
            .filter(|l| !l.contains("check golden"))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let mut tps = String::from(
        "mission \"t\" {\n  area x -50 km .. 50 km, y -50 km .. 50 km\n  duration 10 min\n  step 1 s\n  map {\n    fr 0.005 /km^2\n",
    );
    for i in 0..1000i64 {
        tps.push_str(&format!(
            "    threat t{i} gaussian {{ mean ({} m, {} m) sigma (1 km, 1 km) }}\n",
            (i * 7919) % 40000 - 20000,
            (i * 104729) % 40000 - 20000
        ));
    }
    tps.push_str("  }\n  uav u0 {\n    start (-45 km, 0 km) heading 0 deg speed 30 m/s\n    speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s\n    guidance tps { waypoints [(45 km, 0 km)] }\n  }\n  rule r: always x(u0) < 49 km\n}\n");
    vec![
        ("tps-1000-threats", tps),
        ("ch7-case2", spec("ch7-case2.mission")),
        ("ch8-coop", spec("ch8-coop.mission")),
        ("ch8-noncoop", spec("ch8-noncoop.mission")),
    ]
}

/// In the child: compile, fly and check one spec; print the estimated work and the CPU time.
fn measure_work(src: &str) {
    let compiled = sortie_compiler::compile(src);
    let plan = compiled
        .plan
        .unwrap_or_else(|| panic!("{:?}", compiled.diagnostics));
    let samples = sortie_compiler::limits::estimate(&plan).samples();
    let before = cpu_seconds();
    let flight = sortie_engine::fly(&plan).expect("flies");
    let report = sortie_checker::check_flight(&plan, &flight, &Default::default());
    assert!(!report.verdicts.is_empty());
    println!("\nMEASURED {samples} {}", cpu_seconds() - before);
}

/// The work estimate (E0501) is one scale of time whatever the strategy: CPU seconds per
/// estimated sample, measured by the kernel in a fresh process per spec, agree within
/// [`WORK_SPREAD`] across TPS, the Ch. 7 tracker and the Ch. 8 teams. A strategy whose work the
/// model under-counts (the Ch. 8 disk minimisations were) could otherwise run far past the
/// time the default limit stands for (docs/reliability.md, "Calibration").
#[test]
fn the_work_estimate_is_one_scale_of_time_across_strategies() {
    if let Ok(which) = std::env::var("SORTIE_WORK_CHILD") {
        let (_, src) = work_specs().into_iter().find(|(n, _)| *n == which).unwrap();
        measure_work(&src);
        return;
    }
    let mut rates = vec![];
    for (name, _) in work_specs() {
        let v = measured_in_child(
            "the_work_estimate_is_one_scale_of_time_across_strategies",
            "SORTIE_WORK_CHILD",
            name,
        );
        let per = v[1] / v[0] * 1e9;
        eprintln!(
            "{name}: estimate {:.3e} samples, {:.2} CPU s, {per:.1} s per 10^9",
            v[0], v[1]
        );
        rates.push((name, per));
    }
    let (lo, hi) = (
        rates.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap(),
        rates.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap(),
    );
    assert!(
        hi.1 <= WORK_SPREAD * lo.1,
        "{} takes {:.1} CPU s per 10^9 estimated samples, {} only {:.1}: more than {WORK_SPREAD}x apart; the estimate under-counts {}'s work",
        hi.0,
        hi.1,
        lo.0,
        lo.1,
        hi.0
    );
}

/// The stated spread of CPU time per estimated sample across strategies.
const WORK_SPREAD: f64 = 8.0;

/// The stated factor: the estimate is at most this many times the measured peak.
const MAX_OVER_ESTIMATE: f64 = 8.0;
/// Below this the measured growth is allocator noise.
const FLOOR_BYTES: f64 = 8e6;

/// The calibration table of docs/reliability.md quotes the compiler's estimate of every shipped
/// spec (read, as `tests/regressions/calibrate.sh` reads it, from the refusal of
/// `sortie compile --limit-samples 1 --limit-memory 1`). The measured columns are dated
/// measurements of that script; the estimate columns must be today's.
#[test]
fn the_calibration_table_quotes_the_current_estimates() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let doc = std::fs::read_to_string(root.join("docs/reliability.md")).expect("reliability.md");
    let mut rows = 0;
    for line in doc.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 4 {
            continue;
        }
        let name = cells[1].split(' ').next().unwrap_or("");
        let spec = root.join("specs").join(format!("{name}.mission"));
        if !spec.is_file() {
            continue;
        }
        let out = Command::new(env!("CARGO_BIN_EXE_sortie"))
            .args(["compile", "--limit-samples", "1", "--limit-memory", "1"])
            .arg(&spec)
            .output()
            .expect("sortie");
        let text = String::from_utf8_lossy(&out.stderr);
        let about = |what: &str| {
            text.lines()
                .find_map(|l| {
                    let rest = l.split("needs about ").nth(1)?;
                    rest.split_once(what).map(|(v, _)| v.trim().to_string())
                })
                .unwrap_or_else(|| panic!("no `{what}` estimate for {name}:\n{text}"))
        };
        let (work, memory) = (about("samples of work"), about("of memory"));
        assert_eq!(
            (cells[2], cells[3]),
            (work.as_str(), memory.as_str()),
            "docs/reliability.md's row for {} quotes a stale estimate",
            cells[1]
        );
        rows += 1;
    }
    let specs = std::fs::read_dir(root.join("specs"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .is_ok_and(|e| e.path().extension().is_some_and(|x| x == "mission"))
        })
        .count();
    assert_eq!(
        rows, specs,
        "docs/reliability.md's calibration table should have a row for every shipped spec"
    );
}
