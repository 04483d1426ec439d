//! Block widths against each other in the copy the dispatch chose, alternated in
//! one process: sixteen metrics-only `case2-do` runs (mass ±20 %) per round, as
//! blocks of 2, 4, 8 (what batches use, `BLOCK`) and 16 lanes; per width the
//! median runs/s and the median per-round ratio to `BLOCK`'s runs/s. Every width
//! gives the same bits, and the example asserts it.
//! `cargo run --release -p ftsc-bench --example block_width [rounds]`.
use ftsc_bench::{mass_runs, median};
use ftsc_core::{simd_paths, simulate_block_on, Scenario, Simd, BLOCK};
use std::time::Instant;

const RUNS: usize = 16;
const WIDTHS: [usize; 4] = [2, 4, 8, 16];

/// The IAE of x (as bits) of every run, in blocks of `N`.
fn in_blocks<const N: usize>(path: Simd, scs: &[Scenario]) -> Vec<u64> {
    scs.chunks(N)
        .flat_map(|c| {
            let refs: [&Scenario; N] = std::array::from_fn(|k| &c[k]);
            simulate_block_on(path, &refs).unwrap()
        })
        .map(|o| o.unwrap().metrics.iae[0].to_bits())
        .collect()
}

fn main() {
    let rounds: usize = std::env::args().nth(1).map_or(15, |s| s.parse().expect("rounds"));
    let base = Scenario::paper("case2-do").unwrap();
    let scs = mass_runs(&base, RUNS);
    let path = simd_paths().unwrap().block;
    let mut times = vec![Vec::new(); WIDTHS.len()];
    let mut check = None;
    for r in 0..rounds {
        for j in 0..WIDTHS.len() {
            // rotate the order each round
            let k = (j + r) % WIDTHS.len();
            let t0 = Instant::now();
            let iae = match WIDTHS[k] {
                2 => in_blocks::<2>(path, &scs),
                4 => in_blocks::<4>(path, &scs),
                8 => in_blocks::<8>(path, &scs),
                _ => in_blocks::<16>(path, &scs),
            };
            times[k].push(t0.elapsed().as_secs_f64());
            // every width gives the same bits
            assert_eq!(check.get_or_insert_with(|| iae.clone()), &iae);
        }
    }
    let at = WIDTHS.iter().position(|&w| w == BLOCK).unwrap();
    println!("{RUNS} runs a round in the {} copy, {rounds} rounds; batches use blocks of {BLOCK}", path.name());
    for (k, w) in WIDTHS.iter().enumerate() {
        let ratio = median((0..rounds).map(|r| times[at][r] / times[k][r]).collect());
        println!(
            "{w:>3} lanes: {:6.1} runs/s (median), {ratio:.2}x the runs/s of blocks of {BLOCK} (median per round)",
            RUNS as f64 / median(times[k].clone())
        );
    }
}
