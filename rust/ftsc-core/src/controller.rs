//! Control laws over the six channels of system (8) — x, y, z (position group)
//! and φ, θ, ψ (attitude group), each group with its own gains: the finite-time
//! synergetic controller (21)/(25) (SPEC §5), the TSMC baseline (SPEC §11) and a
//! PID baseline (not in the paper).
//!
//! Every law has the form `B U = Ẍ_d − f − D̂ − F(e, ė, ∫e)`: the closed loop adds
//! the equivalent part, a law returns the feedback `F` and the manifold `s`. Working
//! on all six channels at once lets the fractional powers of both groups run side by
//! side (they vectorise); laws are generic parameters of the closed loop, so the
//! stage has no dynamic dispatch.

use crate::lanes::{gather, F};

/// `[f(0), …, f(5)]` as a plain loop (inlines and vectorises where `array::from_fn`
/// may not).
#[inline(always)]
fn each<const N: usize>(f: impl Fn(usize) -> F<N>) -> [F<N>; 6] {
    let mut out = [F([0.0; N]); 6];
    for c in 0..6 {
        out[c] = f(c);
    }
    out
}
use crate::math::{self, sig, sig_channels};
use crate::scenario::{FtscGains, PidGains, TsmcGains};

pub trait ControlLaw<const N: usize>: Copy + Send + Sync {
    /// Whether the law uses `∫e` (the closed loop carries those six states only then).
    const INTEGRAL: bool = false;
    /// `(F, s)` from `e = X − X_d`, `ė` and `∫e` (integrated by the closed loop
    /// from t = 0), channel order x, y, z, φ, θ, ψ.
    fn feedback(&self, e: &[F<N>; 6], e_dot: &[F<N>; 6], e_int: &[F<N>; 6]) -> ([F<N>; 6], [F<N>; 6]);
}

/// Per-channel gains: the position group's on channels 0–2, the attitude group's on 3–5.
fn channels<G, const N: usize>(position: &[G; N], attitude: &[G; N], f: impl Fn(&G) -> f64) -> [F<N>; 6] {
    let (p, a) = (gather(position, &f), gather(attitude, &f));
    [p, p, p, a, a, a]
}

/// FTSC: manifold (21) and the reaching part of (25), as printed (SPEC Errata).
#[derive(Clone, Copy, Debug)]
pub struct Ftsc<const N: usize> {
    alpha: [F<N>; 6],
    beta: [F<N>; 6],
    gamma: [F<N>; 6],
    r_over_p: [F<N>; 6],
    inv_tau: [F<N>; 6],
    kn: [F<N>; 6],
}

impl<const N: usize> Ftsc<N> {
    pub fn new(position: &[FtscGains; N], attitude: &[FtscGains; N]) -> Self {
        let (p, a) = (position, attitude);
        Self {
            alpha: channels(p, a, |g| g.alpha),
            beta: channels(p, a, |g| g.beta),
            gamma: channels(p, a, |g| g.gamma),
            r_over_p: channels(p, a, |g| g.r / g.p),
            inv_tau: channels(p, a, |g| 1.0 / g.tau),
            kn: channels(p, a, |g| g.kn),
        }
    }
}

impl<const N: usize> ControlLaw<N> for Ftsc<N> {
    #[inline(always)]
    fn feedback(&self, e: &[F<N>; 6], e_dot: &[F<N>; 6], _e_int: &[F<N>; 6]) -> ([F<N>; 6], [F<N>; 6]) {
        let pe = sig_channels(e, &self.gamma);
        // (21): s = ė + α e + β sig(e, γ)
        let s: [F<N>; 6] = each(|c| e_dot[c] + self.alpha[c] * e[c] + self.beta[c] * pe[c]);
        let scaled: [F<N>; 6] = each(|c| s[c] * self.inv_tau[c]);
        let ps = sig_channels(&scaled, &self.r_over_p);
        // (25): F = sig(s/τ, r/p) + k_n s
        (each(|c| ps[c] + self.kn[c] * s[c]), s)
    }
}

/// Terminal sliding-mode baseline (SPEC §11).
#[derive(Clone, Copy, Debug)]
pub struct Tsmc<const N: usize> {
    alpha: [F<N>; 6],
    beta: [F<N>; 6],
    q_over_p: [F<N>; 6],
    slope_power: [F<N>; 6],
    k1: [F<N>; 6],
    k2: [F<N>; 6],
    e_min: [F<N>; 6],
}

