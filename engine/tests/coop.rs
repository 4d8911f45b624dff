//! Ch. 8 cooperative tracking (`teams/coop.rs`, [Z] §8.1) on the [Z] §8.2.2 case.
//!
//! The Plan is `specs/ch8-coop.mission` compiled to JSON (`tests/ch8/coop_plan.json`, written by
//! `sortie compile --emit plan`): target law 8.10/8.11 with the 40 m/s cap, UAV-1 (8, −14) km,
//! UAV-2 (6, −12) km, 60°, 144 km/h, sensors 2 km / 1.5 km with σ 50 m / 100 m, link 4 km,
//! delay 1 step, initial radius 1.1 km, bounds 1.7 / 1.4 / 0.005 km, r_ca 0.25 km, the 19
//! Gaussians. Each test varies the team's mode or K_tc in Rust.
//!
//! TELR = member exposure (summary, trapezoid at h) / the target path's exposure (trapezoid over
//! the target's recorded samples, every Ts), both ∫ f dt in km⁻²·s.

use proptest::prelude::*;
use sortie_engine::fly;
use sortie_engine::plan::{CoopMode, Plan, TeamKind};

fn base() -> Plan {
    serde_json::from_str(include_str!("ch8/coop_plan.json")).expect("plan JSON")
}

fn with(mode: CoopMode, k_tc: f64) -> Plan {
    let mut p = base();
    let TeamKind::CoopTracking(ct) = &mut p.teams[0].kind else {
        panic!("coop team")
    };
    ct.mode = mode;
    ct.k_tc = k_tc;
    p
}

struct Outcome {
    telr: [f64; 2],
    /// Longest distance to the target over [300 s, end] per member.
    worst_dist_m: [f64; 2],
    final_radii: Vec<f64>,
    min_sep_m: f64,
}

fn run(p: &Plan) -> Outcome {
    let f = fly(p).expect("flies");
    let tgt = f.trajectory("convoy").unwrap();
    let mut target_exposure = 0.0;
    for w in tgt.samples.windows(2) {
        target_exposure += 0.5 * (w[0].ptem_per_km2 + w[1].ptem_per_km2) * (w[1].t_s - w[0].t_s);
    }
    let names = ["hawk", "kite"];
    let mut telr = [0.0; 2];
    let mut worst = [0.0_f64; 2];
    for (k, n) in names.iter().enumerate() {
        let s = f.summaries.iter().find(|s| s.name == *n).unwrap();
        telr[k] = s.exposure / target_exposure;
        let tr = f.trajectory(n).unwrap();
        for (a, b) in tr.samples.iter().zip(&tgt.samples) {
            if a.t_s >= 300.0 {
                worst[k] = worst[k].max((a.x_m - b.x_m).hypot(a.y_m - b.y_m));
            }
        }
    }
    let h = f.trajectory("hawk").unwrap();
    let k = f.trajectory("kite").unwrap();
    let min_sep = h
        .samples
        .iter()
        .zip(&k.samples)
        .map(|(a, b)| (a.x_m - b.x_m).hypot(a.y_m - b.y_m))
        .fold(f64::INFINITY, f64::min);
    let last = h.decisions.last().unwrap();
    let radii = last
        .factors
        .iter()
        .find(|(k, _)| k == "r_p_m")
        .map(|(_, v)| v.split(',').map(|x| x.parse().unwrap()).collect())
        .unwrap_or_default();
    eprintln!(
        "telr {:.4} + {:.4} = {:.4}; worst dist {:.0} / {:.0} m; radii {:?}; min sep {:.0} m (target exposure {:.4})",
        telr[0],
        telr[1],
        telr[0] + telr[1],
        worst[0],
        worst[1],
        radii,
        min_sep,
        target_exposure
    );
    Outcome {
        telr,
        worst_dist_m: worst,
        final_radii: radii,
        min_sep_m: min_sep,
    }
}

/// The five flights of the §4.6 claims (cooperative K_tc 0, 0.5, 1; centred; side-by-side, both
/// at K_tc 0.5), flown once per test binary; numbers printed with `--nocapture`.
struct Sweep {
    coop: [Outcome; 3],
    centred: Outcome,
    side: Outcome,
}

fn sweep() -> &'static Sweep {
    static S: std::sync::OnceLock<Sweep> = std::sync::OnceLock::new();
    S.get_or_init(|| {
        let c = [0.0, 0.5, 1.0].map(|k| {
            eprint!("cooperative K_tc {k}: ");
            run(&with(CoopMode::Cooperative, k))
        });
        eprint!("centred: ");
        let centred = run(&with(CoopMode::Centred, 0.5));
        eprint!("side-by-side: ");
        let side = run(&with(CoopMode::SideBySide, 0.5));
        Sweep {
            coop: c,
            centred,
            side,
        }
    })
}

fn total(o: &Outcome) -> f64 {
    o.telr[0] + o.telr[1]
}

