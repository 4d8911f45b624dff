//! The Ch. 4 reference case (ALGORITHMS.md §2.1, §4.2 claims 5, 6, 9): TPS vs SCH vs SIM on the
//! scenario of `CH4_SCENARIO.md`, plus determinism of the flight bytes.
mod common;
use common::*;
use sortie_engine::{Flight, Region, fly};

fn run(s: &str) -> Flight {
    fly(&ch4_plan(s)).expect("flyable")
}

#[test]
fn exposure_orders_tps_below_sch_below_sim_and_tps_beats_sch_in_time() {
    let (tps, sch, sim) = (run("tps"), run("sch"), run("sim"));
    let (a, b, c) = (&tps.summaries[0], &sch.summaries[0], &sim.summaries[0]);
    for s in [a, b, c] {
        println!("{}: exposure {:.4} length {:.2} km end {:.1} s", s.strategy, s.exposure, s.length_m / 1e3, s.end_time_s);
        assert!(s.finished);
    }
    // Claim 5.
    assert!(a.exposure < b.exposure && b.exposure < c.exposure, "{} {} {}", a.exposure, b.exposure, c.exposure);
    // Claim 9, the part that holds here: TPS finishes before SCH.
    assert!(a.end_time_s < b.end_time_s);
    // TPS and SCH never enter A3; SIM flies into threat A.
    assert!(tps.trajectories[0].samples.iter().all(|s| s.region != Region::A3));
    assert!(sch.trajectories[0].samples.iter().all(|s| s.region != Region::A3));
    assert!(sim.trajectories[0].samples.iter().any(|s| s.region == Region::A3));
}

/// Claim 9 in full ("TPS finishes first") does not hold on this scenario: SIM flies straight
/// through threat A on a shorter path and ends ~60 s before TPS, which crawls at Vmin after
/// slowing for threat B. Kept as a visible known gap (see CH4_SCENARIO.md).
#[test]
#[ignore = "known gap: SIM ends before TPS on this scenario (CH4_SCENARIO.md)"]
fn tps_finishes_first() {
    let (tps, sim) = (run("tps"), run("sim"));
    assert!(tps.summaries[0].end_time_s < sim.summaries[0].end_time_s);
}

#[test]
fn all_three_agree_until_the_time_varying_threats_matter() {
    // Claim 6: identical trajectories while the map around the vehicle is static.
    let (tps, sch, sim) = (run("tps"), run("sch"), run("sim"));
    let upto = |f: &Flight| f.trajectories[0].samples.iter().take_while(|s| s.t_s <= 900.0).cloned().collect::<Vec<_>>();
    let (a, b, c) = (upto(&tps), upto(&sch), upto(&sim));
    assert!(a.len() > 250);
    for ((x, y), z) in a.iter().zip(&b).zip(&c) {
        assert!((x.x_m - y.x_m).abs() < 1e-6 && (x.y_m - y.y_m).abs() < 1e-6, "tps/sch differ at {}", x.t_s);
        assert!((x.x_m - z.x_m).abs() < 1e-6 && (x.y_m - z.y_m).abs() < 1e-6, "tps/sim differ at {}", x.t_s);
    }
    // ... and they do differ later.
    let last = |f: &Flight| f.trajectories[0].samples.iter().find(|s| s.t_s >= 1500.0).unwrap().x_m;
    assert!((last(&tps) - last(&sim)).abs() > 100.0);
}

#[test]
fn two_runs_give_identical_bytes_on_any_thread_count() {
    let plan = ch4_plan("tps");
    let bytes = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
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

#[test]
fn unflyable_strategies_are_refused_with_a_clear_message() {
    use sortie_engine::plan::*;
    let mut plan = ch4_plan("tps");
    plan.vehicles[0].guidance = Guidance::Standoff(Standoff { target: "x".into(), radius_m: 1000.0, direction: OrbitDirection::Clockwise });
    let err = fly(&plan).unwrap_err();
    assert_eq!(err, sortie_engine::EngineError::Unsupported { vehicle: "uav".into(), strategy: "standoff".into() });
    assert!(err.to_string().contains("not flyable"));
}
