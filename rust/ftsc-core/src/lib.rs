//! # ftsc-core
//!
//! Finite-time synergetic control (FTSC) of a quadrotor, after Chen, Wang and Hu,
//! to the project's `SPEC.md`: the paper's plant (4), the rotor-speed inverter
//! (6)/(7), the terminal synergetic controller (21)/(25), the position–attitude
//! decoupling (5), an attitude command filter, disturbance observers (9)–(12), a
//! TSMC baseline and classic RK4 over the augmented closed-loop state.
//!
//! Pure Rust: no Python here (the `ftsc-py` crate binds it).
//!
//! ```
//! use ftsc_core::{scenario::Scenario, closed_loop::simulate};
//! let sc = Scenario::paper("case1").unwrap();
//! let run = simulate(&sc).unwrap();
//! assert!(run.metrics.final_error[0].abs() < 1e-2);
//! ```

pub mod actuators;
pub mod batch;
pub mod closed_loop;
pub mod controller;
pub mod decoupling;
pub mod disturbance;
pub mod error;
pub mod filter;
pub mod integrate;
pub mod lanes;
pub mod math;
pub mod math_lanes;
pub mod metrics;
pub mod observer;
pub mod plant;
mod pow_tables;
pub mod reference;
pub mod rigid_body;
pub mod rng;
pub mod scenario;
pub mod schema;
pub mod sensors;
pub mod wind;

pub use closed_loop::{simulate, simulate_with, Run};
pub use error::Error;
pub use scenario::Scenario;
