//! Plant dynamics: the paper's model (4) (SPEC §3).
//!
//! The plant state is `P, η, Ṗ, η̇` (12 numbers). A plant maps it, the applied
//! thrust and torques and the disturbance to its time derivative.

use crate::math;
use crate::scenario::Vehicle;

pub const NQ: usize = 12;

/// Thrust and body torques actually applied to the vehicle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench {
    pub thrust: f64,
    pub torque: [f64; 3],
}

/// `sin`/`cos` of the three Euler angles, computed once per stage and shared by
/// the plant and the position observer.
#[derive(Clone, Copy, Debug)]
pub struct AttitudeTrig {
    pub sphi: f64,
    pub cphi: f64,
    pub stheta: f64,
    pub ctheta: f64,
    pub spsi: f64,
    pub cpsi: f64,
}

impl AttitudeTrig {
    #[inline(always)]
    pub fn new(eta: &[f64]) -> Self {
        let (sphi, cphi) = math::sin_cos(eta[0]);
        let (stheta, ctheta) = math::sin_cos(eta[1]);
        let (spsi, cpsi) = math::sin_cos(eta[2]);
        Self { sphi, cphi, stheta, ctheta, spsi, cpsi }
    }

    /// The translational acceleration `U_p_act` that a thrust `thrust` produces at
    /// this attitude for mass `m` (first three lines of (4) without `d`).
    #[inline(always)]
    pub fn thrust_acceleration(&self, thrust: f64, m: f64, g: f64) -> [f64; 3] {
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
pub struct RotationalModel {
    pub a: [f64; 3],
    pub b: [f64; 3],
    pub inertia: [f64; 3],
}

impl RotationalModel {
    pub fn new(v: &Vehicle) -> Self {
        Self {
            a: [(v.iy - v.iz) / v.ix, (v.iz - v.ix) / v.iy, (v.ix - v.iy) / v.iz],
            b: [1.0 / v.ix, 1.0 / v.iy, 1.0 / v.iz],
            inertia: [v.ix, v.iy, v.iz],
        }
    }

    /// The drift `f = [a1 θ̇ψ̇, a2 φ̇ψ̇, a3 φ̇θ̇]` of (8).
    #[inline(always)]
    pub fn drift(&self, rate: &[f64]) -> [f64; 3] {
        [self.a[0] * rate[1] * rate[2], self.a[1] * rate[0] * rate[2], self.a[2] * rate[0] * rate[1]]
    }
}

/// A vehicle model the closed loop can integrate.
pub trait Plant {
    /// Time derivative of the plant state `q` under the applied `wrench` and the
    /// disturbance `d` (accelerations, m/s² and rad/s²).
    fn derivative(&self, q: &[f64; NQ], trig: &AttitudeTrig, wrench: &Wrench, d: &[f64; 6]) -> [f64; NQ];
}

/// Model (4) of the paper.
#[derive(Clone, Copy, Debug)]
pub struct PaperPlant {
    m: f64,
    g: f64,
    rot: RotationalModel,
}

impl PaperPlant {
    pub fn new(v: &Vehicle) -> Self {
        Self { m: v.m, g: v.g, rot: RotationalModel::new(v) }
    }
}

impl Plant for PaperPlant {
    #[inline(always)]
    fn derivative(&self, q: &[f64; NQ], trig: &AttitudeTrig, w: &Wrench, d: &[f64; 6]) -> [f64; NQ] {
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
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hover_thrust_balances_gravity() {
        let v = Vehicle::PAPER;
        let plant = PaperPlant::new(&v);
        let q = [0.0; NQ];
        let w = Wrench { thrust: v.m * v.g, torque: [0.0; 3] };
        let dq = plant.derivative(&q, &AttitudeTrig::new(&q[3..6]), &w, &[0.0; 6]);
        assert!(dq.iter().all(|x| x.abs() < 1e-15), "{dq:?}");
    }

    #[test]
    fn matches_model_4_at_a_tilted_attitude() {
        let v = Vehicle::PAPER;
        let plant = PaperPlant::new(&v);
        let (phi, theta, psi) = (0.1f64, -0.2f64, 0.7f64);
        let mut q = [0.0; NQ];
        q[3..6].copy_from_slice(&[phi, theta, psi]);
        q[9..12].copy_from_slice(&[0.3, -0.4, 0.5]);
        let w = Wrench { thrust: 7.0, torque: [1e-3, -2e-3, 3e-3] };
        let d = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        let dq = plant.derivative(&q, &AttitudeTrig::new(&q[3..6]), &w, &d);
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
}
