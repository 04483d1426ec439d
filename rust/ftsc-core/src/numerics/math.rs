//! Scalar math used inside the closed loop.
//!
//! Every transcendental function the RK4 stage calls goes through this module and
//! comes from one pure-Rust implementation (`libm`, a port of musl's, correctly
//! rounded or within 1 ulp), never the platform C library: the same inputs give the
//! same bits on every machine, and the batch engine reuses exactly these functions.
//! The fractional powers `sig(x, a)` (96 per RK4 step, most of a step's time) are
//! `e^(a ln|x|)` by branch-free table cores written here so that they inline and
//! vectorise: ARM optimized-routines' reductions, 128-entry tables
//! (`pow_tables.rs`, generated in exact decimal arithmetic by
//! `tools/gen_pow_tables.py`), short polynomials, no division. `exp` and `ln`
//! themselves (set-up code, sampling) are fdlibm's algorithms, also written out.
//! All polynomials use explicit fused multiply-adds ([`fma`]: the vector loop is
//! bound by its multiplies and adds, and a fused one is both fewer and more
//! accurate). The trigonometric functions are the `libm` crate's for one lane
//! (`sin`, `asin`, `atan2` as its code written out in
//! `numerics::libm_inline`, so that they inline into the stage) and
//! their branch-free ports in [`crate::numerics::math_lanes`] (the same bits) for several.
//! `sqrt` is IEEE-754 correctly rounded in hardware and needs no replacement.

use crate::numerics::lanes::{flat, flat_mut, F};
use crate::numerics::libm_inline;
use crate::numerics::math_lanes;
use crate::numerics::pow_tables;

/// `a b + c` with one rounding (IEEE-754 fusedMultiplyAdd): one instruction where the
/// CPU has FMA (every vector path enables it), elsewhere the C library's `fma` (the
/// one exception to "never the C library" above: the operation is exactly specified,
/// so any conforming `fma` gives the same bits).
#[inline(always)]
pub fn fma(a: f64, b: f64, c: f64) -> f64 {
    a.mul_add(b, c)
}

/// `sin x` (`libm`).
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    libm::sincos(x).0
}

/// `cos x` (`libm`).
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    libm::sincos(x).1
}

/// `(sin x, cos x)` with one argument reduction.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// `asin x` (`libm`).
#[inline(always)]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// `atan2(y, x)` (`libm`): the angle of `(x, y)` in `[−π, π]`.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1; // high bits of ln 2 (exact products k·LN2_HI)
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
// fdlibm's invln2 as published (the double nearest 1/ln 2, which is also `LOG2_E`)
#[allow(clippy::approx_constant)]
const INV_LN2: f64 = 1.442_695_040_888_963_387_00;
/// 1.5·2^52: adding it rounds to an integer held in the low mantissa bits.
const ROUND_SHIFT: f64 = 6_755_399_441_055_744.0;

/// `e^x` for `|x| < 708` (error within an ulp of libm's): no branch, no
/// float→int conversion, so a loop over lanes of it vectorises.
#[inline(always)]
fn exp_core(x: f64) -> f64 {
    // Taylor coefficients 1/k!, k = 2…13: on |r| <= ln2/2 the truncation error is
    // below 5e-18 relative, so the result is within an ulp, with no division
    // (fdlibm's rational form needs one, the slowest vector operation here)
    const C2: f64 = 1.0 / 2.0;
    const C3: f64 = 1.0 / 6.0;
    const C4: f64 = 1.0 / 24.0;
    const C5: f64 = 1.0 / 120.0;
    const C6: f64 = 1.0 / 720.0;
    const C7: f64 = 1.0 / 5040.0;
    const C8: f64 = 1.0 / 40320.0;
    const C9: f64 = 1.0 / 362880.0;
    const C10: f64 = 1.0 / 3628800.0;
    const C11: f64 = 1.0 / 39916800.0;
    const C12: f64 = 1.0 / 479001600.0;
    const C13: f64 = 1.0 / 6227020800.0;
    // x = k ln2 + r, |r| <= ln2/2 (k from the shift trick)
    let shifted = fma(x, INV_LN2, ROUND_SHIFT);
    let k = shifted - ROUND_SHIFT;
    let hi = fma(-k, LN2_HI, x);
    let r = fma(-k, LN2_LO, hi);
    // e^r − 1 − r = r² q(r), q by Estrin's scheme (short dependency chains)
    let r2 = r * r;
    let r4 = r2 * r2;
    let r8 = r4 * r4;
    let q01 = fma(fma(C5, r, C4), r2, fma(C3, r, C2));
    let q23 = fma(fma(C9, r, C8), r2, fma(C7, r, C6));
    let q45 = fma(fma(C13, r, C12), r2, fma(C11, r, C10));
    let q = fma(q45, r8, fma(q23, r4, q01));
    let y = 1.0 + fma(r2, q, r);
    // 2^k: the low bits of `shifted` hold k (two's complement); |k| <= 1022 here
    let scale = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    y * scale
}

