//! Oracle for the patched instances (`campaign/src/patch.rs`): every run's Plan made by
//! patching the nominal Plan equals the Plan made the slow way, by writing the draws into the
//! spec and lowering it again (the compiler's own path), and a draw the compiler refuses is
//! refused with its diagnostic and the run index.

use sortie_campaign::patch::Instances;
use sortie_campaign::{Model, mc};

fn demo_uncertain() -> String {
    std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/demo-uncertain.mission"
    ))
    .unwrap()
}

/// Both ways, for `runs` runs: the same Plan (every field, bit for bit) or both refused.
fn same_both_ways(m: &Model, runs: std::ops::Range<u64>) -> (u64, u64) {
    let (mut ok, mut refused) = (0, 0);
    for run in runs {
        let fast = m.instantiate(run);
        let draws = m.draws(run);
        let slow = m.with_draws(&draws).map(|mut p| {
            p.seed = sortie_campaign::draw::run_seed(m.plan.seed, run);
            p
        });
        match (fast, slow) {
            (Ok(a), Ok(b)) => {
                assert_eq!(
                    a, b,
                    "run {run}: the patched Plan differs from the lowered one"
                );
                ok += 1;
            }
            (Err(a), Err(b)) => {
                assert_eq!(
                    format!("{:?}", a.diagnostics),
                    format!("{:?}", b.diagnostics),
                    "run {run}"
                );
                refused += 1;
            }
            (a, b) => panic!(
                "run {run}: patched {:?} vs lowered {:?}",
                a.is_ok(),
                b.is_ok()
            ),
        }
    }
    (ok, refused)
}

#[test]
fn the_demo_patches_and_every_patched_plan_equals_the_lowered_one() {
    let m = Model::new(&demo_uncertain()).unwrap();
    let Instances::Patch(p) = &m.instances else {
        panic!("the demo should patch: {:?}", m.instances);
    };
    // Each value lands in exactly one Plan field (the radar's mean x, mean y, velocity y).
    let locs: Vec<Vec<&str>> = p
        .slots
        .iter()
        .map(|s| s.locations.iter().map(|l| l.pointer.as_str()).collect())
        .collect();
    assert!(locs.iter().all(|l| l.len() == 1), "{locs:?}");
    assert_eq!(same_both_ways(&m, 0..200), (200, 0));
}

/// A start position drawn around the area's edge: the compiler refuses a start outside the
/// area, so the verified range ends at the edge; draws beyond it are made the slow way and
/// refused with the compiler's diagnostic, the others patch — and both ways agree.
#[test]
fn a_draw_past_a_limit_is_refused_with_the_compilers_diagnostic() {
    let src = demo_uncertain().replace(
        "start (-9 km, -2 km) heading 0 deg",
        "start (normal(-9.7 km, 300 m), -2 km) heading 0 deg",
    );
    let m = Model::new(&src).unwrap();
    let Instances::Patch(p) = &m.instances else {
        panic!("should patch with a verified range: {:?}", m.instances);
    };
    let start = p
        .slots
        .iter()
        .find(|s| s.locations[0].pointer == "/vehicles/0/start/at_m/0")
        .unwrap();
    assert!(
        (start.lo - -10_000.0).abs() < 1e-3,
        "the range ends at the area's edge: {}",
        start.lo
    );
    let (ok, refused) = same_both_ways(&m, 0..150);
    // P(x < -10 km) for N(-9.7 km, 0.3 km) = Φ(-1) ≈ 0.159: about 24 of 150.
    assert!(refused > 8 && refused < 45, "refused {refused}");
    assert!(ok > 100);
    // The campaign stops at the first refused run, naming it.
    let first = (0..150u64).find(|&r| m.instantiate(r).is_err()).unwrap();
    match mc::run(&m, sortie_campaign::Runs::Fixed(150), None) {
        Err(sortie_campaign::CampaignError::Instance { run, diagnostics }) => {
            assert_eq!(run, first);
            assert!(!diagnostics.is_empty());
        }
        other => panic!("expected a refused run, got {:?}", other.map(|c| c.runs)),
    }
}

/// A limit that joins two uncertain values (a window whose start and end are both uncertain
/// and may cross): every run is made the slow way.
#[test]
fn joined_limits_fall_back_to_lowering() {
    let src = demo_uncertain().replacen(
        "active 1 min .. 5 min",
        "active uniform(1 min, 4 min) .. uniform(2 min, 5 min)",
        1,
    );
    let m = Model::new(&src).unwrap();
    assert!(
        matches!(m.instances, Instances::Lower { .. }),
        "{:?}",
        m.instances
    );
    same_both_ways(&m, 0..20);
}
