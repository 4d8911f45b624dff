//! The simulation loop's sensing, link, noise and collision paths (`sim/`, [Z] Ch. 5,
//! Eq. 6.2, §8.1.4), observed through the recorded [`Flight`]:
//! - a measurement exists only inside the sensor circle (6.2); out of range the estimate keeps
//!   extrapolating the last fit (§1.3.2);
//! - the t = 0 target cue (crate docs, "Target cue") is every tracker's first estimate; with no
//!   measurement after it the estimate is exactly its dead reckoning; a vehicle that tracks no
//!   target has no estimate;
//! - a shared measurement reaches a team mate exactly `delay_steps` guidance periods later, and
//!   only within link range (§1.3.3);
//! - every entity has its own noise stream: adding a vehicle does not change another's draws;
//! - with `map.collision`, two TPS vehicles on head-on routes keep ≈ r_ca apart; without, they
//!   fly through each other (§8.1.4, Eq. 8.8–8.9).
mod common;
use common::*;
use sortie_engine::plan::*;
use sortie_engine::{Flight, Sample, fly};

const D: f64 = std::f64::consts::PI / 180.0;

/// A target starting at the origin: 60 m/s east, turning north at `turn_s`.
fn fast_target(turn_s: f64) -> Target {
    Target {
        name: "x".into(),
        start_m: [0.0, 0.0],
        motion: TargetMotion::Laws {
            phases: vec![
                LawPhase {
                    from_s: 0.0,
                    speed: Expr::Const(60.0),
                    heading: Expr::Const(0.0),
                },
                LawPhase {
                    from_s: turn_s,
                    speed: Expr::Const(60.0),
                    heading: Expr::Const(90.0 * D),
                },
            ],
        },
    }
}

/// A point-search tracker of target `x` (Ch. 6) that cannot keep up with it (≤ 25 m/s).
fn tracker(name: &str, at_m: [f64; 2], sensor: Option<Sensor>, link: Option<Link>) -> Vehicle {
    Vehicle {
        name: name.into(),
        start: StartState {
            at_m,
            alt_m: None,
            heading_rad: 0.0,
            speed_mps: 20.0,
        },
        limits: Limits {
            speed_min_mps: 10.0,
            speed_max_mps: 25.0,
            accel_min_mps2: -2.0,
            accel_max_mps2: 2.0,
            turn_rate_radps: 10.0 * D,
        },
        response: Response {
            heading_tau_s: 0.5,
            speed_tau_s: 0.5,
        },
        sensor,
        link,
        estimator: Estimator::Position { window: 10 },
        guidance: Guidance::PointSearch(PointSearch {
            target: "x".into(),
            proximity_m: 1000.0,
            hdc_rad: 45.0 * D,
            v_thres_mps: 4.0,
            search_points: 11,
        }),
    }
}

/// A map with nothing near the action (one faraway Gaussian).
fn quiet_map() -> ThreatMap {
    ThreatMap {
        fmax_per_m2: Some(per_km2_to_per_m2(0.0001)),
        fr_per_m2: per_km2_to_per_m2(0.005),
        threats: vec![gauss("far", [-50.0, -50.0], [1.0, 1.0])],
        zones: vec![],
        collision: None,
    }
}

fn plan_with(vehicles: Vec<Vehicle>, targets: Vec<Target>, duration_s: f64) -> Plan {
    let mut p = base_plan("loop", quiet_map(), vehicles);
    p.targets = targets;
    p.duration_s = duration_s;
    p
}

fn samples(f: &Flight, name: &str) -> Vec<Sample> {
    f.trajectories
        .iter()
        .find(|t| t.entity == name)
        .unwrap()
        .samples
        .to_vec()
}

fn first_estimate_s(f: &Flight, name: &str) -> Option<f64> {
    samples(f, name)
        .iter()
        .find(|s| s.target_est_x_m.is_some())
        .map(|s| s.t_s)
}

/// The t = 0 cue of `fast_target` dead-reckoned to t: the target's true start (origin), start
/// heading 0 (east) and speed 60 m/s — what a §5.2 estimator holding only the cue reports.
fn cue_dead_reckoning(t: f64) -> (f64, f64) {
    (60.0 * t, 0.0)
}

