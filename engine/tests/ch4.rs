//! The Ch. 4 reference case ([Z] §4.2): TPS vs SCH vs SIM on the
//! scenario of `CH4_SCENARIO.md`, the speed-search mechanism behind claims 7–8 at single
//! updates, plus determinism of the flight bytes.
mod common;
use common::*;
use sortie_engine::guidance::{self, Context};
use sortie_engine::plan::{Guidance, Limits};
use sortie_engine::{Flight, Ptem, Region, State, fly};

fn run(s: &str) -> Flight {
    fly(&ch4_plan(s)).expect("flyable")
}

#[test]
fn exposure_orders_tps_below_sch_below_sim_and_tps_beats_sch_in_time() {
    let (tps, sch, sim) = (run("tps"), run("sch"), run("sim"));
    let (a, b, c) = (&tps.summaries[0], &sch.summaries[0], &sim.summaries[0]);
    for s in [a, b, c] {
        println!(
            "{}: exposure {:.4} length {:.2} km end {:.1} s",
            s.strategy,
            s.exposure,
            s.length_m / 1e3,
            s.end_time_s
        );
        assert!(s.finished);
    }
    // Claim 5.
    assert!(
        a.exposure < b.exposure && b.exposure < c.exposure,
        "{} {} {}",
        a.exposure,
        b.exposure,
        c.exposure
    );
    // Claim 9 (first half; the other is `tps_finishes_first`): TPS before SCH. The source's
    // order of the other two (SIM 3141 s before SCH 3201 s) holds too.
    assert!(a.end_time_s < b.end_time_s);
    assert!(c.end_time_s < b.end_time_s);
    // TPS and SCH never enter A3; SIM flies into threat A.
    assert!(
        tps.trajectories[0]
            .samples
            .iter()
            .all(|s| s.region != Region::A3)
    );
    assert!(
        sch.trajectories[0]
            .samples
            .iter()
            .all(|s| s.region != Region::A3)
    );
    assert!(
        sim.trajectories[0]
            .samples
            .iter()
            .any(|s| s.region == Region::A3)
    );
}

/// Claim 9 ★: TPS finishes first (source 2880 s vs SIM 3141 s and SCH 3201 s).
#[test]
fn tps_finishes_first() {
    let (tps, sch, sim) = (run("tps"), run("sch"), run("sim"));
    let end = |f: &Flight| f.summaries[0].end_time_s;
    assert!(
        end(&tps) < end(&sim) && end(&tps) < end(&sch),
        "{} {} {}",
        end(&tps),
        end(&sim),
        end(&sch)
    );
}

/// Claims 7–8 on the flight: TPS speeds up while passing threat A (SCH and SIM hold 50 m/s),
/// then is at Vmin beside B while it shrinks (1800–2000 s).
#[test]
fn tps_speeds_up_past_a_and_is_at_vmin_beside_b() {
    let tps = run("tps");
    let s = &tps.trajectories[0].samples;
    let v_at = |t: f64| s.iter().find(|x| x.t_s >= t).unwrap().speed_mps;
    assert!(
        s.iter()
            .filter(|x| x.t_s < 1300.0)
            .all(|x| x.speed_mps == 50.0)
    );
    assert!(
        s.iter()
            .filter(|x| (1300.0..1700.0).contains(&x.t_s))
            .any(|x| x.speed_mps > 60.0)
    );
    for t in [1850.0, 1900.0, 1950.0, 2000.0] {
        assert!(
            (v_at(t) - 39.0).abs() < 1e-6,
            "not at Vmin at {t}: {}",
            v_at(t)
        );
    }
    for name in ["sch", "sim"] {
        assert!(
            run(name).trajectories[0]
                .samples
                .iter()
                .all(|x| x.speed_mps == 50.0)
        );
    }
}

