//! `sin`, `asin` and `atan2` of one lane, written out so that they inline into
//! the compiled copy of the stage that calls them.
//!
//! A call to the `libm` crate leaves the stage: every vector register is
//! caller-saved, so the live ones are spilled and reloaded around the call, the
//! call's SSE2 code needs a `vzeroupper` first, and the compiler cannot schedule
//! the function's arithmetic among the stage's. A single run calls these at
//! every stage (`asin` and `atan2` in the decoupling (5), the sinusoids of
//! `d(t)` at each new time); inlined, a run takes about 3 % less time
//! (BENCHMARKS.md, "Where a single run's time goes").
//!
//! Each function is the `libm` crate's (0.2, the port of musl's fdlibm)
//! operation for operation: the same constants, the same non-fused operations in
//! the same order and the same branches, so it returns the same bits as `libm`
//! for every input (the tests compare them over dense sweeps and every branch's
//! edges, and would catch a `libm` release that changed its algorithms). The
//! constants and the `asin` and `atan` polynomials are those of
//! [`crate::numerics::math_lanes`], the branch-free port: one copy of fdlibm's. Rust
//! never contracts a multiply and an add into an FMA on its own, so compiling
//! them in a copy with FMA enabled changes nothing. The rare paths (huge or
//! non-finite arguments of `sin`, `asin` outside `(-1, 1)`, `atan2`'s zero,
//! infinite and extreme-ratio cases) call `libm` itself.

use crate::numerics::math_lanes::{
    asin_r, atan_s, ATANHI, ATANLO, C1, C2, C3, C4, C5, C6, INV_PIO2, PI, PIO2_1, PIO2_1T, PIO2_2, PIO2_2T, PIO2_3,
    PIO2_3T, PIO2_HI, PIO2_LO, PI_LO, ROUND_SHIFT, S1, S2, S3, S4, S5, S6,
};

// ---------------------------------------------------------------- sin

/// `__sin(x, y, iy)`: `sin(x + y)` for `|x + y| <= π/4`, `y` the tail of a reduced
/// argument (`iy = 0`: no tail).
#[inline(always)]
fn k_sin(x: f64, y: f64, iy: i32) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    if iy == 0 {
        x + v * (S1 + z * r)
    } else {
        x - ((z * (0.5 * y - v * r) - y) - v * S1)
    }
}

/// `__cos(x, y)`: `cos(x + y)` for `|x + y| <= π/4`.
#[inline(always)]
fn k_cos(x: f64, y: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// `__rem_pio2`'s medium case: `x = n π/2 + y0 + y1` by Cody–Waite with up to
/// three parts of π/2 (`ix` is the high word of `|x|`).
#[inline(always)]
fn rem_pio2_medium(x: f64, ix: u32) -> (i32, f64, f64) {
    // musl's TO_INT = 1.5/ε = 1.5·2^52
    let tmp = x * INV_PIO2 + ROUND_SHIFT;
    let f_n = tmp - ROUND_SHIFT;
    let n = f_n as i32;
    let mut r = x - f_n * PIO2_1;
    let mut w = f_n * PIO2_1T;
    let mut y0 = r - w;
    let ey = (y0.to_bits() >> 52) as i32 & 0x7ff;
    let ex = (ix >> 20) as i32;
    if ex - ey > 16 {
        let t = r;
        w = f_n * PIO2_2;
        r = t - w;
        w = f_n * PIO2_2T - ((t - r) - w);
        y0 = r - w;
        let ey = (y0.to_bits() >> 52) as i32 & 0x7ff;
        if ex - ey > 49 {
            let t = r;
            w = f_n * PIO2_3;
            r = t - w;
            w = f_n * PIO2_3T - ((t - r) - w);
            y0 = r - w;
        }
    }
    let y1 = (r - y0) - w;
    (n, y0, y1)
}

/// `__rem_pio2` for `|x| < 2^20 π/2` (above it, `None`: [`sin`] calls `libm`).
#[inline(always)]
fn rem_pio2(x: f64) -> Option<(i32, f64, f64)> {
    let negative = x.to_bits() >> 63 != 0;
    let ix = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    // near k π/2 for k = 1…4 the fixed subtractions below would cancel
    let special = |k: f64, ix_k: bool| -> (i32, f64, f64) {
        if ix_k {
            return rem_pio2_medium(x, ix);
        }
        let n = k as i32;
        if !negative {
            let z = x - k * PIO2_1;
            let y0 = z - k * PIO2_1T;
            (n, y0, (z - y0) - k * PIO2_1T)
        } else {
            let z = x + k * PIO2_1;
            let y0 = z + k * PIO2_1T;
            (-n, y0, (z - y0) + k * PIO2_1T)
        }
    };
    if ix <= 0x400f_6a7a {
        // |x| ~<= 5π/4
        let near = (ix & 0xfffff) == 0x921fb;
        return Some(if ix <= 0x4002_d97c { special(1.0, near) } else { special(2.0, near) });
    }
    if ix <= 0x401c_463b {
        // |x| ~<= 9π/4
        return Some(if ix <= 0x4015_fdbc { special(3.0, ix == 0x4012_d97c) } else { special(4.0, ix == 0x4019_21fb) });
    }
    if ix < 0x4139_21fb {
        return Some(rem_pio2_medium(x, ix));
    }
    None
}

/// `sin x`, the same bits as `libm::sin`.
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    let ix = (x.to_bits() >> 32) as u32 & 0x7fff_ffff;
    if ix <= 0x3fe9_21fb {
        // |x| ~<= π/4; below 2^-26, sin x = x (libm raises flags there only)
        if ix < 0x3e50_0000 {
            return x;
        }
        return k_sin(x, 0.0, 0);
    }
    match rem_pio2(x) {
        Some((n, y0, y1)) => match n & 3 {
            0 => k_sin(y0, y1, 1),
            1 => k_cos(y0, y1),
            2 => -k_sin(y0, y1, 1),
            _ => -k_cos(y0, y1),
        },
        // huge, infinite or NaN
        None => libm::sin(x),
    }
}