/// Whether the recorded estimate is the cue's dead reckoning (to 1 µm; a noisy measurement in
/// the window moves it by metres).
fn is_cue_dead_reckoning(s: &Sample) -> bool {
    let (ex, ey) = cue_dead_reckoning(s.t_s);
    matches!((s.target_est_x_m, s.target_est_y_m), (Some(x), Some(y)) if (x - ex).abs() < 1e-6 && (y - ey).abs() < 1e-6)
}

/// The first sample time at which the estimate is no longer the cue's dead reckoning: when the
/// first measurement (own or received) entered the estimator.
fn first_measurement_s(f: &Flight, name: &str) -> Option<f64> {
    samples(f, name)
        .iter()
        .find(|s| !is_cue_dead_reckoning(s))
        .map(|s| s.t_s)
}

#[test]
fn out_of_sensor_range_there_are_no_measurements_and_the_estimate_extrapolates() {
    // Noise-free sensor of range 3 km; the 60 m/s target leaves it within ~90 s and turns north
    // at 300 s. With measurements the estimate would follow the turn; without, the last fit of a
    // straight 60 m/s track keeps being extrapolated.
    let sensor = Sensor {
        range_m: 3000.0,
        noise_m: 0.0,
    };
    let f = fly(&plan_with(
        vec![tracker("u", [0.0, 0.0], Some(sensor), None)],
        vec![fast_target(300.0)],
        600.0,
    ))
    .unwrap();
    let (u, x) = (samples(&f, "u"), samples(&f, "x"));
    let dist = |a: &Sample, b: &Sample| (a.x_m - b.x_m).hypot(a.y_m - b.y_m);
    let left = u
        .iter()
        .zip(&x)
        .find(|(a, b)| dist(a, b) > 3000.0)
        .map(|(a, _)| a.t_s)
        .unwrap();
    assert!(left < 150.0, "target left the sensor circle at {left} s");
    // Once the target has left, it never comes back (the tracker is slower).
    assert!(
        u.iter()
            .zip(&x)
            .filter(|(a, _)| a.t_s >= left)
            .all(|(a, b)| dist(a, b) > 3000.0)
    );
    // In range: exact fits, the estimate is the truth.
    for (a, b) in u
        .iter()
        .zip(&x)
        .filter(|(a, _)| a.t_s >= 12.0 && a.t_s < left)
    {
        assert!(
            (a.target_est_x_m.unwrap() - b.x_m).abs() < 1e-3
                && a.target_est_y_m.unwrap().abs() < 1e-3,
            "at {}",
            a.t_s
        );
    }
    // Out of range: the straight-line extrapolation (x = 60 t, y = 0), through the turn.
    for a in u.iter().filter(|a| a.t_s >= left + 3.0) {
        let (ex, ey) = (a.target_est_x_m.unwrap(), a.target_est_y_m.unwrap());
        assert!(
            (ex - 60.0 * a.t_s).abs() < 1e-3 && ey.abs() < 1e-3,
            "at {}: ({ex}, {ey})",
            a.t_s
        );
    }
    let last = (u.last().unwrap(), x.last().unwrap());
    assert!(
        last.1.y_m > 15_000.0 && last.0.target_est_y_m.unwrap().abs() < 1e-3,
        "truth turned north, the estimate did not"
    );
}

