//! The measurements behind the [D] INDECT rows of `docs/fidelity.md` (claims 48, 51, 53–57):
//! each function computes one claim's figures against an oracle written here from the source's
//! equations; `tests/standoff.rs` and `tests/cmommt.rs` assert them, `tests/estimation.rs`
//! writes the rows (the `indect` section).
#![allow(dead_code)]

use super::*;
use sortie_engine::guidance::cmommt::{bottleneck_assignment, metric_a};
use sortie_engine::guidance::standoff::{lvf, lvf_elliptical, orbit_matrix};
use sortie_engine::vehicle::{self, Limits as _};
use sortie_engine::{Flight, fly};
use std::f64::consts::PI;

// ------------------------------------------------------------------------------------------------
// Claim 48: the 500 ft / 10 s computation, flown by the engine's vehicle model
// ------------------------------------------------------------------------------------------------

/// g in ft/s² and 1 kt in ft/s, as in [D] §2.4's derived table.
pub const G_FTPS2: f64 = 32.174;
pub const KT_FPS: f64 = 1.68781;

/// D-6 written out: the distance at t between the aircraft turning at bank β from t = 0 and
/// where it would have been on the collision line (y = V t), ft.
pub fn d6_ft(v_fps: f64, bank: f64, t: f64) -> f64 {
    let r = v_fps * v_fps / (G_FTPS2 * bank.tan());
    let g = G_FTPS2 * bank.tan() / v_fps * t;
    (r - r * g.cos()).hypot(v_fps * t - r * g.sin())
}

/// The engine's vehicle ([`vehicle::step`] with its command limits, [`vehicle::Limits`]) flown
/// in ft and s at `v_fps`, with a turn rate of g tan β / V (a coordinated turn at bank β,
/// D-2), commanded to turn as hard as its limits allow from t = 0, guidance period `ts` and
/// heading response τ = `tau`; returns d(t) at t = 1, 2, …, 20 s (distance to the straight-line
/// position at the same time), ft.
pub fn engine_miss_ft(v_fps: f64, bank: f64, ts: f64, tau: f64) -> Vec<f64> {
    let limits = Limits {
        speed_min_mps: 0.5 * v_fps,
        speed_max_mps: 2.0 * v_fps,
        accel_min_mps2: -1.0,
        accel_max_mps2: 1.0,
        turn_rate_radps: G_FTPS2 * bank.tan() / v_fps,
    };
    let response = Response {
        heading_tau_s: tau,
        speed_tau_s: 0.01,
    };
    let mut s = vehicle::State {
        p: [0.0, 0.0],
        heading: PI / 2.0,
        speed: v_fps,
    };
    let h = 0.01;
    let per_update = (ts / h).round() as usize;
    let mut out = Vec::new();
    let mut cmd = vehicle::Command {
        heading: s.heading,
        speed: v_fps,
    };
    for k in 0..2000 {
        if k % per_update == 0 {
            // Turn right as far as the update's ψmax allows (the command is clamped, Eq. 4.x).
            let want = vehicle::Command {
                heading: s.heading - PI / 2.0,
                speed: v_fps,
            };
            cmd = limits.admissible(s.speed, ts).clamp(s.heading, want);
        }
        vehicle::step(&mut s, cmd, &response, h);
        let t = (k + 1) as f64 * h;
        if ((t / 1.0).round() - t / 1.0).abs() < 1e-9 {
            out.push(s.p[0].hypot(s.p[1] - v_fps * t));
        }
    }
    out
}

/// First whole second with d ≥ 500 ft.
pub fn first_second(d: &[f64]) -> Option<usize> {
    d.iter().position(|&x| x >= 500.0).map(|i| i + 1)
}

