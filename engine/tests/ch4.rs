//! The Ch. 4 reference case ([Z] §4.2): TPS vs SCH vs SIM on `specs/ch4-tps.mission` (the
//! scenario of `CH4_SCENARIO.md`), the speed-search mechanism behind claims 7–8 at single
//! updates, determinism of the flight bytes, the spec header's numbers re-measured and the Ch. 4
//! section of `docs/fidelity.md` (claims 5–10).
//!
//! The flights are the spec's: each strategy's vehicle flown alone from the spec's Plan (they
//! are independent: no collision terms), once per binary. `common::ch4_plan` (used by the
//! single-update tests and other binaries) is asserted equal to the spec.
mod common;
#[path = "common/fidelity.rs"]
mod fidelity;
#[path = "common/specs.rs"]
mod specs;
use common::*;
use sortie_engine::guidance::{self, Context};
use sortie_engine::plan::{Guidance, Limits, Plan};
use sortie_engine::{Flight, Ptem, Region, State, fly};
use std::sync::OnceLock;

/// The spec's Plan with only vehicle `s` (rules, checks and expectations dropped).
fn spec_plan_of(s: &str) -> Plan {
    let mut p = specs::spec_plan("ch4-tps");
    p.vehicles.retain(|v| v.name == s);
    assert_eq!(p.vehicles.len(), 1, "the spec has no vehicle {s}");
    p.rules.clear();
    p.checks.clear();
    p.expectations.clear();
    p
}

/// The spec's flight of strategy `s` ("tps", "sch" or "sim"), flown once per binary.
fn run(s: &str) -> &'static Flight {
    static F: OnceLock<Vec<(String, Flight)>> = OnceLock::new();
    let all = F.get_or_init(|| {
        std::thread::scope(|sc| {
            let hs: Vec<_> = ["tps", "sch", "sim"]
                .into_iter()
                .map(|n| sc.spawn(move || (n.to_string(), fly(&spec_plan_of(n)).expect("flyable"))))
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        })
    });
    &all.iter().find(|(n, _)| n == s).expect("strategy").1
}

/// One source of truth: the Rust scenario `common::ch4_plan` is the spec's, number for number
/// (map, area, timing, vehicle, waypoints), only the vehicle's name differs.
#[test]
fn common_scenario_is_the_spec_s() {
    for s in ["tps", "sch", "sim"] {
        let spec = spec_plan_of(s);
        let mut ours = ch4_plan(s);
        ours.vehicles[0].name = s.into();
        for t in &mut ours.map.threats {
            t.name = t.name.to_lowercase(); // the spec's threats are `a`, `b`, `s1` …
        }
        assert_eq!(ours.map, spec.map, "{s}: map");
        assert_eq!(ours.area, spec.area);
        assert_eq!(
            (
                ours.duration_s,
                ours.step_s,
                ours.dynamics_step_s,
                ours.seed
            ),
            (
                spec.duration_s,
                spec.step_s,
                spec.dynamics_step_s,
                spec.seed
            )
        );
        // Representational differences, and only these: the spec writes ψmax as
        // 8.333333333333334 deg/s (1 ulp from 25°/3 s), its waypoints carry source locations, and
        // SCH/SIM (no speed search) take the default speed-point count.
        let mut theirs = spec.vehicles.clone();
        let (a, b) = (
            ours.vehicles[0].limits.turn_rate_radps,
            theirs[0].limits.turn_rate_radps,
        );
        assert!(
            (a - b).abs() <= 2.0 * f64::EPSILON * a,
            "{s}: turn rate {a} vs {b}"
        );
        theirs[0].limits.turn_rate_radps = a;
        if let (
            Guidance::Tps(w) | Guidance::Sch(w) | Guidance::Sim(w),
            Guidance::Tps(v) | Guidance::Sch(v) | Guidance::Sim(v),
        ) = (&mut theirs[0].guidance, &ours.vehicles[0].guidance)
        {
            for (x, y) in w.waypoints.iter_mut().zip(&v.waypoints) {
                x.loc = y.loc;
            }
            if s != "tps" {
                w.speed_points = v.speed_points;
            }
        }
        assert_eq!(ours.vehicles, theirs, "{s}: vehicle");
    }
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
    // Claim 5's ratios, within 15 % of the source's 0.79 and 1.77 (`claim5_holds`).
    assert!(
        claim5_holds(all_measured()),
        "ratios {} {}",
        a.exposure / b.exposure,
        c.exposure / b.exposure
    );
    // Claim 9 (first half; the other is `tps_finishes_first`): TPS before SCH. The source's
    // order of the other two (SIM 3141 s before SCH 3201 s) holds too.
    assert!(a.end_time_s < b.end_time_s);
    assert!(c.end_time_s < b.end_time_s);
    // TPS and SCH never enter A3; SIM flies into threat A's A2 region, on the designed crossing
    // (5 km from A's centre, from the source's SIM/SCH ratio) not into its A3 core.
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
            .all(|s| s.region != Region::A3)
    );
    assert!(
        sim.trajectories[0]
            .samples
            .iter()
            .any(|s| (1300.0..1700.0).contains(&s.t_s) && s.region == Region::A2)
    );
}

