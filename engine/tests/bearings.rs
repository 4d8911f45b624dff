//! `estimator bearings` ([D] INDECT D2.6 §3.1) flown end to end on specs/indect-bearings.mission:
//! three stand-off UAVs triangulate the truck from their shared bearings and smooth the fixes
//! with the CV Kalman filter. Oracles written here, apart from the engine: the truck's true
//! track, and the Cramér–Rao covariance of one instant's fix computed from the true geometry
//! (Σ (I − d dᵀ)/(r σ_θ)² over the three UAVs, inverted), so the test knows how good a raw fix
//! can be without running the estimator.

#[path = "common/specs.rs"]
mod specs;

use sortie_engine::plan::{Estimator, Plan};
use sortie_engine::{EntityKind, Flight, fly};

const NOISE_DEG: f64 = 1.0;

fn truth(flight: &Flight) -> &sortie_engine::Trajectory {
    flight
        .trajectories
        .iter()
        .find(|t| t.kind == EntityKind::Target && t.entity == "truck")
        .expect("the truck's track")
}

/// RMS distance between each UAV's recorded estimate and the truck from `from_s` on, and the
/// RMS error the raw fixes of the same instants would have (the trace of the fix covariance).
fn errors(flight: &Flight, from_s: f64) -> (Vec<f64>, f64) {
    let truck = truth(flight);
    let uavs: Vec<_> = flight
        .trajectories
        .iter()
        .filter(|t| t.kind == EntityKind::Vehicle)
        .collect();
    let sigma = NOISE_DEG.to_radians();
    let mut rms = vec![];
    for u in &uavs {
        let (mut s2, mut n) = (0.0, 0);
        for (a, g) in u.samples.iter().zip(&truck.samples) {
            assert_eq!(a.t_s, g.t_s);
            if a.t_s < from_s {
                continue;
            }
            let (x, y) = (a.target_est_x_m.unwrap(), a.target_est_y_m.unwrap());
            s2 += (x - g.x_m).powi(2) + (y - g.y_m).powi(2);
            n += 1;
        }
        rms.push((s2 / n as f64).sqrt());
    }
    let (mut tr, mut n) = (0.0, 0);
    for (k, g) in truck.samples.iter().enumerate() {
        if g.t_s < from_s {
            continue;
        }
        let mut info = [[0.0; 2]; 2];
        for u in &uavs {
            let s = &u.samples.at(k);
            let (dx, dy) = (g.x_m - s.x_m, g.y_m - s.y_m);
            let r = dx.hypot(dy);
            let (cx, cy) = (dx / r, dy / r);
            let w = 1.0 / (r * sigma).powi(2);
            info[0][0] += w * (1.0 - cx * cx);
            info[0][1] -= w * cx * cy;
            info[1][1] += w * (1.0 - cy * cy);
        }
        let det = info[0][0] * info[1][1] - info[0][1] * info[0][1];
        tr += (info[0][0] + info[1][1]) / det;
        n += 1;
    }
    (rms, (tr / n as f64).sqrt())
}

#[test]
fn three_uavs_triangulate_and_the_filter_beats_a_raw_fix() {
    let plan = specs::spec_plan("indect-bearings");
    for v in &plan.vehicles {
        assert!(matches!(v.estimator, Estimator::Bearings { .. }));
    }
    let flight = fly(&plan).unwrap();
    let (rms, raw) = errors(&flight, 300.0);
    eprintln!(
        "filtered RMS error per UAV {rms:.1?} m; a raw fix's RMS error (Cramér–Rao) {raw:.1} m"
    );
    // A raw fix of three bearings at ≈ 1 km with 1° of noise: ≈ 20 m.
    assert!((10.0..40.0).contains(&raw), "raw {raw}");
    for r in &rms {
        // Claim 50 of the INDECT section, flown: the filter is better than one raw fix, and
        // the estimate is a real estimate (not the truth).
        assert!(
            *r < raw && *r > 0.5,
            "filtered {r} m against a raw fix {raw} m"
        );
    }
}

/// Control: without links each UAV has only its own bearing, never two at one instant, so no
/// fix is ever made and the estimate is the t = 0 cue predicted at constant velocity: after the
/// truck's first turn (10 min) it is far off.
#[test]
fn without_team_mates_there_is_no_fix_and_the_estimate_drifts() {
    let mut plan: Plan = specs::spec_plan("indect-bearings");
    for v in &mut plan.vehicles {
        v.link = None;
    }
    let flight = fly(&plan).unwrap();
    let (rms, _) = errors(&flight, 900.0);
    eprintln!("without links, RMS error per UAV from 15 min {rms:.0?} m");
    for r in &rms {
        assert!(*r > 1000.0, "without links the error is only {r} m");
    }
}
