//! Run the [B] case's A* (`astar`: terrain sampling + the search on the spec's 200 × 200 × 250
//! grid, as `predict/astar_200x200x250`) or the whole prediction (`whole`: `predict`, as
//! `predict/whole_prediction`) `reps` times: the fixed-work driver of docs/benchmarks.md's
//! prediction rows. Under `perf stat -e task-clock` (CPU time, steadier than criterion's wall
//! time on a loaded machine; divide by `reps`) or `perf record`:
//!
//! `cargo build --release -p sortie-engine --example predict_timing`, then
//! `perf stat -e task-clock target/release/examples/predict_timing astar 8`.
#[path = "../tests/bb/mod.rs"]
mod bb;

use sortie_engine::predict::{self, GridSpec, astar, terrain::TerrainGrid};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("astar", String::as_str);
    let reps: usize = args.get(2).map_or(1, |s| s.parse().expect("reps, a count"));
    let plan = bb::bb_plan([200, 200, 250]);
    let p = &plan.predictions[0];
    let mut sum = 0.0;
    for _ in 0..reps {
        sum += match what {
            "astar" => {
                let tg = TerrainGrid::new(GridSpec::of(p).unwrap(), plan.terrain.as_ref(), p);
                astar::search(&tg, [20, 180, 0], [180, 40, 0], p.heuristic_weights, true)
                    .expect("the case has a path")
                    .cost_m
            }
            "whole" => {
                predict::predict(&plan, p)
                    .expect("the case predicts")
                    .arrival_s
            }
            _ => panic!("usage: predict_timing astar|whole [reps]"),
        };
    }
    // The result, so the work is not optimised away (and a check that the runs agree).
    println!("{what} × {reps}: {:.6}", sum / reps as f64);
}
