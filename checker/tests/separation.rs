//! Property tests of P0002 separation and P0003 well clear against brute force. Statements:
//! * forall small fleets on linear segments, d: the separation margin is the exact closest
//!   approach over all pairs and all segments minus d — passing or failing — with its time and
//!   pair as witness;
//! * forall relative segments: the well-clear least margin on a segment is below every point of
//!   the segment and attained up to sampling; the first negative instant has no negative point
//!   before it; the pairwise well-clear result is the least over all pairs and segments.
//!
//! Run longer with `PROPTEST_CASES=100000 cargo test -p sortie-checker --test separation`.
mod common;

use common::*;
use proptest::prelude::*;
use sortie_checker::geometry::closest_approach;
use sortie_checker::properties::separation::{well_clear_margin, well_clear_on_segment};
use sortie_checker::*;
use sortie_engine::plan::*;
use sortie_engine::trajectory::{EntityKind, Trajectory};

/// `n` vehicles, `steps` common sample times, positions anywhere in ±`spread` m.
fn fleet() -> impl Strategy<Value = (Vec<f64>, Vec<Vec<[f64; 2]>>)> {
    (
        2usize..6,
        1usize..6,
        prop_oneof![Just(500.0), Just(20_000.0)],
    )
        .prop_flat_map(|(n, steps, spread)| {
            (
                proptest::collection::vec(0.5..60.0f64, steps),
                proptest::collection::vec(
                    proptest::collection::vec(
                        (-spread..spread, -spread..spread).prop_map(|(x, y)| [x, y]),
                        steps,
                    ),
                    n,
                ),
            )
                .prop_map(|(dts, paths)| {
                    let mut t = 0.0;
                    let times = dts.iter().map(|dt| {
                        let now = t;
                        t += dt;
                        now
                    });
                    (times.collect(), paths)
                })
        })
}

fn brute_force_cpa(times: &[f64], paths: &[Vec<[f64; 2]>]) -> (f64, f64, usize, usize) {
    let mut best = (f64::INFINITY, 0.0, 0, 0);
    let steps = times.len();
    let segs = if steps == 1 { 1 } else { steps - 1 };
    for k in 0..segs {
        let k1 = if steps == 1 { k } else { k + 1 };
        for i in 0..paths.len() {
            for j in i + 1..paths.len() {
                let r0 = [
                    paths[i][k][0] - paths[j][k][0],
                    paths[i][k][1] - paths[j][k][1],
                ];
                let r1 = [
                    paths[i][k1][0] - paths[j][k1][0],
                    paths[i][k1][1] - paths[j][k1][1],
                ];
                let (s, d) = closest_approach(r0, r1);
                if d < best.0 {
                    best = (d, times[k] + s * (times[k1] - times[k]), i, j);
                }
            }
        }
    }
    best
}

fn trajectories(times: &[f64], paths: &[Vec<[f64; 2]>]) -> Vec<Trajectory> {
    paths
        .iter()
        .enumerate()
        .map(|(i, p)| Trajectory {
            entity: format!("u{i}"),
            kind: EntityKind::Vehicle,
            samples: times.iter().zip(p).map(|(t, q)| sample(*t, *q)).collect(),
            decisions: Default::default(),
        })
        .collect()
}

