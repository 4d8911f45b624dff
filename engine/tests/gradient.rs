//! Ch. 7 gradient search: the cone construction and factors on hand-computed geometry, the
//! [`AngleSet`] properties, command limits (proptest), tracking on a Ch. 7 case-1 scenario, and
//! determinism. Property tests run longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine --test gradient`.

mod ch7;

use ch7::*;
use proptest::prelude::*;
use sortie_engine::guidance::angle::{AngleInterval, AngleSet};
use sortie_engine::guidance::gradient::*;
use sortie_engine::guidance::{Context, Strategy as _};
use sortie_engine::plan::*;
use sortie_engine::vehicle::{Limits as _, wrap_pi};
use sortie_engine::{Ptem, State, TargetEstimate, fly};
use std::f64::consts::PI;

const D: f64 = PI / 180.0;

#[track_caller]
fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
}

#[track_caller]
fn close_angle(a: f64, b: f64) {
    assert!(
        wrap_pi(a - b).abs() <= 1e-9,
        "{}° vs {}°",
        a.to_degrees(),
        b.to_degrees()
    );
}

fn gauss_m(mean: [f64; 2], sigma: f64) -> Threat {
    Threat {
        name: "t".into(),
        kind: ThreatKind::Gaussian {
            mean: MeanLaw::Fixed { at_m: mean },
            sigma: SigmaLaw::Fixed {
                sigma_m: [sigma, sigma],
            },
            rotation_rad: 0.0,
        },
        active: None,
    }
}

fn map_of(threats: Vec<Threat>) -> Ptem {
    Ptem::new(&ThreatMap {
        fmax_per_m2: None,
        fr_per_m2: per_km2_to_per_m2(0.025),
        threats,
        zones: vec![],
        collision: None,
    })
}

/// UAV at the origin heading east at 40 m/s, Ts = 3 s, Ch. 7 limits (ψmax = 30°).
fn analyse(ptem: &Ptem, target: Option<TargetEstimate>) -> Analysis {
    let limits = ch7_limits();
    let ctx = Context {
        t: 0.0,
        ts: 3.0,
        state: State {
            p: [0.0, 0.0],
            heading: 0.0,
            speed: 40.0,
        },
        initial_speed: 40.0,
        limits: &limits,
        ptem,
        target,
    };
    GradientSearch::new(&Gradient {
        target: "x".into(),
        proximity_m: 1500.0,
        tracker: ch7_params(),
        local_minimum_averaging: true,
    })
    .analyse(&ctx)
}

fn est(p: [f64; 2], heading_deg: f64, speed: f64) -> Option<TargetEstimate> {
    Some(TargetEstimate {
        t_s: 0.0,
        p,
        heading: heading_deg * D,
        speed,
    })
}

// ---------------------------------------------------------------------------------------------
// Building blocks on hand-computed geometry
// ---------------------------------------------------------------------------------------------

#[test]
fn pr_cone_by_the_law_of_cosines() {
    // d = 1000, ρ = 100, r_p² = d² + ρ² − 2dρ·cos 60° ⇒ V_PR = [−60°, 60°].
    let rp = (1000f64.powi(2) + 100f64.powi(2) - 2.0 * 1000.0 * 100.0 * 0.5).sqrt();
    let c = pr_cone([0.0, 0.0], 100.0, [1000.0, 0.0], rp);
    let arcs = c.arcs();
    assert_eq!(arcs.len(), 1);
    close(arcs[0].0, -60.0 * D, 1e-9);
    close(arcs[0].1, 60.0 * D, 1e-9);
    // Rotated: target due north, cone around 90°.
    let c = pr_cone([5.0, 5.0], 100.0, [5.0, 1005.0], rp);
    assert!(
        c.contains(90.0 * D)
            && c.contains(31.0 * D)
            && !c.contains(29.0 * D)
            && !c.contains(-90.0 * D)
    );
    // C_r inside D_p (Fig. 7.3d): every heading.
    assert!(pr_cone([0.0, 0.0], 50.0, [100.0, 0.0], 200.0).is_full());
    // C_r outside (Fig. 7.3a), and C_r enclosing D_p: none.
    assert!(pr_cone([0.0, 0.0], 100.0, [2000.0, 0.0], 1000.0).is_empty());
    assert!(pr_cone([0.0, 0.0], 500.0, [10.0, 0.0], 100.0).is_empty());
}