pub struct SaaMeasure {
    /// (KTAS, first whole second by D-6, by the engine with τ_ψ = 0.01 s and a guidance period
    /// of 0.1 s, by the engine with the INDECT specs' τ_ψ = 0.5 s and period 1 s). The command
    /// cone is about the *current* heading (±ψmax, Eq. 4.x), so with a lag the heading closes
    /// only 1 − e^(−Ts/τ) of each update's ψmax: the achieved rate is below the limit.
    pub rows: Vec<(f64, usize, usize, usize)>,
    /// Largest |d_engine(t) − d_D-6(t)| / d_D-6(t) over t = 5..10 s, τ = 0.01 s, 70–250 KTAS.
    pub rel_dev: f64,
}

pub fn measure_saa() -> SaaMeasure {
    let bank = 18f64.to_radians();
    let mut rows = Vec::new();
    let mut rel_dev = 0.0_f64;
    for kt in [40.0, 50.0, 70.0, 90.0, 120.0, 160.0, 200.0, 250.0] {
        let v = kt * KT_FPS;
        let analytic: Vec<f64> = (1..=20).map(|t| d6_ft(v, bank, t as f64)).collect();
        let ideal = engine_miss_ft(v, bank, 0.1, 0.01);
        let lagged = engine_miss_ft(v, bank, 1.0, 0.5);
        if kt >= 70.0 {
            for t in 4..10 {
                rel_dev = rel_dev.max((ideal[t] - analytic[t]).abs() / analytic[t]);
            }
        }
        rows.push((
            kt,
            first_second(&analytic).unwrap(),
            first_second(&ideal).unwrap(),
            first_second(&lagged).unwrap(),
        ));
    }
    SaaMeasure { rows, rel_dev }
}

// ------------------------------------------------------------------------------------------------
// Claim 51: the LVF converges to r = R from any start, with magnitude v0
// ------------------------------------------------------------------------------------------------

/// r(t) of the field's radial law, derived from D-20: p·LVF/r = −v0 (r² − R²)/(r² + R²), so
/// ṙ = −v0 (r² − R²)/(r² + R²) whatever the angle (RK4 of the scalar law, step 0.01 s).
pub fn radial_law(r0: f64, radius: f64, v0: f64, t: f64) -> f64 {
    let f = |r: f64| -v0 * (r * r - radius * radius) / (r * r + radius * radius);
    let (mut r, h) = (r0, 0.01);
    let n = (t / h).round() as usize;
    for _ in 0..n {
        let k1 = f(r);
        let k2 = f(r + 0.5 * h * k1);
        let k3 = f(r + 0.5 * h * k2);
        let k4 = f(r + h * k3);
        r += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
    r
}

/// RK4 of a planar field, step `h`, for time `t`.
fn integrate(p0: [f64; 2], t: f64, h: f64, f: impl Fn([f64; 2]) -> [f64; 2]) -> Vec<[f64; 2]> {
    let mut p = p0;
    let mut out = vec![p];
    let n = (t / h).round() as usize;
    for _ in 0..n {
        let k1 = f(p);
        let k2 = f([p[0] + 0.5 * h * k1[0], p[1] + 0.5 * h * k1[1]]);
        let k3 = f([p[0] + 0.5 * h * k2[0], p[1] + 0.5 * h * k2[1]]);
        let k4 = f([p[0] + h * k3[0], p[1] + h * k3[1]]);
        for c in 0..2 {
            p[c] += h / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c]);
        }
        out.push(p);
    }
    out
}

pub struct LvfMeasure {
    /// Starts integrated (Fig. 1: R = 5, target at the origin, v0 = 1, both β).
    pub starts: usize,
    /// Largest |‖LVF‖ − v0| / v0 over the 41 × 41 grid of Fig. 1.
    pub magnitude_dev: f64,
    /// Largest |r(t) − r_radial-law(t)| over every start and t ≤ 150 (the field's r against the
    /// derived scalar law).
    pub law_dev: f64,
    /// Largest |r − R| / R at t = 150 over every start.
    pub final_dev: f64,
    /// Starts whose angle about the target advanced with the sign of β over the last 10 s.
    pub circulation_ok: usize,
    /// Engine flights (R = 1 km, 25 m/s, INDECT vehicle): starts, largest |r − R| / R after
    /// 450 s, flights orbiting with the sign of β.
    pub flights: usize,
    pub flight_dev: f64,
    pub flight_circulation_ok: usize,
}