proptest! {
    #[test]
    fn the_separation_margin_is_the_exact_closest_approach_minus_d((times, paths) in fleet(), d in 1.0..400.0f64) {
        let n = paths.len();
        let steps = times.len();
        let mut pos = vec![[0.0; 2]; n * steps];
        for (i, p) in paths.iter().enumerate() {
            for k in 0..steps {
                pos[k * n + i] = p[k];
            }
        }
        let (best, at, bi, bj) = brute_force_cpa(&times, &paths);
        let r = pairwise_separation(Positions { n, times: &times, positions: &pos }, d);
        let w = r.worst.unwrap();
        prop_assert_eq!(w.value, best);
        // Through the whole check: the verdict carries the margin, its time and the pair.
        let vehicles = (0..n).map(|i| vehicle(&format!("u{i}"), [0.0, 0.0], 40.0, vec![])).collect();
        let mut p = plan(vehicles, vec![]);
        p.checks.push(Check { kind: CheckKind::Separation { vehicles: Selection::All, min_m: Some(d), well_clear: None }, loc: loc(2) });
        let report = check_flight(&p, &flight(trajectories(&times, &paths)), &CheckOptions::default());
        let v = &report.verdicts[0];
        let margin = v.margin.unwrap();
        prop_assert!((margin - (best - d)).abs() <= 1e-9 * best.max(1.0), "{} vs {}", margin, best - d);
        prop_assert_eq!(v.outcome, if best < d { Outcome::Fail } else { Outcome::Pass });
        let wit = v.witness.as_ref().unwrap();
        // Ties between pairs are possible only in degenerate draws; the distance is what matters.
        if wit.vehicles == [format!("u{bi}"), format!("u{bj}")] {
            prop_assert!((v.worst_s.unwrap() - at).abs() <= 1e-9 * at.max(1.0));
        }
    }

    #[test]
    fn the_well_clear_segment_minimum_is_exact(
        (x0, y0, x1, y1) in (-8000.0..8000.0f64, -8000.0..8000.0f64, -8000.0..8000.0f64, -8000.0..8000.0f64),
        dt in 1.0..120.0f64,
        (dmod, tau, hmd) in (100.0..1500.0f64, 0.0..60.0f64, 100.0..2000.0f64),
    ) {
        let wc = WellClear { dmod_m: dmod, tau_s: tau, hmd_m: hmd };
        let (r0, r1) = ([x0, y0], [x1, y1]);
        let seg = well_clear_on_segment(r0, r1, dt, &wc);
        let v = [(x1 - x0) / dt, (y1 - y0) / dt];
        let at = |s: f64| [x0 + s / dt * (x1 - x0), y0 + s / dt * (y1 - y0)];
        let k = 4000;
        let mut dense_min = f64::INFINITY;
        let mut first_neg = None;
        for q in 0..=k {
            let s = dt * q as f64 / k as f64;
            let m = well_clear_margin(at(s), v, &wc);
            prop_assert!(seg.min <= m + 1e-9 * m.abs().max(1.0), "segment min {} above {} at s = {}", seg.min, m, s);
            dense_min = dense_min.min(m);
            if m < -1e-9 && first_neg.is_none() {
                first_neg = Some(s);
            }
        }
        // Attained up to the sampling step (the margin moves at most a few closing speeds × step).
        let step = dt / k as f64;
        let slope = 4.0 * (v[0].hypot(v[1]) + 1.0) * (1.0 + tau);
        prop_assert!(dense_min - seg.min <= slope * step + 1e-6, "dense {} vs exact {}", dense_min, seg.min);
        prop_assert!(seg.at_s >= 0.0 && seg.at_s <= dt);
        if let Some(s) = first_neg {
            let f = seg.first_negative_s.unwrap();
            prop_assert!(f <= s + 1e-9, "first negative {} after a negative sample at {}", f, s);
            prop_assert!(f >= s - step - 1e-9 || well_clear_margin(at(f + 1e-9 * dt), v, &wc) < 1e-6, "first negative {} but no negative sample before {}", f, s);
        }
        if seg.min >= 0.0 {
            prop_assert!(seg.first_negative_s.is_none());
        }
    }

    #[test]
    fn pairwise_well_clear_is_the_least_over_all_pairs((times, paths) in fleet(), (dmod, tau, hmd) in (50.0..1500.0f64, 0.0..60.0f64, 50.0..2000.0f64)) {
        let wc = WellClear { dmod_m: dmod, tau_s: tau, hmd_m: hmd };
        let n = paths.len();
        let steps = times.len();
        let mut pos = vec![[0.0; 2]; n * steps];
        for (i, p) in paths.iter().enumerate() {
            for k in 0..steps {
                pos[k * n + i] = p[k];
            }
        }
        let mut best = f64::INFINITY;
        let mut first = f64::INFINITY;
        let segs = if steps == 1 { 1 } else { steps - 1 };
        for k in 0..segs {
            let k1 = if steps == 1 { k } else { k + 1 };
            for i in 0..n {
                for j in i + 1..n {
                    let r0 = [paths[i][k][0] - paths[j][k][0], paths[i][k][1] - paths[j][k][1]];
                    let r1 = [paths[i][k1][0] - paths[j][k1][0], paths[i][k1][1] - paths[j][k1][1]];
                    let s = well_clear_on_segment(r0, r1, times[k1] - times[k], &wc);
                    best = best.min(s.min);
                    if let Some(f) = s.first_negative_s {
                        first = first.min(times[k] + f);
                    }
                }
            }
        }
        let r = pairwise_well_clear(Positions { n, times: &times, positions: &pos }, &wc);
        prop_assert_eq!(r.worst.unwrap().value, best);
        prop_assert_eq!(r.first_violation.map(|f| f.t_s), first.is_finite().then_some(first));
    }
}

#[test]
fn a_far_apart_pair_passes_with_its_true_margin_time_and_pair() {
    // hawk along y = 0, kite along y = 3 km, 400 m behind at the same speed: always
    // √(400² + 3000²) m apart, far outside the 250 m broad-phase range; the margin is that
    // distance − 250 m, not a figure derived from the range.
    let hawk = straight("hawk", [0.0, 0.0], [10_000.0, 0.0], 500.0, 5.0);
    let kite = straight("kite", [-400.0, 3000.0], [9_600.0, 3000.0], 500.0, 5.0);
    let mut p = plan(
        vec![
            vehicle("hawk", [0.0, 0.0], 40.0, vec![]),
            vehicle("kite", [0.0, 0.0], 40.0, vec![]),
        ],
        vec![],
    );
    let wc = WellClear {
        dmod_m: 1000.0,
        tau_s: 35.0,
        hmd_m: 1000.0,
    };
    p.checks.push(Check {
        kind: CheckKind::Separation {
            vehicles: Selection::All,
            min_m: Some(250.0),
            well_clear: Some(wc),
        },
        loc: loc(3),
    });
    let r = check_flight(&p, &flight(vec![hawk, kite]), &CheckOptions::default());
    let sep = &r.verdicts[0];
    assert_eq!(sep.outcome, Outcome::Pass);
    let exact = 400.0f64.hypot(3000.0) - 250.0;
    assert!((sep.margin.unwrap() - exact).abs() < 1e-9, "{sep:?}");
    assert!(sep.worst_s.is_some());
    assert_eq!(sep.witness.as_ref().unwrap().vehicles, ["hawk", "kite"]);
    let wcv = &r.verdicts[1];
    assert_eq!(wcv.outcome, Outcome::Pass);
    // Parallel, same speed: not converging, so the margin is |r| − dmod.
    assert!(
        (wcv.margin.unwrap() - (400.0f64.hypot(3000.0) - 1000.0)).abs() < 1e-9,
        "{wcv:?}"
    );
    assert_eq!(wcv.witness.as_ref().unwrap().vehicles, ["hawk", "kite"]);
}