impl<const N: usize> Tsmc<N> {
    pub fn new(position: &[TsmcGains; N], attitude: &[TsmcGains; N]) -> Self {
        let (p, a) = (position, attitude);
        Self {
            alpha: channels(p, a, |g| g.alpha),
            beta: channels(p, a, |g| g.beta),
            q_over_p: channels(p, a, |g| g.q_over_p),
            slope_power: channels(p, a, |g| g.q_over_p - 1.0),
            k1: channels(p, a, |g| g.k1),
            k2: channels(p, a, |g| g.k2),
            e_min: channels(p, a, |g| g.e_min),
        }
    }
}

/// `sign(x)` per lane, `sign(0) = 0`.
#[inline(always)]
fn sign<const N: usize>(x: F<N>) -> F<N> {
    x.map(math::sign)
}

impl<const N: usize> ControlLaw<N> for Tsmc<N> {
    #[inline(always)]
    fn feedback(&self, e: &[F<N>; 6], e_dot: &[F<N>; 6], _e_int: &[F<N>; 6]) -> ([F<N>; 6], [F<N>; 6]) {
        let pe = sig_channels(e, &self.q_over_p);
        // |e|^(q/p − 1), kept finite near e = 0 by e_min (positive input: sig = power)
        let floor: [F<N>; 6] = each(|c| e[c].abs().max(self.e_min[c]));
        let pw = sig_channels(&floor, &self.slope_power);
        let s: [F<N>; 6] = each(|c| e_dot[c] + self.alpha[c] * e[c] + self.beta[c] * pe[c]);
        // ė d/de(α e + β sig(e, q/p)) + k1 s + k2 sign(s)
        let f = each(|c| {
            let slope = self.alpha[c] + self.beta[c] * self.q_over_p[c] * pw[c];
            e_dot[c] * slope + self.k1[c] * s[c] + self.k2[c] * sign(s[c])
        });
        (f, s)
    }
}

/// Cascaded PID baseline: `F = kp e + ki ∫e + kd ė`; `s` is reported as
/// `ė + (kp/kd) e`, the PD's own "sliding" combination.
#[derive(Clone, Copy, Debug)]
pub struct Pid<const N: usize> {
    kp: [F<N>; 6],
    ki: [F<N>; 6],
    kd: [F<N>; 6],
}

impl<const N: usize> Pid<N> {
    pub fn new(position: &[PidGains; N], attitude: &[PidGains; N]) -> Self {
        let (p, a) = (position, attitude);
        Self { kp: channels(p, a, |g| g.kp), ki: channels(p, a, |g| g.ki), kd: channels(p, a, |g| g.kd) }
    }
}

impl<const N: usize> ControlLaw<N> for Pid<N> {
    const INTEGRAL: bool = true;