/// Before the cue (e2f80ac) a target never in range was never estimated. Now every tracker
/// starts from the cue; what still holds is that no measurement ever reaches the estimator: the
/// estimate at every sample is exactly the cue dead-reckoned with the target's start heading and
/// speed, even after the true target turns away. A vehicle that tracks no target has none.
#[test]
fn a_target_never_in_range_is_never_measured_only_the_cue_is_dead_reckoned() {
    // Noisy sensor (a measurement would show), target turning north at 30 s (the truth leaves the
    // cue's straight line), and a TPS vehicle with a sensor right at the target that tracks none.
    let sensor = Sensor {
        range_m: 3000.0,
        noise_m: 5.0,
    };
    let mut bystander = tracker("b", [0.0, 0.0], Some(sensor), None);
    bystander.guidance = Guidance::Tps(Waypoints {
        waypoints: vec![Waypoint {
            at_m: [10_000.0, 0.0],
            proximity_m: 500.0,
            window: None,
            loc: None,
        }],
        heading_points: 21,
        speed_points: 11,
    });
    let f = fly(&plan_with(
        vec![
            tracker("u", [0.0, -20_000.0], Some(sensor), None),
            bystander,
        ],
        vec![fast_target(30.0)],
        120.0,
    ))
    .unwrap();
    let (u, x) = (samples(&f, "u"), samples(&f, "x"));
    // The premise: the target is never inside u's sensor circle.
    assert!(
        u.iter()
            .zip(&x)
            .all(|(a, b)| (a.x_m - b.x_m).hypot(a.y_m - b.y_m) > sensor.range_m)
    );
    assert_eq!(u.len(), x.len());
    assert_eq!(u[0].t_s, 0.0);
    for s in &u {
        assert!(
            is_cue_dead_reckoning(s),
            "at {}: {:?} vs the cue's {:?}",
            s.t_s,
            (s.target_est_x_m, s.target_est_y_m),
            cue_dead_reckoning(s.t_s)
        );
    }
    assert_eq!(first_measurement_s(&f, "u"), None);
    // Not vacuous: the truth turned north, the estimate did not follow.
    let (eu, ex) = (u.last().unwrap(), x.last().unwrap());
    assert!(
        ex.y_m > 5000.0 && eu.target_est_y_m.unwrap().abs() < 1e-6,
        "truth y {} m",
        ex.y_m
    );
    // The bystander tracks no target: no cue, no estimate, though the target is in its range.
    let b = samples(&f, "b");
    assert!(
        b.iter()
            .zip(&x)
            .any(|(a, t)| (a.x_m - t.x_m).hypot(a.y_m - t.y_m) < sensor.range_m)
    );
    assert!(
        b.iter()
            .all(|s| s.target_est_x_m.is_none() && s.target_est_y_m.is_none())
    );
}

/// Sender `s` (sensor, link) and receivers `near` (no sensor, within link range) and `far` (no
/// sensor, beyond link range); all track `x`.
fn link_plan(delay_steps: u32) -> Plan {
    let sensor = Sensor {
        range_m: 100_000.0,
        noise_m: 5.0,
    };
    let link = Link {
        range_m: 10_000.0,
        delay_steps,
    };
    plan_with(
        vec![
            tracker("s", [0.0, -1000.0], Some(sensor), Some(link)),
            tracker("near", [0.0, 1000.0], None, None),
            tracker("far", [0.0, -40_000.0], None, None),
        ],
        vec![fast_target(1e9)],
        120.0,
    )
}

#[test]
fn shared_measurements_arrive_delay_steps_later_and_only_within_link_range() {
    for delay in [0u32, 1, 2, 5] {
        let f = fly(&link_plan(delay)).unwrap();
        // Every tracker's first estimate is the cue at t = 0 (before the cue: the first
        // measurement), so arrival is measured as the first departure from the cue's dead
        // reckoning: only a measurement in the window moves the estimate off it.
        for name in ["s", "near", "far"] {
            assert_eq!(
                first_estimate_s(&f, name),
                Some(0.0),
                "{name}: the cue (delay {delay})"
            );
        }
        let s = first_measurement_s(&f, "s").expect("the sender measures");
        let near =
            first_measurement_s(&f, "near").expect("the receiver in range gets the measurements");
        // Te = Ts = 3 s: the first own measurement is taken at 3 s.
        assert_eq!(s, 3.0);
        assert_eq!(near, s + delay as f64 * 3.0, "delay {delay}");
        // Until then the receiver (no sensor) holds exactly the cue.
        assert!(
            samples(&f, "near")
                .iter()
                .filter(|a| a.t_s < near)
                .all(is_cue_dead_reckoning)
        );
        // Beyond link range nothing arrives: the cue's dead reckoning to the end.
        assert_eq!(
            first_measurement_s(&f, "far"),
            None,
            "beyond link range: nothing arrives (delay {delay})"
        );
    }
}

#[test]
fn a_received_measurement_is_the_senders_measurement() {
    // Fusion case 3 (5.29): the receiver's only data are the sender's measurements, so with no
    // delay both fit the same entries and their estimates coincide at every update.
    let f = fly(&link_plan(0)).unwrap();
    let (s, near) = (samples(&f, "s"), samples(&f, "near"));
    let mut compared = 0;
    for (a, b) in s.iter().zip(near) {
        assert_eq!(a.t_s, b.t_s);
        assert_eq!(
            (a.target_est_x_m, a.target_est_y_m),
            (b.target_est_x_m, b.target_est_y_m),
            "at {}",
            a.t_s
        );
        compared += a.target_est_x_m.is_some() as usize;
    }
    assert!(compared > 30);
}

