//! Ch. 9 rendezvous ([Z] §9.2, reading Z-15) on the [Z] §9.2 case: three
//! Ch. 7 UAVs at (8.5, 13), (−9, −5), (13, −5) km meet at (−4, 14) km at T_rv = 1000 s,
//! T_u = 75 s, rendezvous proximity 100 m, r_ca = 10 m. Plus the re-planning law, the detour
//! below Vmin, determinism and the command limits of a member (proptest).

mod ch9;
use ch9::*;
use proptest::prelude::*;
use sortie_engine::guidance::{Context, Strategy};
use sortie_engine::plan::*;
use sortie_engine::vehicle::{Limits as _, wrap_pi};
use sortie_engine::{
    BelowVmin, EngineError, Flight, FlyOptions, Ptem, RendezvousPlan, State, VirtualTargetPath,
    VirtualTargetStrategy, detour_corner, fly, fly_with, required_speed,
};
use std::f64::consts::PI;

const G: [f64; 2] = [RV_POINT_KM[0] * KM, RV_POINT_KM[1] * KM];

/// The §2.6 plan with every member's VT disk r_p = `rp`.
fn plan_with_rp(rp: f64) -> Plan {
    let mut p = rendezvous_plan();
    for v in p.vehicles.iter_mut() {
        if let Guidance::VirtualTarget(vt) = &mut v.guidance {
            vt.proximity_m = rp;
        }
    }
    p
}

fn dist_at(f: &Flight, name: &str, t: f64) -> f64 {
    let s = f
        .trajectory(name)
        .unwrap()
        .samples
        .iter()
        .find(|s| (s.t_s - t).abs() < 1e-6)
        .unwrap();
    (s.x_m - G[0]).hypot(s.y_m - G[1])
}

/// Least pairwise distance over samples at equal times.
fn min_separation(f: &Flight) -> (f64, f64) {
    let tr: Vec<_> = f
        .trajectories
        .iter()
        .filter(|t| t.kind == sortie_engine::EntityKind::Vehicle)
        .collect();
    let mut best = (f64::INFINITY, 0.0);
    for (i, a) in tr.iter().enumerate() {
        for b in &tr[i + 1..] {
            for sa in &a.samples {
                if let Some(sb) = b.samples.iter().find(|s| s.t_s == sa.t_s) {
                    let d = (sa.x_m - sb.x_m).hypot(sa.y_m - sb.y_m);
                    if d < best.0 {
                        best = (d, sa.t_s);
                    }
                }
            }
        }
    }
    best
}

#[test]
fn required_speed_and_detour_geometry() {
    // §2.6 [derived]: 12.54, 19.65, 25.50 km in 1000 s.
    let v: Vec<f64> = RV_UAVS
        .iter()
        .map(|u| required_speed([u.1[0] * KM, u.1[1] * KM], G, 0.0, 1000.0).unwrap())
        .collect();
    assert!(
        (v[0] - 12.54).abs() < 0.01 && (v[1] - 19.65).abs() < 0.01 && (v[2] - 25.50).abs() < 0.01,
        "{v:?}"
    );
    assert_eq!(required_speed([0.0, 0.0], G, 1000.0, 1000.0), None);
    // Two legs of total length l, corner on the perpendicular bisector.
    let (p, g, l) = ([0.0, 0.0], [3000.0, 0.0], 5000.0);
    let [left, right] = detour_corner(p, g, l).unwrap();
    assert!(
        (left[0] - 1500.0).abs() < 1e-9
            && (left[1] - 2000.0).abs() < 1e-9
            && (right[1] + 2000.0).abs() < 1e-9
    );
    let path = VirtualTargetPath::with_corner(p, left, g, 0.0, 20.0);
    assert!((path.length - l).abs() < 1e-9 && (path.arrival_s() - 250.0).abs() < 1e-9);
    assert_eq!(path.position(250.0), g);
    assert!(detour_corner(p, g, 2999.0).is_none());
}

fn member(at: [f64; 2], below: BelowVmin) -> VirtualTargetStrategy {
    let vt = VirtualTarget {
        goal_m: G,
        cruise_mps: 20.0,
        proximity_m: 50.0,
        tracker: ch7_params(),
    };
    let rv = RendezvousPlan {
        at_m: G,
        time_s: 1000.0,
        replan_s: 75.0,
        speed_max_mps: 50.0,
        speed_min_mps: 20.0,
        below_vmin: below,
    };
    VirtualTargetStrategy::rendezvous(at, &vt, rv)
}

