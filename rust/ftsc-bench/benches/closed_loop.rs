//! One `case2-do` run (10 s at dt = 1e-3, 10,000 RK4 steps, continuous mode),
//! recorded and metrics-only, and a block of eight runs (mass ±20 %) side by side;
//! then the same run on the rigid-body plant with drag, motor lag and a 5 m/s mean
//! wind with moderate Dryden turbulence (issue #5: at most 1.5× the paper plant's
//! cost per step): `cargo bench -p ftsc-bench --bench closed_loop`.
use criterion::{criterion_group, criterion_main, Criterion};
use ftsc_bench::mass_runs;
use ftsc_core::{simulate_block, BLOCK};
use ftsc_core::{simulate_with, Scenario};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let sc = Scenario::paper("case2-do").unwrap();
    c.bench_function("case2-do recorded", |b| b.iter(|| simulate_with(black_box(&sc), true).unwrap()));
    c.bench_function("case2-do metrics only", |b| b.iter(|| simulate_with(black_box(&sc), false).unwrap()));
    let scs = mass_runs(&sc, BLOCK);
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
    c.bench_function("case2-do block of 8, metrics only", |b| b.iter(|| simulate_block(black_box(&refs))));

    let windy = rigid_body_in_wind(&sc);
    c.bench_function("case2-do rigid body + lag + Dryden wind, metrics only", |b| {
        b.iter(|| simulate_with(black_box(&windy), false).unwrap())
    });
    let scs: Vec<Scenario> = scs.iter().map(rigid_body_in_wind).collect();
    let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
    c.bench_function("case2-do rigid body + lag + Dryden wind, block of 8", |b| {
        b.iter(|| simulate_block(black_box(&refs)))
    });
}

/// `sc` on the rigid body with drag and rotor inertia, lagging motors and moderate
/// Dryden turbulence on a 5 m/s mean wind (hover-wind's plant and air).
fn rigid_body_in_wind(sc: &Scenario) -> Scenario {
    let mut s = sc.clone();
    s.plant.model = ftsc_core::scenario::PlantModel::RigidBody;
    s.plant.rotor_inertia = 6e-6;
    s.plant.drag_linear = [0.1, 0.1, 0.15];
    s.plant.drag_quadratic = 0.01;
    s.actuators.time_constant = 0.03;
    s.wind.mean = [5.0, 0.0, 0.0];
    s.wind.turbulence.intensity = ftsc_core::scenario::Intensity::Moderate;
    s.validate().unwrap();
    s
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = bench
}
criterion_main!(benches);