/// `true` where [`exp_core`] is exact to within an ulp.
#[inline(always)]
fn exp_in_range(x: f64) -> bool {
    x.abs() < 708.0
}

/// `(bits >> 52) − 1023` as a double, exactly, through the exponent field (no
/// float→int conversion, which would keep the loop from vectorising).
#[inline(always)]
fn unbiased_exponent(bits: u64) -> f64 {
    f64::from_bits(0x4330_0000_0000_0000 | (bits >> 52)) - (4_503_599_627_370_496.0 + 1023.0)
}

/// `ln x` for positive normal `x` (musl/fdlibm's algorithm, error < 1 ulp), written
/// on the 64-bit pattern with no branch and no float→int conversion.
#[inline(always)]
fn ln_core(x: f64) -> f64 {
    const LG1: f64 = 6.666_666_666_666_735_130e-1;
    const LG2: f64 = 3.999_999_999_940_941_908e-1;
    const LG3: f64 = 2.857_142_874_366_239_149e-1;
    const LG4: f64 = 2.222_219_843_214_978_396e-1;
    const LG5: f64 = 1.818_357_216_161_805_012e-1;
    const LG6: f64 = 1.531_383_769_920_937_332e-1;
    const LG7: f64 = 1.479_819_860_511_658_591e-1;
    // x = 2^k (1 + f), 1 + f in [sqrt(2)/2, sqrt(2)): musl's reduction on the high word
    let bits = x.to_bits().wrapping_add((0x3ff0_0000 - 0x3fe6_a09e) << 32);
    let m = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) + (0x3fe6_a09e << 32));
    let dk = unbiased_exponent(bits);
    let f = m - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * fma(w, fma(w, LG6, LG4), LG2);
    let t2 = z * fma(w, fma(w, fma(w, LG7, LG5), LG3), LG1);
    // dk·LN2_HI is exact (LN2_HI has trailing zeros), so fusing it rounds as before
    fma(dk, LN2_HI, fma(s, hfsq + (t2 + t1), dk * LN2_LO) - hfsq + f)
}

/// `true` where [`ln_core`] applies: positive, normal, finite.
#[inline(always)]
fn ln_in_range(x: f64) -> bool {
    x.to_bits().wrapping_sub(0x0010_0000_0000_0000) < 0x7fe0_0000_0000_0000
}

/// `e^x`: `exp_core` inline; the rare rest (overflow, subnormal results, NaN) `libm`.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    if exp_in_range(x) {
        exp_core(x)
    } else {
        libm::exp(x)
    }
}

/// `ln x`: `ln_core` inline; zero, subnormals, infinities, NaN, negatives `libm`.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    if ln_in_range(x) {
        ln_core(x)
    } else {
        libm::log(x)
    }
}

/// `e^x − 1`, accurate near 0 (`libm`; set-up code only, e.g. exact discretisations).
#[inline]
pub fn expm1(x: f64) -> f64 {
    libm::expm1(x)
}

/// `√x`, IEEE-754 correctly rounded (hardware).
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

const LN2_HI_N: f64 = LN2_HI / 128.0; // exact: a power-of-two scaling
const LN2_LO_N: f64 = LN2_LO / 128.0;
const INV_LN2_N: f64 = INV_LN2 * 128.0;

