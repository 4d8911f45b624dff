//! [D] §3.2 stand-off tracking (Eq. D-19–D-29 of `docs/algorithms.md`) and the §1.9.1
//! sense-and-avoid table (claim 48).
//!
//! forall p ≠ 0. ‖LVF(p)‖ = v0; r = R is the stable limit cycle; β sets the circulation; the α
//! root of D-23 gives ‖α LVF + v_t‖ = v0; two phased UAVs settle at θ_D = π. Property tests run
//! longer with `PROPTEST_CASES=10000 cargo test -p sortie-engine --test standoff`.

mod indect;

use indect::claims;
use indect::*;
use proptest::prelude::*;
use sortie_engine::guidance::standoff::{
    alpha_root, angle_to_next_ahead, lvf, lvf_elliptical, orbit_matrix,
};
use sortie_engine::plan::*;
use sortie_engine::vehicle::saa;
use sortie_engine::{Flight, fly};
use std::f64::consts::PI;

fn standoff(target: &str, radius: f64, direction: OrbitDirection) -> Guidance {
    Guidance::Standoff(Standoff {
        target: target.into(),
        radius_m: radius,
        direction,
    })
}

/// One UAV orbiting a target (stationary unless `v_t` ≠ 0) from `start`.
fn single(start: Vec2, heading_deg: f64, radius: f64, v_t: Vec2, duration: f64) -> Plan {
    plan(
        "standoff-single",
        duration,
        1.0,
        vec![moving("truck", [0.0, 0.0], v_t, duration)],
        vec![uav(
            "u",
            start,
            heading_deg,
            25.0,
            standoff("truck", radius, OrbitDirection::CounterClockwise),
        )],
        vec![],
    )
}

fn radius_error_after(f: &Flight, t0: f64, radius: f64) -> f64 {
    let (u, tg) = (f.trajectory("u").unwrap(), f.trajectory("truck").unwrap());
    u.samples
        .iter()
        .zip(&tg.samples)
        .filter(|(s, _)| s.t_s >= t0)
        .map(|(s, g)| (dist(&s, &g) - radius).abs())
        .fold(0.0, f64::max)
}

#[test]
fn at_r_0_with_beta_plus_one_the_field_is_0_v0() {
    let f = lvf([5.0, 0.0], 5.0, 1.0, 2.0).unwrap();
    assert!(f[0].abs() < 1e-12 && (f[1] - 2.0).abs() < 1e-12, "{f:?}");
    let g = lvf([5.0, 0.0], 5.0, -1.0, 2.0).unwrap();
    assert!(g[0].abs() < 1e-12 && (g[1] + 2.0).abs() < 1e-12, "{g:?}");
    assert!(lvf([0.0, 0.0], 5.0, 1.0, 2.0).is_none());
}

proptest! {
    /// forall p ≠ 0. ‖LVF(p)‖ = v0; the circulation p × LVF has the sign of β; the radial
    /// component points towards r = R (inward outside, outward inside, 0 on it).
    #[test]
    fn field_magnitude_circulation_and_attraction(x in -50.0f64..50.0, y in -50.0f64..50.0, r in 1.0f64..20.0, v0 in 1.0f64..60.0, ccw in any::<bool>()) {
        prop_assume!(x.hypot(y) > 1e-3);
        let beta = if ccw { 1.0 } else { -1.0 };
        let f = lvf([x, y], r, beta, v0).unwrap();
        prop_assert!((f[0].hypot(f[1]) - v0).abs() <= 1e-9 * v0);
        let cross = x * f[1] - y * f[0];
        prop_assert!(cross * beta > 0.0);
        let radial = x * f[0] + y * f[1];
        let rr = x.hypot(y);
        if rr > r * (1.0 + 1e-9) { prop_assert!(radial < 0.0); }
        if rr < r * (1.0 - 1e-9) { prop_assert!(radial > 0.0); }
    }

    /// forall ‖v_t‖ ≤ v0. D-23 has a root α ≥ 0 and ‖α LVF + v_t‖ = v0.
    #[test]
    fn alpha_root_makes_the_ground_speed_v0(px in -3000.0f64..3000.0, py in -3000.0f64..3000.0, vt_dir in -PI..PI, frac in 0.0f64..1.0, v0 in 15.0f64..50.0) {
        prop_assume!(px.hypot(py) > 1.0);
        let f = lvf([px, py], 1000.0, 1.0, v0).unwrap();
        let vt = [frac * v0 * vt_dir.cos(), frac * v0 * vt_dir.sin()];
        let a = alpha_root(f, vt, v0).expect("a root exists when ‖v_t‖ ≤ v0");
        prop_assert!(a >= 0.0);
        let g = [a * f[0] + vt[0], a * f[1] + vt[1]];
        prop_assert!((g[0].hypot(g[1]) - v0).abs() <= 1e-9 * v0);
    }
}

