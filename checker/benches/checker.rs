//! Checker benchmarks (`cargo bench -p sortie-checker`); figures go to `docs/benchmarks.md`.
use criterion::{Criterion, criterion_group, criterion_main};

fn placeholder(_c: &mut Criterion) {}

criterion_group!(benches, placeholder);
criterion_main!(benches);