fn standoff_guidance(radius: f64, direction: OrbitDirection) -> Guidance {
    Guidance::Standoff(Standoff {
        target: "truck".into(),
        radius_m: radius,
        direction,
    })
}

pub fn measure_lvf() -> LvfMeasure {
    let (radius, v0) = (5.0, 1.0);
    let mut magnitude_dev = 0.0_f64;
    for i in -20..=20 {
        for j in -20..=20 {
            if let Some(f) = lvf([i as f64, j as f64], radius, 1.0, v0) {
                magnitude_dev = magnitude_dev.max((f[0].hypot(f[1]) - v0).abs() / v0);
            }
        }
    }
    let (mut starts, mut law_dev, mut final_dev, mut circulation_ok) = (0, 0.0_f64, 0.0_f64, 0);
    for beta in [1.0, -1.0] {
        for r0 in [0.25, 2.0, 4.9, 5.1, 10.0, 20.0, 50.0] {
            for k in 0..8 {
                let a = 2.0 * PI * k as f64 / 8.0 + 0.1;
                let path = integrate([r0 * a.cos(), r0 * a.sin()], 150.0, 0.01, |p| {
                    lvf(p, radius, beta, v0).unwrap_or([0.0, 0.0])
                });
                for (n, p) in path.iter().enumerate().step_by(100) {
                    let want = radial_law(r0, radius, v0, n as f64 * 0.01);
                    law_dev = law_dev.max((p[0].hypot(p[1]) - want).abs());
                }
                let last = path[path.len() - 1];
                final_dev = final_dev.max((last[0].hypot(last[1]) - radius).abs() / radius);
                let before = path[path.len() - 1001];
                let turn = (before[0] * last[1] - before[1] * last[0])
                    .atan2(before[0] * last[0] + before[1] * last[1]);
                circulation_ok += usize::from(turn * beta > 0.0);
                starts += 1;
            }
        }
    }
    // Engine flights from inside and outside, both directions.
    let r = 1000.0;
    let (mut flights, mut flight_dev, mut flight_circulation_ok) = (0, 0.0_f64, 0);
    for (start, heading, dir) in [
        ([2.0 * r, 0.0], 90.0, OrbitDirection::CounterClockwise),
        ([0.2 * r, 0.0], 0.0, OrbitDirection::CounterClockwise),
        ([-3.0 * r, 1.5 * r], -45.0, OrbitDirection::CounterClockwise),
        ([2.0 * r, 0.0], 90.0, OrbitDirection::Clockwise),
        ([0.0, -0.3 * r], 180.0, OrbitDirection::Clockwise),
        ([0.0, 4.0 * r], 0.0, OrbitDirection::Clockwise),
    ] {
        let p = plan(
            "lvf-convergence",
            900.0,
            1.0,
            vec![moving("truck", [0.0, 0.0], [0.0, 0.0], 900.0)],
            vec![uav("u", start, heading, 25.0, standoff_guidance(r, dir))],
            vec![],
        );
        let f = fly(&p).unwrap();
        let u = f.trajectory("u").unwrap();
        let mut dev = 0.0_f64;
        for s in u.samples.iter().filter(|s| s.t_s >= 450.0) {
            dev = dev.max((s.x_m.hypot(s.y_m) - r).abs() / r);
        }
        flight_dev = flight_dev.max(dev);
        let (a, b) = (
            &u.samples.at(u.samples.len() - 11),
            &u.samples.at(u.samples.len() - 1),
        );
        let turn = (a.x_m * b.y_m - a.y_m * b.x_m).atan2(a.x_m * b.x_m + a.y_m * b.y_m);
        let beta = if dir == OrbitDirection::CounterClockwise {
            1.0
        } else {
            -1.0
        };
        flight_circulation_ok += usize::from(turn * beta > 0.0);
        flights += 1;
    }
    LvfMeasure {
        starts,
        magnitude_dev,
        law_dev,
        final_dev,
        circulation_ok,
        flights,
        flight_dev,
        flight_circulation_ok,
    }
}

