//! Compile time of a large generated spec: 10,000 Gaussian threats and 100 UAVs (target: under
//! 50 ms). The median is recorded in `docs/benchmarks.md`. Run: `cargo bench -p sortie-compiler`.

use criterion::{Criterion, criterion_group, criterion_main};
use sortie_dsl::testing::generated_spec;

fn bench(c: &mut Criterion) {
    let src = generated_spec(10_000, 100);
    let compiled = sortie_compiler::compile(&src);
    assert!(
        compiled.plan.is_some(),
        "{}",
        sortie_compiler::render(&compiled.diagnostics, "bench", &src)
    );
    let mut g = c.benchmark_group("compile");
    g.sample_size(20);
    g.bench_function("10k_threats_100_uavs", |b| {
        b.iter(|| sortie_compiler::compile(std::hint::black_box(&src)))
    });
    // The share of the dsl's parser in the above (the compiler's own work is the difference).
    g.bench_function("10k_threats_100_uavs_parse_only", |b| {
        b.iter(|| sortie_dsl::parse(std::hint::black_box(&src)))
    });
    // The compiler's own passes (names, units, validation, lowering) on the parsed tree.
    let ast = sortie_dsl::parse(&src).ast.expect("parses");
    g.bench_function("10k_threats_100_uavs_lower_only", |b| {
        b.iter(|| sortie_compiler::lower_to_plan(std::hint::black_box(&ast), &src))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
