//! `[simulation]`: the integration grid, recording, seed and control rate
//! (docs/semantics.md §9, §18, §23).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scenario::checks::{finite, positive};

/// `[simulation]`: the integration grid, recording, seed and control rate
/// (docs/semantics.md §23).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Simulation {
    /// RK4 step (s).
    pub dt: f64,
    /// Final time T (s); the run takes `round(T / dt)` steps.
    pub duration: f64,
    /// Record every this many steps (and at t = 0).
    pub record_every: u64,
    /// Seed of every random process of the run (turbulence, random disturbances,
    /// sensor noise).
    pub seed: u64,
    /// Controller update rate (Hz); 0 evaluates the controller at every RK4 stage
    /// (continuous control, docs/semantics.md §9). Otherwise `1 / (control_rate dt)` must be an
    /// integer: the controller runs every that many steps, zero-order hold between.
    pub control_rate: f64,
}

impl Default for Simulation {
    fn default() -> Self {
        Self { dt: 1e-3, duration: 10.0, record_every: 1, seed: 0, control_rate: 0.0 }
    }
}

impl Simulation {
    /// Number of RK4 steps: `round(T / dt)`.
    pub fn n_steps(&self) -> u64 {
        (self.duration / self.dt).round() as u64
    }

    /// Controller updates every this many RK4 steps (0: continuous control).
    pub fn control_every(&self) -> u64 {
        if self.control_rate > 0.0 {
            (1.0 / (self.control_rate * self.dt)).round() as u64
        } else {
            0
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        let s = self;
        positive("simulation.dt", s.dt)?;
        positive("simulation.duration", s.duration)?;
        if s.dt > s.duration {
            return Err(Error::config(
                "simulation.dt",
                s.dt,
                format!("must not exceed simulation.duration = {}", s.duration),
            ));
        }
        if s.duration / s.dt > 1e9 {
            return Err(Error::config(
                "simulation.dt",
                s.dt,
                "gives more than 1e9 steps; use a larger dt or a shorter duration",
            ));
        }
        if s.record_every < 1 {
            return Err(Error::config("simulation.record_every", s.record_every, "must be an integer >= 1"));
        }
        let path = "simulation.control_rate";
        finite(path, s.control_rate)?;
        if s.control_rate < 0.0 {
            return Err(Error::config(path, s.control_rate, "must be >= 0 (Hz; 0 is continuous control)"));
        }
        if s.control_rate > 0.0 {
            let ratio = 1.0 / (s.control_rate * s.dt);
            if ratio < 0.5 || (ratio - ratio.round()).abs() > 1e-6 * ratio.round() {
                return Err(Error::config(
                    path,
                    s.control_rate,
                    format!(
                        "1/control_rate must be a whole number of steps of simulation.dt = {} (e.g. {} Hz: every {} steps)",
                        s.dt,
                        1.0 / (s.dt * ratio.round().max(1.0)),
                        ratio.round().max(1.0),
                    ),
                ));
            }
        }
        if s.seed >= 1 << 53 {
            return Err(Error::config("simulation.seed", s.seed, "must be an integer in [0, 2^53)"));
        }
        Ok(())
    }
}
