//! Ch. 7 case-1 fixtures ([Z] §7.2), built in Rust: the same map, target and UAVs as
//! `specs/ch7-case1.mission` (17 Gaussians; r1, r2, r3 are the restricted regions the target
//! crosses), and the metrics TIPR / TELR / LR of §1.8.
#![allow(dead_code)]

use sortie_engine::plan::*;
use sortie_engine::{EntityKind, Flight};

pub const KM: f64 = 1000.0;

fn g(name: &str, mean_km: [f64; 2], sigma_km: [f64; 2], rot_deg: f64) -> Threat {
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

/// The map of `specs/ch7-case1.mission`: fr = 0.025 /km², no fmax.
pub fn ch7_map() -> ThreatMap {
    let threats = vec![
        g("r1", [5.0, -7.5], [1.0, 0.9], 0.0),
        g("r2", [0.5, 1.5], [1.2, 1.0], 0.0),
        g("r3", [-8.5, 8.0], [1.1, 1.3], 0.0),
        g("r4", [-1.0, 9.5], [0.9, 0.9], 0.0),
        g("r5", [4.5, 4.5], [1.0, 1.0], 0.0),
        g("g6", [-10.0, -10.0], [2.0, 1.5], 25.0),
        g("g7", [10.0, -2.0], [1.5, 1.5], 0.0),
        g("g8", [-5.0, -5.0], [1.8, 1.4], 0.0),
        g("g9", [12.0, 10.0], [1.5, 2.0], 0.0),
        g("g10", [-12.0, 0.0], [1.3, 1.3], 0.0),
        g("g11", [9.0, 6.0], [1.0, 1.2], 0.0),
        g("g12", [-4.0, 13.0], [1.2, 1.0], 0.0),
        g("g13", [-2.0, -11.0], [1.0, 1.0], 0.0),
        g("g14", [13.0, -12.0], [1.2, 1.0], 0.0),
        g("g15", [-13.0, 13.0], [1.5, 1.5], 0.0),
        g("g16", [7.0, 12.0], [1.3, 1.1], -15.0),
        g("g17", [11.0, 2.5], [1.0, 0.8], 0.0),
    ];
    ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: per_km2_to_per_m2(0.025),
        threats,
        zones: vec![],
        collision: None,
    }
}

fn c(v: f64) -> Expr {
    Expr::Const(v)
}
fn bin(op: BinOp, a: Expr, b: Expr) -> Expr {
    Expr::Bin(op, Box::new(a), Box::new(b))
}
fn sin(a: Expr) -> Expr {
    Expr::Call(Func::Sin, vec![a])
}

/// Case-1 target: (7.36) capped at 40 m/s, (7.37).
pub fn ch7_case1_target() -> Target {
    use BinOp::*;
    let t = || Expr::Time;
    let speed = Expr::Call(
        Func::Min,
        vec![
            bin(
                Mul,
                c(1000.0),
                bin(Add, sin(bin(Mul, c(0.00002), t())), c(0.022)),
            ),
            c(40.0),
        ],
    );
    let heading = bin(
        Add,
        bin(
            Add,
            bin(Sub, c(1.7), bin(Div, t(), c(200.0))),
            bin(Pow, bin(Div, t(), c(650.0)), c(3.0)),
        ),
        bin(Mul, c(3.0), sin(bin(Mul, c(0.002), t()))),
    );
    Target {
        name: "convoy".into(),
        start_m: [7.0 * KM, -13.0 * KM],
        motion: TargetMotion::Laws {
            phases: vec![LawPhase {
                from_s: 0.0,
                speed,
                heading,
            }],
        },
    }
}

/// Table 7.2 / §2.4 gains.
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

pub fn ch7_limits() -> Limits {
    Limits {
        speed_min_mps: 20.0,
        speed_max_mps: 50.0,
        accel_min_mps2: -2.0,
        accel_max_mps2: 2.0,
        turn_rate_radps: 10f64.to_radians(),
    }
}