// ------------------------------------------------------------------------------------------------
// Claim 53: phase keeping drives the group to θ_D = 2π/n
// ------------------------------------------------------------------------------------------------

/// n UAVs of a stand-off group about a stationary target (R = 1 km, 25 m/s, k = `k`), starting
/// on the circle at the angles `start_deg`, counter-clockwise.
pub fn group_plan(k: f64, start_deg: &[f64], duration: f64) -> Plan {
    let r = 1000.0;
    let g = standoff_guidance(r, OrbitDirection::CounterClockwise);
    let names: Vec<String> = (0..start_deg.len()).map(|i| format!("m{i}")).collect();
    let vehicles = start_deg
        .iter()
        .zip(&names)
        .map(|(&a, n)| {
            let a = a.to_radians();
            uav(
                n,
                [r * a.cos(), r * a.sin()],
                a.to_degrees() + 90.0,
                25.0,
                g.clone(),
            )
        })
        .collect();
    plan(
        "phase",
        duration,
        1.0,
        vec![moving("truck", [0.0, 0.0], [0.0, 0.0], duration)],
        vehicles,
        vec![Team {
            name: "ring".into(),
            members: names,
            kind: TeamKind::StandoffGroup(StandoffGroup {
                target: "truck".into(),
                radius_m: r,
                direction: OrbitDirection::CounterClockwise,
                phase_gain: k,
            }),
        }],
    )
}

/// The gaps (rad, counter-clockwise, each member to the next one ahead) at every sample,
/// computed from the flown positions.
fn gaps(f: &Flight, n: usize) -> Vec<(f64, Vec<f64>)> {
    let tr: Vec<_> = (0..n)
        .map(|i| f.trajectory(&format!("m{i}")).unwrap())
        .collect();
    (0..tr[0].samples.len())
        .map(|k| {
            let mut phi: Vec<f64> = tr
                .iter()
                .map(|t| {
                    t.samples
                        .at(k)
                        .y_m
                        .atan2(t.samples.at(k).x_m)
                        .rem_euclid(2.0 * PI)
                })
                .collect();
            phi.sort_by(f64::total_cmp);
            let g = (0..n)
                .map(|i| {
                    if i + 1 < n {
                        phi[i + 1] - phi[i]
                    } else {
                        phi[0] + 2.0 * PI - phi[i]
                    }
                })
                .collect();
            (tr[0].samples.at(k).t_s, g)
        })
        .collect()
}

pub struct PhaseMeasure {
    /// Largest |gap − 2π/n| over the last 300 s, degrees: n = 2 (k = 0.01 s⁻¹, start 60° apart)
    /// and n = 3 (start at 0°, 40°, 100°).
    pub final_err2_deg: f64,
    pub final_err3_deg: f64,
    /// n = 2: the measured decay rate of |θ − π| in the unsaturated regime (|kR(θ − π)| < 4
    /// m/s), s⁻¹, and the rate the law predicts on the circle: θ̇ = −2k(θ − π), i.e. 2k.
    pub rate2: f64,
    pub rate2_law: f64,
}

