//! Ch. 6 point search: the cones and the Fig. 6.8 decision tree on hand-computed geometry,
//! command limits (proptest), and tracking on the Ch. 7 case-1 scenario (the "old" algorithm of
//! Table 7.3). Run the properties longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine --test point_search`.

mod ch7;

use ch7::*;
use proptest::prelude::*;
use sortie_engine::guidance::point_search::*;
use sortie_engine::guidance::{Context, Strategy as _, Update};
use sortie_engine::plan::*;
use sortie_engine::vehicle::{Limits as _, wrap_pi};
use sortie_engine::{Ptem, State, TargetEstimate, fly};
use std::f64::consts::PI;

const D: f64 = PI / 180.0;

#[track_caller]
fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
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

fn strategy(n_s: u32) -> PointSearchStrategy {
    PointSearchStrategy::new(&PointSearch {
        target: "x".into(),
        proximity_m: 1500.0,
        hdc_rad: 45.0 * D,
        v_thres_mps: 4.0,
        search_points: n_s,
    })
}

/// UAV at the origin heading east at 40 m/s, Ts = 3 s, ψmax = 30°, N_s = 31 (0° on the arc).
fn update(ptem: &Ptem, target: Option<TargetEstimate>) -> Update {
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
    strategy(31).update(&ctx)
}

fn est(p: [f64; 2], heading_deg: f64, speed: f64) -> Option<TargetEstimate> {
    Some(TargetEstimate {
        t_s: 0.0,
        p,
        heading: heading_deg * D,
        speed,
    })
}

fn factor(u: &Update, k: &str) -> String {
    u.factors
        .iter()
        .find(|(n, _)| *n == k)
        .unwrap_or_else(|| panic!("no factor {k} in {:?}", u.factors))
        .1
        .to_string()
}

fn empty_map() -> Ptem {
    map_of(vec![gauss_m([-30_000.0, -30_000.0], 1000.0)])
}

#[test]
fn cones() {
    // (6.3): ψ* at or above V_thres, π at 0, halfway at V_thres/2.
    close(hdc_ch6(10.0, 45.0 * D, 4.0), 45.0 * D, 1e-12);
    close(hdc_ch6(0.0, 45.0 * D, 4.0), PI, 1e-12);
    close(hdc_ch6(2.0, 45.0 * D, 4.0), (45.0 * D + PI) / 2.0, 1e-12);
    // Searchable Heading Range = HC ∩ HD: [−30°, 30°] ∩ [20° ∓ 45°] = [−25°, 30°].
    let shr = searchable_heading_range(0.0, 30.0 * D, 20.0 * D, 45.0 * D).arcs();
    close(shr[0].0, -25.0 * D, 1e-12);
    close(shr[0].1, 30.0 * D, 1e-12);
    assert!(searchable_heading_range(0.0, 30.0 * D, 180.0 * D, 45.0 * D).is_empty());
    // Proximity cone: d = 2 r_p ⇒ half-angle asin(1/2) = 30°.
    let pc = proximity_cone([0.0, 0.0], [0.0, 3000.0], 1500.0).arcs();
    close(pc[0].0, 60.0 * D, 1e-12);
    close(pc[0].1, 120.0 * D, 1e-12);
    assert!(proximity_cone([0.0, 0.0], [100.0, 0.0], 1500.0).is_full());
}

#[test]
fn search_arcs() {
    let limits = ch7_limits();
    let ptem = empty_map();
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
        ptem: &ptem,
        target: None,
    };
    let pts = strategy(31).search_points(&ctx);
    assert_eq!(pts.len(), 31);
    close(pts[0].heading, -30.0 * D, 1e-12); // ψ_R first
    close(pts[30].heading, 30.0 * D, 1e-12);
    close(pts[15].heading, 0.0, 1e-12);
    close(pts[15].p1[0], 120.0, 1e-9); // V Δt
    close(pts[15].p2[0], 240.0, 1e-9); // 2 V Δt
}

#[test]
fn case_1_high_risk() {
    // A wide threat 240 m ahead: every arc-2 point is restricted. Sharpest turn at Vmin (clipped
    // by the acceleration limit to 40 − 6 = 34 m/s).
    let u = update(
        &map_of(vec![gauss_m([240.0, 30.0], 1000.0)]),
        est([150.0, 0.0], 0.0, 30.0),
    );
    assert_eq!(u.state, "case-1");
    assert_eq!(factor(&u, "risk"), "high");
    // The threat is left of the axis: the right side has lower PTEM.
    close(u.command.heading, -30.0 * D, 1e-9);
    close(u.command.speed, 34.0, 1e-12);
}

#[test]
fn cases_2_and_3_low_risk() {
    // σ = 100 m at (100, 400): the left arc-2 points are restricted, the right ones are not.
    let ptem = map_of(vec![gauss_m([100.0, 400.0], 100.0)]);
    let u = update(&ptem, est([150.0, 0.0], 0.0, 30.0));
    assert_eq!(
        (u.state.as_str(), factor(&u, "risk").as_str()),
        ("case-2", "low")
    );
    // ψ_min-pr: the lowest PTEM among the remaining points in the circle is the right edge.
    close(u.command.heading, -30.0 * D, 1e-9);
    close(u.command.speed, 34.0, 1e-12); // clip(V_est = 30) into [34, 46]
    let u = update(&ptem, est([5000.0, 0.0], 0.0, 30.0));
    assert_eq!(u.state, "case-3");
    close(u.command.heading, 0.0, 1e-9); // ψ_cl: the remaining point nearest the prediction
}

#[test]
fn case_4_searchable_points_in_the_circle() {
    let u = update(&empty_map(), est([150.0, 0.0], 0.0, 45.0));
    assert_eq!(u.state, "case-4");
    close(u.command.speed, 45.0, 1e-12);
}

