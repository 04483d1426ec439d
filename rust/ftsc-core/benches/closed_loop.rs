//! One `case2-do` run (10 s at dt = 1e-3, 10,000 RK4 steps, continuous mode).
use criterion::{criterion_group, criterion_main, Criterion};
use ftsc_core::{simulate_with, Scenario};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let sc = Scenario::paper("case2-do").unwrap();
    c.bench_function("case2-do recorded", |b| b.iter(|| simulate_with(black_box(&sc), true).unwrap()));
    c.bench_function("case2-do metrics only", |b| b.iter(|| simulate_with(black_box(&sc), false).unwrap()));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30);
    targets = bench
}
criterion_main!(benches);
