//! Ch. 9 virtual-target tracking ([Z] §9.1): the VT law, a UAV
//! following its VT to the goal, the r_p sweep on a small map, determinism, and
//! `forall state, VT, map: |Δψ_cmd| ≤ ψmax, V_cmd ∈ [V_minconst, V_maxconst]` (proptest; run
//! longer with `PROPTEST_CASES=10000 cargo test -p sortie-engine --test virtual_target`).

mod ch9;
use ch9::*;
use proptest::prelude::*;
use sortie_engine::guidance::{Context, Strategy};
use sortie_engine::plan::*;
use sortie_engine::vehicle::{Limits as _, wrap_pi};
use sortie_engine::{Flight, Ptem, State, VirtualTargetPath, VirtualTargetStrategy, fly};
use std::f64::consts::PI;

fn close(a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{a} vs {b} (tol {tol})");
}

#[test]
fn vt_moves_at_cruise_speed_on_the_line_and_stops_at_the_goal() {
    let vt = VirtualTargetPath::new([1000.0, 2000.0], [4000.0, 6000.0], 0.0, 25.0); // 5 km at 25 m/s
    close(vt.heading(0.0), libm::atan2(4000.0, 3000.0), 1e-12);
    assert_eq!(vt.position(0.0), [1000.0, 2000.0]);
    let p = vt.position(80.0); // 2 km along (0.6, 0.8)
    close(p[0], 1000.0 + 1200.0, 1e-9);
    close(p[1], 2000.0 + 1600.0, 1e-9);
    close(vt.arrival_s(), 200.0, 1e-12);
    assert!(!vt.arrived(199.9) && vt.arrived(200.0));
    assert_eq!(vt.position(200.0), [4000.0, 6000.0]);
    assert_eq!(vt.position(1e6), [4000.0, 6000.0]);
    assert_eq!((vt.speed_at(100.0), vt.speed_at(250.0)), (25.0, 0.0));
    // The tracker's disk is centred on the exact r_VT(k+1), which stops at the goal too.
    let inp = vt.track_input(198.0, 3.0, 500.0);
    assert_eq!(inp.centre, [4000.0, 6000.0]);
    close(inp.los_point[0], 1000.0 + 0.6 * 25.0 * 198.0, 1e-9);
    // Before t0 the VT waits at its origin.
    let late = VirtualTargetPath::new([0.0, 0.0], [100.0, 0.0], 50.0, 10.0);
    assert_eq!(late.position(10.0), [0.0, 0.0]);
}

fn sweep_map() -> ThreatMap {
    // Two Gaussians 1.5 km either side of the straight line: the line crosses A2 (fmax 0.025 <
    // f ≤ 0.043 < fr 0.05 /km²), so following it closely costs exposure but no incursion.
    ThreatMap {
        fmax_per_m2: Some(per_km2_to_per_m2(0.025)),
        fr_per_m2: per_km2_to_per_m2(0.05),
        threats: vec![
            gauss("a", [-4.0, 1.5], [1.5, 1.5], 0.0),
            gauss("b", [4.0, -1.5], [1.5, 1.5], 0.0),
        ],
        zones: vec![],
        collision: None,
    }
}

fn sweep_flight(rp: f64) -> Flight {
    let v = uav(
        "u",
        [-10.0, 0.0],
        0.0,
        30.0,
        vt_guidance([10.0, 0.0], 30.0, rp),
    );
    fly(&plan("vt-sweep", sweep_map(), 1500.0, vec![v], vec![])).unwrap()
}

/// Largest distance between the UAV and its VT (the target-estimate columns) over the flight.
fn max_lag(f: &Flight) -> f64 {
    f.trajectories[0]
        .samples
        .iter()
        .map(|s| (s.x_m - s.target_est_x_m.unwrap()).hypot(s.y_m - s.target_est_y_m.unwrap()))
        .fold(0.0, f64::max)
}

#[test]
fn uav_follows_its_vt_and_reaches_the_goal() {
    let f = sweep_flight(500.0);
    let s = &f.summaries[0];
    let vt_arrival = 20_000.0 / 30.0;
    assert!(s.finished, "{s:?}");
    assert!(
        s.end_time_s >= vt_arrival && s.end_time_s <= vt_arrival + 30.0,
        "{s:?}"
    );
    let last = f.trajectories[0].samples.last().unwrap();
    assert!((last.x_m - 10_000.0).hypot(last.y_m) <= 500.0);
    let lag = max_lag(&f);
    assert!(lag <= 3.0 * 500.0, "max UAV–VT distance {lag:.0} m");
    assert!(
        f.trajectories[0]
            .samples
            .iter()
            .all(|s| s.region != sortie_engine::Region::A3)
    );
    // The decisions explain the VT.
    let d = &f.trajectories[0].decisions[10];
    assert!(d.factors.iter().any(|(k, _)| k == "vt_x_m") && d.state.starts_with("state-"));
}

/// Ch. 9 narrative (claim 44): a smaller r_p follows the straight line more closely (shorter
/// path), a larger one buys lower exposure. Measured on `sweep_map`: L = 20101 / 20331 /
/// 20600 m and TEL = 9.74 / 8.17 / 5.29 for r_p = 0.5 / 2 / 5 km.
#[test]
fn larger_rp_trades_length_for_exposure() {
    let runs: Vec<(f64, f64, f64)> = [500.0, 2000.0, 5000.0]
        .into_iter()
        .map(|rp| {
            let f = sweep_flight(rp);
            (rp, f.summaries[0].length_m, f.summaries[0].exposure)
        })
        .collect();
    for w in runs.windows(2) {
        assert!(w[0].1 < w[1].1, "length should grow with r_p: {runs:?}");
        assert!(w[0].2 > w[1].2, "exposure should fall with r_p: {runs:?}");
    }
    for (rp, _, _) in &runs {
        assert!(sweep_flight(*rp).summaries[0].finished);
    }
}

