//! One metrics-only `case2-do` run, for profiles and instruction counts that do
//! not depend on the machine's load:
//! `valgrind --tool=callgrind target/release/examples/profile_single [duration_s] [repeats]`.
use ftsc_core::{simulate_with, Scenario};

fn main() {
    let mut args = std::env::args().skip(1);
    let duration: f64 = args.next().map_or(1.0, |s| s.parse().expect("duration in seconds"));
    let repeats: usize = args.next().map_or(1, |s| s.parse().expect("repeats"));
    let mut sc = Scenario::paper("case2-do").unwrap();
    sc.simulation.duration = duration;
    let t0 = std::time::Instant::now();
    let mut e = 0.0;
    for _ in 0..repeats {
        e += simulate_with(&sc, false).unwrap().metrics.iae[0];
    }
    let dt = t0.elapsed().as_secs_f64() / repeats as f64;
    println!("a run of {duration} s in {:.3} ms (IAE x: {e:.17e})", dt * 1e3);
}