/// `ln x` for positive normal `x` by a 128-entry table (ARM optimized-routines'
/// reduction): no division, a degree-6 polynomial. Its absolute error is below
/// 2^-52·max(1, |ln x|) everywhere, all a power needs; near `x = 1` its relative
/// error is larger than [`ln`]'s, which is why it is private to [`pow_core`].
#[inline(always)]
fn ln_table(x: f64) -> f64 {
    // Taylor coefficients of log1p(r) − r, r² … r⁶: |r| < 0.0039, truncation < 2^-59
    const A0: f64 = -1.0 / 2.0;
    const A1: f64 = 1.0 / 3.0;
    const A2: f64 = -1.0 / 4.0;
    const A3: f64 = 1.0 / 5.0;
    const A4: f64 = -1.0 / 6.0;
    const OFF: u64 = 0x3fe6 << 48;
    // x − OFF with the exponent bias added back: bits 52… hold k + 1023, the
    // mantissa bits those of x − OFF (x = 2^k z, z in [0.6875, 1.375))
    let tmp = x.to_bits().wrapping_add((0x3ff0 - 0x3fe6) << 48);
    let i = ((tmp >> 45) & 127) as usize;
    let z = f64::from_bits((tmp & 0x000f_ffff_ffff_ffff) + OFF);
    let dk = unbiased_exponent(tmp);
    let (invc, logc) = (pow_tables::LN_INVC[i], pow_tables::LN_LOGC[i]);
    // z invc − 1 with one rounding: |r| < 0.0039, so its error is below 2^-61
    let r = fma(z, invc, -1.0);
    // k ln2 + logc + r as hi + lo: dk·LN2_HI is exact, and each sum's rounding error
    // is recovered by Fast2Sum, the larger term first (|k ln2| >= 0.69 > |logc|
    // unless k = 0, when w = logc; |r| is at most about |logc| when k = 0)
    let kl = dk * LN2_HI;
    let w = kl + logc;
    let w_err = kl - w + logc;
    let hi = w + r;
    let lo = fma(dk, LN2_LO, w - hi + r + w_err);
    let r2 = r * r;
    let p = fma(r2, fma(r, A4, A3), fma(r, A2, A1));
    fma(r * r2, p, fma(r2, A0, lo)) + hi
}

/// `e^y` for `|y| < 708` by a 128-entry table of `2^(i/128)` (ARM optimized-routines'
/// `exp`): `|r| <= ln2/256`, a degree-5 polynomial, no branch, no float→int conversion.
#[inline(always)]
fn exp_table(y: f64) -> f64 {
    const C2: f64 = 1.0 / 2.0;
    const C3: f64 = 1.0 / 6.0;
    const C4: f64 = 1.0 / 24.0;
    const C5: f64 = 1.0 / 120.0;
    // y = (128 k + i) ln2/128 + r; the low bits of `shifted` hold 128 k + i
    let shifted = fma(y, INV_LN2_N, ROUND_SHIFT);
    let kd = shifted - ROUND_SHIFT;
    let r = fma(-kd, LN2_LO_N, fma(-kd, LN2_HI_N, y));
    let ki = shifted.to_bits();
    let i = (ki & 127) as usize;
    // 2^(k + i/128): k lands in the exponent field by an integer add (|k| <= 1022)
    let scale = f64::from_bits(pow_tables::EXP_SBITS[i].wrapping_add(ki << 45));
    let tail = pow_tables::EXP_TAIL[i];
    // 2^(i/128) e^r = scale (1 + tail)(1 + r + r²/2 + …): the tail added to r
    // (tail·r is below 2^-61)
    let r2 = r * r;
    let q = fma(r2 * r2, fma(r, C5, C4), fma(r2, fma(r, C3, C2), tail + r));
    fma(scale, q, scale)
}

