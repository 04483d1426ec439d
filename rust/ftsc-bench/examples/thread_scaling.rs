//! Metrics-only `case2-do` batches (mass ±20 %) on 1 and 2 threads, alternated in
//! one process: `cargo run --release -p ftsc-bench --example thread_scaling [runs] [rounds]`.
use ftsc_bench::mass_sampler;
use ftsc_core::{run_range, Scenario};
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: u64 = args.next().map_or(256, |s| s.parse().expect("runs"));
    let rounds: usize = args.next().map_or(5, |s| s.parse().expect("rounds"));
    let base = Scenario::paper("case2-do").unwrap();
    let s = mass_sampler(&base);
    let mut best = [f64::INFINITY; 2];
    for r in 0..rounds {
        for threads in if r % 2 == 0 { [1, 2] } else { [2, 1] } {
            let t0 = Instant::now();
            run_range(&s, 0, 0, runs, threads, None).unwrap();
            let dt = t0.elapsed().as_secs_f64();
            best[threads - 1] = best[threads - 1].min(dt);
            println!("{threads} thread(s): {:.1} runs/s", runs as f64 / dt);
        }
    }
    println!(
        "best: 1 thread {:.1} runs/s, 2 threads {:.1} runs/s, 2/1 = {:.2}",
        runs as f64 / best[0],
        runs as f64 / best[1],
        best[0] / best[1]
    );
}
