//! Parse time of the compiler benchmark's generated spec (10,000 Gaussian threats, 100 UAVs,
//! ≈ 1 MB), so the parser can be measured without building the compiler. The generator is
//! `sortie_dsl::testing::generated_spec`, shared with the compiler's benchmark. Run: `cargo bench -p sortie-dsl`.

use criterion::{Criterion, criterion_group, criterion_main};
use sortie_dsl::testing::generated_spec;

fn bench(c: &mut Criterion) {
    let src = generated_spec(10_000, 100);
    assert!(
        sortie_dsl::parse(&src).ast.is_some(),
        "the generated spec parses"
    );
    let mut g = c.benchmark_group("parse");
    g.sample_size(20);
    g.bench_function("10k_threats_100_uavs", |b| {
        b.iter(|| sortie_dsl::parse(std::hint::black_box(&src)))
    });
    // The same with pest alone (what `parse` falls back to on a syntax error).
    g.bench_function("10k_threats_100_uavs_pest", |b| {
        b.iter(|| sortie_dsl::parse_pest(std::hint::black_box(&src)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
