//! The cascaded PID baseline (not in the paper; docs/semantics.md §14):
//! `F = kp e + ki ∫e + kd ė` after the same equivalent control as FTSC, so the
//! three controllers differ only in their feedback term.

use crate::control::law::{channels, each, ControlLaw};
use crate::numerics::lanes::F;
use crate::scenario::PidGains;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::law::testing::{l, u};

    #[test]
    fn pid_is_kp_e_plus_ki_int_plus_kd_edot() {
        let law = Pid::new(&[PidGains { kp: 2.0, ki: 0.5, kd: 3.0 }], &[PidGains::DEFAULT_ATTITUDE]);
        let (f, s) = law.feedback(&l([1.0; 6]), &l([-0.5; 6]), &l([0.2; 6]));
        let (f, s) = (u(f), u(s));
        assert!((f[0] - (2.0 - 1.5 + 0.1)).abs() < 1e-15);
        assert!((f[4] - (100.0 - 10.0)).abs() < 1e-12);
        assert!((s[1] - (-0.5 + 2.0 / 3.0)).abs() < 1e-15);
    }
}
