//! One `case2-do` run (10 s at dt = 1e-3, 10,000 RK4 steps, continuous mode),
//! recorded and metrics-only, and a block of eight runs (mass ±20 %) side by side:
//! `cargo bench -p ftsc-core --bench closed_loop`.
use criterion::{criterion_group, criterion_main, Criterion};
use ftsc_core::batch::{Distribution, Sampler, Variation};
use ftsc_core::closed_loop::{simulate_block, BLOCK};
use ftsc_core::{simulate_with, Scenario};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let sc = Scenario::paper("case2-do").unwrap();
    c.bench_function("case2-do recorded", |b| b.iter(|| simulate_with(black_box(&sc), true).unwrap()));
    c.bench_function("case2-do metrics only", |b| b.iter(|| simulate_with(black_box(&sc), false).unwrap()));
    let s = Sampler::new(&sc, vec![Variation { path: "plant.m".into(), dist: Distribution::Relative { fraction: 0.2 } }]).unwrap();
    let scs: Vec<Scenario> = (0..BLOCK as u64).map(|i| s.sample(0, i).1.unwrap()).collect();
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
    c.bench_function("case2-do block of 8, metrics only", |b| b.iter(|| simulate_block(black_box(&refs))));
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