#[test]
fn schedules_and_counts() {
    // §7.1.5 with Z-10 thresholds 4 < 20 m/s.
    close(hdc_schedule(25.0, 45.0 * D, 4.0, 20.0), 45.0 * D, 1e-12);
    close(hdc_schedule(20.0, 45.0 * D, 4.0, 20.0), 45.0 * D, 1e-12);
    close(hdc_schedule(4.0, 45.0 * D, 4.0, 20.0), PI, 1e-12);
    close(hdc_schedule(0.0, 45.0 * D, 4.0, 20.0), PI, 1e-12);
    close(hdc_schedule(12.0, 45.0 * D, 4.0, 20.0), 112.5 * D, 1e-12);
    // n = ceil(π / (2ψmax)): 3 for the Ch. 7 UAV (30° per update).
    assert_eq!(turn_updates(30.0 * D), 3);
    assert_eq!(turn_updates(10.0 * D), 9);
    assert_eq!(turn_updates(45.0 * D), 2);
    assert_eq!(turn_updates(100.0 * D), 1);
    // (7.24): 1 below α_tg, 0 above α_temp, linear between.
    close(alpha_blend(0.03, 0.05, 0.2), 1.0, 0.0);
    close(alpha_blend(0.125, 0.05, 0.2), 0.5, 1e-12);
    close(alpha_blend(0.5, 0.05, 0.2), 0.0, 0.0);
}

#[test]
fn local_frame_and_chord() {
    // Heading east, centre 300 m to the left and 1000 m ahead, r_p = 500.
    let (xl, yl) = to_local([1000.0, 300.0], 0.0);
    close(xl, -300.0, 1e-9); // x_L to the right of the heading
    close(yl, 1000.0, 1e-9);
    let (y1, y2) = chord([0.0, 0.0], 0.0, [1000.0, 300.0], 500.0).unwrap();
    close(y1, 600.0, 1e-9);
    close(y2, 1400.0, 1e-9);
    assert!(chord([0.0, 0.0], 0.0, [1000.0, 600.0], 500.0).is_none());
    // Heading north: the same vector is 1000 m to the right, 300 m ahead.
    let (xl, yl) = to_local([1000.0, 300.0], 90.0 * D);
    close(xl, 1000.0, 1e-9);
    close(yl, 300.0, 1e-9);
}

#[test]
fn los_rate_eq_7_3() {
    // Stationary UAV, target 1 km east moving north at 10 m/s: +0.01 rad/s.
    close(
        los_rate([0.0, 0.0], [0.0, 0.0], [1000.0, 0.0], [0.0, 10.0]),
        0.01,
        1e-15,
    );
    // Pure closing motion: 0.
    close(
        los_rate([0.0, 0.0], [40.0, 0.0], [1000.0, 0.0], [10.0, 0.0]),
        0.0,
        0.0,
    );
}

#[test]
fn table_7_1_states() {
    use Risk::*;
    let rows = [
        (None, false, true, true, 1),
        (None, false, true, false, 2),
        (None, false, false, false, 3),
        (None, false, false, true, 3),
        (None, true, false, false, 4),
        (None, true, true, true, 4),
        (Low, false, true, true, 5),
        (Low, false, true, false, 6),
        (Low, false, false, true, 7),
        (Low, true, false, true, 8),
        (High, true, true, true, 9),
        (High, false, false, false, 9),
    ];
    for (f1, f2, f3, f4, s) in rows {
        assert_eq!(state_of(f1, f2, f3, f4), s, "{f1:?} {f2} {f3} {f4}");
    }
}

#[test]
fn local_minimum_between_two_threats() {
    // Two equal threats at x = ±1000: a saddle valley along x = 0. From (−100, 0) the steepest
    // descent points +x; one step of 300 m crosses the minimum at 0 (7.33).
    let ptem = map_of(vec![
        gauss_m([-1000.0, 0.0], 500.0),
        gauss_m([1000.0, 0.0], 500.0),
        gauss_m([0.0, -3000.0], 800.0),
    ]);
    let snap = ptem.snapshot(0.0);
    let r = [-100.0, 0.0];
    let (_, g) = snap.value_gradient(r);
    assert!(local_minimum_ahead(&snap, r, g, 300.0).is_some());
    assert!(local_minimum_ahead(&snap, r, g, 10.0).is_none());
}

// ---------------------------------------------------------------------------------------------
// Cones, factors and states through a whole update
// ---------------------------------------------------------------------------------------------

fn far_threat() -> Ptem {
    map_of(vec![gauss_m([-20_000.0, -20_000.0], 1000.0)])
}

