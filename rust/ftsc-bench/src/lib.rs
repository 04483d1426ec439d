//! Benchmarks and timing examples of `ftsc-core`, kept out of the core's own test
//! build: `cargo bench -p ftsc-bench --bench closed_loop`, `cargo run --release -p
//! ftsc-bench --example block_speed` (the list is in CONTRIBUTING.md, the numbers in
//! BENCHMARKS.md). The library is empty: the targets are `benches/` and `examples/`.