/// "Keeps the target": within 3 km over [300 s, end] (the specs' `both-keep` rule).
const KEEP_M: f64 = 3000.0;

/// Claim: total TELR decreases as K_tc grows (measured 0.711, 0.663, 0.514 for 0, 0.5, 1).
#[test]
fn telr_decreases_with_k_tc() {
    let s = sweep();
    assert!(total(&s.coop[0]) > total(&s.coop[1]) && total(&s.coop[1]) > total(&s.coop[2]));
}

/// Radii always inside their bounds, for every K_tc.
#[test]
fn final_radii_stay_in_their_bounds() {
    for o in &sweep().coop {
        assert!(o.final_radii[0] >= 5.0 - 1e-9 && o.final_radii[0] <= 1700.0 + 1e-9);
        assert!(o.final_radii[1] >= 5.0 - 1e-9 && o.final_radii[1] <= 1400.0 + 1e-9);
        assert!(o.min_sep_m.is_finite());
    }
}

/// Claim: K_dc = 1 (K_tc = 0) drives both radii to the minimum (5 m).
#[test]
#[ignore = "claim K_dc = 1 → minimum radii does not hold: K_tc 0 ends at 254.1 m / 263.2 m (minimum 5 m)"]
fn k_dc_one_drives_both_radii_to_the_minimum() {
    let r = &sweep().coop[0].final_radii;
    assert!(r.iter().all(|&r| r <= 5.0 + 1e-9), "radii {r:?}");
}

/// Claim: cooperative with K_tc > 0.3 beats both non-cooperative modes on total TELR.
#[test]
#[ignore = "claim coop K_tc > 0.3 beats non-coop does not hold at K_tc 0.5: total TELR 0.663 vs centred 0.537, side-by-side 0.563 (K_tc 1: 0.514 beats both)"]
fn cooperative_beats_both_non_cooperative_modes() {
    let s = sweep();
    for o in &s.coop[1..] {
        assert!(
            total(o) < total(&s.centred) && total(o) < total(&s.side),
            "{} vs {} / {}",
            total(o),
            total(&s.centred),
            total(&s.side)
        );
    }
}

/// Claim: in the cooperative cases both UAVs keep the target (measured worst distances over
/// [300 s, end]: 1812/2116, 2018/1583, 2643/2994 m).
#[test]
fn both_uavs_keep_the_target_when_cooperating() {
    for o in &sweep().coop {
        assert!(
            o.worst_dist_m.iter().all(|&d| d <= KEEP_M),
            "{:?}",
            o.worst_dist_m
        );
    }
}

/// Claim: in both non-cooperative cases one UAV loses the target.
#[test]
#[ignore = "claim one UAV loses the target in both non-cooperative cases does not hold for centred: worst 2118 m / 1730 m ≤ 3 km (side-by-side: kite 4838 m, lost)"]
fn one_uav_loses_the_target_in_both_non_cooperative_modes() {
    let s = sweep();
    for o in [&s.centred, &s.side] {
        assert!(
            o.worst_dist_m.iter().any(|&d| d > KEEP_M),
            "{:?}",
            o.worst_dist_m
        );
    }
}

/// The part of the non-cooperative claim that holds: side-by-side loses the target.
#[test]
fn side_by_side_loses_the_target() {
    assert!(sweep().side.worst_dist_m.iter().any(|&d| d > KEEP_M));
}

#[test]
fn coop_flight_is_deterministic() {
    let p = with(CoopMode::Cooperative, 0.5);
    assert_eq!(fly(&p).unwrap(), fly(&p).unwrap());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4))]
    /// Limits: for any K_tc and step, every recorded radius stays in [min, max] and every
    /// command is inside the vehicle's speed range.
    #[test]
    fn radii_and_commands_stay_in_their_limits(k_tc in 0.0..=1.0f64, step in 5.0..60.0f64) {
        let mut p = with(CoopMode::Cooperative, k_tc);
        p.duration_s = 240.0;
        if let TeamKind::CoopTracking(ct) = &mut p.teams[0].kind { ct.radius_step_m = step; }
        let f = fly(&p).unwrap();
        for (n, hi) in [("hawk", 1700.0), ("kite", 1400.0)] {
            let tr = f.trajectory(n).unwrap();
            for d in &tr.decisions {
                prop_assert!(d.speed_cmd_mps >= 20.0 - 1e-9 && d.speed_cmd_mps <= 50.0 + 1e-9);
                if let Some((_, v)) = d.factors.iter().find(|(k, _)| k == "r_p_m") {
                    let r: Vec<f64> = v.split(',').map(|x| x.parse().unwrap()).collect();
                    prop_assert!(r[0] >= 5.0 - 1e-6 && r[0] <= 1700.0 + 1e-6);
                    prop_assert!(r[1] >= 5.0 - 1e-6 && r[1] <= 1400.0 + 1e-6);
                    let _ = hi;
                }
            }
        }
    }
}