#[test]
fn adding_a_vehicle_does_not_change_another_vehicles_noise_draws() {
    let noisy = Sensor {
        range_m: 100_000.0,
        noise_m: 50.0,
    };
    let a = || tracker("a", [0.0, -1000.0], Some(noisy), None);
    let b = tracker("b", [0.0, 2000.0], Some(noisy), None);
    let alone = fly(&plan_with(vec![a()], vec![fast_target(60.0)], 180.0)).unwrap();
    // b is added first, so a also changes its index in the Plan.
    let with_b = fly(&plan_with(vec![b, a()], vec![fast_target(60.0)], 180.0)).unwrap();
    let json = |f: &Flight| {
        serde_json::to_string(f.trajectories.iter().find(|t| t.entity == "a").unwrap()).unwrap()
    };
    assert_eq!(json(&alone), json(&with_b));
    // Not vacuous: the noise is there (the estimate is off the truth), and another seed changes it.
    let (u, x) = (samples(&alone, "a"), samples(&alone, "x"));
    let err = u
        .iter()
        .zip(&x)
        .filter_map(|(a, b)| a.target_est_x_m.map(|e| (e - b.x_m).abs()))
        .fold(0.0, f64::max);
    assert!(err > 1.0, "{err}");
    let mut other_seed = plan_with(vec![a()], vec![fast_target(60.0)], 180.0);
    other_seed.seed = 8;
    assert_ne!(json(&alone), json(&fly(&other_seed).unwrap()));
}

/// Two TPS vehicles 20 km apart flying at each other along y = 0 (each one's waypoint is the
/// other's start), on a map with nothing else near.
fn head_on(collision: Option<CollisionAvoidance>) -> Flight {
    let wp = |x_km: f64| Waypoints {
        waypoints: vec![Waypoint {
            at_m: [x_km * KM, 0.0],
            proximity_m: 500.0,
            window: None,
            loc: None,
        }],
        heading_points: 21,
        speed_points: 11,
    };
    let mut a = ch4_vehicle("a", Guidance::Tps(wp(10.0)));
    a.start.at_m = [-10.0 * KM, 0.0];
    a.start.heading_rad = 0.0;
    let mut b = ch4_vehicle("b", Guidance::Tps(wp(-10.0)));
    b.start.at_m = [10.0 * KM, 0.0];
    b.start.heading_rad = std::f64::consts::PI;
    let mut map = quiet_map();
    map.collision = collision;
    let mut p = base_plan("head-on", map, vec![a, b]);
    p.duration_s = 600.0;
    fly(&p).unwrap()
}

fn min_separation(f: &Flight) -> f64 {
    let (a, b) = (samples(f, "a"), samples(f, "b"));
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            assert_eq!(p.t_s, q.t_s);
            (p.x_m - q.x_m).hypot(p.y_m - q.y_m)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn collision_terms_keep_head_on_tps_vehicles_about_r_ca_apart() {
    let r_ca = 250.0;
    for form in [CollisionForm::OneD, CollisionForm::TwoD] {
        let with = head_on(Some(CollisionAvoidance {
            radius_m: r_ca,
            form,
        }));
        let sep = min_separation(&with);
        // 0.75 r_ca: since TPS's speed points change only the arrival time (Z-5, 2026-12-24)
        // the closest approach measured 194 m (TwoD); before, with a speed point displacing
        // the evaluated point, it was above 0.8 r_ca = 200 m.
        assert!(sep > 0.75 * r_ca, "{form:?}: closest {sep} m");
        // Both still reach their waypoints.
        assert!(with.summaries.iter().all(|s| s.finished), "{form:?}");
    }
    // Without collision terms both fly the line y = 0 and pass through each other (at the 3 s
    // samples the closing speed of 100 m/s leaves them 100 m apart at best).
    let without = head_on(None);
    let (a, b) = (samples(&without, "a"), samples(&without, "b"));
    assert!(a.iter().chain(&b).all(|s| s.y_m.abs() < 1e-6));
    let gap: Vec<f64> = a.iter().zip(&b).map(|(p, q)| q.x_m - p.x_m).collect();
    assert!(gap[0] > 0.0 && gap.iter().any(|&g| g < 0.0), "they cross");
    assert!(min_separation(&without) < 0.5 * r_ca);
}
