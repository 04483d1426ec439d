//! Runs per second of metrics-only `case2-do` runs (mass ±20 %), one at a time
//! against blocks of eight: `cargo run --release -p ftsc-bench --example block_speed`.
//! `FTSC_SIMD=avx512|avx2|baseline` picks the compiled copy (docs: BENCHMARKS.md).
use ftsc_bench::mass_sampler;
use ftsc_core::Scenario;
use ftsc_core::{simulate_block, simulate_with, BLOCK};
use std::time::Instant;

fn main() {
    let paths = ftsc_core::simd_paths().unwrap();
    println!(
        "copies: single runs {}, blocks {} ({}); available {:?}",
        paths.single.name(),
        paths.block.name(),
        paths.reason,
        ftsc_core::simd_available()
    );
    let base = Scenario::paper("case2-do").unwrap();
    let s = mass_sampler(&base);
    let scs: Vec<Scenario> = (0..64).map(|i| s.sample(0, i).1.unwrap()).collect();
    let t0 = Instant::now();
    for sc in &scs {
        simulate_with(sc, false).unwrap();
    }
    let single = scs.len() as f64 / t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    for chunk in scs.chunks(BLOCK) {
        let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &chunk[k]);
        let _ = simulate_block(&refs);
    }
    let block = scs.len() as f64 / t0.elapsed().as_secs_f64();
    println!("one thread: single runs {single:.0} runs/s, blocks of {BLOCK} {block:.0} runs/s");
    for threads in [1, 2] {
        let t0 = Instant::now();
        let out = ftsc_core::run_range(&s, 0, 0, 400, threads, None).unwrap();
        let rate = out.len() as f64 / t0.elapsed().as_secs_f64();
        println!("run_range on {threads} thread(s): {rate:.0} runs/s");
    }
    let t0 = Instant::now();
    for i in 0..400 {
        let _ = s.sample(0, i);
    }
    println!("sampling: {:.1} µs per run", t0.elapsed().as_secs_f64() / 400.0 * 1e6);
}
