//! The stepping plant alone, as the Gymnasium vector environment drives it: `n`
//! vehicles of one scenario (JSON file; default `hover-wind`) held at their hover
//! rotor speeds for `substeps` RK4 steps per call, one lane per vehicle
//! (`independent`, each with its own clock) against blocks of lanes, alternated in
//! one process: `cargo run --release -p ftsc-bench --example plant_step [n] [calls]
//! [threads] [scenario.json]`.
use ftsc_core::stepping::{PlantCommand, PlantStepper};
use ftsc_core::Scenario;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(10_000, |s| s.parse().expect("n"));
    let calls: usize = args.next().map_or(20, |s| s.parse().expect("calls"));
    let threads: usize = args.next().map_or(0, |s| s.parse().expect("threads"));
    let sc = match args.next() {
        Some(path) => Scenario::from_json(&std::fs::read_to_string(path).expect("scenario file")).expect("scenario"),
        None => Scenario::paper("hover-wind").expect("hover-wind"),
    };
    let v = sc.plant.vehicle(&sc.vehicle);
    let hover = (v.m * v.g / (4.0 * v.kf)).sqrt();
    let speeds = vec![hover; 4 * n];
    let substeps = ((1.0 / sc.simulation.control_rate) / sc.simulation.dt).round() as u64;
    let scs = vec![sc; n];
    let mut best = [f64::INFINITY; 2];
    for round in 0..6 {
        for independent in if round % 2 == 0 { [true, false] } else { [false, true] } {
            let mut p = if independent { PlantStepper::independent(&scs) } else { PlantStepper::new(&scs) }.unwrap();
            p.set_threads(threads).unwrap();
            p.step(PlantCommand::RotorSpeeds(&speeds), substeps).unwrap(); // warm
            let t0 = Instant::now();
            for _ in 0..calls {
                p.step(PlantCommand::RotorSpeeds(&speeds), substeps).unwrap();
            }
            let per_call = t0.elapsed().as_secs_f64() / calls as f64;
            let i = usize::from(!independent);
            best[i] = best[i].min(per_call);
        }
    }
    for (name, b) in ["independent lanes", "blocks of lanes"].iter().zip(best) {
        println!(
            "{name}: {:.2} ms per call of {substeps} RK4 steps, {:.0} env steps/s, {:.3} us per vehicle and RK4 step",
            b * 1e3,
            n as f64 / b,
            b * 1e6 / (n as f64 * substeps as f64)
        );
    }
}