/// `(|x|^a, ok)`: `e^(a ln|x|)` by the table cores, `ok` where they apply (`|x|`
/// positive normal, `|a ln|x|| < 708`; elsewhere the value is garbage). No
/// division, two short polynomials and four table reads: the fractional powers are
/// most of a closed-loop step.
#[inline(always)]
fn pow_core(ax: f64, a: f64) -> (f64, bool) {
    let y = a * ln_table(ax);
    (exp_table(y), ln_in_range(ax) & exp_in_range(y))
}

/// `|x|^a` for `x != 0`: the exponents here are fixed fractions in (0, 2), and the
/// relative error is within `(1 + |a ln|x||)` ulp, that of rounding `a ln|x|` (the
/// tests sweep it against the platform's `pow`). Out of the cores' range, `libm`.
#[inline(always)]
pub fn abs_pow(x: f64, a: f64) -> f64 {
    let ax = x.abs();
    match pow_core(ax, a) {
        (p, true) => p,
        _ => libm::pow(ax, a),
    }
}

/// `sig(x, a) = sign(x) |x|^a`, with `sig(0, a) = 0` (docs/semantics.md §1).
#[inline(always)]
pub fn sig(x: f64, a: f64) -> f64 {
    if x == 0.0 {
        0.0
    } else {
        abs_pow(x, a).copysign(x)
    }
}

/// [`sig`] over `C` channels of `N` lanes: the cores run on every element as one
/// flat loop (it vectorises, across channels when `N = 1` and across lanes
/// otherwise); elements out of range are redone by [`sig`], so every element is
/// bit-identical to [`sig`] of it.
#[inline(always)]
pub fn sig_channels<const N: usize, const C: usize>(x: &[F<N>; C], a: &[F<N>; C]) -> [F<N>; C] {
    let mut out = [F([0.0; N]); C];
    let (xs, as_) = (flat(x), flat(a));
    if xs.len() < PAD && xs.len() % 4 != 0 {
        // a single run's six channels: LLVM leaves a loop of six scalar (a vector
        // of four and a remainder of two costs it more than six scalars, which
        // made the powers 44 % of a single run); padded to eight, they are two
        // full vectors. The padding (1^1) is in range, so it never asks for a redo.
        let (mut xp, mut ap, mut op) = ([1.0; PAD], [1.0; PAD], [0.0; PAD]);
        xp[..xs.len()].copy_from_slice(xs);
        ap[..xs.len()].copy_from_slice(as_);
        sig_flat(&xp, &ap, &mut op);
        flat_mut(&mut out).copy_from_slice(&op[..xs.len()]);
    } else {
        sig_flat(xs, as_, flat_mut(&mut out));
    }
    out
}

/// Elements up to which [`sig_channels`] pads to whole vectors of four.
const PAD: usize = 8;

/// [`sig`] of every element of `xs`, `as_` into `os` (all the same length).
#[inline(always)]
fn sig_flat(xs: &[f64], as_: &[f64], os: &mut [f64]) {
    let mut redo = false;
    for i in 0..xs.len() {
        let xi = xs[i];
        // out of range the cores return garbage (never a trap, every table
        // index is masked), which only lanes that are redone below, or are
        // zero, can hold
        let (p, ok) = pow_core(xi.abs(), as_[i]);
        redo |= !ok & (xi != 0.0);
        os[i] = if xi == 0.0 { 0.0 } else { p.copysign(xi) };
    }
    if redo {
        for i in 0..xs.len() {
            os[i] = sig(xs[i], as_[i]);
        }
    }
}

// A single lane takes `libm`'s branchy scalar code: it is faster there than the
// branch-free cores, and on the cores' ranges both give the same bits (the
// `math_lanes` tests sweep this), so single runs and blocks still agree. `sin`,
// `asin` and `atan2` are `libm`'s written out in `libm_inline`, which inline
// into the stage instead of calling out of it (the same bits again).

/// `(sin x, cos x)` per lane, bit-identical to [`sin_cos`] of each lane.
#[inline(always)]
pub fn sin_cos_f<const N: usize>(x: F<N>) -> (F<N>, F<N>) {
    if N == 1 {
        let (s, c) = libm::sincos(x.0[0]);
        return (F::splat(s), F::splat(c));
    }
    let (s, c) = math_lanes::sin_cos_lanes(&x.0);
    (F(s), F(c))
}

