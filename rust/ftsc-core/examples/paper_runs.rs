//! Runs the paper's four scenarios and prints a few numbers and the wall time.
use ftsc_core::{simulate, Scenario};
use std::time::Instant;

fn main() {
    for name in Scenario::PAPER_NAMES {
        let sc = Scenario::paper(name).unwrap();
        let t0 = Instant::now();
        let run = simulate(&sc).unwrap();
        let dt = t0.elapsed();
        let row = &run.data[(run.rows - 1) * 48..];
        println!("{name:12} {:>8.3} ms  final P = {:?} psi = {:.4}  final err x = {:.4}  IAE x = {:.4}", dt.as_secs_f64() * 1e3, &row[1..4], row[6], run.metrics.final_error[0], run.metrics.iae[0]);
    }
}
