//! Classic fixed-step fourth-order Runge–Kutta (SPEC §9) on fixed-size states of
//! any element type that adds and scales (`f64`, or lanes of several runs).

use std::ops::{Add, Mul};

/// A right-hand side `ẋ = f(t, x)`. (A trait rather than a closure, so that the
/// closed loop's stage inlines into code compiled for wider vector units.)
pub trait System<T, const M: usize> {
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
    fn converges_at_fourth_order() {
        let errs: Vec<f64> = [10, 20, 40, 80].iter().map(|&n| error_at_one(n)).collect();
        for w in errs.windows(2) {
            let order = (w[0] / w[1]).log2();
            assert!((order - 4.0).abs() < 0.15, "observed order {order} from {errs:?}");
        }
    }
}