#[test]
fn alpha_root_algebra() {
    let f = [0.0, 20.0];
    // A stationary target: α = 1.
    assert!((alpha_root(f, [0.0, 0.0], 20.0).unwrap() - 1.0).abs() < 1e-12);
    // Target moving along the field at v0/2: α = 1/2 (α·20 + 10 = 20).
    assert!((alpha_root(f, [0.0, 10.0], 20.0).unwrap() - 0.5).abs() < 1e-12);
    // Against the field at v0/2: α = 3/2.
    assert!((alpha_root(f, [0.0, -10.0], 20.0).unwrap() - 1.5).abs() < 1e-12);
    // Across the field at 12 of 20: α = sqrt(400 − 144)/20 = 0.8.
    assert!((alpha_root(f, [12.0, 0.0], 20.0).unwrap() - 0.8).abs() < 1e-12);
    // Faster than the UAV and moving away along the field: no root (D-7).
    assert!(alpha_root(f, [0.0, 30.0], 20.0).is_none());
    // Faster, but against the field: both roots positive (α·20 − 30 = ±20), the larger taken.
    assert!((alpha_root(f, [0.0, -30.0], 20.0).unwrap() - 2.5).abs() < 1e-12);
}

#[test]
fn elliptical_field_circulates_on_the_ellipse() {
    let pp = nalgebra::Matrix2::new(4.0e4, 1.0e4, 1.0e4, 2.5e4);
    let m = orbit_matrix(pp, 2.0, 300.0);
    for k in 0..36 {
        let a = k as f64 * 10f64.to_radians();
        let u = nalgebra::Vector2::new(a.cos(), a.sin());
        let p = m * u;
        let f = lvf_elliptical([p[0], p[1]], m, 1.0, 25.0).unwrap();
        assert!((f[0].hypot(f[1]) - 25.0).abs() < 1e-9);
        // The ellipse's tangent at M u is M u'; the field is parallel to it.
        let tangent = m * nalgebra::Vector2::new(-a.sin(), a.cos());
        let cross = tangent[0] * f[1] - tangent[1] * f[0];
        assert!(cross.abs() < 1e-9 * tangent.norm() * 25.0, "{k}: {cross}");
        assert!(tangent[0] * f[0] + tangent[1] * f[1] > 0.0);
    }
    // Semi-axes σ_i + r_off: with P_p = diag(σ²) the ellipse passes through (2σ1 + r_off, 0).
    let m = orbit_matrix(nalgebra::Matrix2::new(100.0, 0.0, 0.0, 400.0), 2.0, 5.0);
    assert!((m[(0, 0)] - 25.0).abs() < 1e-9 && (m[(1, 1)] - 45.0).abs() < 1e-9);
}

#[test]
fn a_uav_started_at_2r_converges_to_the_circle() {
    let r = 1000.0;
    let f = fly(&single([2.0 * r, 0.0], 90.0, r, [0.0, 0.0], 900.0)).unwrap();
    let e = radius_error_after(&f, 450.0, r);
    assert!(e < 0.05 * r, "|r − R| = {e} m after 450 s");
    // Counter-clockwise: the angle about the target increases.
    let u = f.trajectory("u").unwrap();
    let phi = |s: &sortie_engine::SampleRef<'_>| s.y_m.atan2(s.x_m);
    let (a, b) = (&u.samples.at(600), &u.samples.at(601));
    assert!((phi(b) - phi(a)).sin() > 0.0);
}

