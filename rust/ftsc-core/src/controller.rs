//! Control laws over the six channels of system (8) — x, y, z (position group)
//! and φ, θ, ψ (attitude group), each group with its own gains: the finite-time
//! synergetic controller (21)/(25) (SPEC §5), the TSMC baseline (SPEC §11) and a
//! PID baseline (not in the paper).
//!
//! Both laws have the form `B U = Ẍ_d − f − D̂ − F(e, ė)`: the closed loop adds the
//! equivalent part, a law returns the feedback `F` and the manifold `s`. Working on
//! all six channels at once lets the fractional powers of both groups run side by
//! side (they vectorise); laws are generic parameters of the closed loop, so the
//! stage has no dynamic dispatch.

use crate::math::{sig, sig_lanes, sign};
use crate::scenario::{FtscGains, PidGains, TsmcGains};

pub trait ControlLaw: Copy + Send + Sync {
    /// `(F, s)` from `e = X − X_d`, `ė` and `∫e` (integrated by the closed loop
    /// from t = 0), channel order x, y, z, φ, θ, ψ.
    fn feedback(&self, e: &[f64; 6], e_dot: &[f64; 6], e_int: &[f64; 6]) -> ([f64; 6], [f64; 6]);
}

/// Per-channel gains: the position group's on lanes 0–2, the attitude group's on 3–5.
fn lanes(position: f64, attitude: f64) -> [f64; 6] {
    [position, position, position, attitude, attitude, attitude]
}

/// FTSC: manifold (21) and the reaching part of (25), as printed (SPEC Errata).
#[derive(Clone, Copy, Debug)]
pub struct Ftsc {
    alpha: [f64; 6],
    beta: [f64; 6],
    gamma: [f64; 6],
    r_over_p: [f64; 6],
    inv_tau: [f64; 6],
    kn: [f64; 6],
}

impl Ftsc {
    pub fn new(position: &FtscGains, attitude: &FtscGains) -> Self {
        let (p, a) = (position, attitude);
        Self {
            alpha: lanes(p.alpha, a.alpha),
            beta: lanes(p.beta, a.beta),
            gamma: lanes(p.gamma, a.gamma),
            r_over_p: lanes(p.r / p.p, a.r / a.p),
            inv_tau: lanes(1.0 / p.tau, 1.0 / a.tau),
            kn: lanes(p.kn, a.kn),
        }
    }
}

impl ControlLaw for Ftsc {
    #[inline(always)]
    fn feedback(&self, e: &[f64; 6], e_dot: &[f64; 6], _e_int: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
        let pe = sig_lanes(e, &self.gamma);
        let mut s = [0.0; 6];
        let mut scaled = [0.0; 6];
        for k in 0..6 {
            // (21): s = ė + α e + β sig(e, γ)
            s[k] = e_dot[k] + self.alpha[k] * e[k] + self.beta[k] * pe[k];
            scaled[k] = s[k] * self.inv_tau[k];
        }
        let ps = sig_lanes(&scaled, &self.r_over_p);
        let mut f = [0.0; 6];
        for k in 0..6 {
            // (25): F = sig(s/τ, r/p) + k_n s
            f[k] = ps[k] + self.kn[k] * s[k];
        }
        (f, s)
    }
}

/// Terminal sliding-mode baseline (SPEC §11).
#[derive(Clone, Copy, Debug)]
pub struct Tsmc {
    alpha: [f64; 6],
    beta: [f64; 6],
    q_over_p: [f64; 6],
    slope_power: [f64; 6],
    k1: [f64; 6],
    k2: [f64; 6],
    e_min: [f64; 6],
}

impl Tsmc {
    pub fn new(position: &TsmcGains, attitude: &TsmcGains) -> Self {
        let (p, a) = (position, attitude);
        Self {
            alpha: lanes(p.alpha, a.alpha),
            beta: lanes(p.beta, a.beta),
            q_over_p: lanes(p.q_over_p, a.q_over_p),
            slope_power: lanes(p.q_over_p - 1.0, a.q_over_p - 1.0),
            k1: lanes(p.k1, a.k1),
            k2: lanes(p.k2, a.k2),
            e_min: lanes(p.e_min, a.e_min),
        }
    }
}

impl ControlLaw for Tsmc {
    #[inline(always)]
    fn feedback(&self, e: &[f64; 6], e_dot: &[f64; 6], _e_int: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
        let pe = sig_lanes(e, &self.q_over_p);
        let mut floor = [0.0; 6];
        for k in 0..6 {
            floor[k] = e[k].abs().max(self.e_min[k]);
        }
        // |e|^(q/p − 1), kept finite near e = 0 by e_min (positive input: sig = power)
        let pw = sig_lanes(&floor, &self.slope_power);
        let mut s = [0.0; 6];
        let mut f = [0.0; 6];
        for k in 0..6 {
            s[k] = e_dot[k] + self.alpha[k] * e[k] + self.beta[k] * pe[k];
            // ė d/de(α e + β sig(e, q/p)) + k1 s + k2 sign(s)
            let slope = self.alpha[k] + self.beta[k] * self.q_over_p[k] * pw[k];
            f[k] = e_dot[k] * slope + self.k1[k] * s[k] + self.k2[k] * sign(s[k]);
        }
        (f, s)
    }
}

