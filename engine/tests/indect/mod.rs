//! Shared fixtures of the [D] INDECT tests (stand-off, CMOMMT): hand-built Plans.
#![allow(dead_code)]

use sortie_engine::plan::*;

pub fn map() -> ThreatMap {
    ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: per_km2_to_per_m2(0.025),
        threats: vec![],
        zones: vec![],
        collision: None,
    }
}

/// A UAV with the Ch. 7 limits of the INDECT specs (20–50 m/s, ±2 m/s², 10°/s).
pub fn uav(name: &str, at: Vec2, heading_deg: f64, speed: f64, guidance: Guidance) -> Vehicle {
    Vehicle {
        name: name.into(),
        start: StartState {
            at_m: at,
            alt_m: None,
            heading_rad: heading_deg.to_radians(),
            speed_mps: speed,
        },
        limits: Limits {
            speed_min_mps: 20.0,
            speed_max_mps: 50.0,
            accel_min_mps2: -2.0,
            accel_max_mps2: 2.0,
            turn_rate_radps: 10f64.to_radians(),
        },
        response: Response {
            heading_tau_s: 0.5,
            speed_tau_s: 0.01,
        },
        sensor: Some(Sensor {
            range_m: 2000.0,
            noise_m: 0.0,
        }),
        link: None,
        estimator: Estimator::Truth,
        guidance,
    }
}

/// A target moving from `from` at `velocity` (m/s) for `duration` s (timed waypoints).
pub fn moving(name: &str, from: Vec2, velocity: Vec2, duration: f64) -> Target {
    Target {
        name: name.into(),
        start_m: from,
        motion: TargetMotion::Waypoints {
            points: vec![
                TimedPoint {
                    t_s: 0.0,
                    at_m: from,
                },
                TimedPoint {
                    t_s: duration,
                    at_m: [
                        from[0] + velocity[0] * duration,
                        from[1] + velocity[1] * duration,
                    ],
                },
            ],
        },
    }
}

pub fn plan(
    name: &str,
    duration: f64,
    step: f64,
    targets: Vec<Target>,
    vehicles: Vec<Vehicle>,
    teams: Vec<Team>,
) -> Plan {
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        name: name.into(),
        seed: 11,
        area: Area {
            x_min_m: -20000.0,
            x_max_m: 20000.0,
            y_min_m: -20000.0,
            y_max_m: 20000.0,
        },
        duration_s: duration,
        step_s: step,
        dynamics_step_s: 0.1,
        estimation_period_s: step,
        map: map(),
        terrain: None,
        targets,
        intruders: vec![],
        vehicles,
        teams,
        predictions: vec![],
        rules: vec![],
        checks: vec![],
        expectations: vec![],
        uncertainty: Default::default(),
    }
}

pub fn dist(a: &sortie_engine::SampleRef<'_>, b: &sortie_engine::SampleRef<'_>) -> f64 {
    (a.x_m - b.x_m).hypot(a.y_m - b.y_m)
}

pub mod claims;