#[test]
fn state_4_inside_the_disk() {
    // Centre r̂_t(k+1) = (1000 + 90, 0): d + ρ = 1090 + 120 ≤ 1500 ⇒ V_PR = all, V_FPR = V_HC.
    let a = analyse(&far_threat(), est([1000.0, 0.0], 0.0, 30.0));
    assert_eq!(a.state, 4);
    assert_eq!(a.f1, Risk::None);
    assert_eq!(a.f2, Some(true));
    assert!(a.v_pr.is_full());
    assert_eq!(a.v_fpr, a.v_hc);
    let hc = a.v_hc.arcs();
    close(hc[0].0, -30.0 * D, 1e-12);
    close(hc[0].1, 30.0 * D, 1e-12);
    // α_sch = y_L2 / (2 r_p) along ψ_temp, α from (7.24), ψ_des from (7.26).
    let y2 = a.y_l2.unwrap();
    close(a.alpha_sch.unwrap(), y2 / 3000.0, 1e-12);
    assert!(a.v_ahr.contains(a.command.heading));
    let u = a.to_update();
    assert_eq!(u.state, "state-4");
    let keys: Vec<&str> = u.factors.iter().map(|(k, _)| *k).collect();
    for k in [
        "F1",
        "F2",
        "F3",
        "F4",
        "V_HC",
        "V_HDC",
        "V_PR",
        "V_FPR",
        "V_SHR",
        "psi_des_deg",
        "V_AHR",
        "alpha",
        "V_des_mps",
    ] {
        assert!(keys.contains(&k), "missing factor {k}: {keys:?}");
    }
}

#[test]
fn state_1_pursuit_and_speed_law() {
    // Target 5 km ahead, same heading: V_PR = ∅, V_HC ∩ V_HDC = [−30°, 30°] ∋ ψ_LOS = 0.
    let a = analyse(&far_threat(), est([5000.0, 0.0], 0.0, 30.0));
    assert_eq!(
        (a.state, a.f2, a.f3, a.f4),
        (1, Some(false), Some(true), Some(true))
    );
    assert!(a.v_pr.is_empty());
    close(a.psi_hdc, 45.0 * D, 1e-12);
    close_angle(a.command.heading, 0.0);
    // (7.27): e = 5090 m; (7.28) doubled gains: 40 + 1.0·(30 − 40) + 0.0008·5090/3 = 31.357…
    close(a.e.unwrap(), 5090.0, 1e-9);
    close(
        a.v_des,
        40.0 + 1.0 * (30.0 - 40.0) + 2.0 * 0.0004 * 5090.0 / 3.0,
        1e-9,
    );
    // (7.30)–(7.31): V_minconst = max(20, 40 − 6) = 34.
    close(a.command.speed, 34.0, 1e-12);
}

#[test]
fn state_2_pursuit_clamped_to_the_hdc_cone() {
    // Target 5 km north, heading east at 30 m/s: ψ_LOS = 90° ∉ V_HC ∩ V_HDC.
    let a = analyse(&far_threat(), est([0.0, 5000.0], 0.0, 30.0));
    assert_eq!((a.state, a.f4), (2, Some(false)));
    // (7.3): ((0 − 0)·0 − (30 − 40)·5000) / 5000² = 0.002 rad/s; ψ_des = 90° + 60·0.002 rad.
    close(a.psi_los_rate.unwrap(), 0.002, 1e-15);
    close(a.psi_des, 90.0 * D + 60.0 * 0.002, 1e-12);
    close_angle(a.command.heading, 30.0 * D); // the V_AHR boundary nearest ψ_des
}

#[test]
fn state_3_turns_to_the_target_heading() {
    // Target heading 170°: V_HDC = [125°, 215°] misses V_HC.
    let a = analyse(&far_threat(), est([5000.0, 0.0], 170.0, 30.0));
    assert_eq!((a.state, a.f3), (3, Some(false)));
    close_angle(a.command.heading, 30.0 * D);
}

#[test]
fn state_9_high_risk() {
    // A threat 400 m ahead: all three look-ahead points (360 m at 0°, ±30°) are in A3.
    let ptem = map_of(vec![gauss_m([400.0, 50.0], 1000.0)]);
    let a = analyse(&ptem, est([5000.0, 0.0], 0.0, 30.0));
    assert_eq!(a.n, 3);
    assert!(a.f_ahead.iter().all(|&f| f >= ptem.fr));
    assert_eq!((a.state, a.f1), (9, Risk::High));
    // ψ_min = atan2(−50, −400) (away from the mean) → the V_HC boundary −30°.
    close(a.psi_min.unwrap(), libm::atan2(-50.0, -400.0), 1e-12);
    close_angle(a.command.heading, -30.0 * D);
    close(a.command.speed, 34.0, 1e-12); // (7.29): V + a_min Ts
}

