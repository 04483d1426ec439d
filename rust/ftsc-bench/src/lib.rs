//! Benchmarks and timing examples of `ftsc-core`, kept out of the core's own test
//! build: `cargo bench -p ftsc-bench --bench closed_loop`, `cargo run --release -p
//! ftsc-bench --example block_speed` (the list is in CONTRIBUTING.md, the numbers in
//! BENCHMARKS.md). The targets are `benches/` and `examples/`; this library holds
//! what they share: the batch they time and the statistic they report.
use ftsc_core::{Distribution, Sampler, Scenario, Variation};

/// The batch every timing here runs: `base` with the vehicle mass ±20 % (plant
/// and controller, as the numba kernels' batch of `benches/`).
pub fn mass_sampler(base: &Scenario) -> Sampler {
    Sampler::new(base, vec![Variation { path: "plant.m".into(), dist: Distribution::Relative { fraction: 0.2 } }])
        .expect("a paper scenario takes a mass variation")
}

/// The first `n` runs of [`mass_sampler`] (seed 0).
pub fn mass_runs(base: &Scenario, n: usize) -> Vec<Scenario> {
    let s = mass_sampler(base);
    (0..n as u64).map(|i| s.sample(0, i).1.expect("a valid sample")).collect()
}

/// The median (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}
