//! Shrinking (issue 15) against a mission built so that what matters is known: 40 threats and
//! 4 vehicles, of which only threats `a`, `b` and vehicle `v0` can affect rule `clear`.
//!
//! Construction (the oracle): `v0` flies straight along y = 0 (turn rate 1e-6 deg/s) from
//! x = −9 km. `a` and `b` sit at (0, ±1.2 km) with σ = 1 km: at the origin each gives
//! e^{−0.72}/(2π) = 0.0775 /km², together 0.1549 /km² > fr = 0.1 /km², so `clear`
//! (`always ptem(v0) < fr`) fails with both and holds with either alone (their density is
//! highest at x = 0, and 0.0775 < 0.1 with margin 0.0225). The other 38 threats have σ = 0.5 km
//! and centres at |y| ≥ 7 km: on y = 0 each gives at most e^{−98}/(2π·0.25) < 1e-42 /km², so
//! all 38 together shift the margin by less than 1e-40 — they cannot decide the rule. The other
//! vehicles fly at |y| ≥ 4 km, nothing couples them to `v0` (no team, no collision within 4 km),
//! and the zones, the other rules and the checks do not enter `clear`.

use sortie_campaign::shrink::{self, Options, ShrinkError};

#[path = "common/shrink40.rs"]
mod shrink40;
use shrink40::mission;

fn names(text: &str) -> (Vec<String>, Vec<String>) {
    let ast = sortie_dsl::parse(text).ast.unwrap();
    let mut threats = Vec::new();
    let mut uavs = Vec::new();
    for item in &ast.items {
        match item {
            sortie_dsl::Item::Map(m) => {
                for e in &m.entries {
                    if let sortie_dsl::MapEntry::Threat(t) = e {
                        threats.push(t.name.node.clone());
                    }
                }
            }
            sortie_dsl::Item::Uav(u) => uavs.push(u.name.node.clone()),
            _ => {}
        }
    }
    (threats, uavs)
}

#[test]
fn shrinking_keeps_the_failure_and_only_what_matters() {
    let src = mission();
    let (threats, uavs) = names(&src);
    assert_eq!((threats.len(), uavs.len()), (40, 4));
    let s = shrink::shrink(
        &src,
        &Options {
            rule: "clear".into(),
            budget: 2000,
            origin: "shrink-40".into(),
        },
    )
    .unwrap();
    eprintln!("{}\n{}", shrink::render_text(&s, "shrink-40"), s.source);
    let (threats, uavs) = names(&s.source);
    assert_eq!(threats, ["a", "b"], "{}", s.source);
    assert_eq!(uavs, ["v0"], "{}", s.source);
    assert_eq!(
        (s.after.zones, s.after.rules, s.after.checks),
        (0, 1, 0),
        "{}",
        shrink::render_text(&s, "x")
    );
    assert_eq!((s.before.threats, s.before.vehicles), (40, 4));
    assert!(s.after.bytes * 5 < s.before.bytes, "{:?}", s.after);
    // Still failing (checked independently of the shrinker's own oracle) ...
    let plan = sortie_compiler::compile(&s.source).plan.unwrap();
    let flight = sortie_engine::fly(&plan).unwrap();
    let rule = plan.rules.iter().find(|r| r.name == "clear").unwrap();
    let v = sortie_checker::check_rule(&plan, &flight, rule);
    assert_eq!(v.outcome, sortie_checker::Outcome::Fail);
    // ... shorter: the first violation is near x = −0.5 km, ~170 s in; the duration is cut to
    // within two steps past it.
    assert!(plan.duration_s < 200.0, "{}", plan.duration_s);
    // ... and a fixed point of the formatter.
    assert_eq!(sortie_dsl::format_source(&s.source).unwrap(), s.source);
    assert!(!s.budget_spent, "{}", shrink::render_text(&s, "x"));
    assert!(
        s.source
            .starts_with("// Shrunk by `sortie shrink --rule clear` from shrink-40")
    );
    assert!(!s.source.contains("generated: 40 threats"));
}

#[test]
fn a_passing_rule_or_an_unknown_one_is_refused() {
    let src = mission();
    let opts = |r: &str| Options {
        rule: r.into(),
        budget: 10,
        origin: "x".into(),
    };
    match shrink::shrink(&src, &opts("v1-clear")) {
        Err(e @ ShrinkError::Passes { .. }) => {
            assert!(e.to_string().contains("does not fail"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    match shrink::shrink(&src, &opts("nope")) {
        Err(ShrinkError::UnknownRule { known, .. }) => {
            assert_eq!(known, ["clear", "v1-clear", "apart"])
        }
        other => panic!("{other:?}"),
    }
    let uncertain = src.replace("mean (0 km, 1.2 km)", "mean (0 km, normal(1.2 km, 100 m))");
    assert!(matches!(
        shrink::shrink(&uncertain, &opts("clear")),
        Err(ShrinkError::Uncertain(1))
    ));
}