// ---------------------------------------------------------------- asin

/// `asin x`, the same bits as `libm::asin`.
#[inline(always)]
pub fn asin(x: f64) -> f64 {
    let hx = (x.to_bits() >> 32) as u32;
    let ix = hx & 0x7fff_ffff;
    if ix >= 0x3ff0_0000 {
        // |x| >= 1 or NaN
        return libm::asin(x);
    }
    if ix < 0x3fe0_0000 {
        // |x| < 0.5
        if (0x0010_0000..0x3e50_0000).contains(&ix) {
            return x;
        }
        return x + x * asin_r(x * x);
    }
    // 0.5 <= |x| < 1
    let z = (1.0 - x.abs()) * 0.5;
    let s = z.sqrt();
    let r = asin_r(z);
    let y = if ix >= 0x3fef_3333 {
        PIO2_HI - (2. * (s + s * r) - PIO2_LO)
    } else {
        let f = f64::from_bits(s.to_bits() & 0xffff_ffff_0000_0000);
        let c = (z - f * f) / (s + f);
        0.5 * PIO2_HI - (2.0 * s * r - (PIO2_LO - 2.0 * c) - (0.5 * PIO2_HI - 2.0 * f))
    };
    if hx >> 31 != 0 {
        -y
    } else {
        y
    }
}

// ---------------------------------------------------------------- atan, atan2

/// `atan x` for `|x| < 2^66` and not below 2^-27 (the caller, [`atan2`], sends
/// the rest to `libm`).
#[inline(always)]
fn atan(x: f64) -> f64 {
    let hx = (x.to_bits() >> 32) as u32;
    let ix = hx & 0x7fff_ffff;
    let mut x = x;
    let id = if ix < 0x3fdc_0000 {
        // |x| < 0.4375
        -1
    } else {
        x = x.abs();
        if ix < 0x3ff3_0000 {
            if ix < 0x3fe6_0000 {
                // 7/16 <= |x| < 11/16
                x = (2. * x - 1.) / (2. + x);
                0
            } else {
                // 11/16 <= |x| < 19/16
                x = (x - 1.) / (x + 1.);
                1
            }
        } else if ix < 0x4003_8000 {
            // |x| < 2.4375
            x = (x - 1.5) / (1. + 1.5 * x);
            2
        } else {
            // 2.4375 <= |x| < 2^66
            x = -1. / x;
            3
        }
    };
    let s = atan_s(x);
    if id < 0 {
        return x - x * s;
    }
    let id = id as usize;
    let z = ATANHI[id] - (x * s - ATANLO[id] - x);
    if hx >> 31 != 0 {
        -z
    } else {
        z
    }
}

