//! Lanes: `F<N>` is `N` independent `f64` values (one per simulation) that every
//! operation treats element by element. The closed loop is written once over
//! `F<N>`: a single run is `N = 1`, a Monte Carlo block runs `N = 8` simulations
//! side by side (struct of arrays), and the loops over lanes vectorise.
//!
//! Each operation is the same IEEE-754 operation on every lane, so lane `k` of a
//! block is bit-identical to the single run of the same scenario. No multiply–add
//! is fused implicitly (Rust never contracts `a * b + c`); `math` fuses some
//! explicitly, an exactly specified IEEE-754 operation on every path.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

/// `N` lanes of `f64`, one per simulation (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(transparent)]
pub struct F<const N: usize>(pub [f64; N]);

/// A per-lane condition.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct M<const N: usize>(pub [bool; N]);

impl<const N: usize> F<N> {
    /// `x` on every lane.
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        F([x; N])
    }

    /// Lane `k` is `f(k)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        F(std::array::from_fn(f))
    }

    /// `f` on each lane.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut out = self.0;
        for k in 0..N {
            out[k] = f(self.0[k]);
        }
        F(out)
    }

    /// `f(self, o)` lane by lane.
    #[inline(always)]
    pub fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut out = self.0;
        for k in 0..N {
            out[k] = f(self.0[k], o.0[k]);
        }
        F(out)
    }

    /// `f64::abs` per lane.
    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64::abs)
    }

    /// `f64::sqrt` per lane (correctly rounded, NaN below 0).
    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }

    /// `f64::max` per lane (a NaN operand yields the other).
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        self.zip(o, f64::max)
    }

    /// `f64::clamp` per lane (bounds are never NaN here).
    #[inline(always)]
    pub fn clamp(self, lo: Self, hi: Self) -> Self {
        let mut out = self.0;
        for k in 0..N {
            // written out as f64::clamp is, without its panic on bad bounds
            let mut x = out[k];
            if x < lo.0[k] {
                x = lo.0[k];
            }
            if x > hi.0[k] {
                x = hi.0[k];
            }
            out[k] = x;
        }
        F(out)
    }

    /// The condition `f(self, o)` lane by lane.
    #[inline(always)]
    pub fn cmp(self, o: Self, f: impl Fn(f64, f64) -> bool) -> M<N> {
        let mut out = [false; N];
        for k in 0..N {
            out[k] = f(self.0[k], o.0[k]);
        }
        M(out)
    }

    /// Lanes equal to 0 (`-0.0` included, NaN not).
    #[inline(always)]
    pub fn eq_zero(self) -> M<N> {
        self.cmp(F::splat(0.0), |a, b| a == b)
    }
}

impl<const N: usize> M<N> {
    /// `a` where true, `b` where false.
    #[inline(always)]
    pub fn select(self, a: F<N>, b: F<N>) -> F<N> {
        let mut out = b.0;
        for k in 0..N {
            if self.0[k] {
                out[k] = a.0[k];
            }
        }
        F(out)
    }

    /// Whether some lane is true.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.iter().any(|&b| b)
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $op:tt) => {
        impl<const N: usize> $tr for F<N> {
            type Output = F<N>;
            #[inline(always)]
            fn $f(self, o: F<N>) -> F<N> {
                let mut out = self.0;
                for k in 0..N {
                    out[k] = self.0[k] $op o.0[k];
                }
                F(out)
            }
        }
        impl<const N: usize> $tr<f64> for F<N> {
            type Output = F<N>;
            #[inline(always)]
            fn $f(self, o: f64) -> F<N> {
                let mut out = self.0;
                for k in 0..N {
                    out[k] = self.0[k] $op o;
                }
                F(out)
            }
        }
        impl<const N: usize> $tr<F<N>> for f64 {
            type Output = F<N>;
            #[inline(always)]
            fn $f(self, o: F<N>) -> F<N> {
                let mut out = o.0;
                for k in 0..N {
                    out[k] = self $op o.0[k];
                }
                F(out)
            }
        }
    };
}

binop!(Add, add, +);
binop!(Sub, sub, -);
binop!(Mul, mul, *);
binop!(Div, div, /);

impl<const N: usize> Neg for F<N> {
    type Output = F<N>;
    #[inline(always)]
    fn neg(self) -> F<N> {
        self.map(|x| -x)
    }
}

impl<const N: usize> AddAssign for F<N> {
    #[inline(always)]
    fn add_assign(&mut self, o: F<N>) {
        *self = *self + o;
    }
}

impl<const N: usize> Default for F<N> {
    fn default() -> Self {
        F([0.0; N])
    }
}

/// The `C × N` values of `C` lane vectors as one slice. Loops over it vectorise
/// across lanes with contiguous loads; a loop over the `C` vectors themselves may
/// instead be vectorised across vectors with gathers.
#[inline(always)]
pub fn flat<const N: usize, const C: usize>(x: &[F<N>; C]) -> &[f64] {
    // SAFETY: F<N> is repr(transparent) over [f64; N], so [F<N>; C] is C·N
    // contiguous f64 with the alignment of f64
    unsafe { std::slice::from_raw_parts(x.as_ptr().cast::<f64>(), C * N) }
}

/// [`flat`], mutable.
#[inline(always)]
pub fn flat_mut<const N: usize, const C: usize>(x: &mut [F<N>; C]) -> &mut [f64] {
    // SAFETY: as in `flat`
    unsafe { std::slice::from_raw_parts_mut(x.as_mut_ptr().cast::<f64>(), C * N) }
}

/// Builds the lanes of a parameter from `N` sources.
#[inline]
pub fn gather<T, const N: usize>(items: &[T; N], f: impl Fn(&T) -> f64) -> F<N> {
    F::from_fn(|k| f(&items[k]))
}

/// A 4×4 matrix of each of `N` lanes as lanes of its entries, by columns,
/// `[column][row]`, for [`mul4`].
pub fn matrix4_lanes<const N: usize>(mats: [nalgebra::Matrix4<f64>; N]) -> [[F<N>; 4]; 4] {
    std::array::from_fn(|j| std::array::from_fn(|i| gather(&mats, |m| m[(i, j)])))
}

/// `m u` per lane (`m` by columns, from [`matrix4_lanes`]), each row summed left
/// to right (the same bits on every lane). It goes column by column, so that
/// the four rows of one lane are one vector; LLVM compiled the four rows' dot
/// products separately (BENCHMARKS.md, Zen 3: 61 fewer instructions a step of a
/// single run, 54 fewer a run and step of a block, and a block 0.97× the time).
#[inline(always)]
pub fn mul4<const N: usize>(m: &[[F<N>; 4]; 4], u: &[F<N>; 4]) -> [F<N>; 4] {
    let mut out = m[0].map(|x| x * u[0]);
    for j in 1..4 {
        for i in 0..4 {
            out[i] += m[j][i] * u[j];
        }
    }
    out
}
