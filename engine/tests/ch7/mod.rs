//! Ch. 7 fixtures ([Z] §7.2) read from the shipped specs (`specs/ch7-case*.mission`, one
//! source of truth: the map, target and UAVs are the spec's Plan, never a copy), the source's
//! Table 7.2 gains for hand-computed unit tests, and the metrics TIPR / TELR / LR of §1.8.
#![allow(dead_code)]

use sortie_engine::plan::*;
use sortie_engine::{EntityKind, Flight};

pub const KM: f64 = 1000.0;

#[path = "../common/specs.rs"]
mod specs;
#[allow(unused_imports)]
pub use specs::{spec_plan, spec_text};

/// The Ch. 7 specs, in case order.
pub const CASES: [&str; 3] = ["ch7-case1", "ch7-case2", "ch7-case3"];

/// `specs/ch7-case1.mission`'s Plan (the fixtures below are parts of it).
pub fn case1() -> Plan {
    spec_plan("ch7-case1")
}

fn vehicle(p: &Plan, name: &str) -> Vehicle {
    p.vehicles
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("the spec has no vehicle {name}"))
        .clone()
}

/// The map of `specs/ch7-case1.mission` (the same 17 Gaussians in all three Ch. 7 specs):
/// fr = 0.025 /km², no fmax.
pub fn ch7_map() -> ThreatMap {
    case1().map
}

/// The case-1 target of the spec: (7.36) capped at 40 m/s, (7.37).
pub fn ch7_case1_target() -> Target {
    case1().targets[0].clone()
}

/// Table 7.2 / §2.4 gains as the source prints them (K_e = 0.0004), for the unit tests that
/// compute expected values by hand. The specs fly the same gains
/// (`ch7_spec_gains_are_the_source_s` asserts it); [`spec_params`] is what the flights use.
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

/// The gradient gains `specs/ch7-case1.mission` flies (its `new` UAV).
pub fn spec_params() -> GradientParams {
    match gradient_guidance() {
        Guidance::Gradient(g) => g.tracker,
        _ => unreachable!(),
    }
}

/// The Table 7.2 limits, as the spec's UAVs have them.
pub fn ch7_limits() -> Limits {
    vehicle(&case1(), "new").limits
}

/// A Table 7.2 case-1 UAV of the spec ((8, −14) km, 144 km/h, 60°, sensor 2 km / 50 m, §5.2
/// estimator (50)) flying `guidance`.
pub fn ch7_uav(name: &str, guidance: Guidance) -> Vehicle {
    let mut v = vehicle(&case1(), "new");
    v.name = name.into();
    v.guidance = guidance;
    v
}

/// The spec's gradient guidance (its `new` UAV).
pub fn gradient_guidance() -> Guidance {
    vehicle(&case1(), "new").guidance
}

/// The spec's point-search guidance (its `old` UAV).
pub fn point_search_guidance() -> Guidance {
    vehicle(&case1(), "old").guidance
}

/// The case-1 plan of the spec with the given UAVs (rules, checks and expectations dropped).
pub fn ch7_case1_plan(vehicles: Vec<Vehicle>) -> Plan {
    let mut p = case1();
    p.vehicles = vehicles;
    p.rules.clear();
    p.checks.clear();
    p.expectations.clear();
    p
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
    let (te, tl) = exposure_and_length(&tg.samples.to_vec());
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
