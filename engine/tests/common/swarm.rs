//! A generated swarm mission (issue 16's "U UAVs × 10 min with collision avoidance"): `n`
//! Ch. 8 vehicles (the `ch8-collision` vehicle: Ch. 9 straight-line virtual target, Ch. 7
//! gains, 25 m/s cruise) on a square lattice `spacing_m` apart, each flying 12 km east, north,
//! west or south by `(row + column) mod 4`, so neighbours cross, meet head on and fly abreast;
//! collision radius 250 m (§8.1.4, 1-D form), fr 0.025 /km², two static threats. The lattice
//! grows with `n` at a fixed spacing, so the density of vehicles (what a vehicle's collision
//! terms can reach) does not change with `n`.
#![allow(dead_code)]

use std::fmt::Write as _;

/// The mission text (`duration_s` long, guidance every 3 s, dynamics every 0.1 s).
pub fn swarm_spec(n: usize, spacing_m: f64, duration_s: f64) -> String {
    let side = (n as f64).sqrt().ceil().max(1.0) as usize;
    let extent = side as f64 * spacing_m;
    let (lo, hi) = (-20_000.0, extent + 20_000.0);
    let mut s = String::new();
    let _ = writeln!(s, "mission \"swarm-{n}\" {{");
    let _ = writeln!(s, "  seed 16");
    let _ = writeln!(s, "  area x {lo} m .. {hi} m, y {lo} m .. {hi} m");
    let _ = writeln!(s, "  duration {duration_s} s");
    let _ = writeln!(
        s,
        "  step 3 s\n  dynamics step 0.1 s\n  estimation period 3 s"
    );
    let _ = writeln!(
        s,
        "  map {{\n    fr 0.025 /km^2\n    collision radius 250 m form 1d"
    );
    let _ = writeln!(
        s,
        "    threat ne gaussian {{\n      mean ({} m, {} m)\n      sigma (1 km, 1 km)\n    }}",
        0.25 * extent,
        0.75 * extent
    );
    let _ = writeln!(
        s,
        "    threat sw gaussian {{\n      mean ({} m, {} m)\n      sigma (1 km, 0.8 km)\n    }}\n  }}",
        0.7 * extent,
        0.3 * extent
    );
    for k in 0..n {
        let (row, col) = (k / side, k % side);
        // A small deterministic jitter keeps the lattice from being exactly symmetric.
        let jx = ((k * 37) % 101) as f64 - 50.0;
        let jy = ((k * 53) % 97) as f64 - 48.0;
        let x = col as f64 * spacing_m + jx;
        let y = row as f64 * spacing_m + jy;
        let (dx, dy, hdg) = match (row + col) % 4 {
            0 => (12_000.0, 0.0, 0),
            1 => (0.0, 12_000.0, 90),
            2 => (-12_000.0, 0.0, 180),
            _ => (0.0, -12_000.0, -90),
        };
        let _ = writeln!(
            s,
            "  uav u{k} {{
    start ({x} m, {y} m) heading {hdg} deg speed 90 km/h
    speed 72 km/h .. 180 km/h
    accel -2 m/s^2 .. 2 m/s^2
    turn rate 10 deg/s
    response heading 0.5 s, speed 0.01 s
    estimator truth
    guidance virtual-target {{
      goal ({} m, {} m)
      cruise 25 m/s
      proximity 200 m
      gains ch7
      ke 0.004
      hdc 45 deg
    }}
  }}",
            x + dx,
            y + dy
        );
    }
    s.push_str("}\n");
    s
}

/// The Plan of [`swarm_spec`]. The compiler's work limit is lifted: its estimate counts every
/// vehicle's U − 1 collision terms in every map evaluation (the cost before the shared
/// collision field), so it refuses the 1000-vehicle swarm (5.2e10 samples > 2e10).
pub fn swarm_plan(n: usize, spacing_m: f64, duration_s: f64) -> sortie_engine::plan::Plan {
    let limits = sortie_compiler::Limits {
        samples: u64::MAX,
        ..Default::default()
    };
    let out = sortie_compiler::compile_with(&swarm_spec(n, spacing_m, duration_s), &limits);
    match out.plan {
        Some(p) => p,
        None => panic!("the swarm spec does not compile: {:?}", out.diagnostics),
    }
}
