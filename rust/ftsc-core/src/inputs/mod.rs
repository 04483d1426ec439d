//! What acts on the loop from outside: the reference to track, the disturbances,
//! wind and turbulence, and the sensors' errors.

pub mod disturbance;
pub mod reference;
pub mod sensors;
pub mod wind;