pub fn measure_phase() -> PhaseMeasure {
    let k = 0.01;
    let f2 = fly(&group_plan(k, &[0.0, 60.0], 1500.0)).unwrap();
    let g2 = gaps(&f2, 2);
    let final_err2_deg = g2
        .iter()
        .filter(|(t, _)| *t >= 1200.0)
        .map(|(_, g)| (g[0] - PI).abs().to_degrees())
        .fold(0.0, f64::max);
    // Decay rate: a log-linear least-squares fit of e = |θ − π| where the law is linear
    // (|kR e| < 4 m/s: the speeds 25 ± 4 m/s stay inside the clipping range 20–50 m/s) and
    // e > 0.2° (above the orbit's own wobble).
    let kr = k * 1000.0;
    let pts: Vec<(f64, f64)> = g2
        .iter()
        .map(|(t, g)| (*t, (g[0] - PI).abs()))
        .filter(|(_, e)| kr * e < 4.0 && *e > 0.2f64.to_radians())
        .collect();
    let n = pts.len() as f64;
    let (st, sl) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1.ln()).sum::<f64>() / n,
    );
    let (mut num, mut den) = (0.0, 0.0);
    for (t, e) in &pts {
        num += (t - st) * (e.ln() - sl);
        den += (t - st) * (t - st);
    }
    let rate2 = -num / den;
    let f3 = fly(&group_plan(k, &[0.0, 40.0, 100.0], 1500.0)).unwrap();
    let final_err3_deg = gaps(&f3, 3)
        .iter()
        .filter(|(t, _)| *t >= 1200.0)
        .flat_map(|(_, g)| g.iter().map(|x| (x - 2.0 * PI / 3.0).abs().to_degrees()))
        .fold(0.0, f64::max);
    PhaseMeasure {
        final_err2_deg,
        final_err3_deg,
        rate2,
        rate2_law: 2.0 * k,
    }
}

// ------------------------------------------------------------------------------------------------
// Claim 54: the elliptical orbit of semi-axes σ_i + r_off
// ------------------------------------------------------------------------------------------------

pub struct EllipseMeasure {
    /// Semi-axes derived here: n_σ sqrt(λ_i) + r_off with λ_i the closed-form eigenvalues of P_p.
    pub axes: [f64; 2],
    /// Semi-axes of the integrated orbit (largest extent along each eigenvector, last lap).
    pub orbit_axes: [f64; 2],
    /// Largest |(u/a)² + (v/b)² − 1| over the last lap of every start.
    pub ellipse_dev: f64,
    pub starts: usize,
}

pub fn measure_ellipse() -> EllipseMeasure {
    // P_p with correlated axes: the 2×2 eigen-decomposition written out.
    let (pxx, pxy, pyy): (f64, f64, f64) = (4.0e4, 1.5e4, 2.0e4);
    let (n_sigma, r_off) = (2.0, 300.0);
    let tr = pxx + pyy;
    let disc = ((pxx - pyy).powi(2) / 4.0 + pxy * pxy).sqrt();
    let (l1, l2) = (tr / 2.0 + disc, tr / 2.0 - disc);
    let th = 0.5 * (2.0 * pxy).atan2(pxx - pyy); // major axis direction
    let axes = [n_sigma * l1.sqrt() + r_off, n_sigma * l2.sqrt() + r_off];
    let m = orbit_matrix(nalgebra::Matrix2::new(pxx, pxy, pxy, pyy), n_sigma, r_off);
    let (c, s) = (th.cos(), th.sin());
    let (mut ellipse_dev, mut orbit_axes, mut starts) = (0.0_f64, [0.0_f64; 2], 0);
    for (x, y) in [
        (50.0, 0.0),
        (3000.0, 0.0),
        (0.0, -2500.0),
        (-200.0, 100.0),
        (1500.0, 1500.0),
    ] {
        let path = integrate([x, y], 3000.0, 0.05, |p| {
            lvf_elliptical(p, m, 1.0, 25.0).unwrap_or([0.0, 0.0])
        });
        // The last lap: the ellipse's perimeter is below 2π·axes[0]; at 25 m/s that is < 310 s.
        let lap = (2.0 * PI * axes[0] / 25.0 / 0.05) as usize + 1;
        for p in &path[path.len() - lap..] {
            let (u, v) = (c * p[0] + s * p[1], -s * p[0] + c * p[1]);
            ellipse_dev =
                ellipse_dev.max(((u / axes[0]).powi(2) + (v / axes[1]).powi(2) - 1.0).abs());
            orbit_axes[0] = orbit_axes[0].max(u.abs());
            orbit_axes[1] = orbit_axes[1].max(v.abs());
        }
        starts += 1;
    }
    EllipseMeasure {
        axes,
        orbit_axes,
        ellipse_dev,
        starts,
    }
}

// ------------------------------------------------------------------------------------------------
// Claims 55–57: CMOMMT
// ------------------------------------------------------------------------------------------------