/// [`sin_cos_f`] of three angles, bit-identical to it: one test skips the
/// argument reduction of all three when they are all below π/4, then one
/// vectorised kernel computes them (one run's three padded to a vector of four).
#[inline(always)]
pub fn sin_cos_angles<const N: usize>(eta: &[F<N>; 3]) -> [(F<N>, F<N>); 3] {
    if N == 1 {
        // one run's three angles padded to a vector of four: one pass of the
        // kernel instead of three `libm` calls (the same bits)
        let x = [eta[0].0[0], eta[1].0[0], eta[2].0[0], 0.0];
        let (mut s, mut c) = ([0.0; 4], [0.0; 4]);
        if math_lanes::sin_cos_unreduced(&x, &mut s, &mut c) {
            return std::array::from_fn(|i| (F::splat(s[i]), F::splat(c[i])));
        }
    } else {
        let (mut s, mut c) = ([F([0.0; N]); 3], [F([0.0; N]); 3]);
        if math_lanes::sin_cos_unreduced(flat(eta), flat_mut(&mut s), flat_mut(&mut c)) {
            return [(s[0], c[0]), (s[1], c[1]), (s[2], c[2])];
        }
    }
    [sin_cos_f(eta[0]), sin_cos_f(eta[1]), sin_cos_f(eta[2])]
}

/// `sin` per lane. A sinusoid whose parameters every lane shares (a Monte Carlo
/// that varies the vehicle, not the disturbance) has one argument in all lanes: it
/// is evaluated once, by the same `libm` function the lanes port reproduces (its
/// inlined copy). A single lane is always that case.
#[inline(always)]
pub fn sin_f<const N: usize>(x: F<N>) -> F<N> {
    let x0 = x.0[0].to_bits();
    let mut same = true;
    for v in x.0 {
        same &= v.to_bits() == x0;
    }
    if same {
        // `libm::sin` runs `sincos`'s reduction and sine kernel alone: the same bits
        return F::splat(libm_inline::sin(x.0[0]));
    }
    sin_cos_f(x).0
}

/// [`asin`] per lane, bit-identical to it on each lane.
#[inline(always)]
pub fn asin_f<const N: usize>(x: F<N>) -> F<N> {
    if N == 1 {
        return F::splat(libm_inline::asin(x.0[0]));
    }
    F(math_lanes::asin_lanes(&x.0))
}

/// [`atan2`] per lane, bit-identical to it on each lane.
#[inline(always)]
pub fn atan2_f<const N: usize>(y: F<N>, x: F<N>) -> F<N> {
    if N == 1 {
        return F::splat(libm_inline::atan2(y.0[0], x.0[0]));
    }
    F(math_lanes::atan2_lanes(&y.0, &x.0))
}

