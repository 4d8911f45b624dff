//! Hand-built Plans and Flights for the checker's tests.
#![allow(dead_code)]

use sortie_engine::plan::*;
use sortie_engine::trajectory::{EntityKind, Flight, Region, Sample, Trajectory};

pub fn loc(line: u32) -> SourceLoc {
    SourceLoc {
        line,
        column: 3,
        start: line * 40,
        end: line * 40 + 30,
    }
}

pub fn gaussian(name: &str, at: Vec2, sigma: f64) -> Threat {
    Threat {
        name: name.into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed { at_m: at },
            sigma: SigmaLaw::Fixed {
                sigma_m: [sigma, sigma],
            },
            rotation_rad: 0.0,
        },
        active: None,
    }
}

pub fn vehicle(name: &str, at: Vec2, vmax: f64, waypoints: Vec<Waypoint>) -> Vehicle {
    Vehicle {
        name: name.into(),
        start: StartState {
            at_m: at,
            alt_m: None,
            heading_rad: 0.0,
            speed_mps: vmax * 0.8,
        },
        limits: Limits {
            speed_min_mps: vmax * 0.4,
            speed_max_mps: vmax,
            accel_min_mps2: -2.0,
            accel_max_mps2: 2.0,
            turn_rate_radps: 0.17,
        },
        response: Response {
            heading_tau_s: 0.5,
            speed_tau_s: 0.01,
        },
        sensor: None,
        link: None,
        estimator: Estimator::Truth,
        guidance: Guidance::Tps(Waypoints {
            waypoints,
            heading_points: 9,
            speed_points: 5,
        }),
    }
}

pub fn plan(vehicles: Vec<Vehicle>, threats: Vec<Threat>) -> Plan {
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        name: "hand-built".into(),
        seed: 7,
        area: Area {
            x_min_m: -40_000.0,
            x_max_m: 40_000.0,
            y_min_m: -40_000.0,
            y_max_m: 40_000.0,
        },
        duration_s: 1000.0,
        step_s: 3.0,
        dynamics_step_s: 0.1,
        estimation_period_s: 3.0,
        map: ThreatMap {
            fmax_per_m2: Some(per_km2_to_per_m2(0.0001)),
            fr_per_m2: per_km2_to_per_m2(0.025),
            threats,
            zones: vec![],
            collision: None,
        },
        terrain: None,
        targets: vec![],
        intruders: vec![],
        vehicles,
        teams: vec![],
        predictions: vec![],
        rules: vec![],
        checks: vec![],
        expectations: vec![],
        uncertainty: Default::default(),
    }
}

pub fn sample(t: f64, p: Vec2) -> Sample {
    Sample {
        t_s: t,
        x_m: p[0],
        y_m: p[1],
        z_m: None,
        heading_rad: 0.0,
        speed_mps: 40.0,
        heading_cmd_rad: Some(0.0),
        speed_cmd_mps: Some(40.0),
        ptem_per_km2: 0.0,
        region: Region::A1,
        state: None,
        target_est_x_m: None,
        target_est_y_m: None,
    }
}

/// A straight flight from `a` to `b` over `[0, t_end]`, sampled every `dt`.
pub fn straight(name: &str, a: Vec2, b: Vec2, t_end: f64, dt: f64) -> Trajectory {
    let n = (t_end / dt).round() as usize;
    let samples = (0..=n)
        .map(|k| {
            let t = k as f64 * dt;
            let w = t / t_end;
            sample(t, [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])])
        })
        .collect();
    Trajectory {
        entity: name.into(),
        kind: EntityKind::Vehicle,
        samples,
        decisions: Default::default(),
    }
}

pub fn flight(trajectories: Vec<Trajectory>) -> Flight {
    Flight {
        mission: "hand-built".into(),
        seed: 7,
        trajectories,
        summaries: vec![],
        predictions: vec![],
        teams: vec![],
    }
}

pub fn cmp(lhs: Signal, op: CmpOp, rhs: f64, unit: Unit) -> Formula {
    Formula::Compare {
        lhs,
        op,
        rhs: Signal::Const(rhs),
        unit,
    }
}

pub fn rule(name: &str, formula: Formula, line: u32) -> Rule {
    Rule {
        name: name.into(),
        formula,
        loc: loc(line),
        vacuous_ok: false,
    }
}