/// §4.2.3's case (also `tests/cmommt.rs`): robot r1 between two targets moving apart at 8 m/s,
/// r2 free 21 km away; `sensor_m` the sensing range of both.
pub fn apart(behaviour: ObservationBehaviour, duration: f64, sensor_m: f64) -> Plan {
    let g = || {
        Guidance::Cmommt(CmommtVehicle {
            team: "watch".into(),
        })
    };
    let mut p = plan(
        "cmommt-apart",
        duration,
        2.0,
        vec![
            moving("t1", [-600.0, 0.0], [-8.0, 0.0], duration),
            moving("t2", [600.0, 0.0], [8.0, 0.0], duration),
        ],
        vec![
            uav("r1", [0.0, -300.0], 90.0, 20.0, g()),
            uav("r2", [15_000.0, 15_000.0], 90.0, 20.0, g()),
        ],
        vec![Team {
            name: "watch".into(),
            members: vec!["r1".into(), "r2".into()],
            kind: TeamKind::Observation(Observation {
                targets: vec!["t1".into(), "t2".into()],
                behaviour,
                predictive_range_m: 5000.0,
            }),
        }],
    );
    for v in &mut p.vehicles {
        v.sensor = Some(Sensor {
            range_m: sensor_m,
            noise_m: 0.0,
        });
    }
    p
}

pub fn team_a(f: &Flight) -> f64 {
    f.teams.iter().find(|t| t.name == "watch").unwrap().metrics["A"]
}

/// A from the flown trajectories (the oracle of D-31): the share, over the samples t > 0, of
/// targets within some robot's sensing range, summed over the targets.
pub fn a_from_trajectories(f: &Flight, robots: &[&str], targets: &[&str], range: f64) -> f64 {
    let rs: Vec<_> = robots.iter().map(|r| f.trajectory(r).unwrap()).collect();
    let ts: Vec<_> = targets.iter().map(|t| f.trajectory(t).unwrap()).collect();
    let (mut seen, mut n) = (0.0, 0.0);
    for k in 1..ts[0].samples.len() {
        for t in &ts {
            let q = &t.samples.at(k);
            seen += f64::from(u8::from(
                rs.iter().any(|r| dist(&r.samples.at(k), q) <= range),
            ));
        }
        n += 1.0;
    }
    seen / n
}

pub struct CmommtMeasure {
    /// A of A-CMOMMT, B-CMOMMT and the assignment on the §4.2.3 case (2 km sensors, 1200 s).
    pub a: [f64; 3],
    /// A of every behaviour with 50 km sensors (every target always observed): n = 2 expected.
    pub a_full: [f64; 3],
    /// Largest |A_team − A from the trajectories| (2 km case, samples every 2 s).
    pub a_vs_samples: f64,
    /// metric_a against D-31 evaluated here on random B(t): cases, largest deviation.
    pub random_cases: usize,
    pub random_dev: f64,
    /// B-CMOMMT's free robot answered a help request; A-CMOMMT's never did.
    pub help_answered: bool,
}

