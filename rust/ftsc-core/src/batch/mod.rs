//! Monte Carlo batches: scenario fields drawn from distributions
//! ([`distribution`]), sampled scenarios ([`sampler`]), and the runs spread over
//! threads ([`runner`]), bit-identical whatever the threads or chunking.

pub mod distribution;
pub mod runner;
pub mod sampler;
