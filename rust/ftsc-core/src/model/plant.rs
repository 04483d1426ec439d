//! What every plant model shares: the [`Plant`] trait, the wrench and wind it is
//! driven by, the attitude trigonometry and the rotational model of (4); the
//! models are [`crate::model::paper`] (model (4), docs/semantics.md §3) and
//! [`crate::model::rigid_body`] (§17).
//!
//! A plant has 12 states per lane (for model (4) `P, η, Ṗ, η̇`; the rigid body
//! keeps body rates instead of `η̇`). It maps them and its inputs to their time
//! derivative, and tells the controller `X = [P, η]` and `Ẋ`.

use crate::numerics::lanes::{gather, F};
use crate::numerics::math;
use crate::scenario::Vehicle;

pub const NQ: usize = 12;

/// Thrust and body torques actually applied to the vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench<const N: usize> {
    pub thrust: F<N>,
    pub torque: [F<N>; 3],
}

/// `sin`/`cos` of the three Euler angles, computed once per stage and shared by
/// the plant and the position observer.
#[derive(Clone, Copy, Debug)]
pub struct AttitudeTrig<const N: usize> {
    pub sphi: F<N>,
    pub cphi: F<N>,
    pub stheta: F<N>,
    pub ctheta: F<N>,
    pub spsi: F<N>,
    pub cpsi: F<N>,
}

impl<const N: usize> AttitudeTrig<N> {
    #[inline(always)]
    pub fn new(eta: &[F<N>]) -> Self {
        let [(sphi, cphi), (stheta, ctheta), (spsi, cpsi)] = math::sin_cos_angles(&[eta[0], eta[1], eta[2]]);
        Self { sphi, cphi, stheta, ctheta, spsi, cpsi }
    }

    /// The translational acceleration `U_p_act` that a thrust `thrust` produces at
    /// this attitude for mass `m` (first three lines of (4) without `d`).
    #[inline(always)]
    pub fn thrust_acceleration(&self, thrust: F<N>, m: F<N>, g: F<N>) -> [F<N>; 3] {
        let a = thrust / m;
        [
            a * (self.cphi * self.stheta * self.cpsi + self.sphi * self.spsi),
            a * (self.cphi * self.stheta * self.spsi - self.sphi * self.cpsi),
            a * (self.cphi * self.ctheta) - g,
        ]
    }
}

/// Inertial constants of model (4): `a_i` (gyroscopic coupling) and `b_i = 1/I_i`.
#[derive(Clone, Copy, Debug)]
pub struct RotationalModel<const N: usize> {
    pub a: [F<N>; 3],
    pub b: [F<N>; 3],
    pub inertia: [F<N>; 3],
}

impl<const N: usize> RotationalModel<N> {
    pub fn new(v: &[Vehicle; N]) -> Self {
        Self {
            a: [
                gather(v, |v| (v.iy - v.iz) / v.ix),
                gather(v, |v| (v.iz - v.ix) / v.iy),
                gather(v, |v| (v.ix - v.iy) / v.iz),
            ],
            b: [gather(v, |v| 1.0 / v.ix), gather(v, |v| 1.0 / v.iy), gather(v, |v| 1.0 / v.iz)],
            inertia: [gather(v, |v| v.ix), gather(v, |v| v.iy), gather(v, |v| v.iz)],
        }
    }

    /// The drift `f = [a1 θ̇ψ̇, a2 φ̇ψ̇, a3 φ̇θ̇]` of (8).
    #[inline(always)]
    pub fn drift(&self, rate: &[F<N>]) -> [F<N>; 3] {
        [self.a[0] * rate[1] * rate[2], self.a[1] * rate[0] * rate[2], self.a[2] * rate[0] * rate[1]]
    }
}

/// What drives the plant at one stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct PlantInput<const N: usize> {
    /// Thrust and body torques of the rotors, (6) with the plant's coefficients.
    pub wrench: Wrench<N>,
    /// Signed rotor speed sum `Ω_r = ω1 − ω2 + ω3 − ω4` (rad/s; the rotors of (6)
    /// whose reaction torque is `+kM ω²` count positive), for the gyroscopic torque.
    pub rotor_speed_sum: F<N>,
    /// Its rate `Ω̇_r` (rad/s², lagging rotors), for the reaction of the rotors'
    /// acceleration on the airframe.
    pub rotor_accel_sum: F<N>,
    /// Wind velocity in the world frame (m/s).
    pub wind: [F<N>; 3],
    /// Additive disturbance accelerations `d` over x, y, z, φ, θ, ψ (m/s², rad/s²).
    pub d: [F<N>; 6],
}

/// A vehicle model the closed loop can integrate.
pub trait Plant<const N: usize>: Send + Sync {
    /// Time derivative of the plant state `q`; `trig` holds the sines and cosines
    /// of `q[3..6]`.
    fn derivative(&self, q: &[F<N>; NQ], trig: &AttitudeTrig<N>, input: &PlantInput<N>) -> [F<N>; NQ];

    /// `X = [x, y, z, φ, θ, ψ]` and `Ẋ` as the controller sees them (before sensor errors).
    fn output(&self, q: &[F<N>; NQ], trig: &AttitudeTrig<N>) -> [F<N>; NQ];
}

#[cfg(test)]
pub(crate) fn input<const N: usize>(wrench: Wrench<N>, d: [F<N>; 6]) -> PlantInput<N> {
    PlantInput { wrench, d, ..Default::default() }
}
