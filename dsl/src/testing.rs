//! Test and benchmark support, not part of the language API.

use std::fmt::Write;

/// A valid mission with `threats` Gaussian threats and `uavs` UAVs flying TPS, ≈ 1 MB at
/// 10,000 / 100: the compiler benchmark's spec, also used by the dsl's parse benchmark and
/// property tests of the hand-written reader.
pub fn generated_spec(threats: usize, uavs: usize) -> String {
    let mut s = String::from(
        "mission \"bench\" {\n  seed 1\n  area x -100 km .. 100 km, y -100 km .. 100 km\n  duration 60 min\n  step 3 s\n  map {\n    fmax 0.0001 /km^2\n    fr 0.005 /km^2\n    collision radius 250 m\n",
    );
    for i in 0..threats {
        let (x, y) = ((i % 100) as f64 * 2.0 - 99.0, (i / 100) as f64 * 2.0 - 99.0);
        let _ = writeln!(
            s,
            "    threat t{i} gaussian {{ mean ({x:.1} km, {y:.1} km)  sigma ({:.2} km, 1.8 km)  rotation {} deg }}",
            1.0 + (i % 7) as f64 * 0.1,
            i % 90
        );
    }
    s.push_str("  }\n");
    for u in 0..uavs {
        let (x, y) = ((u % 10) as f64 * 10.0 - 45.0, (u / 10) as f64 * 10.0 - 45.0);
        let _ = write!(
            s,
            "  uav u{u} {{\n    start ({x} km, {y} km) heading 60 deg speed 144 km/h\n    speed 72 km/h .. 180 km/h\n    accel -2 m/s^2 .. 2 m/s^2\n    turn rate 10 deg/s\n    sensor range 2 km noise 50 m\n    guidance tps {{ waypoints [({} km, {} km) within 500 m, (0 km, 0 km)] }}\n  }}\n",
            -x, -y
        );
        let _ = writeln!(s, "  rule clear{u}: always ptem(u{u}) < fr");
    }
    s.push_str("  check separation(all) >= 250 m\n}\n");
    s
}