/// One TPS update of the scenario's vehicle at `p_km`, heading `heading_deg`, speed `v`, time `t`
/// flying to a single far waypoint at `goal_km`; returns the commanded speed and the case.
fn tps_update(
    p_km: [f64; 2],
    heading_deg: f64,
    v: f64,
    t: f64,
    goal_km: [f64; 2],
) -> (f64, String) {
    let mut w = ch4_waypoints();
    w.waypoints.truncate(1);
    w.waypoints[0].at_m = [goal_km[0] * KM, goal_km[1] * KM];
    let veh = ch4_vehicle("uav", Guidance::Tps(w));
    let mut s = guidance::build(&veh).unwrap();
    let ptem = Ptem::new(&ch4_map());
    let limits: Limits = veh.limits;
    let up = s.update(&Context {
        t,
        ts: 3.0,
        state: State {
            p: [p_km[0] * KM, p_km[1] * KM],
            heading: heading_deg.to_radians(),
            speed: v,
        },
        initial_speed: 50.0,
        limits: &limits,
        ptem: &ptem,
        target: None,
    });
    (up.command.speed, up.state)
}

/// The mechanism of claim 8 at single updates (Arc1 speed points displaced by (V_c + V)Δt/2 and
/// evaluated at t + Δt, Z-5): 4.2 km north of B while it regrows (2080 s, σ ≈ (1.3, 1.2) km,
/// the point is in A2), flying away from B, the speed search commands more than V_c = Vmin; flying
/// towards B it commands less than V_c = 50 m/s.
#[test]
fn speed_search_speeds_up_away_from_a_regrowing_b_and_slows_towards_it() {
    let (v_away, case) = tps_update([-20.0, 4.2], 90.0, 39.0, 2080.0, [-20.0, 40.0]);
    assert!(case == "case-2" || case == "case-3", "{case}");
    assert!(v_away > 39.0 + 1.0, "away from B: {v_away}");
    let (v_towards, case) = tps_update([-20.0, 4.6], -90.0, 50.0, 2080.0, [-20.0, -40.0]);
    assert!(case != "case-1", "{case}");
    assert!(v_towards < 50.0 - 1.0, "towards B: {v_towards}");
}

#[test]
fn all_three_agree_until_the_time_varying_threats_matter() {
    // Claim 6: identical trajectories until threat A's A2 region reaches the route (1335 s here,
    // ≈ 1400 s in the source).
    let (tps, sch, sim) = (run("tps"), run("sch"), run("sim"));
    let upto = |f: &Flight| {
        f.trajectories[0]
            .samples
            .iter()
            .take_while(|s| s.t_s <= 1300.0)
            .cloned()
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (upto(&tps), upto(&sch), upto(&sim));
    assert!(a.len() > 430);
    for ((x, y), z) in a.iter().zip(&b).zip(&c) {
        assert!(
            (x.x_m - y.x_m).abs() < 1e-6 && (x.y_m - y.y_m).abs() < 1e-6,
            "tps/sch differ at {}",
            x.t_s
        );
        assert!(
            (x.x_m - z.x_m).abs() < 1e-6 && (x.y_m - z.y_m).abs() < 1e-6,
            "tps/sim differ at {}",
            x.t_s
        );
    }
    // ... and they do differ later.
    let last = |f: &Flight| {
        f.trajectories[0]
            .samples
            .iter()
            .find(|s| s.t_s >= 1500.0)
            .unwrap()
            .x_m
    };
    assert!((last(&tps) - last(&sim)).abs() > 100.0);
}

#[test]
fn two_runs_give_identical_bytes_on_any_thread_count() {
    let plan = ch4_plan("tps");
    let bytes = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| serde_json::to_vec(&fly(&plan).unwrap()).unwrap())
    };
    let one = bytes(1);
    assert_eq!(one, bytes(1));
    assert_eq!(one, bytes(2));
}

