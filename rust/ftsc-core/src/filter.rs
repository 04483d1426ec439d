//! Attitude command filter (SPEC §7): a critically damped second-order filter per
//! channel giving `φ_d, θ_d` and their first two derivatives from the commands of (5).

#[derive(Clone, Copy, Debug)]
pub struct CommandFilter {
    omega_sq: f64,
    two_zeta_omega: f64,
}

impl CommandFilter {
    pub fn new(omega: f64, zeta: f64) -> Self {
        Self { omega_sq: omega * omega, two_zeta_omega: 2.0 * zeta * omega }
    }

    /// `ξ̈ = ω_c² (cmd − ξ) − 2 ζ_c ω_c ξ̇`
    #[inline(always)]
    pub fn acceleration(&self, cmd: f64, xi: f64, xi_dot: f64) -> f64 {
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
        let f = CommandFilter::new(w, 1.0);
        let dt = 1e-4;
        let mut x = [0.0, 0.0];
        let mut worst: f64 = 0.0;
        for k in 0..2000 {
            x = rk4_step(&mut |_t, x: &[f64; 2]| [x[1], f.acceleration(1.0, x[0], x[1])], k as f64 * dt, &x, dt);
            let t = (k + 1) as f64 * dt;
            let want = 1.0 - (1.0 + w * t) * (-w * t).exp();
            let want_rate = w * w * t * (-w * t).exp();
            worst = worst.max((x[0] - want).abs()).max((x[1] - want_rate).abs() / w);
        }
        assert!(worst < 1e-10, "{worst}");
    }
}
