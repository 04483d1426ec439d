//! Plant dynamics: the [`Plant`] trait and the paper's model (4) (SPEC §3); the
//! rigid-body plant is in [`crate::rigid_body`].
//!
//! A plant has 12 states per lane (for model (4) `P, η, Ṗ, η̇`; the rigid body
//! keeps body rates instead of `η̇`). It maps them and its inputs to their time
//! derivative, and tells the controller `X = [P, η]` and `Ẋ`.

use crate::lanes::{gather, F};
use crate::math;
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

/// Model (4) of the paper.
#[derive(Clone, Copy, Debug)]
pub struct PaperPlant<const N: usize> {
    m: F<N>,
    g: F<N>,
    rot: RotationalModel<N>,
}

impl<const N: usize> PaperPlant<N> {
    pub fn new(v: &[Vehicle; N]) -> Self {
        Self { m: gather(v, |v| v.m), g: gather(v, |v| v.g), rot: RotationalModel::new(v) }
    }
}

impl<const N: usize> Plant<N> for PaperPlant<N> {
    /// Model (4); the rotor gyroscopic term and the wind are not part of it.
    #[inline(always)]
    fn derivative(&self, q: &[F<N>; NQ], trig: &AttitudeTrig<N>, input: &PlantInput<N>) -> [F<N>; NQ] {
        let (w, d) = (&input.wrench, &input.d);
        let acc = trig.thrust_acceleration(w.thrust, self.m, self.g);
        let rate = &q[9..12];
        let f = self.rot.drift(rate);
        let b = &self.rot.b;
        [
            q[6],
            q[7],
            q[8],
            q[9],
            q[10],
            q[11],
            acc[0] + d[0],
            acc[1] + d[1],
            acc[2] + d[2],
            f[0] + b[0] * w.torque[0] + d[3],
            f[1] + b[1] * w.torque[1] + d[4],
            f[2] + b[2] * w.torque[2] + d[5],
        ]
    }

    #[inline(always)]
    fn output(&self, q: &[F<N>; NQ], _trig: &AttitudeTrig<N>) -> [F<N>; NQ] {
        *q
    }
}

#[cfg(test)]
pub(crate) fn input<const N: usize>(wrench: Wrench<N>, d: [F<N>; 6]) -> PlantInput<N> {
    PlantInput { wrench, d, ..Default::default() }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lanes1(x: [f64; NQ]) -> [F<1>; NQ] {
        x.map(|v| F([v]))
    }

    #[test]
    fn hover_thrust_balances_gravity() {
        let v = Vehicle::PAPER;
        let plant = PaperPlant::new(&[v]);
        let q = lanes1([0.0; NQ]);
        let w = Wrench { thrust: F([v.m * v.g]), torque: [F([0.0]); 3] };
        let dq = plant.derivative(&q, &AttitudeTrig::new(&q[3..6]), &input(w, [F([0.0]); 6]));
        assert!(dq.iter().all(|x| x.0[0].abs() < 1e-15), "{dq:?}");
    }

    #[test]
    fn matches_model_4_at_a_tilted_attitude() {
        let v = Vehicle::PAPER;
        let plant = PaperPlant::new(&[v]);
        let (phi, theta, psi) = (0.1f64, -0.2f64, 0.7f64);
        let mut raw = [0.0; NQ];
        raw[3..6].copy_from_slice(&[phi, theta, psi]);
        raw[9..12].copy_from_slice(&[0.3, -0.4, 0.5]);
        let q = lanes1(raw);
        let w = Wrench { thrust: F([7.0]), torque: [F([1e-3]), F([-2e-3]), F([3e-3])] };
        let d = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6].map(|x| F([x]));
        let dq = plant.derivative(&q, &AttitudeTrig::new(&q[3..6]), &input(w, d)).map(|x| x.0[0]);
        let a = 7.0 / v.m;
        let want_x = a * (phi.cos() * theta.sin() * psi.cos() + phi.sin() * psi.sin()) + 0.1;
        let want_y = a * (phi.cos() * theta.sin() * psi.sin() - phi.sin() * psi.cos()) + 0.2;
        let want_z = a * phi.cos() * theta.cos() - 9.81 + 0.3;
        let want_phi = (v.iy - v.iz) / v.ix * (-0.4 * 0.5) + 1e-3 / v.ix + 0.4;
        let want_psi = (v.ix - v.iy) / v.iz * (0.3 * -0.4) + 3e-3 / v.iz + 0.6;
        for (got, want) in [(dq[6], want_x), (dq[7], want_y), (dq[8], want_z), (dq[9], want_phi), (dq[11], want_psi)] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_eq!(&dq[0..6], &[0.0, 0.0, 0.0, 0.3, -0.4, 0.5]);
    }

    #[test]
    fn lanes_are_independent() {
        let (mut v2, v1) = (Vehicle::PAPER, Vehicle::PAPER);
        v2.m = 1.0;
        let plant = PaperPlant::new(&[v1, v2]);
        let q = [F([0.0, 0.0]); NQ];
        let w = Wrench { thrust: F([v1.m * v1.g, v1.m * v1.g]), torque: [F([0.0; 2]); 3] };
        let dq = plant.derivative(&q, &AttitudeTrig::new(&q[3..6]), &input(w, [F([0.0; 2]); 6]));
        assert!(dq[8].0[0].abs() < 1e-15);
        assert!((dq[8].0[1] - (0.625 * 9.81 - 9.81)).abs() < 1e-12);
    }
}