#[test]
fn decisions_explain_every_update() {
    let f = run("tps");
    let t = &f.trajectories[0];
    assert!(!t.decisions.is_empty());
    for d in &t.decisions {
        assert!(d.state.starts_with("case-"));
        assert!(d.factors.iter().any(|(k, _)| k == "reason"));
    }
}

/// What is refused today, and that stand-off (refused until 122b460) now flies. Every guidance
/// strategy in the Plan is flyable alone except `cmommt`, which flies only as a member of an
/// observation team; a team whose members fly the wrong strategy stays refused, never
/// substituted (crate docs: "it returns `UnsupportedTeam` (or another error), never a
/// substitute").
#[test]
fn unflyable_strategies_are_refused_with_a_clear_message() {
    use sortie_engine::EngineError;
    use sortie_engine::plan::*;
    let standoff = || {
        Guidance::Standoff(Standoff {
            target: "x".into(),
            radius_m: 1000.0,
            direction: OrbitDirection::Clockwise,
        })
    };
    // A stationary target 3 km ahead (west) of the Ch. 4 start.
    let target = || Target {
        name: "x".into(),
        start_m: [(CH4_START_KM[0] - 3.0) * KM, CH4_START_KM[1] * KM],
        motion: TargetMotion::Laws {
            phases: vec![LawPhase {
                from_s: 0.0,
                speed: Expr::Const(0.0),
                heading: Expr::Const(0.0),
            }],
        },
    };

    // A stand-off vehicle now flies: it orbits its target, not a substitute strategy.
    let mut plan = ch4_plan("tps");
    plan.vehicles[0].guidance = standoff();
    plan.targets = vec![target()];
    plan.duration_s = 600.0;
    let f = fly(&plan).expect("standoff is flyable");
    assert_eq!(f.summaries[0].strategy, "standoff");
    assert!(
        f.trajectories[0]
            .decisions
            .iter()
            .any(|d| d.state == "orbit")
    );

    // ... but it still needs its target: an unknown one is an invalid plan, named.
    plan.targets.clear();
    let err = fly(&plan).unwrap_err();
    assert_eq!(
        err,
        EngineError::InvalidPlan {
            message: "unknown target `x`".into()
        }
    );
    assert_eq!(err.to_string(), "invalid plan: unknown target `x`");

    // A `cmommt` vehicle that no observation team lists is refused, naming vehicle and team.
    let mut plan = ch4_plan("tps");
    plan.vehicles[0].guidance = Guidance::Cmommt(CmommtVehicle {
        team: "watch".into(),
    });
    let err = fly(&plan).unwrap_err();
    assert_eq!(
        err,
        EngineError::InvalidPlan { message: "vehicle `uav` flies cmommt with team `watch`, which is no observation team listing it".into() }
    );
    assert!(
        err.to_string()
            .starts_with("invalid plan: vehicle `uav` flies cmommt"),
        "{err}"
    );

    // A team whose member flies the wrong strategy is refused as not flyable, naming the member.
    let mut plan = ch4_plan("tps"); // the vehicle flies TPS
    plan.targets = vec![target()];
    plan.teams = vec![Team {
        name: "ring".into(),
        members: vec!["uav".into()],
        kind: TeamKind::StandoffGroup(StandoffGroup {
            target: "x".into(),
            radius_m: 1000.0,
            direction: OrbitDirection::Clockwise,
            phase_gain: 0.5,
        }),
    }];
    let err = fly(&plan).unwrap_err();
    assert_eq!(
        err,
        EngineError::UnsupportedTeam {
            team: "ring".into(),
            kind: "standoff-group with member `uav` not flying standoff".into()
        }
    );
    assert!(err.to_string().contains("not flyable"), "{err}");
    // The same team with the member flying stand-off flies.
    plan.vehicles[0].guidance = standoff();
    plan.duration_s = 600.0;
    assert_eq!(
        fly(&plan)
            .expect("a stand-off group of stand-off vehicles flies")
            .summaries[0]
            .strategy,
        "standoff"
    );
}
