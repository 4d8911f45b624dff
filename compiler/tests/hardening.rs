//! Bounded work and hostile sources (issue 9): each test fails on the compiler before it.

use sortie_compiler::limits::{self, Limits, estimate};
use sortie_compiler::{Code, SourceFile, compile, compile_with};
use std::path::Path;

fn spec(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../specs")
            .join(name),
    )
    .unwrap()
}

fn codes(src: &str, limits: &Limits) -> Vec<Code> {
    compile_with(src, limits)
        .diagnostics
        .iter()
        .filter(|d| d.is_error())
        .map(|d| d.code)
        .collect()
}

#[test]
fn every_reference_spec_fits_the_default_limits_with_room() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut largest = (0.0f64, 0.0f64);
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "mission") {
            continue;
        }
        let c = compile(&std::fs::read_to_string(&p).unwrap());
        let plan = c
            .plan
            .unwrap_or_else(|| panic!("{}: {:?}", p.display(), c.diagnostics));
        let est = estimate(&plan);
        largest.0 = largest.0.max(est.samples());
        largest.1 = largest.1.max(est.bytes());
    }
    assert!(
        largest.0 < limits::DEFAULT_SAMPLES as f64 / 20.0,
        "{largest:?}"
    );
    assert!(
        largest.1 < limits::DEFAULT_MEMORY_BYTES as f64 / 4.0,
        "{largest:?}"
    );
}

#[test]
fn a_long_duration_is_refused_at_the_step_and_accepted_under_a_raised_limit() {
    let src = spec("demo.mission").replace("duration 7 min", "duration 1e9 s");
    let c = compile(&src);
    let d = c
        .diagnostics
        .iter()
        .find(|d| d.code == Code::WorkLimit)
        .expect("E0501");
    assert_eq!(&src[d.span.start..d.span.end], "3 s", "points at the step");
    assert!(d.message.contains("more than the limit"), "{}", d.message);
    assert!(d.hints.iter().any(|h| h.contains("--limit-samples")));
    let raised = Limits {
        samples: u64::MAX,
        memory_bytes: u64::MAX,
        ..Limits::default()
    };
    assert_eq!(codes(&src, &raised), []);
}

#[test]
fn many_rules_are_refused_at_the_first_rule_past_the_limit() {
    let mut src = spec("demo.mission");
    let end = src.rfind('}').unwrap();
    let rules: String = (0..2000)
        .map(|k| format!("  rule r{k}: always dist(alpha, bravo) >= 250 m\n"))
        .collect();
    src.insert_str(end, &rules);
    let small = Limits {
        samples: estimate(&compile(&spec("demo.mission")).plan.unwrap()).samples() as u64 + 100_000,
        ..Limits::default()
    };
    let c = compile_with(&src, &small);
    let d = c
        .diagnostics
        .iter()
        .find(|d| d.code == Code::WorkLimit)
        .expect("E0501");
    let at = &src[d.span.start..d.span.end];
    assert!(at.starts_with("rule r"), "{at}");
    assert!(!at.starts_with("rule r0:"), "{at}");
}

#[test]
fn a_source_past_the_limit_is_refused_unread() {
    let small = Limits {
        source_bytes: 100,
        ..Limits::default()
    };
    assert_eq!(codes(&spec("demo.mission"), &small), [Code::SourceTooLarge]);
    // `/dev/zero` stops after limit + 1 bytes instead of reading until memory runs out.
    #[cfg(unix)]
    {
        let e = SourceFile::read_limited("/dev/zero", 1 << 20).unwrap_err();
        assert!(e.contains("longer than the source limit of 1 MiB"), "{e}");
    }
}