    #[inline(always)]
    fn feedback(&self, e: &[F<N>; 6], e_dot: &[F<N>; 6], e_int: &[F<N>; 6]) -> ([F<N>; 6], [F<N>; 6]) {
        let f = each(|c| self.kp[c] * e[c] + self.ki[c] * e_int[c] + self.kd[c] * e_dot[c]);
        let s = each(|c| e_dot[c] + (self.kp[c] / self.kd[c]) * e[c]);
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

    fn l(x: [f64; 6]) -> [F<1>; 6] {
        x.map(|v| F([v]))
    }

    fn u(x: [F<1>; 6]) -> [f64; 6] {
        x.map(|v| v.0[0])
    }

    #[test]
    fn ftsc_is_equation_25() {
        let (gp, ga) = (FtscGains::PAPER_POSITION, FtscGains::PAPER_ATTITUDE);
        let law = Ftsc::new(&[gp], &[ga]);
        let e = [-2.0, 0.7, 0.0, 0.3, -0.1, 0.0];
        let ed = [0.5, -0.2, 0.0, 0.1, 0.4, 0.0];
        let (f, s) = law.feedback(&l(e), &l(ed), &l([0.0; 6]));
        let (f, s) = (u(f), u(s));
        let sg = |x: f64, a: f64| if x == 0.0 { 0.0 } else { x.signum() * x.abs().powf(a) };
        for k in 0..6 {
            let g = if k < 3 { gp } else { ga };
            let sk = ed[k] + g.alpha * e[k] + g.beta * sg(e[k], g.gamma);
            assert!((s[k] - sk).abs() < 1e-15, "s[{k}]");
            let want = sg(sk / g.tau, g.r / g.p) + g.kn * sk;
            assert!((f[k] - want).abs() < 1e-13, "F[{k}] = {} vs {}", f[k], want);
        }
        // e = 0, ė = 0: s = 0, no feedback
        assert_eq!((s[2], f[2]), (0.0, 0.0));
        assert!((s[0] - ftsc_manifold(&gp, -2.0, 0.5)).abs() < 1e-15);
    }

    #[test]
    fn tsmc_matches_spec_11() {
        let (gp, ga) = (TsmcGains::DEFAULT_POSITION, TsmcGains::DEFAULT_ATTITUDE);
        let law = Tsmc::new(&[gp], &[ga]);
        let e = [0.4, 0.0, 0.0, 0.4, 0.0, -1e-9];
        let ed = [-0.1, 0.0, 0.2, -0.1, 0.0, 0.0];
        let (f, s) = law.feedback(&l(e), &l(ed), &l([0.0; 6]));
        let (f, s) = (u(f), u(s));
        let s3 = -0.1 + 2.0 * 0.4 + 0.1 * 0.4f64.powf(0.8);
        assert!((s[3] - s3).abs() < 1e-15);
        let slope = 2.0 + 0.1 * 0.8 * 0.4f64.powf(-0.2);
        assert!((f[3] - (-0.1 * slope + s3 + 2.0)).abs() < 1e-13);
        // e = 0 and ė = 0: s = 0, sign(0) = 0, no feedback
        assert_eq!((s[1], f[1]), (0.0, 0.0));
        // near e = 0 the slope uses e_min instead of dividing by zero
        let slope_min = 1.5 + 0.1 * 0.8 * 1e-6f64.powf(-0.2);
        assert!((f[2] - (0.2 * slope_min + 0.2 + 0.5)).abs() < 1e-12, "{}", f[2]);
        assert!(f.iter().all(|x| x.is_finite()));
        assert_eq!(u(l([-3.0, 0.0, 2.0, -0.0, 1e-300, -1e-300]).map(sign)), [-1.0, 0.0, 1.0, 0.0, 1.0, -1.0]);
    }

    #[test]
    fn pid_is_kp_e_plus_ki_int_plus_kd_edot() {
        let law = Pid::new(&[PidGains { kp: 2.0, ki: 0.5, kd: 3.0 }], &[PidGains::DEFAULT_ATTITUDE]);
        let (f, s) = law.feedback(&l([1.0; 6]), &l([-0.5; 6]), &l([0.2; 6]));
        let (f, s) = (u(f), u(s));
        assert!((f[0] - (2.0 - 1.5 + 0.1)).abs() < 1e-15);
        assert!((f[4] - (100.0 - 10.0)).abs() < 1e-12);
        assert!((s[1] - (-0.5 + 2.0 / 3.0)).abs() < 1e-15);
    }

    #[test]
    fn lanes_of_a_block_equal_single_lanes() {
        let gp = [FtscGains::PAPER_POSITION, FtscGains { alpha: 2.5, gamma: 0.6, p: 9.0, r: 7.0, ..FtscGains::PAPER_POSITION }];
        let ga = [FtscGains::PAPER_ATTITUDE, FtscGains { tau: 0.3, ..FtscGains::PAPER_ATTITUDE }];
        let block = Ftsc::new(&gp, &ga);
        let e = [F([0.3, -1.0]), F([0.0, 2.0]), F([1e-310, -4.0]), F([0.1, 0.2]), F([-0.3, 0.0]), F([1e300, 0.05])];
        let ed = [F([0.1, 0.2]); 6];
        let (fb, sb) = block.feedback(&e, &ed, &[F([0.0; 2]); 6]);
        for k in 0..2 {
            let single = Ftsc::new(&[gp[k]], &[ga[k]]);
            let (f1, s1) = single.feedback(&e.map(|x| F([x.0[k]])), &ed.map(|x| F([x.0[k]])), &[F([0.0]); 6]);
            for c in 0..6 {
                assert_eq!(fb[c].0[k].to_bits(), f1[c].0[0].to_bits());
                assert_eq!(sb[c].0[k].to_bits(), s1[c].0[0].to_bits());
            }
        }
    }
}
