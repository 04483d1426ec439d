//! Reference signals: `P_d`, `ψ_d` and their first two derivatives, analytic in t.

use crate::math;
use crate::scenario::ReferenceSpec;

#[derive(Clone, Copy, Debug, Default)]
pub struct RefSample {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub acceleration: [f64; 3],
    /// `ψ_d, ψ̇_d, ψ̈_d`
    pub yaw: [f64; 3],
    pub sin_yaw: f64,
    pub cos_yaw: f64,
}

pub trait Reference: Copy + Send + Sync {
    fn sample(&self, t: f64) -> RefSample;
    /// Set-point of `x, y, z, ψ` when the reference is a step held from t = 0 (used
    /// for overshoot and settling time), else `None`.
    fn step_target(&self) -> Option<[f64; 4]>;
}

/// A set-point held from t = 0 (the paper's references).
#[derive(Clone, Copy, Debug)]
pub struct Constant {
    sample: RefSample,
}

impl Constant {
    pub fn new(position: [f64; 3], yaw: f64) -> Self {
        let (sin_yaw, cos_yaw) = math::sin_cos(yaw);
        Self {
            sample: RefSample { position, yaw: [yaw, 0.0, 0.0], sin_yaw, cos_yaw, ..Default::default() },
        }
    }

    pub fn from_spec(spec: &ReferenceSpec) -> Self {
        match *spec {
            ReferenceSpec::Constant { position, yaw } => Self::new(position, yaw),
        }
    }
}

impl Reference for Constant {
    #[inline(always)]
    fn sample(&self, _t: f64) -> RefSample {
        self.sample
    }

    fn step_target(&self) -> Option<[f64; 4]> {
        let s = &self.sample;
        Some([s.position[0], s.position[1], s.position[2], s.yaw[0]])
    }
}
