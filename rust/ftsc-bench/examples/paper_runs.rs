//! Runs the paper's four scenarios and prints a few numbers and the wall time
//! (best of five): `cargo run --release -p ftsc-bench --example paper_runs`.
use ftsc_core::{simulate_with, Scenario};
use std::time::Instant;

fn main() {
    for name in Scenario::BUILTIN_NAMES {
        let sc = Scenario::paper(name).unwrap();
        for record in [true, false] {
            let mut best = f64::INFINITY;
            let mut run = None;
            for _ in 0..5 {
                let t0 = Instant::now();
                run = Some(simulate_with(&sc, record).unwrap());
                best = best.min(t0.elapsed().as_secs_f64());
            }
            let m = run.unwrap().metrics;
            println!(
                "{name:12} record={record:<5} {:>7.3} ms   final error {:?}",
                best * 1e3,
                m.final_error.map(|e| (e * 1e4).round() / 1e4)
            );
        }
    }
}
