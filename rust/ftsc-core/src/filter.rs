//! Attitude command filter (SPEC §7): a critically damped second-order filter per
//! channel giving `φ_d, θ_d` and their first two derivatives from the commands of (5).

use crate::lanes::{gather, F};
use crate::scenario::FilterSpec;

#[derive(Clone, Copy, Debug)]
pub struct CommandFilter<const N: usize> {
    omega_sq: F<N>,
    two_zeta_omega: F<N>,
}

impl<const N: usize> CommandFilter<N> {
    pub fn new(spec: &[FilterSpec; N]) -> Self {
        Self {
            omega_sq: gather(spec, |f| f.omega * f.omega),
            two_zeta_omega: gather(spec, |f| 2.0 * f.zeta * f.omega),
        }
    }

    /// `ξ̈ = ω_c² (cmd − ξ) − 2 ζ_c ω_c ξ̇`
    #[inline(always)]
    pub fn acceleration(&self, cmd: F<N>, xi: F<N>, xi_dot: F<N>) -> F<N> {
        self.omega_sq * (cmd - xi) - self.two_zeta_omega * xi_dot
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::rk4_step;

    #[test]
    fn step_response_matches_the_critically_damped_solution() {
        // ξ(0) = 0, ξ̇(0) = 0, cmd = 1: ξ(t) = 1 − (1 + ωt) e^(−ωt)
        let w = 50.0;
        let f = CommandFilter::new(&[FilterSpec { omega: w, zeta: 1.0 }]);
        let dt = 1e-4;
        let mut x = [0.0, 0.0];
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            x = rk4_step(
                &|_t, x: &[f64; 2]| [x[1], f.acceleration(F([1.0]), F([x[0]]), F([x[1]])).0[0]],
                k as f64 * dt,
                &x,
                dt,
            );
            let t = (k + 1) as f64 * dt;
            let want = 1.0 - (1.0 + w * t) * (-w * t).exp();
            let want_rate = w * w * t * (-w * t).exp();
            worst = worst.max((x[0] - want).abs()).max((x[1] - want_rate).abs() / w);
        }
        assert!(worst < 1e-10, "{worst}");
    }
}