/// `sign(x)` with `sign(0) = 0` (the TSMC switching term, docs/semantics.md §11).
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

    /// Uniforms in [0, 1) from the project's counter-based generator, one stream
    /// per test: fixed inputs, the same on every run.
    fn sweep(stream: u64) -> impl FnMut() -> f64 {
        let mut k = 0;
        move || {
            k += 1;
            crate::numerics::rng::uniform(0x5eed, 0, stream, k)
        }
    }

    /// Distance in units in the last place.
    fn ulps(a: f64, b: f64) -> f64 {
        if a == b {
            return 0.0;
        }
        (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE))
    }

    #[test]
    fn exp_and_ln_are_within_an_ulp() {
        // a fixed pseudo-random sweep over the ranges the loop uses
        let mut next = sweep(1);
        let (mut worst_exp, mut worst_ln) = (0.0f64, 0.0f64);
        for _ in 0..200_000 {
            let x = (next() - 0.5) * 1400.0;
            worst_exp = worst_exp.max(ulps(exp(x), libm::exp(x)));
            let y = 10f64.powf((next() - 0.5) * 600.0);
            worst_ln = worst_ln.max(ulps(ln(y), libm::log(y)));
        }
        assert!(worst_exp <= 1.0 && worst_ln <= 1.0, "exp {worst_exp} ulp, ln {worst_ln} ulp");
    }

    #[test]
    fn table_cores_are_within_an_ulp() {
        let mut next = sweep(2);
        let (mut worst_exp, mut worst_ln) = (0.0f64, 0.0f64);
        for _ in 0..200_000 {
            let y = (next() - 0.5) * 1415.0;
            worst_exp = worst_exp.max(ulps(exp_table(y), libm::exp(y)));
        }
        // every interval of the ln table, in binades from 2^-1000 to 2^1000
        for i in 0..128u64 {
            for _ in 0..400 {
                let z_bits = (0x3fe6u64 << 48) + (i << 45) + ((next() * (1u64 << 45) as f64) as u64);
                let k = ((next() - 0.5) * 2000.0) as i64;
                let x = f64::from_bits(z_bits) * 2f64.powi(k as i32);
                let want = libm::log(x);
                // absolute error, in ulps of max(1, |ln x|): what e^(a ln x) depends on
                worst_ln = worst_ln.max((ln_table(x) - want).abs() / (f64::EPSILON * want.abs().max(1.0)));
            }
        }
        assert!(worst_exp <= 1.0 && worst_ln <= 1.0, "exp {worst_exp} ulp, ln {worst_ln}");
    }

    #[test]
    fn powers_are_within_the_rounding_of_a_ln_x() {
        // against the platform's pow, an independent implementation
        let mut next = sweep(3);
        let exponents = [0.8, 5.0 / 7.0, 0.5, 1.9, 0.2, 3.0 / 5.0, 7.0 / 9.0 - 1.0];
        let mut worst = 0.0f64;
        for _ in 0..300_000 {
            let a = exponents[(next() * exponents.len() as f64) as usize];
            let x = 10f64.powf((next() - 0.5) * 24.0);
            let want = x.powf(a);
            let got = abs_pow(if next() < 0.5 { x } else { -x }, a);
            // the rounding of a ln x, amplified by e^(·): (1 + |a ln x|) ulp
            worst = worst.max((got - want).abs() / (want * f64::EPSILON * (1.0 + (a * x.ln()).abs())));
        }
        assert!(worst <= 1.5, "{worst} × (1 + |a ln x|) ulp");
        // out of the cores' range: the platform's answers
        for (x, a) in [(1e-310, 0.8), (1e300, 1.9), (1e-300, 5.0 / 7.0 - 3.0), (f64::INFINITY, 0.5)] {
            assert_eq!(abs_pow(x, a), x.powf(a), "{x:e}^{a}");
        }
    }

    #[test]
    fn exp_and_ln_special_values() {
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(1000.0), f64::INFINITY);
        assert_eq!(exp(-1000.0), 0.0);
        assert!(exp(f64::NAN).is_nan());
        assert_eq!(exp(-720.0), libm::exp(-720.0)); // subnormal result
        assert_eq!(ln(1.0), 0.0);
        assert_eq!(ln(0.0), f64::NEG_INFINITY);
        assert!(ln(-1.0).is_nan() && ln(f64::NAN).is_nan());
        assert_eq!(ln(f64::INFINITY), f64::INFINITY);
        assert_eq!(ln(5e-324), libm::log(5e-324));
        assert_eq!(ln(std::f64::consts::E), 1.0);
    }

    #[test]
    fn lanes_are_bit_identical_to_scalar() {
        let xs = [0.0, -0.0, 1e-310, -3.0, 2.5e-8, 1e300, -7.0, f64::NAN, f64::INFINITY, 0.3];
        let a = [0.8, 5.0 / 7.0, 0.8, 0.2, 5.0 / 7.0, 1.9, 0.8, 0.8, 0.5, 0.8];
        // ten channels of one lane, then two channels of five lanes
        let lanes = sig_channels(&xs.map(|x| F([x])), &a.map(|x| F([x])));
        for i in 0..xs.len() {
            let (one, got) = (sig(xs[i], a[i]), lanes[i].0[0]);
            assert!(one.to_bits() == got.to_bits() || (one.is_nan() && got.is_nan()), "{i}: {one} vs {got}");
        }
        let x2 = [F([xs[0], xs[1], xs[2], xs[3], xs[4]]), F([xs[5], xs[6], xs[7], xs[8], xs[9]])];
        let a2 = [F([a[0], a[1], a[2], a[3], a[4]]), F([a[5], a[6], a[7], a[8], a[9]])];
        let wide = sig_channels(&x2, &a2);
        for i in 0..10 {
            let (one, got) = (sig(xs[i], a[i]), wide[i / 5].0[i % 5]);
            assert!(one.to_bits() == got.to_bits() || (one.is_nan() && got.is_nan()), "{i}: {one} vs {got}");
        }
        // six channels of one lane take the padded path, with and without a redo
        let odd = [0.0, -1e-310, f64::NAN, -3.0, f64::INFINITY, 1e300];
        let g6 = [0.8, 5.0 / 7.0, 0.8, 1.9, 0.5, 1.9];
        let lanes = sig_channels(&odd.map(|x| F([x])), &g6.map(|x| F([x])));
        for i in 0..6 {
            let (one, got) = (sig(odd[i], g6[i]), lanes[i].0[0]);
            assert!(one.to_bits() == got.to_bits() || (one.is_nan() && got.is_nan()), "{i}: {one} vs {got}");
        }
        let typical = [0.3, -1.2, 2.0, -0.01, 0.5, 4.0];
        let g = [0.8, 0.8, 0.8, 5.0 / 7.0, 5.0 / 7.0, 5.0 / 7.0];
        let lanes = sig_channels(&typical.map(|x| F([x])), &g.map(|x| F([x])));
        for i in 0..6 {
            assert_eq!(lanes[i].0[0].to_bits(), sig(typical[i], g[i]).to_bits());
        }
    }

    #[test]
    fn three_angles_at_once_are_bit_identical_to_each() {
        let small = [F([0.0, -0.0, 1e-310, -1e-9, 0.3, -0.78, 0.785, 1e-5]), F([0.1; 8]), F([-0.2; 8])];
        let mut mixed = small;
        mixed[2].0[5] = 2.5; // one lane needs the reduction: all take the general path
        for eta in [small, mixed] {
            let got = sin_cos_angles(&eta);
            for a in 0..3 {
                for k in 0..8 {
                    let (s, c) = sin_cos(eta[a].0[k]);
                    assert_eq!(
                        (got[a].0 .0[k].to_bits(), got[a].1 .0[k].to_bits()),
                        (s.to_bits(), c.to_bits()),
                        "angle {a} lane {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn three_angles_of_one_lane_are_bit_identical_to_each() {
        // all below π/4 (the padded kernel), then one that needs the reduction
        for eta in [[0.3, -1e-9, -0.0], [0.785, 1e-310, -0.78], [0.1, 2.5, -0.2], [f64::NAN, 0.0, 0.1]] {
            let got = sin_cos_angles(&eta.map(|x| F([x])));
            for a in 0..3 {
                let (s, c) = sin_cos(eta[a]);
                let (gs, gc) = (got[a].0 .0[0], got[a].1 .0[0]);
                assert!(gs.to_bits() == s.to_bits() || (gs.is_nan() && s.is_nan()), "sin {}", eta[a]);
                assert!(gc.to_bits() == c.to_bits() || (gc.is_nan() && c.is_nan()), "cos {}", eta[a]);
            }
        }
    }

    #[test]
    fn sin_of_one_shared_argument_is_the_lanes_sin() {
        for x in [0.0, -0.0, 0.3, -2.5, 50.0, 1e7, 1e300, f64::NAN] {
            let shared = sin_f(F([x; 8]));
            let apart = sin_cos_f(F([x, x, x, x, x, x, x, -1.0])).0;
            let (one, both) = (sin_f(F([x])).0[0], sin_cos(x).0);
            assert!(one.to_bits() == both.to_bits() || (one.is_nan() && both.is_nan()), "one lane's sin({x:e})");
            for k in 0..7 {
                assert_eq!(shared.0[k].to_bits(), apart.0[k].to_bits(), "sin({x:e})");
            }
        }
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
