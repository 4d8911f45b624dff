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
