//! The terminal sliding-mode (TSMC) baseline the paper compares with
//! (docs/semantics.md §11): `s = ė + α e + β sig(e, q/p)` and
//! `F = ė (α + β (q/p) max(|e|, e_min)^(q/p − 1)) + k1 s + k2 sign(s)`.

use crate::control::law::{channels, each, ControlLaw};
use crate::numerics::lanes::F;
use crate::numerics::math::{self, sig_channels};
use crate::scenario::TsmcGains;

/// Terminal sliding-mode baseline (docs/semantics.md §11).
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::law::testing::{l, u};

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
}
