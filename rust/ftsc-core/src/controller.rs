//! Channel-group control laws: the finite-time synergetic controller (21)/(25)
//! (SPEC §5) and the TSMC baseline (SPEC §11).
//!
//! A law works on one group of three channels (position or attitude) and returns
//! the demanded acceleration `B U` and the manifold `s`; the closed loop multiplies
//! by `B⁻¹`. Laws are generic parameters of the closed loop, so the stage has no
//! dynamic dispatch.

use crate::math::{abs_pow, sig, sign};
use crate::scenario::{FtscGains, TsmcGains};

/// What a law sees of one group (all per channel).
#[derive(Clone, Copy, Debug)]
pub struct GroupState {
    /// `e = X − X_d`
    pub e: [f64; 3],
    /// `ė`
    pub e_dot: [f64; 3],
    /// Reference acceleration `Ẍ_d`.
    pub acc_ref: [f64; 3],
    /// Drift `f` of (8).
    pub drift: [f64; 3],
    /// Disturbance estimate `D̂` (0 without an observer).
    pub d_hat: [f64; 3],
}

pub trait GroupLaw: Copy + Send + Sync {
    /// Returns `(B U, s)`.
    fn evaluate(&self, x: &GroupState) -> ([f64; 3], [f64; 3]);
}

/// FTSC, (21) and (25) as printed (see SPEC Errata).
#[derive(Clone, Copy, Debug)]
pub struct Ftsc {
    alpha: f64,
    beta: f64,
    gamma: f64,
    r_over_p: f64,
    inv_tau: f64,
    kn: f64,
}

impl Ftsc {
    pub fn new(g: &FtscGains) -> Self {
        Self { alpha: g.alpha, beta: g.beta, gamma: g.gamma, r_over_p: g.r / g.p, inv_tau: 1.0 / g.tau, kn: g.kn }
    }

    /// Terminal synergetic manifold (21): `s = ė + α e + β sig(e, γ)`.
    #[inline(always)]
    pub fn manifold(&self, e: f64, e_dot: f64) -> f64 {
        e_dot + self.alpha * e + self.beta * sig(e, self.gamma)
    }
}

impl GroupLaw for Ftsc {
    #[inline(always)]
    fn evaluate(&self, x: &GroupState) -> ([f64; 3], [f64; 3]) {
        let mut bu = [0.0; 3];
        let mut s = [0.0; 3];
        for k in 0..3 {
            s[k] = self.manifold(x.e[k], x.e_dot[k]);
            // (25): B U = Ẍ_d − f − D̂ − [sig(s/τ, r/p) + k_n s]
            bu[k] = x.acc_ref[k] - x.drift[k] - x.d_hat[k] - (sig(s[k] * self.inv_tau, self.r_over_p) + self.kn * s[k]);
        }
        (bu, s)
    }
}

/// Terminal sliding-mode baseline (SPEC §11).
#[derive(Clone, Copy, Debug)]
pub struct Tsmc {
    alpha: f64,
    beta: f64,
    q_over_p: f64,
    k1: f64,
    k2: f64,
    e_min: f64,
}

impl Tsmc {
    pub fn new(g: &TsmcGains) -> Self {
        Self { alpha: g.alpha, beta: g.beta, q_over_p: g.q_over_p, k1: g.k1, k2: g.k2, e_min: g.e_min }
    }
}

impl GroupLaw for Tsmc {
    #[inline(always)]
    fn evaluate(&self, x: &GroupState) -> ([f64; 3], [f64; 3]) {
        let mut bu = [0.0; 3];
        let mut s = [0.0; 3];
        let qp = self.q_over_p;
        for k in 0..3 {
            let (e, ed) = (x.e[k], x.e_dot[k]);
            s[k] = ed + self.alpha * e + self.beta * sig(e, qp);
            // d/dt sig(e, q/p) = (q/p)|e|^(q/p − 1) ė, kept finite near e = 0 by e_min
            let slope = self.alpha + self.beta * qp * abs_pow(e.abs().max(self.e_min), qp - 1.0);
            bu[k] = -(x.drift[k] + x.d_hat[k] + ed * slope - x.acc_ref[k] + self.k1 * s[k] + self.k2 * sign(s[k]));
        }
        (bu, s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(e: f64, ed: f64) -> GroupState {
        GroupState { e: [e, -e, 0.0], e_dot: [ed, ed, 0.0], acc_ref: [0.1; 3], drift: [0.2; 3], d_hat: [0.3; 3] }
    }

    #[test]
    fn ftsc_is_equation_25() {
        let g = FtscGains::PAPER_POSITION;
        let law = Ftsc::new(&g);
        let (bu, s) = law.evaluate(&state(-2.0, 0.5));
        let s0 = 0.5 + 1.5 * -2.0 - 0.1 * 2f64.powf(0.8);
        assert!((s[0] - s0).abs() < 1e-15);
        let want = 0.1 - 0.2 - 0.3 - (-(s0.abs() / 0.2).powf(5.0 / 7.0) + s0);
        assert!((bu[0] - want).abs() < 1e-13, "{} vs {}", bu[0], want);
        // e = 0, ė = 0: s = 0 and only the equivalent control remains
        assert_eq!(s[2], 0.0);
        assert!((bu[2] - (0.1 - 0.2 - 0.3)).abs() < 1e-16);
    }

    #[test]
    fn tsmc_matches_spec_11() {
        let g = TsmcGains::DEFAULT_ATTITUDE;
        let law = Tsmc::new(&g);
        let (bu, s) = law.evaluate(&state(0.4, -0.1));
        let s0 = -0.1 + 2.0 * 0.4 + 0.1 * 0.4f64.powf(0.8);
        assert!((s[0] - s0).abs() < 1e-15);
        let slope = 2.0 + 0.1 * 0.8 * 0.4f64.powf(-0.2);
        let want = -(0.2 + 0.3 + -0.1 * slope - 0.1 + s0 + 2.0);
        assert!((bu[0] - want).abs() < 1e-13);
        // at e = 0 the slope uses e_min instead of dividing by zero
        let (bu, s) = law.evaluate(&state(0.0, 0.0));
        assert_eq!(s[0], 0.0);
        assert!(bu[0].is_finite());
    }
}
