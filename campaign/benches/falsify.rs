//! Falsification and shrinking throughput (issue 15).
//!
//! `falsify/ch7_case1_cem_40`: 40 flights (2 CEM iterations of 20) of specs/ch7-case1.mission
//! with two uncertain values (threat r1's centre, normal(5 km, 500 m) and normal(-7.5 km,
//! 500 m)), rule `new-clear`, on the global rayon pool; beside it the reference kernel: one
//! nominal flight and check of the same rule, no search machinery. flights/s = 40 / median.
//! `shrink/forty_threats`: `shrink` of the 40-threat, 4-vehicle mission of tests/shrink.rs.

use criterion::{Criterion, criterion_group, criterion_main};
use sortie_campaign::Model;
use sortie_campaign::falsify::{self, Config};
use sortie_campaign::search::{Method, Options};

#[path = "../tests/common/shrink40.rs"]
mod shrink40;

fn bench(c: &mut Criterion) {
    let src = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../specs/ch7-case1.mission"
    ))
    .unwrap()
    .replacen(
        "mean (5.0 km, -7.5 km)",
        "mean (normal(5 km, 500 m), normal(-7.5 km, 500 m))",
        1,
    );
    let model = Model::new(&src).unwrap();
    assert_eq!(model.plan.uncertainty.values.len(), 2);
    let rule = model
        .plan
        .rules
        .iter()
        .position(|r| r.name == "new-clear")
        .unwrap();
    let cfg = Config {
        rule: Some("new-clear".into()),
        search: Options {
            method: Method::Cem,
            budget: 40,
            population: 20,
            seed: 1,
            first: false,
        },
        sigmas: 4.0,
    };
    let mut g = c.benchmark_group("falsify");
    g.sample_size(10);
    g.bench_function("nominal_flight_and_check", |b| {
        b.iter(|| falsify::robustness(&model.plan, &[rule]).unwrap())
    });
    g.bench_function("ch7_case1_cem_40", |b| {
        b.iter(|| falsify::falsify(&model, &cfg, None, &mut |_| {}).unwrap())
    });
    g.finish();
    let forty = shrink40::mission();
    let mut g = c.benchmark_group("shrink");
    g.sample_size(10);
    g.bench_function("forty_threats", |b| {
        b.iter(|| {
            sortie_campaign::shrink::shrink(
                &forty,
                &sortie_campaign::shrink::Options {
                    rule: "clear".into(),
                    budget: 2000,
                    origin: "shrink-40".into(),
                },
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
