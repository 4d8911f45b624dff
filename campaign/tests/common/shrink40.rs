//! The 40-threat, 4-vehicle failing mission of `tests/shrink.rs` (its doc says why only
//! threats `a`, `b` and vehicle `v0` matter); shared with `benches/falsify.rs`.

/// The mission's text.
pub fn mission() -> String {
    let mut s = String::from(
        "// generated: 40 threats, 4 vehicles\nmission \"shrink-40\" {\n  seed 3\n  area x -12 km .. 12 km, y -12 km .. 12 km\n  duration 6 min\n  step 3 s\n  map {\n    fmax 0.0001 /km^2\n    fr 0.1 /km^2\n",
    );
    for i in 0..38 {
        // Centres on a grid at |y| in {7, 8.5, 10, 11.5} km, x in [-9, 9] km.
        let y = [7.0, 8.5, 10.0, 11.5][i % 4] * if i % 8 < 4 { 1.0 } else { -1.0 };
        let x = -9.0 + 18.0 * (i as f64 / 37.0);
        s.push_str(&format!(
            "    threat t{i} gaussian {{ mean ({x:.3} km, {y} km)  sigma (0.5 km, 0.5 km) }}\n"
        ));
        if i == 11 {
            s.push_str("    threat a gaussian { mean (0 km, 1.2 km)  sigma (1 km, 1 km) }\n");
        }
        if i == 29 {
            s.push_str("    threat b gaussian { mean (0 km, -1.2 km)  sigma (1 km, 1 km) }\n");
        }
    }
    s.push_str("    zone tower circle center (6 km, 9.5 km) radius 300 m\n");
    s.push_str("    zone mast polygon [(-6 km, -9 km), (-5 km, -9 km), (-5 km, -8 km)]\n  }\n");
    for (v, y) in [("v0", 0.0), ("v1", 4.0), ("v2", -4.0), ("v3", 5.5)] {
        s.push_str(&format!(
            "  uav {v} {{\n    start (-9 km, {y} km) heading 0 deg speed 50 m/s\n    speed 39 m/s .. 100 m/s\n    accel -10 m/s^2 .. 10 m/s^2\n    turn rate 0.000001 deg/s\n    response heading 0.5 s, speed 0.01 s\n    sensor range 2 km noise 50 m\n    estimator truth\n    guidance sch {{ waypoints [(11 km, {y} km) within 500 m] }}\n  }}\n"
        ));
    }
    s.push_str("  rule clear: always ptem(v0) < fr\n");
    s.push_str("  rule v1-clear: always ptem(v1) < fr\n");
    s.push_str("  rule apart: always dist(v0, v1) >= 250 m\n");
    s.push_str("  check separation(all) >= 250 m\n");
    s.push_str("  check no-incursion(all)\n}\n");
    s
}
