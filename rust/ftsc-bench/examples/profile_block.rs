//! One block of eight metrics-only `case2-do` runs (mass ±20 %), for instruction
//! counts that do not depend on the machine's load:
//! `valgrind --tool=callgrind target/release/examples/profile_block [duration_s]`.
use ftsc_core::Scenario;
use ftsc_core::{simulate_block, BLOCK};
use ftsc_core::{Distribution, Sampler, Variation};

fn main() {
    let duration: f64 = std::env::args().nth(1).map_or(1.0, |s| s.parse().expect("duration in seconds"));
    let mut base = Scenario::paper("case2-do").unwrap();
    base.simulation.duration = duration;
    let s =
        Sampler::new(&base, vec![Variation { path: "plant.m".into(), dist: Distribution::Relative { fraction: 0.2 } }])
            .unwrap();
    let scs: Vec<Scenario> = (0..BLOCK as u64).map(|i| s.sample(0, i).1.unwrap()).collect();
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
    let t0 = std::time::Instant::now();
    let out = simulate_block(&refs);
    let dt = t0.elapsed();
    let e: f64 = out.iter().map(|r| r.as_ref().unwrap().metrics.iae[0]).sum();
    println!("{BLOCK} runs of {duration} s in {:.2} ms (sum of IAE x: {e:.17e})", dt.as_secs_f64() * 1e3);
}
