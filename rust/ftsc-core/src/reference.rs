//! Reference signals: `P_d`, `ψ_d` and their first two derivatives, analytic in t.

use crate::lanes::{gather, F};
use crate::math;
use crate::scenario::ReferenceSpec;

#[derive(Clone, Copy, Debug, Default)]
pub struct RefSample<const N: usize> {
    pub position: [F<N>; 3],
    pub velocity: [F<N>; 3],
    pub acceleration: [F<N>; 3],
    /// `ψ_d, ψ̇_d, ψ̈_d`
    pub yaw: [F<N>; 3],
    pub sin_yaw: F<N>,
    pub cos_yaw: F<N>,
}

pub trait Reference<const N: usize>: Copy + Send + Sync {
    fn sample(&self, t: F<N>) -> RefSample<N>;
    /// Set-point of `x, y, z, ψ` when the reference is a step held from t = 0 (used
    /// for overshoot and settling time), else `None`.
    fn step_target(&self) -> Option<[F<N>; 4]>;
}

/// A set-point held from t = 0 (the paper's references).
#[derive(Clone, Copy, Debug)]
pub struct Constant<const N: usize> {
    sample: RefSample<N>,
}

impl<const N: usize> Constant<N> {
    pub fn new(position: [F<N>; 3], yaw: F<N>) -> Self {
        let (sin_yaw, cos_yaw) = math::sin_cos_f(yaw);
        let zero = [F::splat(0.0); 3];
        Self {
            sample: RefSample {
                position,
                velocity: zero,
                acceleration: zero,
                yaw: [yaw, F::splat(0.0), F::splat(0.0)],
                sin_yaw,
                cos_yaw,
            },
        }
    }

    pub fn from_spec(spec: &[ReferenceSpec; N]) -> Self {
        let pos = |i: usize| gather(spec, move |s| match s {
            ReferenceSpec::Constant { position, .. } => position[i],
        });
        let yaw = gather(spec, |s| match s {
            ReferenceSpec::Constant { yaw, .. } => *yaw,
        });
        Self::new([pos(0), pos(1), pos(2)], yaw)
    }
}

impl<const N: usize> Reference<N> for Constant<N> {
    #[inline(always)]
    fn sample(&self, _t: F<N>) -> RefSample<N> {
        self.sample
    }

    fn step_target(&self) -> Option<[F<N>; 4]> {
        let s = &self.sample;
        Some([s.position[0], s.position[1], s.position[2], s.yaw[0]])
    }
}
