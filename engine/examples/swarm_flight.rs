//! Fly issue 16's swarm (`tests/common/swarm.rs`: U vehicles, 10 minutes, collision avoidance)
//! `reps` times and print the median wall time, with or without decisions
//! (`FlyOptions::no_decisions`): the profiling driver of docs/benchmarks.md's swarm section.
//! Under `perf stat -e task-clock` (CPU time, steadier than wall time on a loaded machine) or
//! `perf record -g`:
//!
//! `cargo build --profile bench -p sortie-engine --example swarm_flight`, then
//! `perf stat -e task-clock target/release/examples/swarm_flight 1000 1 [nodec]`.
#[path = "../tests/common/swarm.rs"]
mod swarm;

use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(1000, |s| s.parse().expect("U, a count"));
    let reps: usize = args.get(2).map_or(1, |s| s.parse().expect("reps, a count"));
    let no_decisions = args.get(3).is_some_and(|s| s == "nodec");
    let plan = swarm::swarm_plan(n, 1500.0, 600.0);
    let options = sortie_engine::FlyOptions {
        no_decisions,
        ..Default::default()
    };
    let mut times = Vec::with_capacity(reps);
    for _ in 0..reps.max(1) {
        let start = Instant::now();
        let flight = sortie_engine::fly_with(&plan, &options).expect("the swarm flies");
        times.push(start.elapsed().as_secs_f64());
        std::hint::black_box(flight);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "swarm of {n}, decisions {}: median {:.4} s over {} flights",
        if no_decisions { "off" } else { "on" },
        times[times.len() / 2],
        times.len()
    );
}
