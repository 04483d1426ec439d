//! The compiled copies of the block engine against each other, alternated block
//! by block in one process (so every copy sees the machine in the same state):
//! metrics-only `case2-do` blocks of eight (mass ±20 %), per copy the median
//! runs/s and the median per-round ratio to the copy the dispatch chose.
//! `cargo run --release -p ftsc-bench --example simd_speed [rounds]`.
use ftsc_bench::{mass_runs, median};
use ftsc_core::{simd_available, simd_paths, simulate_block_on, Scenario, BLOCK};
use std::time::Instant;

fn main() {
    let rounds: usize = std::env::args().nth(1).map_or(15, |s| s.parse().expect("rounds"));
    let base = Scenario::paper("case2-do").unwrap();
    let scs = mass_runs(&base, BLOCK);
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
    let chosen = simd_paths().unwrap();
    let paths = simd_available();
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); paths.len()];
    let mut check = None;
    for r in 0..rounds {
        for j in 0..paths.len() {
            // rotate the order each round
            let k = (j + r) % paths.len();
            let t0 = Instant::now();
            let out = simulate_block_on(paths[k], &refs).unwrap();
            times[k].push(t0.elapsed().as_secs_f64());
            let iae: Vec<u64> = out.iter().map(|o| o.as_ref().unwrap().metrics.iae[0].to_bits()).collect();
            // every copy gives the same bits
            assert_eq!(check.get_or_insert_with(|| iae.clone()), &iae);
        }
    }
    let at = paths.iter().position(|&p| p == chosen.block).unwrap();
    println!("blocks of {BLOCK}, {rounds} rounds; the dispatch chose {} ({})", chosen.block.name(), chosen.reason);
    for (k, p) in paths.iter().enumerate() {
        let ratio = median((0..rounds).map(|r| times[at][r] / times[k][r]).collect());
        println!(
            "{:>8}: {:6.1} runs/s (median), {:.2}x the chosen copy's runs/s (median per round)",
            p.name(),
            BLOCK as f64 / median(times[k].clone()),
            ratio
        );
    }
}