#[test]
fn members_vt_reaches_the_point_at_t_rv() {
    // Fast enough: the straight line at |r_g − r| / T_rv.
    let s = member([13.0 * KM, -5.0 * KM], BelowVmin::Detour);
    assert!(s.path().via.is_empty() && (s.path().arrival_s() - 1000.0).abs() < 1e-9);
    // Below Vmin (r1, 12.5 m/s): kept on the line (Loiter) or two legs at Vmin (Detour); both
    // reach the point at T_rv.
    let slow = member([8.5 * KM, 13.0 * KM], BelowVmin::Loiter);
    assert!(slow.path().via.is_empty() && (slow.path().speed - 12.54).abs() < 0.01);
    let det = member([8.5 * KM, 13.0 * KM], BelowVmin::Detour);
    assert!(!det.path().via.is_empty() && det.path().speed == 20.0);
    for p in [slow.path(), det.path()] {
        assert!((p.arrival_s() - 1000.0).abs() < 1e-6);
    }
}

/// The §2.6 case with member r_p = 30 m. The source gives no VT r_p; the tracker's State-4
/// equilibrium for a VT it can match is the *rear rim* of D_p (K_e e/Ts is ≈ 0.01 m/s, so the
/// speed law does not pull the UAV forward), so a member arrives ≈ r_p from the point: r_p must
/// be well below the rendezvous proximity (see `arrival_distance_is_about_rp`). Measured at
/// 1000 s: 99.8 / 26.0 / 34.8 m, least separation 60.6 m (at 1000 s). The separation is
/// geometry, not avoidance: with r_ca = 10 m (σ ≈ 2.4 m) the collision terms are invisible to
/// Factor 1's look-ahead (≈ 180 m) and to ∇f beyond ≈ 15 m; r_p = 50 m gives 0.5 m at 1000 s.
#[test]
fn three_uavs_meet_within_100_m_at_1000_s() {
    let f = fly(&plan_with_rp(30.0)).unwrap();
    for (name, ..) in RV_UAVS {
        let d = dist_at(&f, name, 1000.0);
        assert!(
            d <= RV_PROXIMITY_M,
            "{name} {d:.1} m from the point at 1000 s"
        );
        let sum = f.summaries.iter().find(|s| s.name == name).unwrap();
        assert!(
            sum.finished && (sum.end_time_s - 1000.0).abs() < 0.1 + 1e-9,
            "{sum:?}"
        );
    }
    let (sep, at) = min_separation(&f);
    assert!(sep >= RV_CA_M, "{sep:.1} m at {at} s");
    // Re-planned at 0, 75, …, 975 s; r1 (12.5 m/s) detours at Vmin, r3 needs the most speed.
    for tr in f.trajectories.iter() {
        let re: Vec<f64> = tr
            .decisions
            .iter()
            .filter(|d| d.factors.iter().any(|(k, _)| k == "vt_replanned"))
            .map(|d| d.t_s)
            .collect();
        assert_eq!(
            re,
            (0..14).map(|k| k as f64 * 75.0).collect::<Vec<_>>(),
            "{}",
            tr.entity
        );
    }
    let first = |n: &str, key: &str| -> String {
        let d = &f.trajectory(n).unwrap().decisions.at(0);
        d.factors.get(key).unwrap().to_string()
    };
    assert_eq!(first("r1", "vt_speed_clip"), "below-vmin-detour");
    assert_eq!(first("r2", "vt_speed_clip"), "below-vmin-detour"); // 19.65 < 20 m/s
    assert_eq!(first("r3", "vt_speed_clip"), "none");
    assert!(f.trajectories.iter().all(|t| {
        t.samples
            .iter()
            .all(|s| s.region != sortie_engine::Region::A3)
    }));
}

/// The straight-line members (r2, r3) arrive on the rim of D_p: measured r2 48.8 / 102.9 m and
/// r3 41.3 / 98.1 m at 1000 s for r_p = 50 / 100 m. With the spec's r_p = 100 m (equal to the
/// rendezvous proximity) the team therefore does not finish (r1, detouring, 204.5 m).
#[test]
fn arrival_distance_is_about_rp() {
    for rp in [50.0, 100.0] {
        let f = fly_with(
            &plan_with_rp(rp),
            &FlyOptions {
                record_dynamics_steps: true,
                ..FlyOptions::default()
            },
        )
        .unwrap();
        for name in ["r2", "r3"] {
            let d = dist_at(&f, name, 1000.0);
            assert!(d <= 1.1 * rp, "r_p {rp}: {name} {d:.1} m");
        }
    }
}