#[test]
fn case_5_look_ahead_and_v_req() {
    // Target 5 km ahead: no SHR point in the circle, but the SHR meets the proximity cone.
    // ψ_cl = 0°; the 5 look-ahead points are clear; V_req = (5090 − 1500)/3 → clipped to 46.
    let u = update(&empty_map(), est([5000.0, 0.0], 0.0, 30.0));
    assert_eq!(u.state, "case-5");
    assert_eq!(factor(&u, "look_ahead_clear"), "true");
    close(
        factor(&u, "v_req_mps").parse().unwrap(),
        (5090.0 - 1500.0) / 3.0,
        1e-6,
    );
    close(u.command.heading, 0.0, 1e-12);
    close(u.command.speed, 46.0, 1e-12);
    // A threat on the look-ahead line (beyond arc 2): sharpest turn, current speed.
    let u = update(
        &map_of(vec![gauss_m([600.0, 10.0], 100.0)]),
        est([5000.0, 0.0], 0.0, 30.0),
    );
    assert_eq!(
        (u.state.as_str(), factor(&u, "look_ahead_clear").as_str()),
        ("case-5", "false")
    );
    close(wrap_pi(u.command.heading).abs(), 30.0 * D, 1e-9);
    close(u.command.speed, 40.0, 1e-12);
}

#[test]
fn case_6_heading_away() {
    // Target 5 km behind with the UAV's heading: the proximity cone is around 180°.
    let u = update(&empty_map(), est([-5000.0, 0.0], 0.0, 30.0));
    assert_eq!(u.state, "case-6");
    close(wrap_pi(u.command.heading).abs(), 30.0 * D, 1e-9); // the sharpest turn
}

#[test]
fn case_7_disjoint_cones() {
    // Target heading 170°: HD = [125°, 215°] misses HC; the edge nearest 170° is +30°.
    let u = update(&empty_map(), est([150.0, 0.0], 170.0, 30.0));
    assert_eq!(u.state, "case-7");
    close(u.command.heading, 30.0 * D, 1e-9);
    // Exactly 180°: tie, Eq. 6.18 with equal PTEM picks ψ_R.
    let u = update(&empty_map(), est([150.0, 0.0], 180.0, 30.0));
    assert_eq!(u.state, "case-7");
    close(u.command.heading, -30.0 * D, 1e-9);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// forall UAV state, target estimate and map: |Δψ_cmd| ≤ ψmax, V_cmd within the admissible
    /// range, and the state is one of the seven cases (or no-estimate).
    #[test]
    fn commands_respect_the_limits(
        x in -3000.0..3000.0f64, y in -3000.0..3000.0f64, h in -PI..PI, v in 20.0..50.0f64,
        tx in -4000.0..4000.0f64, ty in -4000.0..4000.0f64, th in -PI..PI, tv in 0.0..45.0f64,
        threats in proptest::collection::vec((-3000.0..3000.0f64, -3000.0..3000.0f64, 200.0..1500.0f64), 0..5),
        n_s in 2u32..40, has_target in proptest::bool::weighted(0.9),
    ) {
        let ptem = map_of(threats.iter().map(|&(mx, my, s)| gauss_m([mx, my], s)).collect());
        let limits = ch7_limits();
        let target = if has_target { Some(TargetEstimate { t_s: 0.0, p: [tx, ty], heading: th, speed: tv }) } else { None };
        let ctx = Context { t: 0.0, ts: 3.0, state: State { p: [x, y], heading: h, speed: v }, initial_speed: 40.0, limits: &limits, ptem: &ptem, target };
        let u = strategy(n_s).update(&ctx);
        let adm = limits.admissible(v, 3.0);
        prop_assert!(wrap_pi(u.command.heading - h).abs() <= adm.psi_max + 1e-9, "{}", u.state);
        prop_assert!(u.command.speed >= adm.v_lower - 1e-9 && u.command.speed <= adm.v_upper + 1e-9);
        prop_assert!(u.state.starts_with("case-") || u.state == "no-estimate");
    }
}

/// Ch. 7 case 1 flown by the point search (Table 7.3's "old"): it follows the target through the
/// first restricted region r1 and stays on it until the second (r2, ≈ 600 s).
#[test]
fn point_search_tracks_case_1() {
    let f = fly(&ch7_case1_plan(vec![ch7_uav(
        "old",
        point_search_guidance(),
    )]))
    .unwrap();
    let m = metrics(&f, "old");
    let v = f.trajectories.iter().find(|t| t.entity == "old").unwrap();
    let tg = f
        .trajectories
        .iter()
        .find(|t| t.entity == "convoy")
        .unwrap();
    let err_until = |t_end: f64| {
        v.samples
            .iter()
            .zip(&tg.samples)
            .filter(|(s, _)| s.t_s <= t_end)
            .filter_map(|(s, t)| Some((s.target_est_x_m? - t.x_m).hypot(s.target_est_y_m? - t.y_m)))
            .fold(0.0, f64::max)
    };
    eprintln!(
        "point search: {m:?}, max estimate error to 550 s {:.0} m, overall {:.0} m",
        err_until(550.0),
        err_until(1e9)
    );
    assert!(err_until(550.0) < 300.0, "lost the target before r2");
    assert!(m.tipr_distance > 0.2, "TIPR {}", m.tipr_distance);
    // Ch. 6 allows short violations of fr (claim 17); the excess stays small.
    assert!(
        m.max_f_per_km2 < 1.05 * 0.025,
        "deep in A3: {}",
        m.max_f_per_km2
    );
    assert!(
        v.decisions
            .iter()
            .all(|d| !d.factors.iter().any(|(k, _)| k == "clamped")),
        "a command was clamped by the loop"
    );
}
