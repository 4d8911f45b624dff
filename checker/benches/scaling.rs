//! Scaling of `check` (issue 16): the checker's work on the generated spec
//! (`sortie_dsl::testing::generated_spec`: rotated Gaussian threats on a 2 km grid, TPS UAVs,
//! one `always ptem(u) < fr` rule per UAV, `check separation(all) >= 250 m`, 60 min at a 3 s
//! step) with 1, 10, 100, 1000 threats (one UAV) and 1, 10, 100 UAVs (ten threats), flown once
//! by the engine (not timed), then `check_flight` + the default checks — what `sortie check`
//! spends in the checker — timed: the median of several runs. Printed with the growth exponent
//! (least-squares slope of log time against log n; target ≤ 1.1) and the median of a reference
//! kernel measured in the same run (a plain min over a 1e6-sample slice), so that the times can
//! be quoted as ratios on this shared, noisy machine.
//!
//! The flight's own time (`fly`, once per size) gets its growth exponent too: in the UAV series
//! it is the engine's cost in U with the §8.1.4 collision terms on. The generated fleet is a
//! 10 × 10 grid converging on one point, so it stops at 100 UAVs; the engine's scaling to 1000
//! UAVs is `swarm_collision` in `engine/benches/engine.rs` (a fleet that keeps its density).
//!
//! Run: `cargo bench -p sortie-checker --bench scaling` (`SCALING_UAVS=0` skips the UAV
//! series; `SCALING_RUNS=k` sets the runs per point, default 5).
use sortie_checker::CheckOptions;
use std::hint::black_box;
use std::time::{Duration, Instant};

#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn median(mut xs: Vec<Duration>) -> Duration {
    xs.sort();
    xs[xs.len() / 2]
}

fn time<T>(runs: usize, mut f: impl FnMut() -> T) -> Duration {
    black_box(f()); // warm-up
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                black_box(f());
                t.elapsed()
            })
            .collect(),
    )
}

/// Least-squares slope of `ln y` against `ln x`.
fn growth(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (lx, ly): (Vec<f64>, Vec<f64>) = points.iter().map(|(x, y)| (x.ln(), y.ln())).unzip();
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = lx.iter().map(|x| (x - mx) * (x - mx)).sum();
    sxy / sxx
}

fn reference(runs: usize) -> Duration {
    let d: Vec<f64> = (0..1_000_000).map(|k| (k as f64 * 0.1).sin()).collect();
    time(runs.max(11), || {
        black_box(&d).iter().fold(f64::INFINITY, |m, &v| m.min(v))
    })
}

fn series(label: &str, sizes: &[(usize, usize)], runs: usize) {
    let mut points = Vec::new();
    let mut fly_points = Vec::new();
    println!("{label}: threats uavs | samples | fly (once) | check median | ratio to reference");
    for &(threats, uavs) in sizes {
        let src = sortie_dsl::testing::generated_spec(threats, uavs);
        // The checker is timed, not the work limit: raised, as `--limit-samples` would.
        let limits = sortie_compiler::Limits {
            samples: u64::MAX,
            ..sortie_compiler::Limits::default()
        };
        let compiled = sortie_compiler::compile_with(&src, &limits);
        let plan = compiled.plan.unwrap_or_else(|| {
            panic!(
                "the generated spec compiles: {}",
                sortie_compiler::render(&compiled.diagnostics, "scaling", &src)
            )
        });
        let t0 = Instant::now();
        let flight = sortie_engine::fly(&plan).expect("the generated spec flies");
        let fly = t0.elapsed();
        let samples: usize = flight.trajectories.iter().map(|t| t.samples.len()).sum();
        let opts = CheckOptions::default();
        let r0 = reference(runs);
        let check = time(runs, || {
            let mut report = sortie_checker::check_flight(&plan, &flight, &opts);
            sortie_checker::add_default_checks(&mut report, &plan, &flight);
            report.verdicts.len()
        });
        let r1 = reference(runs);
        let r = (r0 + r1) / 2;
        let n = if label.starts_with("threats") {
            threats
        } else {
            uavs
        };
        points.push((n as f64, check.as_secs_f64()));
        fly_points.push((n as f64, fly.as_secs_f64()));
        println!(
            "  {threats:5} {uavs:4} | {samples:7} | {:9.3} s | {:10.3} ms | {:8.1} (reference {:.3} ms)",
            fly.as_secs_f64(),
            check.as_secs_f64() * 1e3,
            check.as_secs_f64() / r.as_secs_f64(),
            r.as_secs_f64() * 1e3
        );
    }
    println!("  growth exponent ({label}): {:.3}", growth(&points));
    println!(
        "  growth exponent of the flight ({label}, one run each): {:.3}",
        growth(&fly_points)
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a filter argument is ignored here.
    let runs = std::env::var("SCALING_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    series(
        "threats (1 UAV)",
        &[(1, 1), (10, 1), (100, 1), (1000, 1)],
        runs,
    );
    if std::env::var("SCALING_UAVS").as_deref() != Ok("0") {
        series("uavs (10 threats)", &[(10, 1), (10, 10), (10, 100)], runs);
    }
}
