//! Disturbance observer (9)–(12) of one channel group (SPEC §8).
//!
//! States `ẑ`; estimate `D̂ = ẑ + k_d ẋ2`; `dẑ/dt = −k_d (f + B U_applied + ẑ + k_d ẋ2)`,
//! so `D̂` obeys `dD̂/dt = k_d (D − D̂)` and tracks a constant disturbance at rate `k_d`.

#[derive(Clone, Copy, Debug)]
pub struct Observer {
    kd: f64,
    enabled: bool,
}

impl Observer {
    pub fn new(enabled: bool, kd: f64) -> Self {
        Self { kd, enabled }
    }

    pub fn enabled(&self) -> bool {
        self.enabled
    }

    /// `ẑ(0) = −k_d ẋ2(0)`, so that `D̂(0) = 0`.
    pub fn initial_state(&self, x2: &[f64]) -> [f64; 3] {
        [-self.kd * x2[0], -self.kd * x2[1], -self.kd * x2[2]]
    }

    /// (12): `D̂ = ẑ + k_d ẋ2`; zero when disabled.
    #[inline(always)]
    pub fn estimate(&self, z: &[f64], x2: &[f64]) -> [f64; 3] {
        if self.enabled {
            [z[0] + self.kd * x2[0], z[1] + self.kd * x2[1], z[2] + self.kd * x2[2]]
        } else {
            [0.0; 3]
        }
    }

    /// (11) with `f + B U_applied` given as `known_acc`; frozen when disabled.
    #[inline(always)]
    pub fn derivative(&self, known_acc: &[f64; 3], d_hat: &[f64; 3]) -> [f64; 3] {
        if self.enabled {
            // ẑ + k_d ẋ2 is D̂, already computed at this stage
            [-self.kd * (known_acc[0] + d_hat[0]), -self.kd * (known_acc[1] + d_hat[1]), -self.kd * (known_acc[2] + d_hat[2])]
        } else {
            [0.0; 3]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk4_step;

    #[test]
    fn converges_to_a_constant_disturbance_at_rate_kd() {
        // ẍ = u + D with u = 0.3 known and D = 2: D̂(t) = D (1 − e^(−k_d t)).
        let kd = 50.0;
        let ob = Observer::new(true, kd);
        let (u, d) = (0.3, 2.0);
        let z0 = ob.initial_state(&[0.1, 0.0, 0.0]);
        let mut x = [0.1, z0[0]]; // ẋ, ẑ of one channel
        let dt = 1e-4;
        for k in 0..1000 {
            x = rk4_step(
                &mut |_t, x: &[f64; 2]| {
                    let dh = ob.estimate(&[x[1], 0.0, 0.0], &[x[0], 0.0, 0.0]);
                    [u + d, ob.derivative(&[u, 0.0, 0.0], &dh)[0]]
                },
                k as f64 * dt,
                &x,
                dt,
            );
            let t = (k + 1) as f64 * dt;
            let dh = ob.estimate(&[x[1], 0.0, 0.0], &[x[0], 0.0, 0.0])[0];
            let want = d * (1.0 - (-kd * t).exp());
            assert!((dh - want).abs() < 1e-9, "t = {t}: {dh} vs {want}");
        }
    }

    #[test]
    fn disabled_observer_is_zero_and_frozen() {
        let ob = Observer::new(false, 50.0);
        assert_eq!(ob.estimate(&[1.0; 3], &[2.0; 3]), [0.0; 3]);
        assert_eq!(ob.derivative(&[1.0; 3], &[0.0; 3]), [0.0; 3]);
    }
}
