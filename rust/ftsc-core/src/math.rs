//! Scalar math used inside the closed loop.
//!
//! Every transcendental function the RK4 stage calls goes through this module and
//! comes from one pure-Rust implementation (`libm`, a port of musl's, correctly
//! rounded or within 1 ulp), never the platform C library: the same inputs give the
//! same bits on every machine, and the batch engine reuses exactly these functions.
//! `sqrt` is IEEE-754 correctly rounded in hardware and needs no replacement.

#[inline(always)]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

#[inline(always)]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// `(sin x, cos x)` in one call (musl's `sincos` shares the argument reduction).
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

#[inline(always)]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

#[inline(always)]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

#[inline(always)]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

/// `|x|^a` for `x != 0` as `exp(a ln|x|)`: cheaper than a general `pow`, and the
/// exponents here are fixed fractions in (0, 2), for which the relative error stays
/// within a few ulp over the range the controllers see.
#[inline(always)]
pub fn abs_pow(x: f64, a: f64) -> f64 {
    exp(a * ln(x.abs()))
}

/// `sig(x, a) = sign(x) |x|^a`, with `sig(0, a) = 0` (SPEC §1).
#[inline(always)]
pub fn sig(x: f64, a: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        abs_pow(x, a).copysign(x)
    }
}

/// `sign(x)` with `sign(0) = 0` (the TSMC switching term, SPEC §11).
#[inline(always)]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_is_odd_and_matches_power() {
        for &(x, a) in &[(2.0, 0.8), (0.3, 5.0 / 7.0), (1e-8, 0.8), (123.0, 0.2), (1.0, 0.5)] {
            let want = f64::powf(x, a);
            let got = sig(x, a);
            // exp(a ln x) carries the rounding of a·ln x: relative error ~ (1 + |a ln x|) ulp
            let tol = 2.0 * (1.0 + (a * x.ln()).abs()) * f64::EPSILON * want;
            assert!((got - want).abs() <= tol, "{x}^{a}: {got} vs {want}");
            assert_eq!(sig(-x, a), -got);
        }
        assert_eq!(sig(0.0, 0.8), 0.0);
        assert_eq!(sig(-0.0, 0.8), 0.0);
    }

    #[test]
    fn odd_root_is_the_real_root() {
        // For odd p, r: x^(r/p) of a negative x is the real root, i.e. sig.
        let x: f64 = -0.5;
        let root = sig(x, 5.0 / 7.0);
        assert!((root.powi(7) - x.powi(5)).abs() < 1e-15);
    }

    #[test]
    fn sign_of_zero_is_zero() {
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(sign(-3.0), -1.0);
        assert_eq!(sign(1e-300), 1.0);
    }

    #[test]
    fn trig_matches_std_within_an_ulp() {
        let mut x = -3.0;
        while x < 3.0 {
            let (s, c) = sin_cos(x);
            assert!((s - x.sin()).abs() <= f64::EPSILON);
            assert!((c - x.cos()).abs() <= f64::EPSILON);
            assert!((atan2(x, 0.7) - x.atan2(0.7)).abs() <= 2.0 * f64::EPSILON);
            if x.abs() <= 1.0 {
                assert!((asin(x) - x.asin()).abs() <= 2.0 * f64::EPSILON);
            }
            x += 0.01;
        }
    }
}
