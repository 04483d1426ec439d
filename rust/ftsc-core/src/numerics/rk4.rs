//! Classic fixed-step fourth-order Runge–Kutta (docs/semantics.md §9) on fixed-size states of
//! any element type that adds and scales (`f64`, or lanes of several runs).

use std::ops::{Add, Mul};

use crate::numerics::lanes::{flat, flat_mut, F};

/// A right-hand side `ẋ = f(t, x)`. (A trait rather than a closure, so that the
/// closed loop's stage inlines into code compiled for wider vector units.)
pub trait System<T, const M: usize> {
    /// `ẋ` at time `t` (s) and state `x`.
    fn rhs(&self, t: f64, x: &[T; M]) -> [T; M];
}

impl<T, const M: usize, Fun: Fn(f64, &[T; M]) -> [T; M]> System<T, M> for Fun {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &[T; M]) -> [T; M] {
        self(t, x)
    }
}

/// One RK4 step from `(t, x)` whose first stage `k1 = f(t, x)` is already known
/// (the closed loop takes its recorded signals from that stage). Stages are at
/// `t`, `t + dt/2`, `t + dt/2`, `t + dt`.
#[inline(always)]
pub fn rk4_step_from<T, const M: usize, S>(f: &S, t: f64, x: &[T; M], k1: &[T; M], dt: f64) -> [T; M]
where
    T: Copy + Add<Output = T> + Mul<f64, Output = T>,
    S: System<T, M> + ?Sized,
{
    let h2 = 0.5 * dt;
    let k2 = f.rhs(t + h2, &axpy(x, h2, k1));
    let k3 = f.rhs(t + h2, &axpy(x, h2, &k2));
    let k4 = f.rhs(t + dt, &axpy(x, dt, &k3));
    let h6 = dt / 6.0;
    let mut out = *x;
    for i in 0..M {
        out[i] = x[i] + (k1[i] + (k2[i] + k3[i]) * 2.0 + k4[i]) * h6;
    }
    out
}

/// One RK4 step from `(t, x)`.
#[inline(always)]
pub fn rk4_step<T, const M: usize, S>(f: &S, t: f64, x: &[T; M], dt: f64) -> [T; M]
where
    T: Copy + Add<Output = T> + Mul<f64, Output = T>,
    S: System<T, M> + ?Sized,
{
    let k1 = f.rhs(t, x);
    rk4_step_from(f, t, x, &k1, dt)
}

/// [`rk4_step_from`] for states of lane vectors, written as flat loops over all
/// `M × N` numbers (the generic loops over `M` vectors may vectorise across
/// vectors, with gathers), and with stages 2–4 in a loop that is kept rolled, so
/// that a large right-hand side is inlined once rather than three times. The same
/// operations in the same order: the same bits.
#[inline(always)]
pub fn rk4_step_lanes<const N: usize, const M: usize, S>(
    f: &S,
    t: f64,
    x: &[F<N>; M],
    k1: &[F<N>; M],
    dt: f64,
) -> [F<N>; M]
where
    S: System<F<N>, M> + ?Sized,
{
    let h2 = 0.5 * dt;
    // `mid` sums k2 + k3 as they come (from −0, the identity of +), `k` is the
    // newest stage: no stage is copied whole (26 × 8 numbers each, a tenth of the
    // block loop when they were)
    let mut mid: [F<N>; M] = [F::splat(-0.0); M];
    let mut k: [F<N>; M] = [F::splat(0.0); M];
    // an opaque trip count: unrolled, the loop would inline `f` three times
    for s in 1..std::hint::black_box(4usize) {
        let (ts, a) = if s < 3 { (t + h2, h2) } else { (t + dt, dt) };
        let from = if s == 1 { k1 } else { &k };
        k = f.rhs(ts, &axpy_lanes(x, a, from));
        // opaque too: a test on `s` the compiler can relate to the one above would
        // let it copy the whole stage once per value of `s`
        if std::hint::black_box(s) < 3 {
            let (m, b) = (flat_mut(&mut mid), flat(&k));
            for i in 0..m.len() {
                m[i] += b[i];
            }
        }
    }
    let h6 = dt / 6.0;
    let mut out = [F::splat(0.0); M];
    {
        let (xs, a, bc, d) = (flat(x), flat(k1), flat(&mid), flat(&k));
        let o = flat_mut(&mut out);
        for i in 0..o.len() {
            o[i] = xs[i] + (a[i] + bc[i] * 2.0 + d[i]) * h6;
        }
    }
    out
}

#[inline(always)]
fn axpy_lanes<const N: usize, const M: usize>(x: &[F<N>; M], a: f64, k: &[F<N>; M]) -> [F<N>; M] {
    let mut out = [F::splat(0.0); M];
    {
        let (xs, ks) = (flat(x), flat(k));
        let o = flat_mut(&mut out);
        for i in 0..o.len() {
            o[i] = xs[i] + ks[i] * a;
        }
    }
    out
}

#[inline(always)]
fn axpy<T, const M: usize>(x: &[T; M], a: f64, k: &[T; M]) -> [T; M]
where
    T: Copy + Add<Output = T> + Mul<f64, Output = T>,
{
    let mut out = *x;
    for i in 0..M {
        out[i] = x[i] + k[i] * a;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ẋ = −t x², y' = cos(t) y: smooth, time-varying, nonlinear; known solutions.
    fn error_at_one(n: usize) -> f64 {
        let dt = 1.0 / n as f64;
        let mut x = [1.0, 1.0];
        let f = |t: f64, x: &[f64; 2]| [-t * x[0] * x[0], t.cos() * x[1]];
        for k in 0..n {
            x = rk4_step(&f, k as f64 * dt, &x, dt);
        }
        let exact = [1.0 / (1.0 + 0.5), 1f64.sin().exp()];
        (x[0] - exact[0]).abs().max((x[1] - exact[1]).abs())
    }

    #[test]
    fn lane_step_is_the_generic_step() {
        let f = |t: f64, x: &[F<2>; 3]| [x[1], -x[0] * F::splat(t.cos()), x[2] * x[0]];
        let x = [F([0.3, -1.0]), F([0.1, 2.0]), F([1.0, 0.5])];
        let k1 = f(0.2, &x);
        let a = rk4_step_lanes(&f, 0.2, &x, &k1, 0.01);
        let b = rk4_step_from(&f, 0.2, &x, &k1, 0.01);
        for i in 0..3 {
            for k in 0..2 {
                assert_eq!(a[i].0[k].to_bits(), b[i].0[k].to_bits());
            }
        }
    }

    #[test]
    fn converges_at_fourth_order() {
        let errs: Vec<f64> = [10, 20, 40, 80].iter().map(|&n| error_at_one(n)).collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 4.0).abs() < 0.15, "observed order {order} from {errs:?}");
        }
    }
}
