//! Shared test fixtures: the Ch. 4 scenario (documented in `engine/tests/CH4_SCENARIO.md`).
#![allow(dead_code)]

use sortie_engine::plan::*;

pub const KM: f64 = 1000.0;

pub fn gauss(name: &str, mean_km: [f64; 2], sigma_km: [f64; 2]) -> Threat {
    Threat {
        name: name.into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed {
                at_m: [mean_km[0] * KM, mean_km[1] * KM],
            },
            sigma: SigmaLaw::Fixed {
                sigma_m: [sigma_km[0] * KM, sigma_km[1] * KM],
            },
            rotation_rad: 0.0,
        },
        active: None,
    }
}

/// The Ch. 4 waypoints, km.
pub const CH4_START_KM: [f64; 2] = [69.337, -23.466];
/// Start heading, degrees (along the first leg, west by 7.86° north).
pub const CH4_START_HEADING_DEG: f64 = 172.14;
/// Threat A's speed along +y, m/s.
pub const CH4_THREAT_A_SPEED_MPS: f64 = 7.5;
/// Threat A's σ, km (designed: 0.94 × B's (1.9, 1.8) km).
pub const CH4_THREAT_A_SIGMA_KM: [f64; 2] = [1.786, 1.692];
pub const CH4_WAYPOINTS_KM: [[f64; 2]; 3] = [[-27.29, -10.127], [-12.919, 3.722], [15.0, 35.0]];

pub fn ch4_map() -> ThreatMap {
    let mut threats = vec![
        Threat {
            name: "A".into(),
            kind: ThreatKind::Gaussian {
                mean: MeanLaw::Velocity {
                    at_m: [-3.0 * KM, -29.5 * KM],
                    velocity_mps: [0.0, CH4_THREAT_A_SPEED_MPS],
                },
                sigma: SigmaLaw::Fixed {
                    sigma_m: [CH4_THREAT_A_SIGMA_KM[0] * KM, CH4_THREAT_A_SIGMA_KM[1] * KM],
                },
                rotation_rad: 0.0,
            },
            active: None,
        },
        Threat {
            name: "B".into(),
            kind: ThreatKind::Gaussian {
                mean: MeanLaw::Fixed {
                    at_m: [-20.0 * KM, 0.0],
                },
                sigma: SigmaLaw::Keyframes {
                    keys: vec![
                        Keyframe {
                            t_s: 1800.0,
                            value: [1.9 * KM, 1.8 * KM],
                        },
                        Keyframe {
                            t_s: 2000.0,
                            value: [0.9 * KM, 0.8 * KM],
                        },
                        Keyframe {
                            t_s: 2200.0,
                            value: [1.9 * KM, 1.8 * KM],
                        },
                    ],
                },
                rotation_rad: 0.0,
            },
            active: None,
        },
    ];
    threats.push(gauss("S1", [15.0, -30.0], [2.0, 2.0]));
    threats.push(gauss("S2", [20.0, 0.0], [1.5, 2.0]));
    threats.push(gauss("S3", [-36.0, 14.0], [2.0, 1.5]));
    threats.push(gauss("S4", [28.0, 12.0], [1.8, 1.8]));
    ThreatMap {
        fmax_per_m2: Some(per_km2_to_per_m2(0.0001)),
        fr_per_m2: per_km2_to_per_m2(0.005),
        threats,
        zones: vec![],
        collision: None,
    }
}

pub fn ch4_waypoints() -> Waypoints {
    Waypoints {
        waypoints: CH4_WAYPOINTS_KM
            .iter()
            .map(|w| Waypoint {
                at_m: [w[0] * KM, w[1] * KM],
                proximity_m: 1000.0,
                window: None,
                loc: None,
            })
            .collect(),
        heading_points: 21,
        speed_points: 11,
    }
}

pub fn ch4_vehicle(name: &str, guidance: Guidance) -> Vehicle {
    Vehicle {
        name: name.into(),
        start: StartState {
            at_m: [CH4_START_KM[0] * KM, CH4_START_KM[1] * KM],
            alt_m: None,
            heading_rad: CH4_START_HEADING_DEG.to_radians(),
            speed_mps: 50.0,
        },
        limits: Limits {
            speed_min_mps: 39.0,
            speed_max_mps: 100.0,
            accel_min_mps2: -10.0,
            accel_max_mps2: 10.0,
            turn_rate_radps: 25f64.to_radians() / 3.0,
        },
        response: Response {
            heading_tau_s: 0.5,
            speed_tau_s: 0.01,
        },
        sensor: None,
        link: None,
        estimator: Estimator::Truth,
        guidance,
    }
}

pub fn base_plan(name: &str, map: ThreatMap, vehicles: Vec<Vehicle>) -> Plan {
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        name: name.into(),
        seed: 7,
        area: Area {
            x_min_m: -60.0 * KM,
            x_max_m: 80.0 * KM,
            y_min_m: -60.0 * KM,
            y_max_m: 60.0 * KM,
        },
        duration_s: 5000.0,
        step_s: 3.0,
        dynamics_step_s: 0.1,
        estimation_period_s: 3.0,
        map,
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

/// The Ch. 4 mission flown with one strategy ("tps", "sch" or "sim").
pub fn ch4_plan(strategy: &str) -> Plan {
    let w = ch4_waypoints();
    let g = match strategy {
        "tps" => Guidance::Tps(w),
        "sch" => Guidance::Sch(w),
        "sim" => Guidance::Sim(w),
        other => panic!("unknown strategy {other}"),
    };
    base_plan(
        &format!("ch4-{strategy}"),
        ch4_map(),
        vec![ch4_vehicle("uav", g)],
    )
}
