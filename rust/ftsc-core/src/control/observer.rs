//! Disturbance observer (9)–(12) of one channel group (docs/semantics.md §8).
//!
//! States `ẑ`; estimate `D̂ = ẑ + k_d ẋ2`; `dẑ/dt = −k_d (f + B U_applied + ẑ + k_d ẋ2)`,
//! so `D̂` obeys `dD̂/dt = k_d (D − D̂)` and tracks a constant disturbance at rate `k_d`.
//!
//! For sampled control, (11) is discretised exactly with its inputs (`f + B U`,
//! `ẋ2`) held over the period `T`: it is then linear in `ẑ` with rate `−k_d`, so
//! `ẑ_{j+1} = e^{−k_d T} ẑ_j − (1 − e^{−k_d T}) (f + B U + k_d ẋ2)_j`.

use crate::numerics::lanes::{gather, F};
use crate::scenario::ObserverSpec;

#[derive(Clone, Copy, Debug)]
pub struct Observer<const N: usize> {
    kd: F<N>,
    /// The same on all lanes (the batch engine groups runs so).
    enabled: bool,
}

impl<const N: usize> Observer<N> {
    pub fn new(spec: &[ObserverSpec; N]) -> Self {
        Self { kd: gather(spec, |o| o.kd), enabled: spec[0].enabled }
    }

    /// `ẑ(0) = −k_d ẋ2(0)`, so that `D̂(0) = 0`.
    pub fn initial_state(&self, x2: &[F<N>]) -> [F<N>; 3] {
        [-self.kd * x2[0], -self.kd * x2[1], -self.kd * x2[2]]
    }

    /// (12): `D̂ = ẑ + k_d ẋ2`; zero when disabled.
    #[inline(always)]
    pub fn estimate(&self, z: &[F<N>], x2: &[F<N>]) -> [F<N>; 3] {
        if self.enabled {
            [z[0] + self.kd * x2[0], z[1] + self.kd * x2[1], z[2] + self.kd * x2[2]]
        } else {
            [F::splat(0.0); 3]
        }
    }

    /// (11) with `f + B U_applied` given as `known_acc`; frozen when disabled.
    #[inline(always)]
    pub fn derivative(&self, known_acc: &[F<N>; 3], d_hat: &[F<N>; 3]) -> [F<N>; 3] {
        if self.enabled {
            // ẑ + k_d ẋ2 is D̂, already computed at this stage
            [
                -self.kd * (known_acc[0] + d_hat[0]),
                -self.kd * (known_acc[1] + d_hat[1]),
                -self.kd * (known_acc[2] + d_hat[2]),
            ]
        } else {
            [F::splat(0.0); 3]
        }
    }
}

/// `e^{−k_d T}` per lane: the decay of the sampled observer over one period.
pub fn decay<const N: usize>(spec: &[ObserverSpec; N], period: f64) -> F<N> {
    gather(spec, |o| (-o.kd * period).exp())
}

impl<const N: usize> Observer<N> {
    /// `ẑ` one period later (exact ZOH discretisation of (11), `decay` from [`decay`]).
    #[inline(always)]
    pub fn discrete_step(&self, decay: F<N>, z: &[F<N>], known_acc: &[F<N>; 3], x2: &[F<N>]) -> [F<N>; 3] {
        if !self.enabled {
            return [z[0], z[1], z[2]];
        }
        let gain = F::splat(1.0) - decay;
        std::array::from_fn(|i| decay * z[i] - gain * (known_acc[i] + self.kd * x2[i]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::rk4::rk4_step;

    fn one(x: f64) -> [F<1>; 3] {
        [F([x]), F([0.0]), F([0.0])]
    }

    #[test]
    fn converges_to_a_constant_disturbance_at_rate_kd() {
        // ẍ = u + D with u = 0.3 known and D = 2: D̂(t) = D (1 − e^(−k_d t)).
        let kd = 50.0;
        let ob = Observer::new(&[ObserverSpec { enabled: true, kd }]);
        let (u, d) = (0.3, 2.0);
        let z0 = ob.initial_state(&one(0.1));
        let mut x = [0.1, z0[0].0[0]]; // ẋ, ẑ of one channel
        let dt = 1e-4;
        for k in 0..1000 {
            x = rk4_step(
                &|_t, x: &[f64; 2]| {
                    let dh = ob.estimate(&one(x[1]), &one(x[0]));
                    [u + d, ob.derivative(&one(u), &dh)[0].0[0]]
                },
                k as f64 * dt,
                &x,
                dt,
            );
            let t = (k + 1) as f64 * dt;
            let dh = ob.estimate(&one(x[1]), &one(x[0]))[0].0[0];
            let want = d * (1.0 - (-kd * t).exp());
            assert!((dh - want).abs() < 1e-9, "t = {t}: {dh} vs {want}");
        }
    }

    #[test]
    fn disabled_observer_is_zero_and_frozen() {
        let ob = Observer::new(&[ObserverSpec { enabled: false, kd: 50.0 }]);
        assert_eq!(ob.estimate(&one(1.0), &one(2.0)), [F([0.0]); 3]);
        assert_eq!(ob.derivative(&one(1.0), &one(0.0)), [F([0.0]); 3]);
    }

    #[test]
    fn sampled_observer_matches_the_continuous_one_on_held_inputs() {
        // with u and ẋ2 constant, the continuous ẑ(t) solves ż = −k_d (u + ẑ + k_d v):
        // ẑ(t) = −(u + k_d v) + (ẑ0 + u + k_d v) e^(−k_d t)
        let (kd, period, u, v, z0) = (50.0, 2e-3, 0.3, 0.7, 1.5);
        let spec = [ObserverSpec { enabled: true, kd }];
        let ob = Observer::new(&spec);
        let dec = decay(&spec, period);
        let mut z = one(z0);
        for j in 1..=50 {
            z = ob.discrete_step(dec, &z, &one(u), &one(v));
            let t = j as f64 * period;
            let want = -(u + kd * v) + (z0 + u + kd * v) * (-kd * t).exp();
            assert!((z[0].0[0] - want).abs() < 1e-12, "{} vs {want}", z[0].0[0]);
        }
    }
}
