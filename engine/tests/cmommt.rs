//! [D] §4.2 CMOMMT ([D] §4.2.1–4.2.4): the exact bottleneck
//! assignment against brute force, the metric A's range, and B-CMOMMT's fix of A-CMOMMT's
//! "robot between two targets moving apart" failure. Property tests run longer with
//! `PROPTEST_CASES=10000 cargo test -p sortie-engine --test cmommt`.

mod indect;

use indect::claims;
use indect::*;
use proptest::prelude::*;
use sortie_engine::guidance::cmommt::{bottleneck_assignment, metric_a};
use sortie_engine::plan::*;
use sortie_engine::{EngineError, Flight, fly};

/// The least max-distance over every injective target → robot map (brute force).
fn brute_force(d: &[Vec<f64>], n: usize) -> f64 {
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

proptest! {
    /// forall m ≥ n, distances d. D-33's optimum equals brute force; the assignment gives each
    /// target exactly one robot, each robot at most one target, and attains D.
    #[test]
    fn bottleneck_assignment_equals_brute_force(m in 1usize..6, n0 in 1usize..6, seed in prop::collection::vec((0.0f64..10_000.0, 0.0f64..10_000.0), 12)) {
        let n = n0.min(m);
        let robots: Vec<Vec2> = seed.iter().take(m).map(|p| [p.0, p.1]).collect();
        let targets: Vec<Vec2> = seed.iter().rev().take(n).map(|p| [p.1, p.0]).collect();
        let d: Vec<Vec<f64>> = robots.iter().map(|r| targets.iter().map(|t| (r[0] - t[0]).hypot(r[1] - t[1])).collect()).collect();
        let a = bottleneck_assignment(&d, n).expect("feasible with m ≥ n");
        prop_assert_eq!(a.d_max, brute_force(&d, n));
        let mut used = vec![false; m];
        for (k, &i) in a.robot_of_target.iter().enumerate() {
            prop_assert!(!used[i]);
            used[i] = true;
            prop_assert!(d[i][k] <= a.d_max);
        }
    }
}

#[test]
fn fewer_robots_than_targets_is_infeasible() {
    let d = vec![vec![1.0, 2.0, 3.0], vec![3.0, 2.0, 1.0]];
    assert!(bottleneck_assignment(&d, 3).is_none());
    let mut p = apart(ObservationBehaviour::Assignment, 60.0);
    p.vehicles.truncate(1);
    if let TeamKind::Observation(_) = &p.teams[0].kind {
        p.teams[0].members.truncate(1);
    }
    match fly(&p) {
        Err(EngineError::InvalidPlan { message }) => {
            assert!(
                message.contains("team `watch`") && message.contains("infeasible"),
                "{message}"
            )
        }
        other => panic!("expected an infeasible assignment, got {other:?}"),
    }
}

#[test]
fn metric_a_counts_observed_targets() {
    let all = vec![vec![vec![true, false], vec![false, true]]; 5];
    assert_eq!(metric_a(&all, 2), 2.0);
    let none = vec![vec![vec![false, false]; 2]; 5];
    assert_eq!(metric_a(&none, 2), 0.0);
    let half = vec![vec![vec![true, false]], vec![vec![false, false]]];
    assert_eq!(metric_a(&half, 2), 0.5);
}

/// §4.2.3's case: robot `r1` sits between two targets moving apart at 8 m/s; `r2` is free far
/// away (21 km, beyond the predictive range of both), exploring its own corner of the area.
fn apart(behaviour: ObservationBehaviour, duration: f64) -> Plan {
    let g = || {
        Guidance::Cmommt(CmommtVehicle {
            team: "watch".into(),
        })
    };
    plan(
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
    )
}

fn metric(f: &Flight) -> f64 {
    f.teams.iter().find(|t| t.name == "watch").unwrap().metrics["A"]
}

#[test]
fn b_cmommt_fixes_the_robot_between_two_targets() {
    let a = fly(&apart(ObservationBehaviour::ACmommt, 1200.0)).unwrap();
    let b = fly(&apart(ObservationBehaviour::BCmommt, 1200.0)).unwrap();
    let (ma, mb) = (metric(&a), metric(&b));
    eprintln!("A-CMOMMT A = {ma:.3}, B-CMOMMT A = {mb:.3}");
    assert!(mb > ma + 0.2, "B-CMOMMT A = {mb}, A-CMOMMT A = {ma}");
    // The help request was answered.
    assert!(
        b.trajectory("r2")
            .unwrap()
            .decisions
            .iter()
            .any(|d| d.state == "b-help")
    );
    assert!(
        a.trajectory("r2")
            .unwrap()
            .decisions
            .iter()
            .all(|d| d.state != "b-help")
    );
}

#[test]
fn metric_a_is_in_0_n_for_every_behaviour() {
    for b in [
        ObservationBehaviour::ACmommt,
        ObservationBehaviour::BCmommt,
        ObservationBehaviour::Assignment,
    ] {
        let f = fly(&apart(b, 600.0)).unwrap();
        let s = f.teams.iter().find(|t| t.name == "watch").unwrap();
        assert_eq!(s.kind, "observation");
        let a = s.metrics["A"];
        assert!((0.0..=2.0).contains(&a), "{b:?}: A = {a}");
        eprintln!("{b:?}: A = {a:.3}");
    }
}

#[test]
fn the_assignment_team_keeps_both_targets_with_two_robots_at_them() {
    let mut p = apart(ObservationBehaviour::Assignment, 600.0);
    p.vehicles[1].start.at_m = [800.0, 300.0];
    let f = fly(&p).unwrap();
    let s = &f.teams[0];
    assert!(s.metrics["A"] > 1.9, "{s:?}");
    assert!(s.metrics.contains_key("assignment_D_m"));
}

#[test]
fn flights_are_deterministic() {
    for b in [ObservationBehaviour::ACmommt, ObservationBehaviour::BCmommt] {
        let p = apart(b, 300.0);
        assert_eq!(fly(&p).unwrap(), fly(&p).unwrap());
    }
}

/// Robots exploring next to a hard zone: `r1` starts 240 m from it heading straight in (inside
/// the filter's 250 m margin, so every heading breaks the margin at first), `r2` explores an
/// area whose nearest unvisited cells have their centres inside the zone. The targets are
/// never in range, so every robot explores throughout.
fn beside_a_zone(behaviour: ObservationBehaviour) -> Plan {
    let g = || {
        Guidance::Cmommt(CmommtVehicle {
            team: "watch".into(),
        })
    };
    let mut p = plan(
        "cmommt-zone",
        900.0,
        2.0,
        vec![moving("t1", [-18_000.0, 18_000.0], [0.0, 0.0], 900.0)],
        vec![
            uav("r1", [1260.0, 0.0], 0.0, 30.0, g()),
            uav("r2", [-3000.0, -3000.0], 45.0, 30.0, g()),
        ],
        vec![Team {
            name: "watch".into(),
            members: vec!["r1".into(), "r2".into()],
            kind: TeamKind::Observation(Observation {
                targets: vec!["t1".into()],
                behaviour,
                predictive_range_m: 5000.0,
            }),
        }],
    );
    p.map.zones.push(Zone {
        name: "airport".into(),
        shape: Shape::Polygon {
            vertices_m: vec![
                [1500.0, -2500.0],
                [6500.0, -2500.0],
                [6500.0, 2500.0],
                [1500.0, 2500.0],
            ],
        },
        active: None,
        margin_m: 250.0,
    });
    p
}

/// forall exploring behaviour. no robot enters the hard zone: exploration never picks a cell
/// whose centre is in (or within 250 m of) it, and a robot already within the margin takes the
/// escape heading (with B-CMOMMT a robot used to fly 800 m into `airport` of indect-cmommt).
#[test]
fn exploring_robots_keep_out_of_hard_zones() {
    for b in [ObservationBehaviour::ACmommt, ObservationBehaviour::BCmommt] {
        let p = beside_a_zone(b);
        let zone = p.map.zones[0].shape.clone();
        let f = fly(&p).unwrap();
        for r in ["r1", "r2"] {
            let tr = f.trajectory(r).unwrap();
            let deepest = tr
                .samples
                .iter()
                .map(|s| sortie_engine::world::zones::signed_distance(&zone, [s.x_m, s.y_m]))
                .fold(f64::INFINITY, f64::min);
            assert!(
                deepest > 0.0,
                "{b:?}: {r} comes {deepest:.1} m from the zone (negative: inside)"
            );
            assert!(
                tr.decisions.iter().all(|d| d.state == "explore"),
                "{b:?}: {r} only explores"
            );
        }
    }
}

// ------------------------------------------------------------------------------------------------
// The claims of the [D] rows of docs/fidelity.md (measured in `indect/claims.rs`, rows written by
// `tests/estimation.rs`)
// ------------------------------------------------------------------------------------------------

/// Claim 55 (§4.2, D-31): A is in [0, n]; every behaviour scores exactly n = 2 when its sensors
/// see every target all the time; the team's A equals the share counted from the flown
/// trajectories; `metric_a` equals D-31 evaluated here on random B(t).
#[test]
fn metric_a_is_n_when_every_target_is_always_observed() {
    let m = claims::measure_cmommt();
    for a in m.a {
        assert!((0.0..=2.0).contains(&a), "{a}");
    }
    assert_eq!(m.a_full, [2.0, 2.0, 2.0]);
    assert!(m.a_vs_samples < 0.02, "{}", m.a_vs_samples);
    assert_eq!(m.random_dev, 0.0);
    // Claim 56: B-CMOMMT beats A-CMOMMT in the narrated case, through the help request.
    assert!(m.a[1] > m.a[0] + 0.2, "{:?}", m.a);
    assert!(m.help_answered);
}

/// Claim 57 (§4.2.4, D-33): on 1000 random cases (m, n ≤ 6) the assignment's D equals brute
/// force over every injective target → robot map, each target has exactly one robot, each robot
/// at most one target; m < n is refused.
#[test]
fn bip_equals_brute_force_on_small_cases() {
    let m = claims::measure_bip();
    assert!(m.cases > 300 && m.infeasible_cases > 100);
    assert_eq!(m.wrong, 0);
    assert_eq!(m.infeasible_refused, m.infeasible_cases);
}
