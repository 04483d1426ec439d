//! One block of eight metrics-only `case2-do` runs (mass ±20 %), for instruction
//! counts that do not depend on the machine's load:
//! `valgrind --tool=callgrind target/release/examples/profile_block [duration_s]`.
use ftsc_bench::mass_runs;
use ftsc_core::Scenario;
use ftsc_core::{simulate_block, BLOCK};

fn main() {
    let duration: f64 = std::env::args().nth(1).map_or(1.0, |s| s.parse().expect("duration in seconds"));
    let mut base = Scenario::paper("case2-do").unwrap();
    base.simulation.duration = duration;
    let scs = mass_runs(&base, BLOCK);
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
    let t0 = std::time::Instant::now();
    let out = simulate_block(&refs);
    let dt = t0.elapsed();
    let e: f64 = out.iter().map(|r| r.as_ref().unwrap().metrics.iae[0]).sum();
    println!("{BLOCK} runs of {duration} s in {:.2} ms (sum of IAE x: {e:.17e})", dt.as_secs_f64() * 1e3);
}