/// `atan2(y, x)`, the same bits as `libm::atan2`.
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    let (xb, yb) = (x.to_bits(), y.to_bits());
    let (ix, iy) = ((xb >> 32) as u32 & 0x7fff_ffff, (yb >> 32) as u32 & 0x7fff_ffff);
    // the common case: both finite and nonzero, x != 1, 2^-64 < |y/x| < 2^64, and
    // |y/x| where `atan` neither returns early (below 2^-27) nor saturates; all
    // else (NaN, zeros, infinities, extreme ratios) is libm's
    let finite = ix < 0x7ff0_0000 && iy < 0x7ff0_0000;
    let nonzero = (ix | xb as u32) != 0 && (iy | yb as u32) != 0;
    let is_one = xb == 1f64.to_bits();
    if !(finite && nonzero) || is_one || ix.wrapping_add(64 << 20) < iy || iy.wrapping_add(64 << 20) < ix {
        return libm::atan2(y, x);
    }
    let q = (y / x).abs();
    if (q.to_bits() >> 32) < 0x3e40_0000 || (q.to_bits() >> 32) >= 0x4410_0000 {
        return libm::atan2(y, x);
    }
    let m = ((yb >> 63) as u32) | (((xb >> 62) as u32) & 2);
    let z = atan(q);
    match m {
        0 => z,
        1 => -z,
        2 => PI - (z - PI_LO),
        _ => (z - PI_LO) - PI,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    /// Doubles from a xorshift stream, spread over many binades of both signs.
    fn inputs(n: usize, min_exp: f64, max_exp: f64, seed: u64) -> impl Iterator<Item = f64> {
        let mut s = seed;
        (0..n).map(move |_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let u = (s >> 11) as f64 / (1u64 << 53) as f64;
            let e = min_exp + (max_exp - min_exp) * ((s & 0xffff) as f64 / 65536.0);
            let v = u * 10f64.powf(e);
            if s & (1 << 20) != 0 {
                -v
            } else {
                v
            }
        })
    }

    /// Values next to `x`, `k` ulps either side.
    fn around(x: f64, k: u64) -> impl Iterator<Item = f64> {
        let b = x.to_bits();
        (b.saturating_sub(k)..=b + k).map(f64::from_bits).flat_map(|v| [v, -v])
    }

    #[test]
    fn sin_is_libms_sin() {
        // 0, tiny, 2^-26, the multiples k π/4 of rem_pio2's cases, 2^20 π/2 (medium's end)
        let mut edges = vec![0.0, 1e-300, 1.4901161193847656e-8, 1647099.3291652855, 1647099.3291652855 * 2.0];
        edges.extend((1..=9).map(|k| k as f64 * std::f64::consts::FRAC_PI_4));
        for x in inputs(400_000, -9.0, 6.5, 7).chain(edges.iter().flat_map(|&e| around(e, 64))) {
            assert!(same(sin(x), libm::sin(x)), "sin({x:e}): {} against {}", sin(x), libm::sin(x));
        }
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e300, -5e22, f64::MIN_POSITIVE, 5e-324] {
            assert!(same(sin(x), libm::sin(x)), "sin({x:e})");
        }
        // the arguments of the sinusoidal disturbances: frequency × time + phase
        for k in 0..200_000u32 {
            let t = k as f64 * 1e-3;
            for w in [4.0, 5.0, 12.566370614359172] {
                let x = w * t + 0.3;
                assert!(same(sin(x), libm::sin(x)), "sin({x:e})");
            }
        }
    }

    #[test]
    fn asin_is_libms_asin() {
        let edges = [0.0, 1.4901161193847656e-8, 2.2250738585072014e-308, 0.5, 0.975, 1.0];
        for x in inputs(400_000, -12.0, 0.0, 11).chain(edges.iter().flat_map(|&e| around(e, 64))) {
            assert!(same(asin(x), libm::asin(x)), "asin({x:e})");
        }
        for x in [1.5, -2.0, f64::NAN, f64::INFINITY, 5e-324] {
            assert!(same(asin(x), libm::asin(x)), "asin({x:e})");
        }
    }

    #[test]
    fn atan2_is_libms_atan2() {
        let ys: Vec<f64> = inputs(2_000, -20.0, 20.0, 3).collect();
        let xs: Vec<f64> = inputs(1_000, -20.0, 20.0, 5).collect();
        for &y in &ys {
            for &x in &xs {
                assert!(same(atan2(y, x), libm::atan2(y, x)), "atan2({y:e}, {x:e})");
            }
        }
        // atan's range edges, both signs, against x = ±1 and ±3
        let edges = [0.4375, 0.6875, 1.1875, 2.4375, 7.450580596923828e-9, 7.378697629483821e19];
        for q in edges.iter().flat_map(|&e| around(e, 64)) {
            for x in [1.0, -1.0, 3.0, -3.0, 1e-300, 1e300] {
                let y = q * x;
                assert!(same(atan2(y, x), libm::atan2(y, x)), "atan2({y:e}, {x:e})");
            }
        }
        let special = [0.0, -0.0, 1.0, -1.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, 1e-310, 1e308, 2.0];
        for &y in &special {
            for &x in &special {
                assert!(same(atan2(y, x), libm::atan2(y, x)), "atan2({y:e}, {x:e})");
            }
        }
    }
}
