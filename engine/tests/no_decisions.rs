//! `FlyOptions::no_decisions` (a flight only checked: Monte Carlo runs, sweeps, benchmarks of the
//! loop) asks the strategies for no factors ([`sortie_engine::Strategy::set_explain`]). The
//! promise is that nothing but the decision table changes: every sample, summary, team metric
//! and prediction is the same bits as the explained flight's. Checked here on every shipped spec
//! whose vehicles fly a strategy that honours the flag (TPS, the Ch. 7 gradient tracker, the
//! Ch. 9 virtual target), against the default flight of the same Plan.
#[path = "common/specs.rs"]
mod specs;
#[path = "common/swarm.rs"]
mod swarm;

use sortie_engine::{FlyOptions, fly, fly_with};

/// The explained and the unexplained flight of `plan`, compared field by field (the JSON of the
/// flight without its decisions, so a NaN or a −0.0 counts as it is written).
fn same_without_decisions(name: &str, plan: &sortie_engine::plan::Plan) {
    let explained = fly(plan).unwrap_or_else(|e| panic!("{name}: {e}"));
    let quiet = fly_with(
        plan,
        &FlyOptions {
            no_decisions: true,
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"));
    assert!(
        explained
            .trajectories
            .iter()
            .any(|t| !t.decisions.is_empty()),
        "{name}: the default flight records decisions"
    );
    assert!(
        quiet.trajectories.iter().all(|t| t.decisions.is_empty()),
        "{name}: no_decisions records none"
    );
    let mut stripped = explained.clone();
    for t in stripped.trajectories.iter_mut() {
        t.decisions.clear();
    }
    let a = serde_json::to_string(&stripped).unwrap();
    let b = serde_json::to_string(&quiet).unwrap();
    assert!(a == b, "{name}: the flight without decisions differs");
    // Bits, not only the decimal form: positions and exposures of every sample.
    for (s, q) in stripped.trajectories.iter().zip(&quiet.trajectories) {
        assert_eq!(s.samples.len(), q.samples.len(), "{name}: {}", s.entity);
        for (x, y) in s.samples.iter().zip(&q.samples) {
            assert_eq!(x.x_m.to_bits(), y.x_m.to_bits(), "{name}: {}", s.entity);
            assert_eq!(x.y_m.to_bits(), y.y_m.to_bits(), "{name}: {}", s.entity);
            assert_eq!(x.state, y.state, "{name}: {}", s.entity);
        }
    }
}

#[test]
fn no_decisions_changes_only_the_decision_table_on_the_shipped_specs() {
    // TPS (Ch. 4), the gradient tracker (Ch. 7), the virtual target (Ch. 9), and the Ch. 8
    // collision spec (virtual target with collision terms).
    for name in [
        "ch4-tps",
        "demo",
        "ch7-case1",
        "ch7-case3",
        "ch9-virtual-target",
        "ch9-rendezvous",
        "ch8-collision",
    ] {
        same_without_decisions(name, &specs::spec_plan(name));
    }
}

#[test]
fn no_decisions_changes_only_the_decision_table_on_a_swarm() {
    // 16 virtual-target vehicles that meet head on: collision terms from the shared field.
    same_without_decisions("swarm-16", &swarm::swarm_plan(16, 1_500.0, 300.0));
}
