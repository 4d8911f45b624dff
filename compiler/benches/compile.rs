//! Compile time of a large generated spec: 10,000 Gaussian threats and 100 UAVs (target: under
//! 50 ms). The median is recorded in `docs/benchmarks.md`. Run: `cargo bench -p sortie-compiler`.

use criterion::{Criterion, criterion_group, criterion_main};
use sortie_dsl::testing::generated_spec;

fn bench(c: &mut Criterion) {
    let src = generated_spec(10_000, 100);
    // Flying this spec is ≈ 6.8e10 samples of work (10,100 map terms per TPS candidate), past
    // the default 2e10 work limit (E0501): a user compiles it with `--limit-samples 1e11`, and
    // the benchmark does the same. The limit check itself is part of what is timed.
    let limits = sortie_compiler::Limits {
        samples: 100_000_000_000,
        ..sortie_compiler::Limits::default()
    };
    let compiled = sortie_compiler::compile_with(&src, &limits);
    assert!(
        compiled.plan.is_some(),
        "{}",
        sortie_compiler::render(&compiled.diagnostics, "bench", &src)
    );
    let mut g = c.benchmark_group("compile");
    g.sample_size(20);
    g.bench_function("10k_threats_100_uavs", |b| {
        b.iter(|| sortie_compiler::compile_with(std::hint::black_box(&src), &limits))
    });
    // The share of the dsl's parser in the above (the compiler's own work is the difference).
    g.bench_function("10k_threats_100_uavs_parse_only", |b| {
        b.iter(|| sortie_dsl::parse(std::hint::black_box(&src)))
    });
    // The compiler's own passes (names, units, validation, lowering) on the parsed tree.
    let ast = sortie_dsl::parse(&src).ast.expect("parses");
    g.bench_function("10k_threats_100_uavs_lower_only", |b| {
        b.iter(|| sortie_compiler::lower_to_plan_with(std::hint::black_box(&ast), &src, &limits))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