#[test]
fn a_uav_started_inside_converges_and_clockwise_orbits_clockwise() {
    let r = 1500.0;
    let mut p = single([200.0, 0.0], 0.0, r, [0.0, 0.0], 900.0);
    p.vehicles[0].guidance = standoff("truck", r, OrbitDirection::Clockwise);
    let f = fly(&p).unwrap();
    assert!(radius_error_after(&f, 450.0, r) < 0.05 * r);
    let u = f.trajectory("u").unwrap();
    let phi = |s: &sortie_engine::SampleRef<'_>| s.y_m.atan2(s.x_m);
    assert!((phi(&u.samples.at(701)) - phi(&u.samples.at(700))).sin() < 0.0);
}

#[test]
fn a_moving_target_is_orbited_at_the_stand_off_radius() {
    let r = 1000.0;
    let f = fly(&single([2.0 * r, 0.0], 90.0, r, [0.0, 5.0], 1200.0)).unwrap();
    let e = radius_error_after(&f, 600.0, r);
    assert!(e < 0.05 * r, "|r − R| = {e} m");
    let d = &f.trajectory("u").unwrap().decisions;
    assert!(d.iter().skip(600).all(|d| d.state == "orbit"));
    let names: Vec<&str> = d.at(700).factors.iter().map(|(k, _)| k).collect();
    assert_eq!(names, ["r_m", "r_minus_R_m", "alpha", "beta"]);
}

#[test]
fn a_target_faster_than_the_uav_saturates() {
    // 60 m/s > Vmax: stand-off cannot be maintained; D-7 commands full speed along v_t.
    let f = fly(&single([0.0, -1000.0], 90.0, 1000.0, [0.0, 60.0], 200.0)).unwrap();
    let d = &f.trajectory("u").unwrap().decisions;
    let sat = d
        .iter()
        .find(|d| d.state == "saturated")
        .expect("saturates");
    assert!(
        sat.factors
            .iter()
            .any(|(k, v)| k == "standoff" && v == "cannot-keep-up")
    );
    // Full speed, reached at the acceleration limit (2 m/s², 25 → 50 m/s in 12.5 s).
    assert!(
        d.iter()
            .filter(|d| d.state == "saturated")
            .any(|d| (d.speed_cmd_mps - 50.0).abs() < 1e-9)
    );
}

fn group(k: f64, theta0_deg: f64, duration: f64) -> Plan {
    let r = 1000.0;
    let a = theta0_deg.to_radians();
    let g = standoff("truck", r, OrbitDirection::CounterClockwise);
    plan(
        "standoff-group",
        duration,
        1.0,
        vec![moving("truck", [0.0, 0.0], [0.0, 0.0], duration)],
        vec![
            uav("a", [r, 0.0], 90.0, 25.0, g.clone()),
            uav("b", [r * a.cos(), r * a.sin()], 90.0 + theta0_deg, 25.0, g),
        ],
        vec![Team {
            name: "ring".into(),
            members: vec!["a".into(), "b".into()],
            kind: TeamKind::StandoffGroup(StandoffGroup {
                target: "truck".into(),
                radius_m: r,
                direction: OrbitDirection::CounterClockwise,
                phase_gain: k,
            }),
        }],
    )
}

fn final_phase_error_deg(f: &Flight, from: f64) -> f64 {
    let (a, b) = (f.trajectory("a").unwrap(), f.trajectory("b").unwrap());
    let tg = f.trajectory("truck").unwrap();
    a.samples
        .iter()
        .zip(&b.samples)
        .zip(&tg.samples)
        .filter(|((s, _), _)| s.t_s >= from)
        .map(|((s, q), g)| {
            let th = angle_to_next_ahead([g.x_m, g.y_m], [s.x_m, s.y_m], &[[q.x_m, q.y_m]], 1.0)
                .unwrap();
            (th - PI).abs().to_degrees()
        })
        .fold(0.0, f64::max)
}

