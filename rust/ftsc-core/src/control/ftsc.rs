//! The finite-time synergetic controller (FTSC) of the paper: the terminal
//! synergetic manifold (21) `s = ė + α e + β sig(e, γ)` and the reaching term of
//! the control (25), `F = sig(s/τ, r/p) + k_n s`, as printed (docs/semantics.md §5
//! and Errata). The whole input (25), `U = B⁻¹ (ẍ_d − f − D̂ − F)`, is assembled
//! by [`crate::control::controller`].

use crate::control::law::{channels, each, ControlLaw};
use crate::numerics::lanes::F;
use crate::numerics::math::sig_channels;
use crate::scenario::FtscGains;

/// FTSC: manifold (21) and the reaching part of (25), as printed (docs/semantics.md, Errata).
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

/// The manifold (21) of one channel, for the tests.
#[cfg(test)]
fn ftsc_manifold(g: &FtscGains, e: f64, e_dot: f64) -> f64 {
    e_dot + g.alpha * e + g.beta * crate::numerics::math::sig(e, g.gamma)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::law::testing::{l, u};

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
    fn lanes_of_a_block_equal_single_lanes() {
        let gp = [
            FtscGains::PAPER_POSITION,
            FtscGains { alpha: 2.5, gamma: 0.6, p: 9.0, r: 7.0, ..FtscGains::PAPER_POSITION },
        ];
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