#[test]
fn low_risk_uses_the_safe_heading_range() {
    // σ = 100 m at (100, 400): only the left look-ahead point (311.8, 180) is in A3; ψ_min =
    // atan2(−400, −100), so V_SHR = V_HC ∩ [ψ_min ∓ 90°] = [−30°, ψ_min + 90°].
    let ptem = map_of(vec![gauss_m([100.0, 400.0], 100.0)]);
    let a = analyse(&ptem, est([5000.0, 0.0], 0.0, 30.0));
    let psi_min = libm::atan2(-400.0, -100.0);
    close(a.psi_min.unwrap(), psi_min, 1e-9);
    assert_eq!(a.f1, Risk::Low);
    let shr = a.v_shr.arcs();
    assert_eq!(shr.len(), 1);
    close(shr[0].0, -30.0 * D, 1e-12);
    close(shr[0].1, psi_min + PI / 2.0, 1e-9);
    // ψ_LOS = 0 ∉ V_SHR ∩ V_HDC: State 6, ψ_cmd the SHR boundary nearest 0.
    assert_eq!(a.state, 6);
    close_angle(a.command.heading, psi_min + PI / 2.0);
}

#[test]
fn no_estimate_holds_heading() {
    let a = analyse(&far_threat(), None);
    assert_eq!(a.label(), "no-estimate");
    assert_eq!(a.command.heading, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Properties
// ---------------------------------------------------------------------------------------------

fn arc() -> impl Strategy<Value = AngleInterval> {
    (-10.0..10.0f64, 0.0..4.0f64).prop_map(|(c, h)| AngleInterval::centered(c, h))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// forall arcs a, b, c and angle x: x ∈ a ∩ b ∩ c ⇔ x ∈ a ∧ x ∈ b ∧ x ∈ c (away from the
    /// boundaries, where closedness and rounding decide).
    #[test]
    fn intersection_is_conjunction(a in arc(), b in arc(), c in arc(), x in -10.0..10.0f64) {
        let s = a.to_set().intersect(&b.to_set()).intersect_arc(c);
        let near_edge = [a, b, c].iter().any(|i| !i.is_full() && (wrap_pi(x - i.start).abs() < 1e-6 || wrap_pi(x - i.start - i.width).abs() < 1e-6));
        prop_assume!(!near_edge);
        prop_assert_eq!(s.contains(x), a.contains(x) && b.contains(x) && c.contains(x));
        prop_assert_eq!(a.to_set().intersect(&b.to_set()), b.to_set().intersect(&a.to_set()));
    }

    /// forall set s, angle x: nearest(x) ∈ s, and no sampled member of s is closer to x.
    #[test]
    fn nearest_is_a_closest_member(a in arc(), b in arc(), x in -10.0..10.0f64) {
        let s: AngleSet = a.to_set().intersect(&b.to_set());
        match s.nearest(x) {
            None => prop_assert!(s.is_empty()),
            Some(n) => {
                prop_assert!(s.contains(n));
                let dn = wrap_pi(n - x).abs();
                for i in 0..720 {
                    let y = -PI + 2.0 * PI * i as f64 / 720.0;
                    if s.contains(y) {
                        prop_assert!(wrap_pi(y - x).abs() >= dn - 1e-9);
                    }
                }
            }
        }
    }

    /// forall UAV state, target estimate and map: |Δψ_cmd| ≤ ψmax and
    /// V_cmd ∈ [V_minconst, V_maxconst] (7.30–7.31).
    #[test]
    fn commands_respect_the_limits(
        x in -3000.0..3000.0f64, y in -3000.0..3000.0f64, h in -PI..PI, v in 20.0..50.0f64,
        tx in -4000.0..4000.0f64, ty in -4000.0..4000.0f64, th in -PI..PI, tv in 0.0..45.0f64,
        threats in proptest::collection::vec((-3000.0..3000.0f64, -3000.0..3000.0f64, 200.0..1500.0f64), 0..5),
        has_target in proptest::bool::weighted(0.9),
    ) {
        let ptem = map_of(threats.iter().map(|&(mx, my, s)| gauss_m([mx, my], s)).collect());
        let limits = ch7_limits();
        let state = State { p: [x, y], heading: h, speed: v };
        let target = if has_target { Some(TargetEstimate { t_s: 0.0, p: [tx, ty], heading: th, speed: tv }) } else { None };
        let ctx = Context { t: 0.0, ts: 3.0, state, initial_speed: 40.0, limits: &limits, ptem: &ptem, target };
        let mut s = GradientSearch::new(&Gradient { target: "x".into(), proximity_m: 1500.0, tracker: ch7_params(), local_minimum_averaging: true });
        let u = s.update(&ctx);
        let adm = limits.admissible(v, 3.0);
        prop_assert!(wrap_pi(u.command.heading - h).abs() <= adm.psi_max + 1e-9, "{}", u.state);
        prop_assert!(u.command.speed >= adm.v_lower - 1e-9 && u.command.speed <= adm.v_upper + 1e-9);
        prop_assert!(u.state.starts_with("state-") || u.state == "no-estimate");
    }
}

// ---------------------------------------------------------------------------------------------
// Tracking (Ch. 7 case 1) and determinism
// ---------------------------------------------------------------------------------------------

/// The gradient UAV with a given K_e.
fn gradient_uav(k_e: f64) -> Vehicle {
    let mut v = ch7_uav("new", gradient_guidance());
    if let Guidance::Gradient(g) = &mut v.guidance {
        g.tracker.k_e = k_e;
    }
    v
}

fn max_estimate_error(f: &sortie_engine::Flight, vehicle: &str) -> f64 {
    let v = f.trajectories.iter().find(|t| t.entity == vehicle).unwrap();
    let tg = f
        .trajectories
        .iter()
        .find(|t| t.entity == "convoy")
        .unwrap();
    v.samples
        .iter()
        .zip(&tg.samples)
        .filter_map(|(s, t)| Some((s.target_est_x_m? - t.x_m).hypot(s.target_est_y_m? - t.y_m)))
        .fold(0.0, f64::max)
}

/// Ch. 7 case 1 (law 7.36/7.37 capped at 40 m/s, Table 7.2 UAV, the 17-Gaussian map of
/// `specs/ch7-case1.mission` whose restricted regions r1, r2, r3 the target crosses).
///
/// K_e is 0.004 here, ten times the source's 0.0004: with 0.0004 the position term of (7.28) is
/// 0.13 m/s per km of error (Z-10), the UAV trails on the edge of D_p and, after the detour
/// around r1, never closes the gap, so it loses the target (`source_gain_loses_the_target`).
#[test]
fn gradient_tracks_case_1() {
    let f = fly(&ch7_case1_plan(vec![gradient_uav(0.004)])).unwrap();
    let m = metrics(&f, "new");
    eprintln!(
        "gradient K_e 0.004: {m:?}, max estimate error {:.0} m",
        max_estimate_error(&f, "new")
    );
    let fr = 0.025;
    assert!(m.max_f_per_km2 < fr, "entered A3: {}", m.max_f_per_km2);
    assert!(max_estimate_error(&f, "new") < 500.0, "lost the target");
    assert!(m.tipr_states > 0.3, "TIPR {}", m.tipr_states);
    let v = f.trajectories.iter().find(|t| t.entity == "new").unwrap();
    assert!(
        v.decisions
            .iter()
            .all(|d| !d.factors.iter().any(|(k, _)| k == "clamped")),
        "a command was clamped by the loop"
    );
}

/// With the source's K_e = 0.0004 the UAV stays out of A3 but loses the target after r1.
#[test]
fn source_gain_loses_the_target() {
    let f = fly(&ch7_case1_plan(vec![gradient_uav(0.0004)])).unwrap();
    let m = metrics(&f, "new");
    eprintln!(
        "gradient K_e 0.0004: {m:?}, max estimate error {:.0} m",
        max_estimate_error(&f, "new")
    );
    assert!(m.max_f_per_km2 < 0.025);
    assert!(m.tipr_states < 0.2);
}

#[test]
fn same_plan_same_bytes() {
    let plan = ch7_case1_plan(vec![
        gradient_uav(0.004),
        ch7_uav("old", point_search_guidance()),
    ]);
    let a = serde_json::to_vec(&fly(&plan).unwrap()).unwrap();
    let b = serde_json::to_vec(&fly(&plan).unwrap()).unwrap();
    assert!(a == b, "flights differ");
}