#[test]
fn two_phased_uavs_settle_half_an_orbit_apart() {
    // k = 0.01 s⁻¹: k R = 10 m/s per rad, linear over ±3 rad·(5..25 m/s); starts 60° apart.
    let f = fly(&group(0.01, 60.0, 1500.0)).unwrap();
    let e = final_phase_error_deg(&f, 1000.0);
    assert!(e < 5.0, "|θ − π| ≤ {e}° after 1000 s");
    let s = f.teams.iter().find(|t| t.name == "ring").unwrap();
    assert_eq!(s.kind, "standoff-group");
    assert!(s.metrics["phase_error_mean_deg"] < 5.0, "{s:?}");
}

#[test]
fn the_specs_high_gain_also_settles() {
    // k = 0.5 s⁻¹ (specs/indect-standoff.mission): bang-bang between the speed limits at first.
    let f = fly(&group(0.5, 60.0, 900.0)).unwrap();
    let e = final_phase_error_deg(&f, 600.0);
    assert!(e < 10.0, "|θ − π| ≤ {e}°");
}

#[test]
fn flights_are_deterministic() {
    let p = group(0.5, 60.0, 300.0);
    let (a, b) = (fly(&p).unwrap(), fly(&p).unwrap());
    assert_eq!(a, b);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 8, ..ProptestConfig::default() })]
    /// forall start, update k. |Δψ_k| ≤ ψmax and Vmin ≤ V_cmd ≤ Vmax.
    #[test]
    fn commands_respect_the_limits(x in -3000.0f64..3000.0, y in -3000.0f64..3000.0, hd in -180.0f64..180.0, vy in -8.0f64..8.0) {
        let mut p = single([x, y], hd, 800.0, [0.0, vy], 120.0);
        p.vehicles[0].sensor = Some(Sensor { range_m: 10_000.0, noise_m: 10.0 });
        p.vehicles[0].estimator = Estimator::Position { window: 10 };
        let f = fly(&p).unwrap();
        let u = f.trajectory("u").unwrap();
        let psi_max = 10f64.to_radians() * 1.0;
        for w in u.samples.to_vec().windows(2) {
            let cmd = w[0].heading_cmd_rad.unwrap();
            let d = (cmd - w[0].heading_rad + PI).rem_euclid(2.0 * PI) - PI;
            prop_assert!(d.abs() <= psi_max + 1e-9);
            let v = w[0].speed_cmd_mps.unwrap();
            prop_assert!((20.0 - 1e-9..=50.0 + 1e-9).contains(&v));
        }
    }
}

// ------------------------------------------------------------------------------------------------
// §1.9.1 sense and avoid (claim 48, D-4)
// ------------------------------------------------------------------------------------------------

#[test]
fn sense_and_avoid_reproduces_the_derived_table() {
    let bank = 18f64.to_radians();
    // (KTAS, R ft, γ °/s, d(9 s), d(10 s), first t) derived from [D] §2.4 (D-1–D-8).
    let table = [
        (40.0, 436.0, 8.87, 401.0, 488.8, 11),
        (50.0, 681.0, 7.10, 409.0, 500.8, 10),
        (70.0, 1335.0, 5.07, 416.0, 511.4, 10),
        (120.0, 3924.0, 2.96, 420.9, 518.8, 10),
        (200.0, 10900.0, 1.77, 422.5, 521.3, 10),
    ];
    for (kt, r, gamma, d9, d10, t) in table {
        let v = saa::knots_to_fps(kt);
        let rr = saa::turn_radius_ft(v, bank);
        assert!((rr - r).abs() <= 0.002 * r, "{kt} kt: R = {rr}");
        assert!(
            (saa::turn_rate_radps(v, bank).to_degrees() - gamma).abs() < 0.01,
            "{kt} kt"
        );
        assert!(
            (saa::miss_distance_ft(v, bank, 9.0) - d9).abs() < 0.1,
            "{kt} kt d(9)"
        );
        assert!(
            (saa::miss_distance_ft(v, bank, 10.0) - d10).abs() < 0.1,
            "{kt} kt d(10)"
        );
        assert_eq!(
            saa::manoeuvre_time_s(v, bank, saa::NMAC_FT, 60),
            Some(t),
            "{kt} kt"
        );
    }
    // 120 KTAS: R ≈ 3924 ft; at exactly 200 ft/s, 3826 ft (D-4).
    assert!((saa::turn_radius_ft(200.0, bank) - 3826.0).abs() < 1.0);
    // Two aircraft at 120 kt: detection range ≈ 4051 ft.
    let v = saa::knots_to_fps(120.0);
    assert!((saa::detection_range_ft(v, v, 10.0) - 4051.0).abs() < 1.0);
}

