//! The paper's plant, model (4) (docs/semantics.md §3): state `P, η, Ṗ, η̇`,
//! driven by the thrust and torques applied and the disturbance `d(t)`.

use crate::model::plant::{AttitudeTrig, Plant, PlantInput, RotationalModel, NQ};
use crate::numerics::lanes::{gather, F};
use crate::scenario::Vehicle;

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
mod tests {
    use super::*;
    use crate::model::plant::{input, Wrench};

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
