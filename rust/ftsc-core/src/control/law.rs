//! The interface every control law meets, over the six channels of system (8):
//! x, y, z (position group) and φ, θ, ψ (attitude group), each group with its own
//! gains. Implementations: [`crate::control::ftsc`] (21)/(25), the TSMC baseline
//! [`crate::control::tsmc`] (docs/semantics.md §11) and the PID baseline
//! [`crate::control::pid`] (§14).
//!
//! Every law has the form `B U = Ẍ_d − f − D̂ − F(e, ė, ∫e)`: a law returns the
//! feedback `F` and its manifold `s`; the controller
//! ([`crate::control::controller`]) adds the equivalent part and the model terms.
//! Working on all six channels at once lets the fractional powers of both groups
//! run side by side (they vectorise); laws are generic parameters of the
//! controller, so a stage has no dynamic dispatch.

use crate::numerics::lanes::{gather, F};

/// `[f(0), …, f(5)]` as a plain loop (inlines and vectorises where `array::from_fn`
/// may not).
#[inline(always)]
pub(crate) fn each<const N: usize>(f: impl Fn(usize) -> F<N>) -> [F<N>; 6] {
    let mut out = [F([0.0; N]); 6];
    for c in 0..6 {
        out[c] = f(c);
    }
    out
}

pub trait ControlLaw<const N: usize>: Copy + Send + Sync {
    /// Whether the law uses `∫e` (the controller carries those six states only then).
    const INTEGRAL: bool = false;
    /// `(F, s)` from `e = X − X_d`, `ė` and `∫e` (integrated by the controller
    /// from t = 0), channel order x, y, z, φ, θ, ψ.
    fn feedback(&self, e: &[F<N>; 6], e_dot: &[F<N>; 6], e_int: &[F<N>; 6]) -> ([F<N>; 6], [F<N>; 6]);
}

/// Per-channel gains: the position group's on channels 0–2, the attitude group's on 3–5.
pub(crate) fn channels<G, const N: usize>(position: &[G; N], attitude: &[G; N], f: impl Fn(&G) -> f64) -> [F<N>; 6] {
    let (p, a) = (gather(position, &f), gather(attitude, &f));
    [p, p, p, a, a, a]
}

#[cfg(test)]
pub(crate) mod testing {
    use crate::numerics::lanes::F;

    pub fn l(x: [f64; 6]) -> [F<1>; 6] {
        x.map(|v| F([v]))
    }

    pub fn u(x: [F<1>; 6]) -> [f64; 6] {
        x.map(|v| v.0[0])
    }
}
