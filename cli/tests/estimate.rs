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
        let out = Command::new(std::env::current_exe().unwrap())
            .args([
                "the_memory_estimate_bounds_the_measured_peak",
                "--exact",
                "--nocapture",
                "--test-threads=1",
            ])
            .env("SORTIE_ESTIMATE_CHILD", name)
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
        let v: Vec<f64> = line.split(' ').map(|x| x.parse().unwrap()).collect();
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

/// The stated factor: the estimate is at most this many times the measured peak.
const MAX_OVER_ESTIMATE: f64 = 8.0;
/// Below this the measured growth is allocator noise.
const FLOOR_BYTES: f64 = 8e6;