/// A Table 7.2 case-1 UAV: (8, −14) km, 144 km/h, 60°, sensor 2 km / 50 m, §5.2 estimator (50).
pub fn ch7_uav(name: &str, guidance: Guidance) -> Vehicle {
    Vehicle {
        name: name.into(),
        start: StartState {
            at_m: [8.0 * KM, -14.0 * KM],
            alt_m: None,
            heading_rad: 60f64.to_radians(),
            speed_mps: 40.0,
        },
        limits: ch7_limits(),
        response: Response {
            heading_tau_s: 0.5,
            speed_tau_s: 0.01,
        },
        sensor: Some(Sensor {
            range_m: 2000.0,
            noise_m: 50.0,
        }),
        link: None,
        estimator: Estimator::Position { window: 50 },
        guidance,
    }
}

pub fn gradient_guidance() -> Guidance {
    Guidance::Gradient(Gradient {
        target: "convoy".into(),
        proximity_m: 1500.0,
        tracker: ch7_params(),
    })
}

pub fn point_search_guidance() -> Guidance {
    Guidance::PointSearch(PointSearch {
        target: "convoy".into(),
        proximity_m: 1500.0,
        hdc_rad: 45f64.to_radians(),
        v_thres_mps: 4.0,
        search_points: 30,
    })
}

/// The case-1 plan with the given UAVs (1000 s, Ts = Te = 3 s, dynamics 0.1 s).
pub fn ch7_case1_plan(vehicles: Vec<Vehicle>) -> Plan {
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        name: "ch7-case1".into(),
        seed: 71,
        area: Area {
            x_min_m: -15.0 * KM,
            x_max_m: 15.0 * KM,
            y_min_m: -15.0 * KM,
            y_max_m: 15.0 * KM,
        },
        duration_s: 1000.0,
        step_s: 3.0,
        dynamics_step_s: 0.1,
        estimation_period_s: 3.0,
        map: ch7_map(),
        terrain: None,
        targets: vec![ch7_case1_target()],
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

/// §1.8 metrics of one vehicle against the (first) target.
#[derive(Debug, Clone, Copy)]
pub struct Metrics {
    /// Time in States 4/8 over the number of updates (Ch. 7 definition), if the vehicle records states.
    pub tipr_states: f64,
    /// Time with the true target within r_p / total time (the loop's proximity accumulator).
    pub tipr_distance: f64,
    pub telr: f64,
    pub lr: f64,
    pub max_f_per_km2: f64,
}

fn exposure_and_length(s: &[sortie_engine::Sample]) -> (f64, f64) {
    let mut e = 0.0;
    let mut l = 0.0;
    for w in s.windows(2) {
        e += 0.5 * (w[0].ptem_per_km2 + w[1].ptem_per_km2) * (w[1].t_s - w[0].t_s);
        l += (w[1].x_m - w[0].x_m).hypot(w[1].y_m - w[0].y_m);
    }
    (e, l)
}

pub fn metrics(f: &Flight, vehicle: &str) -> Metrics {
    let v = f.trajectories.iter().find(|t| t.entity == vehicle).unwrap();
    let tg = f
        .trajectories
        .iter()
        .find(|t| t.kind == EntityKind::Target)
        .unwrap();
    let s = f.summaries.iter().find(|s| s.name == vehicle).unwrap();
    let (te, tl) = exposure_and_length(&tg.samples);
    let n48 = v
        .decisions
        .iter()
        .filter(|d| d.state == "state-4" || d.state == "state-8")
        .count();
    Metrics {
        tipr_states: n48 as f64 / v.decisions.len() as f64,
        tipr_distance: s.time_in_proximity_s.unwrap_or(0.0) / s.end_time_s,
        telr: s.exposure / te,
        lr: s.length_m / tl,
        max_f_per_km2: v.samples.iter().map(|x| x.ptem_per_km2).fold(0.0, f64::max),
    }
}