/// `heading(t) = 90° · sqrt(1 − t / 100 s)`: NaN for t > 100 s. The compiler refuses this law
/// (E0506), so it is built here at the Plan level, as a hand-written or edited Plan could be.
fn heading_law_nan_after_100_s() -> Expr {
    let frac = Expr::Bin(
        BinOp::Div,
        Box::new(Expr::Time),
        Box::new(Expr::Const(100.0)),
    );
    Expr::Bin(
        BinOp::Mul,
        Box::new(Expr::Const(90f64.to_radians())),
        Box::new(Expr::Call(
            Func::Sqrt,
            vec![Expr::Bin(
                BinOp::Sub,
                Box::new(Expr::Const(1.0)),
                Box::new(frac),
            )],
        )),
    )
}

/// Issue #9's stand-off panic: a target law that goes NaN at 100 s, tracked by a phase-kept
/// stand-off group (the input that, before the hardening, carried the NaN through the estimate
/// into the group's commanded speed and the next update's admissible range, and panicked in
/// `f64::clamp` with "min > max, or either was NaN"). The engine must stop the flight with an
/// error naming the target and its heading law, at the first step past 100 s.
#[test]
fn a_nan_target_law_under_a_standoff_group_stops_the_flight_naming_the_law() {
    let mut p = group(0.01, 60.0, 300.0);
    p.targets[0].motion = TargetMotion::Laws {
        phases: vec![LawPhase {
            from_s: 0.0,
            speed: Expr::Const(5.0),
            heading: heading_law_nan_after_100_s(),
        }],
    };
    let r = std::panic::catch_unwind(|| fly(&p));
    let e = match r {
        Ok(Ok(_)) => panic!("a flight with a NaN target was returned"),
        Ok(Err(e)) => e,
        Err(_) => panic!("the engine panicked on a NaN target law"),
    };
    let text = e.to_string();
    assert!(
        text.contains("`truck`") && text.contains("heading law") && text.contains("NaN"),
        "{text}"
    );
    // The first dynamics step past t = 100 s (dynamics step 0.1 s) is where the law's
    // sqrt argument becomes negative.
    match e {
        sortie_engine::EngineError::NotFinite {
            ref entity, t_s, ..
        } => {
            assert_eq!(entity, "truck");
            assert!((100.0..=100.2 + 1e-9).contains(&t_s), "stopped at {t_s} s");
        }
        other => panic!("{other:?}"),
    }
}

/// The same group with a member whose own state is NaN from the start (a hand-built Plan with a
/// NaN start speed): the admissible range of its first update is NaN, which `f64::clamp`
/// rejected with a panic. Now the NaN goes through the clamp into the command, and the loop's
/// finiteness check stops the flight naming the vehicle and its guidance.
#[test]
fn a_nan_vehicle_state_reaches_no_clamp_panic() {
    let mut p = group(0.01, 60.0, 60.0);
    p.vehicles[1].start.speed_mps = f64::NAN;
    let r = std::panic::catch_unwind(|| fly(&p));
    let e = match r {
        Ok(Ok(_)) => panic!("a flight with a NaN vehicle was returned"),
        Ok(Err(e)) => e,
        Err(_) => panic!("the engine panicked on a NaN vehicle state"),
    };
    let text = e.to_string();
    assert!(
        text.contains("`b`") && text.contains("standoff") && text.contains("NaN"),
        "{text}"
    );
}

proptest! {
    /// `clamp_or_nan` against the standard library's `f64::clamp` (the oracle) wherever the
    /// latter is defined (bounds ordered, no NaN): the same bits; elsewhere no panic, NaN for a
    /// NaN operand, the upper bound for crossed bounds.
    #[test]
    fn clamp_or_nan_is_f64_clamp_where_that_is_defined(
        v in prop_oneof![any::<f64>(), Just(0.0), Just(-0.0)],
        a in prop_oneof![any::<f64>(), Just(0.0), Just(-0.0), Just(f64::INFINITY)],
        b in prop_oneof![any::<f64>(), Just(0.0), Just(-0.0), Just(f64::NEG_INFINITY)],
    ) {
        use sortie_engine::vehicle::clamp_or_nan;
        let got = clamp_or_nan(v, a, b);
        if v.is_nan() || a.is_nan() || b.is_nan() {
            prop_assert!(got.is_nan());
        } else if a <= b {
            prop_assert_eq!(got.to_bits(), v.clamp(a, b).to_bits());
        } else {
            prop_assert_eq!(got.to_bits(), b.to_bits());
        }
    }
}