pub fn measure_cmommt() -> CmommtMeasure {
    let behaviours = [
        ObservationBehaviour::ACmommt,
        ObservationBehaviour::BCmommt,
        ObservationBehaviour::Assignment,
    ];
    let flights: Vec<Flight> = behaviours
        .iter()
        .map(|&b| fly(&apart(b, 1200.0, 2000.0)).unwrap())
        .collect();
    let a = [
        team_a(&flights[0]),
        team_a(&flights[1]),
        team_a(&flights[2]),
    ];
    let mut a_vs_samples = 0.0_f64;
    for f in &flights {
        let s = a_from_trajectories(f, &["r1", "r2"], &["t1", "t2"], 2000.0);
        a_vs_samples = a_vs_samples.max((team_a(f) - s).abs());
    }
    let mut a_full = [0.0; 3];
    for (i, &b) in behaviours.iter().enumerate() {
        a_full[i] = team_a(&fly(&apart(b, 600.0, 50_000.0)).unwrap());
    }
    let help = |f: &Flight, want: bool| {
        f.trajectory("r2")
            .unwrap()
            .decisions
            .iter()
            .any(|d| d.state == "b-help")
            == want
    };
    let help_answered = help(&flights[1], true) && help(&flights[0], false);
    // D-31 on random B(t).
    let mut g = 0x9e3779b97f4a7c15u64;
    let mut next = || {
        g = g
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (g >> 33) as usize
    };
    let (mut random_cases, mut random_dev) = (0, 0.0_f64);
    for _ in 0..300 {
        let (m, n, t) = (1 + next() % 4, 1 + next() % 4, 1 + next() % 20);
        let bs: Vec<Vec<Vec<bool>>> = (0..t)
            .map(|_| {
                (0..m)
                    .map(|_| (0..n).map(|_| next() % 3 == 0).collect())
                    .collect()
            })
            .collect();
        let mut want = 0.0;
        for b in &bs {
            for j in 0..n {
                want += f64::from(u8::from(b.iter().take(m).any(|row| row[j])));
            }
        }
        want /= t as f64;
        let got = metric_a(&bs, n);
        random_dev = random_dev.max((got - want).abs());
        assert!((0.0..=n as f64).contains(&got));
        random_cases += 1;
    }
    CmommtMeasure {
        a,
        a_full,
        a_vs_samples,
        random_cases,
        random_dev,
        help_answered,
    }
}

/// The least max-distance over every injective target → robot map (brute force).
pub fn brute_force(d: &[Vec<f64>], n: usize) -> f64 {
    fn go(k: usize, n: usize, d: &[Vec<f64>], used: &mut Vec<bool>, cur: f64, best: &mut f64) {
        if k == n {
            *best = best.min(cur);
            return;
        }
        for i in 0..d.len() {
            if !used[i] {
                used[i] = true;
                go(k + 1, n, d, used, cur.max(d[i][k]), best);
                used[i] = false;
            }
        }
    }
    let mut best = f64::INFINITY;
    go(0, n, d, &mut vec![false; d.len()], 0.0, &mut best);
    best
}

pub struct BipMeasure {
    pub cases: usize,
    /// Cases where D differs from brute force, or the assignment breaks a constraint of D-33.
    pub wrong: usize,
    /// Cases with m < n refused (`None`), of those tried.
    pub infeasible_refused: usize,
    pub infeasible_cases: usize,
}

pub fn measure_bip() -> BipMeasure {
    let mut g = 0x2545f4914f6cdd1du64;
    let mut next = || {
        g = g
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (g >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut cases, mut wrong, mut infeasible_refused, mut infeasible_cases) = (0, 0, 0, 0);
    for _ in 0..1000 {
        let m = 1 + (next() * 6.0) as usize;
        let n = 1 + (next() * 6.0) as usize;
        let robots: Vec<[f64; 2]> = (0..m).map(|_| [next() * 1e4, next() * 1e4]).collect();
        let targets: Vec<[f64; 2]> = (0..n).map(|_| [next() * 1e4, next() * 1e4]).collect();
        let d: Vec<Vec<f64>> = robots
            .iter()
            .map(|r| {
                targets
                    .iter()
                    .map(|t| (r[0] - t[0]).hypot(r[1] - t[1]))
                    .collect()
            })
            .collect();
        let a = bottleneck_assignment(&d, n);
        if m < n {
            infeasible_cases += 1;
            infeasible_refused += usize::from(a.is_none());
            continue;
        }
        cases += 1;
        let Some(a) = a else {
            wrong += 1;
            continue;
        };
        let mut used = vec![false; m];
        let mut ok = a.robot_of_target.len() == n && a.d_max == brute_force(&d, n);
        for (k, &i) in a.robot_of_target.iter().enumerate() {
            ok &= i < m && !used[i] && d[i][k] <= a.d_max;
            if i < m {
                used[i] = true;
            }
        }
        wrong += usize::from(!ok);
    }
    BipMeasure {
        cases,
        wrong,
        infeasible_refused,
        infeasible_cases,
    }
}
