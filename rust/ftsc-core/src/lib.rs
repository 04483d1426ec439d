//! # ftsc-core
//!
//! Finite-time synergetic control (FTSC) of a quadrotor, after Chen, Wang and Hu,
//! to the project's closed-loop semantics (`docs/semantics.md`): the paper's plant
//! (4) and a rigid body, the rotor-speed inverter (7) and rotor forces (6), the
//! terminal synergetic controller (21)/(25), the position–attitude decoupling (5),
//! an attitude command filter, disturbance observers (9)–(12), TSMC and PID
//! baselines, exogenous inputs, and classic RK4 over the augmented closed-loop
//! state; Monte Carlo batches on top.
//!
//! Pure Rust: no Python here (the `ftsc-py` crate binds it). The folders follow the
//! design (`docs/architecture.md`): [`numerics`] → [`scenario`] → `model`,
//! `control`, `inputs` → `simulation` → `batch`.
//!
//! ```
//! use ftsc_core::{simulate, Scenario};
//! let sc = Scenario::paper("case1").unwrap();
//! let run = simulate(&sc).unwrap();
//! assert!(run.metrics.final_error[0].abs() < 1e-2);
//! ```
//!
//! **Debug builds.** Unoptimised, a run's state and stages take more stack than
//! a thread's 2 MB (a block of eight runs some 8 MB), and a `cargo test` of a
//! crate that depends on this one overflows it. Optimise this crate in your
//! debug profile, as this workspace's tests do:
//!
//! ```toml
//! [profile.dev.package.ftsc-core]
//! opt-level = 2
//! ```
//!
//! **What the Python front adds.** [`Scenario::from_json`] takes the JSON a
//! scenario resolves to. An omitted key takes its default, except in the two
//! kinded tables: a `controller` or `reference` table given needs its `kind`, and
//! a controller gain table given (`position`, `attitude`) has all its keys. The
//! Python package, `ftsc`, fills those from the kind's defaults too, reads TOML
//! and its `[montecarlo]` table, and names the built-in scenario files.
//!
//! The control law is an enum by kind, so a gain is changed through its variant:
//!
//! ```
//! use ftsc_core::scenario::ControllerSpec;
//! let mut sc = ftsc_core::Scenario::paper("case1").unwrap();
//! if let ControllerSpec::Ftsc { position, .. } = &mut sc.controller {
//!     position.alpha = 2.0;
//! }
//! assert!(ftsc_core::simulate(&sc).is_ok());
//! ```

#![warn(missing_docs)]

// README.md's Rust example runs as a doc test, so it stays true
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
struct ReadmeExample;

pub(crate) mod batch;
pub(crate) mod control;
pub mod error;
pub(crate) mod inputs;
pub(crate) mod model;
pub mod numerics;
pub mod scenario;
pub mod schema;
pub(crate) mod simulation;
pub mod stepping;

pub use batch::distribution::Distribution;
pub use batch::runner::{run_one, run_range, run_range_cancellable, RunOutcome, Status, TrajectorySpec};
pub use batch::sampler::{run_seed, Sampler, Variation};
pub use error::{Divergence, Error, Result};
pub use scenario::Scenario;
pub use simulation::block::{compatible, simulate_block, simulate_block_on, BLOCK};
pub use simulation::closed_loop::DIVERGENCE_LIMIT;
pub use simulation::dispatch::{hardware_gathers, simd_available, simd_paths, Simd, SimdPaths};
pub use simulation::metrics::{Metrics, CHANNELS, CONTROLS, SETTLING_BAND};
pub use simulation::run::{Run, Signal, N_COLUMNS, SIGNALS};
pub use simulation::{
    kept_rows, record_bytes, simulate, simulate_opts, simulate_with, step_response, RunOptions, MAX_RECORD_BYTES,
};