// ------------------------------------------------------------------------------------------------
// The claims of the [D] rows of docs/fidelity.md (measured in `indect/claims.rs`, rows written by
// `tests/estimation.rs`)
// ------------------------------------------------------------------------------------------------

/// Claim 48 (§2.4): the engine's vehicle (its command limits and heading lag) turning at the
/// coordinated-turn rate g tan 18° / V from t = 0 reaches 500 ft from its straight-line position
/// in the same whole second as D-6 written out, 10 s from 50 to 250 KTAS (11 s at 40 KTAS), and
/// follows D-6 to 3 % from 5 to 10 s; with the INDECT specs' 0.5 s heading lag (1 s update) it
/// is later: the command cone is about the current heading, so the lag lowers the achieved rate.
#[test]
fn the_engine_turn_reaches_500_ft_at_10_s_whatever_the_airspeed() {
    let m = claims::measure_saa();
    for &(kt, analytic, ideal, lagged) in &m.rows {
        assert_eq!(ideal, analytic, "{kt} KTAS");
        if kt >= 50.0 {
            assert_eq!(analytic, 10, "{kt} KTAS");
        }
        assert!(lagged >= ideal, "{kt} KTAS");
    }
    assert!(m.rel_dev < 0.03, "{}", m.rel_dev);
}

/// Claim 51 (§3.2, Fig. 1): from every start tried the field's trajectory follows the derived
/// radial law ṙ = −v0 (r² − R²)/(r² + R²) and ends on r = R, circulating with the sign of β;
/// ‖LVF‖ = v0 on the Fig. 1 grid; flown by the engine, the UAV ends within 5 % of R.
#[test]
fn lvf_trajectories_converge_to_the_circle_from_any_start() {
    let m = claims::measure_lvf();
    assert!(m.magnitude_dev < 1e-12, "{}", m.magnitude_dev);
    assert!(m.law_dev < 1e-6, "{}", m.law_dev);
    assert!(m.final_dev < 1e-3, "{}", m.final_dev);
    assert_eq!(m.circulation_ok, m.starts);
    assert!(m.flight_dev < 0.05, "{}", m.flight_dev);
    assert_eq!(m.flight_circulation_ok, m.flights);
}

/// Claim 53 (§3.2, D-28/D-29): two members settle 180° apart and three 120° apart; in the
/// unclipped regime the two-member phase error decays at the rate the law predicts on the
/// circle, θ̇ = −2k(θ − π).
#[test]
fn phase_keeping_reaches_equal_spacing_at_the_laws_rate() {
    let m = claims::measure_phase();
    assert!(m.final_err2_deg < 2.0, "{}", m.final_err2_deg);
    assert!(m.final_err3_deg < 3.0, "{}", m.final_err3_deg);
    assert!(
        (m.rate2 - m.rate2_law).abs() < 0.15 * m.rate2_law,
        "{} vs {}",
        m.rate2,
        m.rate2_law
    );
}

/// Claim 54 (§3.2, D-24–D-27): the elliptical field's trajectories end on the ellipse whose
/// semi-axes are n_σ sqrt(λ_i) + r_off (eigenvalues written out here).
#[test]
fn uncertainty_stretches_the_orbit_to_the_sigma_plus_r_off_ellipse() {
    let m = claims::measure_ellipse();
    assert!(m.ellipse_dev < 1e-3, "{}", m.ellipse_dev);
    for i in 0..2 {
        assert!(
            (m.orbit_axes[i] - m.axes[i]).abs() < 1e-3 * m.axes[i],
            "{:?} vs {:?}",
            m.orbit_axes,
            m.axes
        );
    }
}
