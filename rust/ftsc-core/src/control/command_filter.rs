//! Attitude command filter (docs/semantics.md §7): a critically damped second-order filter per
//! channel giving `φ_d, θ_d` and their first two derivatives from the commands of (5),
//! and its exact zero-order-hold discretisation for sampled control.

use nalgebra::Matrix3;

use crate::numerics::lanes::{gather, F};
use crate::scenario::FilterSpec;

#[derive(Clone, Copy, Debug)]
pub struct CommandFilter<const N: usize> {
    omega_sq: F<N>,
    two_zeta_omega: F<N>,
}

impl<const N: usize> CommandFilter<N> {
    pub fn new(spec: &[FilterSpec; N]) -> Self {
        Self { omega_sq: gather(spec, |f| f.omega * f.omega), two_zeta_omega: gather(spec, |f| 2.0 * f.zeta * f.omega) }
    }

    /// `ξ̈ = ω_c² (cmd − ξ) − 2 ζ_c ω_c ξ̇`
    #[inline(always)]
    pub fn acceleration(&self, cmd: F<N>, xi: F<N>, xi_dot: F<N>) -> F<N> {
        self.omega_sq * (cmd - xi) - self.two_zeta_omega * xi_dot
    }
}

/// The filter sampled with period `T`, its command held in between (exact
/// zero-order-hold discretisation): `[ξ, ξ̇]_{j+1} = A_d [ξ, ξ̇]_j + b_d cmd_j`,
/// with `[[A_d, b_d], [0, 1]] = exp(T [[A, b], [0, 0]])`, `A = [[0, 1], [−ω², −2ζω]]`,
/// `b = [0, ω²]`.
#[derive(Clone, Copy, Debug)]
pub struct DiscreteFilter<const N: usize> {
    a: [[F<N>; 2]; 2],
    b: [F<N>; 2],
}

impl<const N: usize> DiscreteFilter<N> {
    pub fn new(spec: &[FilterSpec; N], period: f64) -> Self {
        let mats: [Matrix3<f64>; N] = spec.map(|f| {
            let (w2, c) = (f.omega * f.omega, 2.0 * f.zeta * f.omega);
            (Matrix3::new(0.0, 1.0, 0.0, -w2, -c, w2, 0.0, 0.0, 0.0) * period).exp()
        });
        let at = |i: usize, j: usize| gather(&mats, |m| m[(i, j)]);
        Self { a: [[at(0, 0), at(0, 1)], [at(1, 0), at(1, 1)]], b: [at(0, 2), at(1, 2)] }
    }

    /// `(ξ, ξ̇)` one period later under the held command `cmd`.
    #[inline(always)]
    pub fn step(&self, cmd: F<N>, xi: F<N>, xi_dot: F<N>) -> (F<N>, F<N>) {
        let a = &self.a;
        (a[0][0] * xi + a[0][1] * xi_dot + self.b[0] * cmd, a[1][0] * xi + a[1][1] * xi_dot + self.b[1] * cmd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::rk4::rk4_step;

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

    #[test]
    fn discrete_filter_samples_the_continuous_step_response() {
        // from rest at 0 with cmd = 1 held: ξ(jT) = 1 − (1 + ω jT) e^(−ω jT) exactly
        let (w, period) = (50.0, 4e-3);
        let d = DiscreteFilter::new(&[FilterSpec { omega: w, zeta: 1.0 }], period);
        let (mut xi, mut rate) = (F([0.0]), F([0.0]));
        for j in 1..=100 {
            (xi, rate) = d.step(F([1.0]), xi, rate);
            let t = j as f64 * period;
            assert!((xi.0[0] - (1.0 - (1.0 + w * t) * (-w * t).exp())).abs() < 1e-12);
            assert!((rate.0[0] - w * w * t * (-w * t).exp()).abs() < 1e-9 * w);
        }
        // underdamped: ξ(t) = 1 − e^(−ζωt) (cos ω_d t + ζω/ω_d sin ω_d t)
        let (w, z) = (30.0, 0.4);
        let d = DiscreteFilter::new(&[FilterSpec { omega: w, zeta: z }], period);
        let (mut xi, mut rate) = (F([0.0]), F([0.0]));
        let wd = w * (1.0f64 - z * z).sqrt();
        for j in 1..=100 {
            (xi, rate) = d.step(F([1.0]), xi, rate);
            let t = j as f64 * period;
            let want = 1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin());
            assert!((xi.0[0] - want).abs() < 1e-12, "{} vs {want}", xi.0[0]);
        }
    }
}