/// Claim 9 ★: TPS finishes first (source 2880 s vs SIM 3141 s and SCH 3201 s).
#[test]
fn tps_finishes_first() {
    let (tps, sch, sim) = (run("tps"), run("sch"), run("sim"));
    let end = |f: &Flight| f.summaries[0].end_time_s;
    assert!(
        end(tps) < end(sim) && end(tps) < end(sch),
        "{} {} {}",
        end(tps),
        end(sim),
        end(sch)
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
/// flying to a single far waypoint at `goal_km`; returns the command and the case.
fn tps_update(
    p_km: [f64; 2],
    heading_deg: f64,
    v: f64,
    t: f64,
    goal_km: [f64; 2],
) -> (sortie_engine::vehicle::Command, String) {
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
    (up.command, up.state)
}

/// ∂f/∂t (per m² per s) at the Arc1 point of the commanded heading (distance V_c Δt), at t + Δt:
/// a central difference of the map itself, independent of the search.
fn df_dt_at_arc1(p_km: [f64; 2], vc: f64, t: f64, heading: f64) -> f64 {
    let ptem = Ptem::new(&ch4_map());
    let (s, c) = heading.sin_cos();
    let q = [p_km[0] * KM + vc * 3.0 * c, p_km[1] * KM + vc * 3.0 * s];
    let h = 0.5;
    (ptem.value(q, t + 3.0 + h) - ptem.value(q, t + 3.0 - h)) / (2.0 * h)
}

/// The mechanism of claims 7–8 at single updates (Z-5: a speed point changes only the time at
/// which the heading's Arc1 point is reached, §4.1.2): beside B while it regrows (2080 s) the map
/// at the commanded Arc1 point rises with time and TPS commands more than V_c = Vmin (arrive
/// earlier); while B shrinks (1900 s) it falls and TPS commands less than V_c = 50 m/s (arrive
/// later); at 1000 s, with B constant and A 30 km away, the map there is static, and TPS in A2
/// keeps V_c exactly although it searches (the old reading, a speed point displacing the
/// position, slowed down ahead of any threat).
#[test]
fn speed_search_follows_the_time_variation_of_the_map() {
    let p = [-20.0, 4.2];
    let (cmd, case) = tps_update(p, 90.0, 39.0, 2080.0, [-20.0, 40.0]);
    assert!(case == "case-2" || case == "case-3", "{case}");
    assert!(df_dt_at_arc1(p, 39.0, 2080.0, cmd.heading) > 0.0);
    assert!(cmd.speed > 39.0 + 1.0, "regrowing B: {}", cmd.speed);
    let p = [-20.0, 4.6];
    let (cmd, case) = tps_update(p, -90.0, 50.0, 1900.0, [-20.0, -40.0]);
    assert!(case != "case-1", "{case}");
    assert!(df_dt_at_arc1(p, 50.0, 1900.0, cmd.heading) < 0.0);
    assert!(cmd.speed < 50.0 - 1.0, "shrinking B: {}", cmd.speed);
    let p = [-20.0, 4.6];
    let (cmd, case) = tps_update(p, -90.0, 50.0, 1000.0, [-20.0, -40.0]);
    assert!(case != "case-1", "{case}");
    assert_eq!(df_dt_at_arc1(p, 50.0, 1000.0, cmd.heading), 0.0);
    assert_eq!(cmd.speed, 50.0, "static map");
}

#[test]
fn all_three_agree_until_the_time_varying_threats_matter() {
    // Claim 6: identical trajectories until threat A's A2 region reaches the route (1395 s here,
    // ≈ 1400 s in the source).
    let (tps, sch, sim) = (run("tps"), run("sch"), run("sim"));
    let upto = |f: &Flight| {
        f.trajectories[0]
            .samples
            .iter()
            .take_while(|s| s.t_s <= 1300.0)
            .map(|s| s.to_sample())
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (upto(tps), upto(sch), upto(sim));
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
    assert!((last(tps) - last(sim)).abs() > 100.0);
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

// ------------------------------------------------------------- measured figures and fidelity

/// What the test measures on one strategy's spec flight.
#[derive(Debug, Clone)]
struct Measured {
    exposure: f64,
    length_km: f64,
    end_s: f64,
    /// Time spent in A3 (f ≥ fr) on the recorded samples, and its first and last sample.
    a3_s: f64,
    a3_span: Option<(f64, f64)>,
    /// First sample whose heading leaves the first leg's heading by more than 1°.
    first_turn_s: Option<f64>,
    /// First sample whose speed differs from V0 = 50 m/s.
    first_speed_change_s: Option<f64>,
    /// Peak speed over [1300 s, 1800 s] (passing threat A).
    peak_speed_a: f64,
    /// Farthest distance either side of the first leg's line before W1.
    max_offset_leg1_m: f64,
    /// Time at Vmin (39 m/s) within [1800 s, 2200 s] (B shrinking and regrowing).
    vmin_s_b: f64,
    /// Peak speed after 2200 s (B back at full size).
    peak_speed_after_b: f64,
    /// Time in A2 (fmax ≤ f < fr) after 2000 s.
    a2_after_2000_s: f64,
}

fn measure(f: &Flight) -> Measured {
    let s = f.trajectories[0].samples.to_vec();
    let sum = &f.summaries[0];
    let dt = |i: usize| {
        if i + 1 < s.len() {
            s[i + 1].t_s - s[i].t_s
        } else {
            0.0
        }
    };
    let mut m = Measured {
        exposure: sum.exposure,
        length_km: sum.length_m / 1e3,
        end_s: sum.end_time_s,
        a3_s: 0.0,
        a3_span: None,
        first_turn_s: None,
        first_speed_change_s: None,
        peak_speed_a: 0.0,
        max_offset_leg1_m: 0.0,
        vmin_s_b: 0.0,
        peak_speed_after_b: 0.0,
        a2_after_2000_s: 0.0,
    };
    let mut leg1 = true;
    // The first leg: from the start along its heading to W1 (CH4_SCENARIO.md).
    let hd = CH4_START_HEADING_DEG;
    let (sn, cs) = hd.to_radians().sin_cos();
    let (x0, y0) = (CH4_START_KM[0] * KM, CH4_START_KM[1] * KM);
    let w1 = [CH4_WAYPOINTS_KM[0][0] * KM, CH4_WAYPOINTS_KM[0][1] * KM];
    for (i, x) in s.iter().enumerate() {
        if x.region == Region::A3 {
            m.a3_s += dt(i);
            m.a3_span = Some(m.a3_span.map_or((x.t_s, x.t_s), |(a, _)| (a, x.t_s)));
        }
        if m.first_turn_s.is_none()
            && ((x.heading_rad.to_degrees() - hd + 180.0).rem_euclid(360.0) - 180.0).abs() > 1.0
        {
            m.first_turn_s = Some(x.t_s);
        }
        if m.first_speed_change_s.is_none() && (x.speed_mps - 50.0).abs() > 1e-6 {
            m.first_speed_change_s = Some(x.t_s);
        }
        if (1300.0..=1800.0).contains(&x.t_s) {
            m.peak_speed_a = m.peak_speed_a.max(x.speed_mps);
        }
        if leg1 {
            let across = -(x.x_m - x0) * sn + (x.y_m - y0) * cs;
            m.max_offset_leg1_m = m.max_offset_leg1_m.max(across.abs());
            if (x.x_m - w1[0]).hypot(x.y_m - w1[1]) <= 1000.0 {
                leg1 = false;
            }
        }
        if (1800.0..=2200.0).contains(&x.t_s) && (x.speed_mps - 39.0).abs() < 1e-6 {
            m.vmin_s_b += dt(i);
        }
        if x.t_s > 2200.0 {
            m.peak_speed_after_b = m.peak_speed_after_b.max(x.speed_mps);
        }
        if x.t_s >= 2000.0 && x.region == Region::A2 {
            m.a2_after_2000_s += dt(i);
        }
    }
    m
}

fn all_measured() -> &'static [Measured; 3] {
    static M: OnceLock<[Measured; 3]> = OnceLock::new();
    M.get_or_init(|| {
        [
            measure(run("tps")),
            measure(run("sch")),
            measure(run("sim")),
        ]
    })
}

/// The first time two strategies' positions part by more than 1 m.
fn split_time_s() -> f64 {
    let (a, b, c) = (run("tps"), run("sch"), run("sim"));
    let (a, b, c) = (
        &a.trajectories[0].samples,
        &b.trajectories[0].samples,
        &c.trajectories[0].samples,
    );
    for ((x, y), z) in a.iter().zip(b).zip(c) {
        let d1 = (x.x_m - y.x_m).hypot(x.y_m - y.y_m);
        let d2 = (x.x_m - z.x_m).hypot(x.y_m - z.y_m);
        if d1 > 1.0 || d2 > 1.0 {
            return x.t_s;
        }
    }
    f64::INFINITY
}

/// Every command of every strategy within the vehicle's limits (claim 10), as the loop applies
/// them: |ψ_cmd − ψ| ≤ ψmax per update, V_cmd in [Vmin, Vmax] and in V ± a Δt.
fn commands_within_limits(name: &str) -> (usize, usize) {
    let f = run(name);
    let tr = &f.trajectories[0];
    let v = &spec_plan_of(name).vehicles[0];
    let l = &v.limits;
    let psi_max = l.turn_rate_radps * 3.0;
    let mut bad = 0;
    for d in &tr.decisions {
        let before = tr
            .samples
            .iter()
            .rev()
            .find(|s| s.t_s <= d.t_s + 1e-9)
            .expect("a sample before");
        let turn = sortie_engine::vehicle::wrap_pi(d.heading_cmd_rad - before.heading_rad).abs();
        let v_ok = d.speed_cmd_mps >= l.speed_min_mps - 1e-9
            && d.speed_cmd_mps <= l.speed_max_mps + 1e-9
            && d.speed_cmd_mps >= before.speed_mps + l.accel_min_mps2 * 3.0 - 1e-6
            && d.speed_cmd_mps <= before.speed_mps + l.accel_max_mps2 * 3.0 + 1e-6;
        if turn > psi_max + 1e-6 || !v_ok {
            bad += 1;
        }
    }
    (bad, tr.decisions.len())
}

/// The search of the designed elements (`tests/regressions/ch4_search.py`, CH4_SCENARIO.md):
/// what was flown and what held, by the criteria of this file's fidelity rows.
const ALT_SEARCH: &str = "search of 2026-12-25: 3,101 designs (a random grid of 600 and five hill-climbs of 400–600, from the design of 2026-12-24 and from the best found), 2,926 flown (the others put the start outside the area), each scored on claims 5–9 by the criteria of these rows; 1,345 held claims 6 and 9 with claim 5's order; of these 38 held claim 5 (both ratios within 15 %), 167 claim 8, 25 claims 5 and 8 together (the spec's design is the best of these), 395 TPS's first reaction at least one update before SCH's first turn, none claim 7 (its +10..+32 % peak held on 24 designs, none of them with claims 6 and 9 and claim 5's order); on the 25, TPS and SCH react at the same update";

/// The source's figures (§4.2).
const SRC_EXPOSURE: [f64; 3] = [0.1221, 0.1552, 0.2746];
const SRC_LENGTH_KM: [f64; 3] = [158.03, 160.20, 157.20];
const SRC_END_S: [f64; 3] = [2880.0, 3201.0, 3141.0];
const NAMES: [&str; 3] = ["tps", "sch", "sim"];

/// The spec header's result lines, rendered from this run.
fn header_lines() -> Vec<String> {
    let m = all_measured();
    let mut out = vec![];
    for i in 0..3 {
        out.push(format!(
            "//   {:<8}  {:.4}    {:.2} km  {:.1} s   ({}, {:.2} km, {} s)",
            NAMES[i],
            m[i].exposure,
            m[i].length_km,
            m[i].end_s,
            SRC_EXPOSURE[i],
            SRC_LENGTH_KM[i],
            SRC_END_S[i]
        ));
    }
    out.push(format!(
        "// measured: split {:.0} s; TPS peak {:.1} m/s while passing A, first turn TPS {} s / SCH {} s;",
        split_time_s(),
        m[0].peak_speed_a,
        opt(m[0].first_turn_s),
        opt(m[1].first_turn_s)
    ));
    out.push(format!(
        "// SIM in A3 {:.0} s ({}); TPS at Vmin {:.0} s in 1800-2200 s, peak after 2200 s {:.1} m/s;",
        m[2].a3_s,
        span(m[2].a3_span),
        m[0].vmin_s_b,
        m[0].peak_speed_after_b
    ));
    out.push(format!(
        "// SCH in A2 {:.0} s after 2000 s; exposure ratios TPS/SCH {:.2} (source 0.79), SIM/SCH {:.2} (1.77).",
        m[1].a2_after_2000_s,
        m[0].exposure / m[1].exposure,
        m[2].exposure / m[1].exposure
    ));
    out
}

fn opt(t: Option<f64>) -> String {
    t.map_or("never".into(), |t| format!("{t:.0}"))
}

fn span(s: Option<(f64, f64)>) -> String {
    s.map_or("never".into(), |(a, b)| format!("{a:.0}-{b:.0} s"))
}

/// The results table of `CH4_SCENARIO.md`, rendered from this run: a stale row fails here.
#[test]
fn scenario_doc_table_carries_the_measured_numbers() {
    let doc = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/CH4_SCENARIO.md"),
    )
    .unwrap();
    let m = all_measured();
    for (i, label) in ["TPS", "SCH", "SIM"].iter().enumerate() {
        let a3_samples = run(NAMES[i]).trajectories[0]
            .samples
            .iter()
            .filter(|s| s.region == Region::A3)
            .count();
        let row = format!(
            "| {label} | {:.4} | {:.2} km | {:.1} s | {a3_samples} | {}, {:.2}, {} |",
            m[i].exposure,
            m[i].length_km,
            m[i].end_s,
            SRC_EXPOSURE[i],
            SRC_LENGTH_KM[i],
            SRC_END_S[i]
        );
        assert!(doc.contains(&row), "CH4_SCENARIO.md lacks\n{row}");
    }
}

/// Every number of the spec header's results, rendered from this run: a stale header fails here.
#[test]
fn spec_header_carries_the_measured_numbers() {
    let text = specs::spec_text("ch4-tps");
    for l in header_lines() {
        assert!(
            text.contains(l.as_str()),
            "specs/ch4-tps.mission header lacks\n{l}\n(all lines:\n{})",
            header_lines().join("\n")
        );
    }
}

#[test]
fn fidelity_rows_of_ch4() {
    let m = all_measured();
    let (t, c, i) = (&m[0], &m[1], &m[2]);
    let split = split_time_s();
    let rows = vec![
        fidelity::Claim {
            id: "5",
            source: "[Z] §4.2 ★",
            source_figure: "total exposure TPS 0.1221 < SCH 0.1552 < SIM 0.2746 (ratios TPS/SCH 0.79, SIM/SCH 1.77)",
            measured: format!(
                "TPS {:.4} < SCH {:.4} < SIM {:.4}: ratios {:.2}, {:.2}; SIM in A3 {:.0} s ({})",
                t.exposure,
                c.exposure,
                i.exposure,
                t.exposure / c.exposure,
                i.exposure / c.exposure,
                i.a3_s,
                span(i.a3_span)
            ),
            reproduced: claim5_holds(m),
            cause: Box::leak(format!("the order is reproduced; the ratios TPS/SCH {:.2} (0.79) and SIM/SCH {:.2} (1.77) are outside 15 % of the source's (designed elements: CH4_SCENARIO.md, {ALT_SEARCH})", t.exposure / c.exposure, i.exposure / c.exposure).into_boxed_str()),
            test: "ch4::exposure_orders_tps_below_sch_below_sim_and_tps_beats_sch_in_time",
        },
        fidelity::Claim {
            id: "6",
            source: "[Z] §4.2",
            source_figure: "all three coincide until ≈ 1400 s",
            measured: format!("positions identical until {split:.0} s"),
            reproduced: (1250.0..=1550.0).contains(&split),
            cause: "",
            test: "ch4::all_three_agree_until_the_time_varying_threats_matter",
        },
        fidelity::Claim {
            id: "7",
            source: "[Z] §4.2",
            source_figure: "TPS reacts earlier than SCH, accelerating ≈ 20 % (≈ 60 m/s) to pass ahead of A; SCH reacts later and turns wider; SIM flies into the threat",
            measured: format!(
                "TPS peak {:.1} m/s (+{:.0} %), first speed change {} s, first turn {} s; SCH first turn {} s; widest offset from leg 1 TPS {:.2} km, SCH {:.2} km; SIM in A3 {:.0} s",
                t.peak_speed_a,
                (t.peak_speed_a / 50.0 - 1.0) * 100.0,
                opt(t.first_speed_change_s),
                opt(t.first_turn_s),
                opt(c.first_turn_s),
                t.max_offset_leg1_m / 1e3,
                c.max_offset_leg1_m / 1e3,
                i.a3_s
            ),
            reproduced: claim7_parts(m, sim_in_a2_passing_a()).iter().all(|&b| b),
            cause: Box::leak(format!("TPS does not react earlier than SCH: on both maps (TPS's at its arrival times, t + Δt; SCH's the current one) ψ_ref's Arc1 point leaves A1 at the same update, and both react there (`tps_look_ahead_leads_sch_by_at_most_one_update`); SCH's detour is wider and SIM flies through A's A2 region, as in the source. The speed-up is not ≈ 20 %: {}; case 1 then holds that speed in A1 (§4.1.2.3: \"the current speed of the UAV\"; the narrative's \"this speed is maintained\"). A speed point changes only the time at which its heading's Arc1 point is reached (Z-5, read from §4.1.2: \"the time at which to reach the next position can be varied by changing the speed\"; tps.rs), less than 1 s over the speed range, and the search is heading-major and ends at its first A1 point (rule (b) of §4.1.2.2), so at A's edge it commands whatever speed first brings the heading nearest ψ_ref into A1, often the fastest: a step set by where the contour lies within that sub-second band, not by a parameter. For the same reason TPS's lead over SCH is at most one update whatever A's speed or the leg (`look_ahead_lead_is_at_most_one_update_for_any_designed_a`), not the source's 200 s between TPS's speed-up (1400 s) and its turn (1600 s). In the search of the designed elements ({ALT_SEARCH}) the peak by A was within +10..+32 % on some designs and TPS reacted one update before SCH on others, neither together with claims 5, 6, 8 and 9", tps_speed_changes_text()).into_boxed_str()),
            test: "ch4::tps_reaction_measured, ch4::tps_speed_changes_end_at_the_first_a1_point",
        },
        fidelity::Claim {
            id: "8",
            source: "[Z] §4.2",
            source_figure: "TPS slows to Vmin and waits while B shrinks, then speeds up (80 % above Vmin); SCH is exposed ≈ 200 s",
            measured: format!(
                "TPS at Vmin {:.0} s within 1800–2200 s, peak speed after 2200 s {:.1} m/s; SCH in A2 {:.0} s after 2000 s",
                t.vmin_s_b, t.peak_speed_after_b, c.a2_after_2000_s
            ),
            reproduced: claim8_parts(m).iter().all(|&b| b),
            cause: "a part of claim 8 fails on this design (criteria: `claim8_parts`); on the design of 2026-12-24 (W2 at (−20, 5.5) km) TPS reached W2 at B's smallest and left B's A2 before it regrew, where case 1 keeps V_c",
            test: "ch4::tps_reaction_measured, ch4::tps_speed_changes_end_at_the_first_a1_point",
        },
        fidelity::Claim {
            id: "9",
            source: "[Z] §4.2 ★",
            source_figure: "TPS finishes first: 2880 s vs SCH 3201 s, SIM 3141 s; lengths close (157–160 km)",
            measured: format!(
                "end TPS {:.1} s, SCH {:.1} s, SIM {:.1} s; lengths {:.2} / {:.2} / {:.2} km (spread {:.1} %)",
                t.end_s,
                c.end_s,
                i.end_s,
                t.length_km,
                c.length_km,
                i.length_km,
                lengths_spread(m) * 100.0
            ),
            reproduced: t.end_s < c.end_s
                && t.end_s < i.end_s
                && i.end_s < c.end_s
                && lengths_spread(m) < 0.05,
            cause: "",
            test: "ch4::tps_finishes_first",
        },
        fidelity::Claim {
            id: "10",
            source: "[Z] §4.1.1, §10.1",
            source_figure: "every command respects ψmax, [Vmin, Vmax] and [amin, amax]",
            measured: {
                let r: Vec<String> = NAMES
                    .iter()
                    .map(|n| {
                        let (b, n_d) = commands_within_limits(n);
                        format!("{n} {b} of {n_d} outside")
                    })
                    .collect();
                r.join(", ")
            },
            reproduced: NAMES.iter().all(|n| commands_within_limits(n).0 == 0),
            cause: "",
            test: "ch4::every_command_within_the_limits",
        },
    ];
    fidelity::check_section(
        "ch4",
        "[Z] Ch. 4 — TPS vs SCH vs SIM (specs/ch4-tps.mission)",
        &rows,
    );
}

/// Claim 5's verdict (the criteria `tests/regressions/ch4_search.py` scores designs on): the
/// order TPS < SCH < SIM and both ratios within 15 % of the source's (0.79, 1.77).
fn claim5_holds(m: &[Measured; 3]) -> bool {
    let (r1, r2) = (m[0].exposure / m[1].exposure, m[2].exposure / m[1].exposure);
    m[0].exposure < m[1].exposure
        && m[1].exposure < m[2].exposure
        && (r1 / 0.79 - 1.0).abs() <= 0.15
        && (r2 / 1.77 - 1.0).abs() <= 0.15
}

/// Claim 7's parts (as `ch4_search.py` scores them): TPS's first reaction (speed or heading) at
/// least one update before SCH's first turn; TPS's first speed change no later than its first
/// turn; TPS's peak speed passing A (1300–1800 s) within +10..+32 % of V0 (source ≈ +20 %);
/// SCH's detour from leg 1 wider than TPS's; SIM in A2 while passing A.
fn claim7_parts(m: &[Measured; 3], sim_in_a2: bool) -> [bool; 5] {
    let (t, c) = (&m[0], &m[1]);
    let react = t
        .first_speed_change_s
        .unwrap_or(f64::INFINITY)
        .min(t.first_turn_s.unwrap_or(f64::INFINITY));
    [
        react + 3.0 <= c.first_turn_s.unwrap_or(f64::INFINITY),
        t.first_speed_change_s
            .is_some_and(|v| v <= t.first_turn_s.unwrap_or(f64::INFINITY)),
        (55.0..=66.0).contains(&t.peak_speed_a),
        c.max_offset_leg1_m > t.max_offset_leg1_m,
        sim_in_a2,
    ]
}

/// Claim 8's parts (as `ch4_search.py` scores them): TPS at Vmin ≥ 100 s within 1800–2200 s
/// (source ≈ 150 s), TPS faster than 45 m/s after 2200 s (it speeds up again; the 80 % is not a
/// target, Z-6), SCH in A2 100–300 s after 2000 s (source ≈ 200 s).
fn claim8_parts(m: &[Measured; 3]) -> [bool; 3] {
    [
        m[0].vmin_s_b >= 100.0,
        m[0].peak_speed_after_b >= 45.0,
        (100.0..=300.0).contains(&m[1].a2_after_2000_s),
    ]
}

/// SIM in A2 at some sample of 1300–1800 s (passing A).
fn sim_in_a2_passing_a() -> bool {
    run("sim").trajectories[0]
        .samples
        .iter()
        .any(|s| (1300.0..=1800.0).contains(&s.t_s) && s.region == Region::A2)
}

fn lengths_spread(m: &[Measured; 3]) -> f64 {
    let l: Vec<f64> = m.iter().map(|x| x.length_km).collect();
    let (lo, hi) = (
        l.iter().copied().fold(f64::INFINITY, f64::min),
        l.iter().copied().fold(0.0, f64::max),
    );
    hi / lo - 1.0
}

/// Claim 10: every command of the three spec flights is within ψmax, [Vmin, Vmax] and the
/// update's acceleration range.
#[test]
fn every_command_within_the_limits() {
    for n in NAMES {
        let (bad, total) = commands_within_limits(n);
        assert!(total > 900, "{n}: {total} decisions");
        assert_eq!(bad, 0, "{n}: {bad} of {total} commands outside the limits");
    }
}

/// Claims 7 and 8 as measured (the parts of claim 7 that differ from the source are asserted as
/// they are, so a change in the engine that reproduces them shows here): TPS changes speed no
/// later than it turns, TPS and SCH turn first at the same update (`tps_look_ahead_…`), the
/// speed-up by A beyond the source's ≈ +20 % (one step to V_c + a_max Δt,
/// `tps_speed_changes_…`), SCH's detour wider; TPS at Vmin beside B for more than the source's
/// ≈ 150 s and faster again after B regrows, SCH in A2 after 2000 s (claim 8).
#[test]
fn tps_reaction_measured() {
    let m = all_measured();
    let (t, c) = (&m[0], &m[1]);
    assert!(t.first_speed_change_s.unwrap() <= t.first_turn_s.unwrap());
    assert_eq!(t.first_turn_s, c.first_turn_s, "TPS and SCH first turn");
    assert!(
        t.peak_speed_a > 66.0 && t.peak_speed_a < 90.0,
        "peak {}",
        t.peak_speed_a
    );
    assert!(c.max_offset_leg1_m > t.max_offset_leg1_m);
    assert!(t.vmin_s_b >= 150.0, "{}", t.vmin_s_b);
    assert!(t.peak_speed_after_b > 45.0, "{}", t.peak_speed_after_b);
    assert!(c.a2_after_2000_s > 100.0, "{}", c.a2_after_2000_s);
    assert_eq!(claim8_parts(m), [true; 3], "claim 8");
}

/// Claims 7–8, the mechanism of TPS's speed: over its pass by A (1380–1500 s) and by B
/// (1500–2600 s), the updates at which TPS's commanded speed changed (by more than 0.5 m/s),
/// grouped by the reason the update gives, and the speed held in A1 afterwards.
struct SpeedChanges {
    /// (window, changes, changes whose search ended at its first Arc1 point in A1)
    windows: Vec<((f64, f64), usize, usize)>,
    /// the first speed change passing A: (time, from, to)
    first_step: (f64, f64, f64),
    /// commanded speeds of the case-1 ("all Arc1 in A1") updates of 1460–1700 s: (min, max)
    a1_after_a: (f64, f64),
}

fn tps_speed_changes() -> SpeedChanges {
    let u = run("tps").trajectory("tps").unwrap();
    let reason = |d: &sortie_engine::trajectory::Decision| {
        d.factors
            .iter()
            .find(|(k, _)| *k == "reason")
            .map(|(_, v)| v.clone())
            .unwrap_or_default()
    };
    let first_step = u
        .decisions
        .to_vec()
        .windows(2)
        .find(|w| (w[1].speed_cmd_mps - w[0].speed_cmd_mps).abs() > 0.5)
        .map(|w| (w[1].t_s, w[0].speed_cmd_mps, w[1].speed_cmd_mps))
        .expect("a speed change");
    let windows = [(1380.0, 1500.0), (1500.0, 2600.0)]
        .into_iter()
        .map(|(t0, t1)| {
            let mut n = 0;
            let mut a1 = 0;
            for w in u.decisions.to_vec().windows(2) {
                if w[1].t_s < t0 || w[1].t_s > t1 {
                    continue;
                }
                if (w[1].speed_cmd_mps - w[0].speed_cmd_mps).abs() > 0.5 {
                    n += 1;
                    if reason(&w[1]) == "search reached A1" {
                        a1 += 1;
                    }
                }
            }
            ((t0, t1), n, a1)
        })
        .collect();
    let v: Vec<f64> = u
        .decisions
        .iter()
        .filter(|d| d.t_s >= 1460.0 && d.t_s <= 1670.0 && d.state == "case-1")
        .map(|d| d.speed_cmd_mps)
        .collect();
    SpeedChanges {
        first_step,
        windows,
        a1_after_a: (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        ),
    }
}

fn tps_speed_changes_text() -> String {
    let s = tps_speed_changes();
    let w: Vec<String> = s
        .windows
        .iter()
        .map(|((a, b), n, a1)| {
            format!("{a:.0}–{b:.0} s: {n} speed changes, {a1} of them at a search that ended at its first A1 point")
        })
        .collect();
    let (t0, v0, v1) = s.first_step;
    format!(
        "first step {v0:.1} → {v1:.1} m/s ({:+.0} %) at {t0:.0} s; {}; in A1 after A (case 1, 1460–1670 s) TPS holds {:.1}–{:.1} m/s",
        (v1 / v0 - 1.0) * 100.0,
        w.join("; "),
        s.a1_after_a.0,
        s.a1_after_a.1
    )
}

/// Claims 7–8, why (§4.1.2.2–§4.1.2.3 as implemented): TPS changes speed only where a search
/// runs, and every speed change by A came from a search ended by rule (b), "PTEM less than
/// fmax ... the strategy ends the search and chooses the corresponding speed and heading", at
/// the first A1 point of the numbering (ψ_ref's speeds come before any other heading), never by
/// the speed-direction stopping rule (a); in A1 case 1 then holds V_c ("this speed is
/// maintained"), so the speed reached at A's edge is kept until B. By B (A2 around it) some
/// speed changes come from searches that found no A1 point (the minimum, rules (a)).
#[test]
fn tps_speed_changes_end_at_the_first_a1_point() {
    let s = tps_speed_changes();
    eprintln!("{}", tps_speed_changes_text());
    let ((_, n_a, a1_a), _) = (s.windows[0], s.windows[1]);
    assert!(n_a >= 1, "{}", tps_speed_changes_text());
    assert_eq!(a1_a, n_a, "{}", tps_speed_changes_text());
    // The ratchet: in A1 after A, case 1 holds the speed reached at A's edge, its peak there.
    let peak = all_measured()[0].peak_speed_a;
    assert!(s.a1_after_a.0 > 66.0, "{}", tps_speed_changes_text());
    // The first step, at A's edge, is to the top of the admissible range, V_c + a_max Δt
    // (Eq. 4.10): the first A1 point of the heading-major numbering was its fastest speed.
    let (_, v0, v1) = s.first_step;
    assert!(
        (v1 - (v0 + 10.0 * 3.0)).abs() < 1e-9,
        "{}",
        tps_speed_changes_text()
    );
    assert_eq!(
        s.a1_after_a.0,
        s.a1_after_a.1,
        "{}",
        tps_speed_changes_text()
    );
    assert!(
        (s.a1_after_a.1 - peak).abs() < 1e-9,
        "{}",
        tps_speed_changes_text()
    );
}

/// Claim 7's "TPS reacts earlier than SCH", against the look-ahead the source gives both
/// ([Z] §4.1.2: TPS evaluates "the next position of the UAV and the time at which the UAV will
/// reach that position"; §4.2: SCH uses "the current PTEM" and the same heading search): one
/// step, Δt = 3 s. The oracle is the map itself (`Ptem::region`) at the recorded states, not
/// the search: per update, whether the Arc1 point of ψ_ref (the leg's 180°, V_c Δt ahead) is in
/// A1 on the map at t + Δt (what TPS evaluates) and at t (what SCH evaluates), and whether any
/// Arc1 point is. Until ψ_ref's point leaves A1 both command (ψ_ref, V_c) (§4.1.2.3 cases 1
/// and 2), so the first update that commands anything else is, for each, the first at which
/// its own map puts ψ_ref's point outside A1; TPS's map is 3 s ahead, and A's contour crosses
/// that point much faster through the vehicle's own motion (150 m an update towards A) than
/// through A's (about 22 m in 3 s), so TPS sees it at most one update earlier; here (as on the
/// previous design) at the same update, 1392 s, while a design of the search (A 6.91 m/s, σ 1.21
/// × B's) gave 1389 s against 1392 s. What TPS sees earlier here is one off-axis Arc1 point in
/// A2 at 1389 s (case 2 with ψ_ref in A1): no reaction, by the source's rule.
#[test]
fn tps_look_ahead_leads_sch_by_at_most_one_update() {
    let ptem = Ptem::new(&ch4_map());
    let seen = |name: &str, lead: f64| -> (f64, f64, f64) {
        let tr = &run(name).trajectories[0];
        let s = tr.samples.to_vec();
        let mut first_any = f64::NAN;
        for d in tr.decisions.iter() {
            let st = s.iter().rev().find(|x| x.t_s <= d.t_s + 1e-9).unwrap();
            let arc1 = |off_deg: f64| {
                let h = st.heading_rad + off_deg.to_radians();
                [
                    st.x_m + st.speed_mps * 3.0 * h.cos(),
                    st.y_m + st.speed_mps * 3.0 * h.sin(),
                ]
            };
            let out = |p| ptem.region(p, d.t_s + lead) != Region::A1;
            if first_any.is_nan() && (0..21).any(|i| out(arc1(-25.0 + 2.5 * i as f64))) {
                first_any = d.t_s;
            }
            if out(arc1(0.0)) {
                // The first update at which this strategy's flight did not command (ψ_ref, V_c)
                // by case 1 or case 2 (the reason each decision records).
                let first_cmd = tr
                    .decisions
                    .iter()
                    .find(|e| {
                        e.factors.iter().any(|(k, v)| {
                            k == "reason"
                                && v != "all Arc1 in A1: head at the waypoint"
                                && v != "psi_ref in A1"
                        })
                    })
                    .unwrap()
                    .t_s;
                return (first_any, d.t_s, first_cmd);
            }
        }
        panic!("{name}: ψ_ref's Arc1 point never leaves A1");
    };
    let (tps_any, tps_ref, tps_cmd) = seen("tps", 3.0);
    let (sch_any, sch_ref, sch_cmd) = seen("sch", 0.0);
    eprintln!(
        "first Arc1 point outside A1: TPS {tps_any} s, SCH {sch_any} s; ψ_ref's: TPS {tps_ref} s, SCH {sch_ref} s; first command other than (ψ_ref, V_c): TPS {tps_cmd} s, SCH {sch_cmd} s"
    );
    assert_eq!(
        tps_cmd, tps_ref,
        "TPS reacts when its ψ_ref point leaves A1"
    );
    assert_eq!(
        sch_cmd, sch_ref,
        "SCH reacts when its ψ_ref point leaves A1"
    );
    assert!(sch_ref - tps_ref <= 3.0 + 1e-9 && sch_ref >= tps_ref);
    assert!(tps_any < sch_any, "TPS sees A's A2 on its arc first");
    // On this scenario both maps put ψ_ref's point outside A1 at the same update.
    assert_eq!(tps_ref, sch_ref, "the same update on this scenario");
}

/// The look-ahead's lead over SCH is at most one update whatever the designed elements (A's
/// speed, the first leg's direction): the map alone (`Ptem::region`), on a straight leg at
/// 50 m/s crossing A's track at 1460 s (updates until 1700 s), for A at 5–40 m/s and legs from the east, south-east,
/// north-east and south. The first update whose ψ_ref Arc1 point (150 m ahead) is outside A1
/// on the map at t + Δt (TPS) is the same as, or one before, the one on the map at t (SCH).
#[test]
fn look_ahead_lead_is_at_most_one_update_for_any_designed_a() {
    let mut leads = vec![];
    for va in [5.0, 7.2, 10.0, 20.0, 40.0] {
        let mut map = ch4_map();
        if let sortie_engine::plan::ThreatKind::Gaussian {
            mean: sortie_engine::plan::MeanLaw::Velocity { velocity_mps, .. },
            ..
        } = &mut map.threats[0].kind
        {
            *velocity_mps = [0.0, va];
        } else {
            panic!("threat A moves");
        }
        let ptem = Ptem::new(&map);
        for from_deg in [0.0f64, -45.0, 45.0, -89.0] {
            let (s, c) = from_deg.to_radians().sin_cos();
            let first = |lead: f64| {
                (0..567).map(|k| 3.0 * k as f64).find(|&t| {
                    let d = 50.0 * (1460.0 - t) - 150.0; // ψ_ref's Arc1 point, from C
                    let p = [-3.0 * KM + d * c, -14.0 * KM + d * s];
                    ptem.region(p, t + lead) != Region::A1
                })
            };
            if let (Some(tps), Some(sch)) = (first(3.0), first(0.0)) {
                assert!(
                    sch >= tps && sch - tps <= 3.0,
                    "A {va} m/s, leg from {from_deg}°: TPS {tps} s, SCH {sch} s"
                );
                leads.push(sch - tps);
            }
        }
    }
    eprintln!("leads (s): {leads:?}");
    assert!(leads.len() >= 10, "{leads:?}");
}
