//! Monte Carlo throughput of specs/demo-uncertain.mission in process (issue 11): 100 runs
//! (draw, instantiate, fly, check) on the global rayon pool, beside the reference kernel of the
//! same run: one nominal flight and check of the same Plan, no Monte Carlo machinery.
//! runs/s = 100 / median of `mc_100_runs`; the ratio to `nominal_flight_and_check` is the
//! overhead per run of the campaign (instantiation, parallel split). `instantiate` patches the
//! nominal Plan; `instantiate_by_lowering` is the old path (draws written in, lowered again).
//! `reference_exp_1e5` is a yardstick that no change to Sortie moves (10^5 `f64::exp` in a
//! loop), so figures of runs at different loads compare as ratios to it;
//! `nominal_flight_and_check_explained` is the same flight and check the way `sortie check`
//! does it (decisions recorded, every probabilistic formula checked on its own).

use criterion::{Criterion, criterion_group, criterion_main};
use sortie_campaign::{Model, Runs, mc};

// The allocator the `sortie` binary uses (cli/src/main.rs), so a run costs here what it costs
// in `sortie check --runs N`.
#[global_allocator]
static ALLOC: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn bench(c: &mut Criterion) {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/demo-uncertain.mission"
    ))
    .unwrap();
    let model = Model::new(&src).unwrap();
    let mut g = c.benchmark_group("montecarlo");
    g.sample_size(10);
    g.bench_function("reference_exp_1e5", |b| {
        b.iter(|| {
            let mut s = 0.0f64;
            for i in 0..100_000u32 {
                s += std::hint::black_box(-(i as f64) * 1e-5).exp();
            }
            s
        })
    });
    g.bench_function("nominal_flight_and_check", |b| {
        b.iter(|| mc::evaluate(&model.plan, 0).unwrap())
    });
    g.bench_function("nominal_flight_and_check_explained", |b| {
        b.iter(|| {
            let plan = &model.plan;
            let flight = sortie_engine::fly(plan).unwrap();
            let mut report = sortie_checker::check_flight(plan, &flight, &Default::default());
            sortie_checker::add_default_checks(&mut report, plan, &flight);
            for r in &plan.uncertainty.rules {
                if let sortie_plan::ProbEvent::Formula { rule, .. } = &r.event {
                    std::hint::black_box(sortie_checker::check_rule(plan, &flight, rule));
                }
            }
            report
        })
    });
    // A run's Plan patched into the nominal Plan (campaign/src/patch.rs), and the old way
    // beside it: the draws written into the spec and lowered again.
    g.bench_function("instantiate", |b| b.iter(|| model.instantiate(3).unwrap()));
    let draws = model.draws(3);
    g.bench_function("instantiate_by_lowering", |b| {
        b.iter(|| model.with_draws(&draws).unwrap())
    });
    g.bench_function("mc_100_runs", |b| {
        b.iter(|| mc::run(&model, Runs::Fixed(100), None).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