#[test]
fn same_plan_same_bytes() {
    let a = serde_json::to_string(&sweep_flight(2000.0)).unwrap();
    let b = serde_json::to_string(&sweep_flight(2000.0)).unwrap();
    assert_eq!(a, b);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// forall UAV state, VT (origin, goal, speed, time) and map: the command respects the
    /// limits (7.30–7.31, ψmax = turn rate × Ts).
    #[test]
    fn commands_respect_the_limits(
        x in -3000.0..3000.0f64, y in -3000.0..3000.0f64, h in -PI..PI, v in 20.0..50.0f64,
        gx in -8000.0..8000.0f64, gy in -8000.0..8000.0f64, cruise in 0.0..60.0f64, t in 0.0..600.0f64,
        rp in 5.0..5000.0f64,
        threats in proptest::collection::vec((-3000.0..3000.0f64, -3000.0..3000.0f64, 200.0..1500.0f64), 0..5),
    ) {
        let map = ThreatMap {
            fmax_per_m2: None,
            fr_per_m2: per_km2_to_per_m2(0.025),
            threats: threats.iter().enumerate().map(|(i, &(mx, my, s))| gauss(&format!("t{i}"), [mx / KM, my / KM], [s / KM, s / KM], 0.0)).collect(),
            zones: vec![],
            collision: None,
        };
        let ptem = Ptem::new(&map);
        let limits = ch7_limits();
        let vt = VirtualTarget { goal_m: [gx, gy], cruise_mps: cruise, proximity_m: rp, tracker: ch7_params() };
        let mut s = VirtualTargetStrategy::new([x - 500.0, y + 200.0], &vt);
        let state = State { p: [x, y], heading: h, speed: v };
        let ctx = Context { t, ts: 3.0, state, initial_speed: 30.0, limits: &limits, ptem: &ptem, target: None };
        let u = s.update(&ctx);
        let adm = limits.admissible(v, 3.0);
        prop_assert!(wrap_pi(u.command.heading - h).abs() <= adm.psi_max + 1e-9, "{}", u.state);
        prop_assert!(u.command.speed >= adm.v_lower - 1e-9 && u.command.speed <= adm.v_upper + 1e-9);
        prop_assert!(u.state.starts_with("state-"));
    }
}

/// Virtual-target re-planning around a hard zone: a circle (radius 1.5 km, margin 250 m)
/// centred on the straight line from the start to the goal. The VT's path keeps the margin at
/// every metre (the circle's distance is written here), it is no shorter than the analytic
/// shortest path around the margin's circle (two tangents and an arc) and at most 10 % longer,
/// and the UAV that pursues it reaches the goal without entering the margin.
#[test]
fn the_vt_is_routed_around_a_zone_and_the_uav_follows_it_out_of_the_margin() {
    let (c, r, m) = ([0.0, 0.0], 1_500.0, 250.0);
    let zone = Zone {
        name: "airfield".into(),
        shape: Shape::Circle {
            center_m: c,
            radius_m: r,
        },
        active: None,
        margin_m: m,
    };
    let mut map = sweep_map();
    map.threats.clear();
    map.zones = vec![zone.clone()];
    let v = uav(
        "u",
        [-6.0, 0.0],
        0.0,
        25.0,
        vt_guidance([6.0, 0.0], 25.0, 300.0),
    );
    let mut p = plan("vt-zone", map, 1200.0, vec![v.clone()], vec![]);
    let mut s = match &v.guidance {
        Guidance::VirtualTarget(vt) => VirtualTargetStrategy::new(v.start.at_m, vt),
        _ => unreachable!(),
    };
    s.route_around(&p.map.zones, p.area);
    let path = s.path().clone();
    assert!(!path.via.is_empty(), "no corners: {path:?}");
    let t_end = path.arrival_s();
    let mut t = 0.0;
    while t <= t_end {
        let q = path.position(t);
        let d = (q[0] - c[0]).hypot(q[1] - c[1]) - r;
        assert!(d >= m - 1e-6, "VT {d:.2} m from the circle at t = {t:.1} s");
        t += 1.0 / path.speed; // every metre
    }
    let (a, rr): (f64, f64) = (6_000.0, r + m);
    let exact = 2.0 * (a * a - rr * rr).sqrt() + rr * (PI - 2.0 * (rr / a).acos());
    assert!(
        path.length >= exact && path.length <= 1.1 * exact,
        "{} vs {exact}",
        path.length
    );
    p.checks.clear();
    let flight = fly(&p).expect("flies");
    let tr = &flight.trajectories[0];
    for w in tr.samples.windows(2) {
        for k in 0..=20 {
            let u = k as f64 / 20.0;
            let x = w[0].x_m + u * (w[1].x_m - w[0].x_m);
            let y = w[0].y_m + u * (w[1].y_m - w[0].y_m);
            let d = (x - c[0]).hypot(y - c[1]) - r;
            assert!(
                d >= m,
                "UAV {d:.1} m from the circle near t = {} s",
                w[0].t_s
            );
        }
    }
    let last = tr.samples.last().unwrap();
    assert!(
        (last.x_m - 6_000.0).hypot(last.y_m) <= 300.0,
        "ends at {last:?}"
    );
}
