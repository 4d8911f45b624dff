//! Ch. 9 fixtures ([Z] §9.1–9.2), built in Rust: the rendezvous case of
//! `specs/ch9-rendezvous.mission` (three UAVs at (8.5, 13), (−9, −5), (13, −5) km → (−4, 14) km
//! at 1000 s, T_u = 75 s, proximity 100 m, r_ca = 10 m, the Ch. 7 vehicle) and a small
//! trajectory-planning map for the virtual-target tests.
#![allow(dead_code)]

use sortie_engine::plan::*;

pub const KM: f64 = 1000.0;

pub fn gauss(name: &str, mean_km: [f64; 2], sigma_km: [f64; 2], rot_deg: f64) -> Threat {
    Threat {
        name: name.into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed {
                at_m: [mean_km[0] * KM, mean_km[1] * KM],
            },
            sigma: SigmaLaw::Fixed {
                sigma_m: [sigma_km[0] * KM, sigma_km[1] * KM],
            },
            rotation_rad: rot_deg.to_radians(),
        },
        active: None,
    }
}

/// Table 7.2 / §2.4 gains (`gains ch7`, ψ*_HDC = 45°, V_thres = 0.2·Vmin .. Vmin).
pub fn ch7_params() -> GradientParams {
    GradientParams {
        hdc_rad: 45f64.to_radians(),
        v_thres1_mps: 4.0,
        v_thres2_mps: 20.0,
        alpha_tg: 0.05,
        alpha_temp: 0.2,
        k_s: 0.5,
        k_e: 0.0004,
        k_d_towards: 10.0,
        k_d_away: 60.0,
    }
}

/// The Ch. 7 vehicle: 72–180 km/h, ±2 m/s², 10°/s.
pub fn ch7_limits() -> Limits {
    Limits {
        speed_min_mps: 20.0,
        speed_max_mps: 50.0,
        accel_min_mps2: -2.0,
        accel_max_mps2: 2.0,
        turn_rate_radps: 10f64.to_radians(),
    }
}

pub fn vt_guidance(goal_km: [f64; 2], cruise_mps: f64, proximity_m: f64) -> Guidance {
    Guidance::VirtualTarget(VirtualTarget {
        goal_m: [goal_km[0] * KM, goal_km[1] * KM],
        cruise_mps,
        proximity_m,
        tracker: ch7_params(),
    })
}

pub fn uav(
    name: &str,
    at_km: [f64; 2],
    heading_deg: f64,
    speed_mps: f64,
    guidance: Guidance,
) -> Vehicle {
    Vehicle {
        name: name.into(),
        start: StartState {
            at_m: [at_km[0] * KM, at_km[1] * KM],
            alt_m: None,
            heading_rad: heading_deg.to_radians(),
            speed_mps,
        },
        limits: ch7_limits(),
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

pub fn plan(
    name: &str,
    map: ThreatMap,
    duration_s: f64,
    vehicles: Vec<Vehicle>,
    teams: Vec<Team>,
) -> Plan {
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        name: name.into(),
        seed: 9,
        // As specs/ch9-rendezvous.mission: y to 20 km, r1's detour climbs to 18.9 km (geofence).
        area: Area {
            x_min_m: -16.0 * KM,
            x_max_m: 16.0 * KM,
            y_min_m: -16.0 * KM,
            y_max_m: 20.0 * KM,
        },
        duration_s,
        step_s: 3.0,
        dynamics_step_s: 0.1,
        estimation_period_s: 3.0,
        map,
        terrain: None,
        targets: vec![],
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

pub const RV_POINT_KM: [f64; 2] = [-4.0, 14.0];
pub const RV_TIME_S: f64 = 1000.0;
pub const RV_PROXIMITY_M: f64 = 100.0;
pub const RV_CA_M: f64 = 10.0;
/// (name, start km, heading deg, speed m/s) as in `specs/ch9-rendezvous.mission` (r2's bearing
/// 10° is heading 80°).
pub const RV_UAVS: [(&str, [f64; 2], f64, f64); 3] = [
    ("r1", [8.5, 13.0], 180.0, 20.0),
    ("r2", [-9.0, -5.0], 80.0, 20.0),
    ("r3", [13.0, -5.0], 130.0, 25.0),
];

/// The map of `specs/ch9-rendezvous.mission`: fr 0.025 /km², collision r_ca = 10 m (1-D form).
pub fn rendezvous_map() -> ThreatMap {
    ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: per_km2_to_per_m2(0.025),
        threats: vec![
            gauss("g1", [-0.6, 10.4], [0.8, 0.8], 0.0),
            gauss("g2", [-8.0, 5.0], [1.5, 1.2], 0.0),
            gauss("g3", [8.0, 4.0], [1.2, 1.5], 0.0),
            gauss("g4", [3.0, -10.0], [2.0, 1.5], 0.0),
        ],
        zones: vec![],
        collision: Some(CollisionAvoidance {
            radius_m: RV_CA_M,
            form: CollisionForm::OneD,
        }),
    }
}

pub fn rendezvous_plan() -> Plan {
    let vehicles = RV_UAVS
        .iter()
        .map(|&(n, at, h, v)| uav(n, at, h, v, vt_guidance(RV_POINT_KM, v, RV_PROXIMITY_M)))
        .collect();
    let team = Team {
        name: "meet".into(),
        members: RV_UAVS.iter().map(|u| u.0.to_string()).collect(),
        kind: TeamKind::Rendezvous(Rendezvous {
            at_m: [RV_POINT_KM[0] * KM, RV_POINT_KM[1] * KM],
            time_s: RV_TIME_S,
            proximity_m: RV_PROXIMITY_M,
            replan_s: 75.0,
            loc: None,
        }),
    };
    plan(
        "ch9-rendezvous",
        rendezvous_map(),
        1100.0,
        vehicles,
        vec![team],
    )
}