#[test]
fn same_plan_same_bytes() {
    let a = serde_json::to_string(&fly(&plan_with_rp(50.0)).unwrap()).unwrap();
    let b = serde_json::to_string(&fly(&plan_with_rp(50.0)).unwrap()).unwrap();
    assert_eq!(a, b);
}

#[test]
fn other_teams_and_non_vt_members_are_refused() {
    let mut p = rendezvous_plan();
    p.vehicles[0].guidance = Guidance::Gradient(Gradient {
        target: "x".into(),
        proximity_m: 100.0,
        tracker: ch7_params(),
        local_minimum_averaging: true,
    });
    let err = fly(&p).unwrap_err();
    assert_eq!(
        err,
        EngineError::UnsupportedTeam {
            team: "meet".into(),
            kind: "rendezvous with a `gradient` member (members fly virtual-target)".into()
        }
    );
    assert!(err.to_string().contains("not flyable"), "{err}");
    // Every team kind is flyable now (122b460, e2f80ac), but each checks its members' strategies:
    // the rendezvous members fly virtual-target, so as any other team kind they are refused,
    // naming the team and the first member that does not fit.
    let mut p = rendezvous_plan();
    p.teams[0].kind = TeamKind::StandoffGroup(StandoffGroup {
        target: "x".into(),
        radius_m: 1.0,
        direction: OrbitDirection::Clockwise,
        phase_gain: 1.0,
    });
    let err = fly(&p).unwrap_err();
    assert_eq!(
        err,
        EngineError::UnsupportedTeam {
            team: "meet".into(),
            kind: "standoff-group with member `r1` not flying standoff".into()
        }
    );
    assert!(err.to_string().contains("not flyable"), "{err}");
    let mut p = rendezvous_plan();
    p.teams[0].kind = TeamKind::Observation(Observation {
        targets: vec![],
        behaviour: ObservationBehaviour::ACmommt,
        predictive_range_m: 1000.0,
    });
    assert_eq!(
        fly(&p).unwrap_err(),
        EngineError::UnsupportedTeam {
            team: "meet".into(),
            kind: "observation with member `r1` not flying cmommt".into()
        }
    );
    let mut p = rendezvous_plan();
    let member = |n: &str| CoopMember {
        vehicle: n.into(),
        radius_init_m: 500.0,
        radius_min_m: 100.0,
        radius_max_m: 1000.0,
        overlap_m: 100.0,
    };
    p.teams[0].kind = TeamKind::CoopTracking(CoopTracking {
        target: "x".into(),
        mode: CoopMode::Cooperative,
        k_tc: 0.5,
        alpha: 1.0,
        formation_angle_rad: 0.0,
        radius_step_m: 10.0,
        gradient_threshold: 1e-9,
        small_disk_m: 10.0,
        pdf_subset: true,
        members: vec![member("r1"), member("r2"), member("r3")],
    });
    assert_eq!(
        fly(&p).unwrap_err(),
        EngineError::UnsupportedTeam {
            team: "meet".into(),
            kind: "coop-tracking (members must fly gradient)".into()
        }
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// forall member state, time and detour policy: the command respects the limits.
    #[test]
    fn member_commands_respect_the_limits(
        x in -15000.0..15000.0f64, y in -15000.0..15000.0f64, h in -PI..PI, v in 20.0..50.0f64,
        t in 0.0..1100.0f64, detour in proptest::bool::ANY,
    ) {
        let ptem = Ptem::new(&rendezvous_map());
        let limits = ch7_limits();
        let mut s = member([x, y], if detour { BelowVmin::Detour } else { BelowVmin::Loiter });
        let state = State { p: [x + 100.0, y - 50.0], heading: h, speed: v };
        let ctx = Context { t, ts: 3.0, state, initial_speed: 20.0, limits: &limits, ptem: &ptem, target: None };
        let u = s.update(&ctx);
        let adm = limits.admissible(v, 3.0);
        prop_assert!(wrap_pi(u.command.heading - h).abs() <= adm.psi_max + 1e-9, "{}", u.state);
        prop_assert!(u.command.speed >= adm.v_lower - 1e-9 && u.command.speed <= adm.v_upper + 1e-9);
    }
}