/// Cascaded PID baseline: `F = kp e + ki ∫e + kd ė`; `s` is reported as
/// `ė + (kp/kd) e`, the PD's own "sliding" combination.
#[derive(Clone, Copy, Debug)]
pub struct Pid {
    kp: [f64; 6],
    ki: [f64; 6],
    kd: [f64; 6],
}

impl Pid {
    pub fn new(position: &PidGains, attitude: &PidGains) -> Self {
        let (p, a) = (position, attitude);
        Self { kp: lanes(p.kp, a.kp), ki: lanes(p.ki, a.ki), kd: lanes(p.kd, a.kd) }
    }
}

impl ControlLaw for Pid {
    #[inline(always)]
    fn feedback(&self, e: &[f64; 6], e_dot: &[f64; 6], e_int: &[f64; 6]) -> ([f64; 6], [f64; 6]) {
        let mut f = [0.0; 6];
        let mut s = [0.0; 6];
        for k in 0..6 {
            f[k] = self.kp[k] * e[k] + self.ki[k] * e_int[k] + self.kd[k] * e_dot[k];
            s[k] = e_dot[k] + (self.kp[k] / self.kd[k]) * e[k];
        }
        (f, s)
    }
}

/// The manifold (21) of one channel, for reference and tests.
pub fn ftsc_manifold(g: &FtscGains, e: f64, e_dot: f64) -> f64 {
    e_dot + g.alpha * e + g.beta * sig(e, g.gamma)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ftsc_is_equation_25() {
        let (gp, ga) = (FtscGains::PAPER_POSITION, FtscGains::PAPER_ATTITUDE);
        let law = Ftsc::new(&gp, &ga);
        let e = [-2.0, 0.7, 0.0, 0.3, -0.1, 0.0];
        let ed = [0.5, -0.2, 0.0, 0.1, 0.4, 0.0];
        let (f, s) = law.feedback(&e, &ed, &[0.0; 6]);
        for k in 0..6 {
            let g = if k < 3 { gp } else { ga };
            let sk = ed[k] + g.alpha * e[k] + g.beta * e[k].signum() * e[k].abs().powf(g.gamma) * (e[k] != 0.0) as i32 as f64;
            assert!((s[k] - sk).abs() < 1e-15, "s[{k}]");
            let reach = (sk / g.tau).signum() * (sk / g.tau).abs().powf(g.r / g.p) * (sk != 0.0) as i32 as f64;
            assert!((f[k] - (reach + g.kn * sk)).abs() < 1e-13, "F[{k}] = {} vs {}", f[k], reach + g.kn * sk);
        }
        // e = 0, ė = 0: s = 0, no feedback
        assert_eq!((s[2], f[2]), (0.0, 0.0));
        assert!((s[0] - ftsc_manifold(&gp, -2.0, 0.5)).abs() < 1e-15);
    }

    #[test]
    fn tsmc_matches_spec_11() {
        let (gp, ga) = (TsmcGains::DEFAULT_POSITION, TsmcGains::DEFAULT_ATTITUDE);
        let law = Tsmc::new(&gp, &ga);
        let e = [0.4, 0.0, 0.0, 0.4, 0.0, -1e-9];
        let ed = [-0.1, 0.0, 0.2, -0.1, 0.0, 0.0];
        let (f, s) = law.feedback(&e, &ed, &[0.0; 6]);
        let s3 = -0.1 + 2.0 * 0.4 + 0.1 * 0.4f64.powf(0.8);
        assert!((s[3] - s3).abs() < 1e-15);
        let slope = 2.0 + 0.1 * 0.8 * 0.4f64.powf(-0.2);
        assert!((f[3] - (-0.1 * slope + s3 + 2.0)).abs() < 1e-13);
        // e = 0 and ė = 0: s = 0, sign(0) = 0, no feedback
        assert_eq!((s[1], f[1]), (0.0, 0.0));
        // near e = 0 the slope uses e_min instead of dividing by zero
        let slope_min = 1.5 + 0.1 * 0.8 * 1e-6f64.powf(-0.2);
        let s2 = 0.2;
        assert!((f[2] - (0.2 * slope_min + s2 + 0.5)).abs() < 1e-12, "{}", f[2]);
        assert!(f.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn pid_is_kp_e_plus_ki_int_plus_kd_edot() {
        let law = Pid::new(&PidGains { kp: 2.0, ki: 0.5, kd: 3.0 }, &PidGains::DEFAULT_ATTITUDE);
        let (f, s) = law.feedback(&[1.0; 6], &[-0.5; 6], &[0.2; 6]);
        assert!((f[0] - (2.0 - 1.5 + 0.1)).abs() < 1e-15);
        assert!((f[4] - (100.0 - 10.0)).abs() < 1e-12);
        assert!((s[1] - (-0.5 + 2.0 / 3.0)).abs() < 1e-15);
    }
}