#[test]
fn a_byte_order_mark_is_accepted() {
    let src = format!("\u{feff}{}", spec("demo.mission"));
    let c = compile(&src);
    assert!(c.plan.is_some(), "{:?}", c.diagnostics);
    let dir = std::env::temp_dir().join(format!("sortie-bom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("bom.mission");
    std::fs::write(&p, src.as_bytes()).unwrap();
    let f = SourceFile::read(p.to_str().unwrap()).unwrap();
    assert!(f.text.starts_with("// demo"), "{:?}", &f.text[..10]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_huge_polygon_is_refused_before_the_quadratic_test() {
    let n = 100_000;
    let verts: Vec<String> = (0..n)
        .map(|k| {
            let a = k as f64 / n as f64 * std::f64::consts::TAU;
            format!("({:.6} km, {:.6} km)", 5.0 * a.cos(), 5.0 * a.sin())
        })
        .collect();
    let src = spec("demo.mission").replace(
        "zone tower polygon [(-3 km, 3.5 km), (-2 km, 3.5 km), (-2 km, 4.5 km), (-3 km, 4.5 km)]",
        &format!("zone tower polygon [{}]", verts.join(", ")),
    );
    assert_eq!(codes(&src, &Limits::default()), [Code::TooManyVertices]);
}

#[test]
fn a_bearing_of_1e20_degrees_is_refused_and_the_wrap_terminates() {
    let src = spec("demo.mission").replacen(
        "start (-9 km, -2 km) heading 0 deg",
        "start (-9 km, -2 km) bearing 1e20 deg",
        1,
    );
    assert_eq!(codes(&src, &Limits::default()), [Code::Resolution]);
    // The wrap itself: one remainder, in (−π, π], for any finite input.
    let src = spec("demo.mission").replacen(
        "start (-9 km, -2 km) heading 0 deg",
        "start (-9 km, -2 km) bearing 450 deg",
        1,
    );
    let h = compile(&src).plan.unwrap().vehicles[0].start.heading_rad;
    assert!((h - 0.0).abs() < 1e-12, "{h}"); // bearing 450° = 90° = east = heading 0
}

/// `n` TPS UAVs with §8.1.4 collision avoidance (r_ca 250 m), 10 min at a 1 s step, on a
/// lattice 40 wide, `spacing_km` apart; each flies 3 km east of its start (`to_centre`: all to
/// the origin instead). No threats, so the map terms are the collision ones.
fn fleet(n: usize, spacing_km: f64, to_centre: bool, collision: bool) -> String {
    let mut s = String::from(
        "mission \"fleet\" {\n  area x -80 km .. 80 km, y -80 km .. 80 km\n  duration 10 min\n  step 1 s\n  map {\n    fr 0.005 /km^2\n",
    );
    if collision {
        s.push_str("    collision radius 250 m\n");
    }
    s.push_str("  }\n");
    for u in 0..n {
        let x = (u % 40) as f64 * spacing_km - 30.0;
        let y = (u / 40) as f64 * spacing_km - 30.0;
        let (wx, wy) = if to_centre { (0.0, 0.0) } else { (x + 3.0, y) };
        s.push_str(&format!(
            "  uav u{u} {{\n    start ({x} km, {y} km) heading 0 deg speed 30 m/s\n    speed 20 m/s .. 50 m/s  accel -2 m/s^2 .. 2 m/s^2  turn rate 10 deg/s\n    guidance tps {{ waypoints [({wx} km, {wy} km)] }}\n  }}\n"
        ));
    }
    s.push_str("}\n");
    s
}

/// Issue 16: the engine visits only the collision terms near a vehicle (a uniform grid,
/// `engine/src/world/ptem/collision.rs`), so a 1000-UAV collision mission, refused while every
/// vehicle was counted with U − 1 terms (3.4e10 samples against the 2e10 limit), now compiles;
/// and the terms the estimate counts are at least those the grid can visit at the start,
/// counted by brute force over all pairs (every mean within 2R + 1 m per axis, R = σ·√1500: the
/// grid's cells of side R around the query's square of half-width R + 1 m).
#[test]
fn a_1000_uav_collision_fleet_compiles_and_counts_what_the_grid_visits() {
    let n = 1000;
    let with = compile(&fleet(n, 1.5, false, true));
    let plan = with
        .plan
        .unwrap_or_else(|| panic!("{:?}", with.diagnostics));
    let without = compile(&fleet(n, 1.5, false, false)).plan.unwrap();
    let (a, b) = (estimate(&plan).samples(), estimate(&without).samples());
    // Same candidates per vehicle, so the difference is steps × (candidates + 1) × Σ terms.
    let steps = 601.0;
    let v = &plan.vehicles[0];
    let cand = match &v.guidance {
        sortie_plan::Guidance::Tps(w) => f64::from(w.heading_points) * f64::from(w.speed_points),
        g => panic!("{g:?}"),
    };
    let counted = (a - b) / (steps * (cand + 1.0));
    let c = plan.map.collision.unwrap();
    let sigma = sortie_plan::collision_sigma_m(plan.map.fr_per_m2, c.radius_m, c.form).unwrap();
    let reach = sigma * 1500f64.sqrt();
    let mut visited = 0usize;
    for (i, p) in plan.vehicles.iter().enumerate() {
        for (j, q) in plan.vehicles.iter().enumerate() {
            let d = [0, 1].map(|k| (p.start.at_m[k] - q.start.at_m[k]).abs());
            if i != j && d[0] <= 2.0 * reach + 1.0 && d[1] <= 2.0 * reach + 1.0 {
                visited += 1;
            }
        }
    }
    assert!(visited > 0, "the lattice is dense enough for neighbours");
    assert!(counted >= visited as f64, "{counted} < {visited}");
    // Near-linear: far from the all-pairs count (U − 1 each).
    assert!(counted < 0.1 * (n * (n - 1)) as f64, "{counted}");
}

/// The same fleet flying to one point (every corridor meets every other) is counted all-pairs,
/// and a larger one is refused as before, at the step, naming the map terms.
#[test]
fn a_converging_1000_uav_collision_fleet_is_still_refused_at_the_step() {
    let src = fleet(1000, 1.5, true, true);
    let c = compile(&src);
    let d = c
        .diagnostics
        .iter()
        .find(|d| d.code == Code::WorkLimit)
        .unwrap_or_else(|| panic!("E0501: {:?}", c.diagnostics));
    assert_eq!(&src[d.span.start..d.span.end], "1 s", "points at the step");
    let label = &d.labels[0].message;
    assert!(label.contains("× 1000 map terms"), "{label}");
    assert!(d.hints.iter().any(|h| h.contains("--limit-samples")));
}
