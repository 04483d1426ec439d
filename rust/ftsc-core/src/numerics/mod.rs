//! Numerics the closed loop is built on, independent of the physics: lanes of
//! `f64` (several runs side by side), the transcendental functions every stage
//! calls (the same bits on every machine and vector width), the counter-based
//! random numbers of batches and stochastic inputs, and the RK4 step.

pub mod lanes;
mod libm_inline;
pub mod math;
pub mod math_lanes;
mod pow_tables;
pub mod rk4;
pub mod rng;
