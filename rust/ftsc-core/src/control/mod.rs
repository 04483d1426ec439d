//! The control side: the laws (FTSC, TSMC, PID), the position–attitude
//! decoupling (5), the attitude command filter, the disturbance observers, the
//! rotor-speed inverter (7) and the evaluation order that joins them into one
//! controller.

pub mod command_filter;
pub mod controller;
pub mod decoupling;
pub mod ftsc;
pub mod inverter;
pub mod law;
pub mod observer;
pub mod pid;
pub mod tsmc;
