//! Classic fixed-step fourth-order Runge–Kutta (SPEC §9) on fixed-size states.

/// One RK4 step from `(t, x)` whose first stage `k1 = f(t, x)` is already known
/// (the closed loop takes its recorded signals from that stage). Stages are at
/// `t`, `t + dt/2`, `t + dt/2`, `t + dt`.
#[inline(always)]
pub fn rk4_step_from<const N: usize, F>(f: &mut F, t: f64, x: &[f64; N], k1: &[f64; N], dt: f64) -> [f64; N]
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
{
    let h2 = 0.5 * dt;
    let k2 = f(t + h2, &axpy(x, h2, k1));
    let k3 = f(t + h2, &axpy(x, h2, &k2));
    let k4 = f(t + dt, &axpy(x, dt, &k3));
    let h6 = dt / 6.0;
    let mut out = *x;
    for i in 0..N {
        out[i] += h6 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    out
}

/// One RK4 step from `(t, x)`.
#[inline(always)]
pub fn rk4_step<const N: usize, F>(f: &mut F, t: f64, x: &[f64; N], dt: f64) -> [f64; N]
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
{
    let k1 = f(t, x);
    rk4_step_from(f, t, x, &k1, dt)
}

#[inline(always)]
fn axpy<const N: usize>(x: &[f64; N], a: f64, k: &[f64; N]) -> [f64; N] {
    let mut out = *x;
    for i in 0..N {
        out[i] += a * k[i];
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
        let mut f = |t: f64, x: &[f64; 2]| [-t * x[0] * x[0], t.cos() * x[1]];
        for k in 0..n {
            x = rk4_step(&mut f, k as f64 * dt, &x, dt);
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
