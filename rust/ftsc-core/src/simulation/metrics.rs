//! Run metrics of docs/semantics.md §12, accumulated online while the run goes, so that a batch
//! needs no trajectory in memory.
//!
//! Integrals use the trapezoid rule on the recorded grid; the chattering index sums
//! `|U_{k+1} − U_k|` over every integration step. Overshoot and settling time are
//! step-response metrics: measured against the final set-point of a set-point
//! reference (kinds `constant` and `step`), the other tracking metrics against the
//! reference itself.

use crate::numerics::lanes::F;

/// Tracking channels, in this order in every per-channel array.
pub const CHANNELS: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];
/// Control channels.
pub const CONTROLS: [&str; 6] = ["Ux", "Uy", "Uz", "tau_x", "tau_y", "tau_z"];
/// Width of the settling band, as a fraction of the step.
pub const SETTLING_BAND: f64 = 0.02;

/// The metrics of one run (docs/semantics.md §12): one value per tracking
/// channel of [`CHANNELS`], or for `effort` and `chattering` per control channel
/// of [`CONTROLS`]. Errors are of the true output, never the measured one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// ∫|e| dt
    pub iae: [f64; 6],
    /// ∫e² dt
    pub ise: [f64; 6],
    /// ∫t|e| dt
    pub itae: [f64; 6],
    /// e at the last recorded sample (signed)
    pub final_error: [f64; 6],
    /// max(0, max sign(step)·(y − y_set)): how far past its final set-point the
    /// channel went (its units); NaN for channels without a step
    pub overshoot: [f64; 6],
    /// Time of the last recorded sample with |y − y_set| > 2 % |step| (0 if none);
    /// NaN if the final sample is outside the band or the channel has no step
    pub settling_time: [f64; 6],
    /// ∫U² dt over (Ux, Uy, Uz, τx, τy, τz)
    pub effort: [f64; 6],
    /// Σ_k |U_{k+1} − U_k| over every step
    pub chattering: [f64; 6],
}

impl Metrics {
    /// The metrics' names, in field order (as the Python front and the schema
    /// spell them).
    pub const NAMES: [&'static str; 8] =
        ["IAE", "ISE", "ITAE", "final_error", "overshoot", "settling_time", "effort", "chattering"];

    /// `(name, values)` of every metric, in [`Metrics::NAMES`] order.
    pub fn arrays(&self) -> [(&'static str, [f64; 6]); 8] {
        [
            ("IAE", self.iae),
            ("ISE", self.ise),
            ("ITAE", self.itae),
            ("final_error", self.final_error),
            ("overshoot", self.overshoot),
            ("settling_time", self.settling_time),
            ("effort", self.effort),
            ("chattering", self.chattering),
        ]
    }
}

/// Online accumulator of [`Metrics`] over `N` lanes (struct of arrays, so that a
/// block of runs updates all its lanes with vector operations; lane `k` gets the
/// same bits as an accumulator of that lane alone).
#[derive(Clone, Debug)]
pub struct MetricsAccumulator<const N: usize> {
    /// Step size `set-point − initial` per channel; NaN where there is no step.
    step: [F<N>; 6],
    /// The final set-point `y_set` per channel (NaN where there is none).
    set_point: [F<N>; 6],
    /// 2 % of |step|.
    band: [F<N>; 6],
    /// `signum(step)` (NaN where there is no step).
    step_sign: [F<N>; 6],
    has_prev: bool,
    prev_t: f64,
    prev_e: [F<N>; 6],
    prev_u: [F<N>; 6],
    has_prev_step: bool,
    prev_step_u: [F<N>; 6],
    iae: [F<N>; 6],
    ise: [F<N>; 6],
    itae: [F<N>; 6],
    effort: [F<N>; 6],
    chattering: [F<N>; 6],
    final_error: [F<N>; 6],
    peak: [F<N>; 6],
    last_outside: [F<N>; 6],
    /// `|y − y_set|` at the last sample.
    final_offset: [F<N>; 6],
}

impl<const N: usize> MetricsAccumulator<N> {
    /// `step[c]` is the size of the step channel `c` is asked to make (NaN if none,
    /// or if it is zero), `set_point[c]` the value it is asked to settle at.
    pub fn new(step: [F<N>; 6], set_point: [F<N>; 6]) -> Self {
        let step = step.map(|s| s.map(|x| if x == 0.0 { f64::NAN } else { x }));
        let zero = [F::splat(0.0); 6];
        Self {
            band: step.map(|s| s.abs() * SETTLING_BAND),
            step_sign: step.map(|s| s.map(f64::signum)),
            step,
            set_point,
            has_prev: false,
            prev_t: 0.0,
            prev_e: zero,
            prev_u: zero,
            has_prev_step: false,
            prev_step_u: zero,
            iae: zero,
            ise: zero,
            itae: zero,
            effort: zero,
            chattering: zero,
            final_error: [F::splat(f64::NAN); 6],
            peak: zero,
            last_outside: zero,
            final_offset: [F::splat(f64::NAN); 6],
        }
    }

    /// A recorded sample at time `t`: tracking errors `e` (against the reference),
    /// outputs `y` (position and attitude) and controls `u`.
    #[inline(always)]
    pub fn sample(&mut self, t: f64, e: &[F<N>; 6], y: &[F<N>; 6], u: &[F<N>; 6]) {
        if self.has_prev {
            let (t0, e0, u0) = (self.prev_t, &self.prev_e, &self.prev_u);
            let h = 0.5 * (t - t0);
            for c in 0..6 {
                let (a0, a1) = (e0[c].abs(), e[c].abs());
                self.iae[c] += (a0 + a1) * h;
                self.ise[c] += (e0[c] * e0[c] + e[c] * e[c]) * h;
                self.itae[c] += (a0 * t0 + a1 * t) * h;
                self.effort[c] += (u0[c] * u0[c] + u[c] * u[c]) * h;
            }
        }
        let tt = F::splat(t);
        for c in 0..6 {
            // NaN steps give NaN products, which `max` and the compare ignore
            let offset = y[c] - self.set_point[c];
            let signed = offset * self.step_sign[c];
            self.peak[c] = self.peak[c].max(signed);
            let outside = offset.abs().cmp(self.band[c], |a, b| a > b);
            self.last_outside[c] = outside.select(tt, self.last_outside[c]);
            self.final_offset[c] = offset.abs();
        }
        self.final_error = *e;
        self.has_prev = true;
        self.prev_t = t;
        self.prev_e = *e;
        self.prev_u = *u;
    }

    /// The controls at the start of every integration step (and at the end).
    #[inline(always)]
    pub fn step_control(&mut self, u: &[F<N>; 6]) {
        if self.has_prev_step {
            for c in 0..6 {
                self.chattering[c] += (u[c] - self.prev_step_u[c]).abs();
            }
        }
        self.has_prev_step = true;
        self.prev_step_u = *u;
    }

    /// The metrics of lane `k`.
    pub fn finish(&self, k: usize) -> Metrics {
        let l = |x: &[F<N>; 6]| x.map(|v| v.0[k]);
        let mut m = Metrics {
            iae: l(&self.iae),
            ise: l(&self.ise),
            itae: l(&self.itae),
            final_error: l(&self.final_error),
            overshoot: [0.0; 6],
            settling_time: [0.0; 6],
            effort: l(&self.effort),
            chattering: l(&self.chattering),
        };
        for c in 0..6 {
            let step = self.step[c].0[k];
            if step.is_finite() {
                m.overshoot[c] = self.peak[c].0[k];
                let outside = self.final_offset[c].0[k] > self.band[c].0[k];
                m.settling_time[c] = if outside { f64::NAN } else { self.last_outside[c].0[k] };
            } else {
                m.overshoot[c] = f64::NAN;
                m.settling_time[c] = f64::NAN;
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_error_integrals() {
        // e(t) = e^(−t) on [0, 5], fine grid: IAE = 1 − e^−5, ISE = (1 − e^−10)/2
        let n = 50_000;
        let dt = 5.0 / n as f64;
        let mut acc =
            MetricsAccumulator::new([-1.0, f64::NAN, 0.0, f64::NAN, f64::NAN, f64::NAN].map(|x| F([x])), [F([0.0]); 6]);
        for k in 0..=n {
            let t = k as f64 * dt;
            let e = [F([(-t).exp()]); 6];
            acc.sample(t, &e, &e, &e);
            acc.step_control(&e);
        }
        let m = acc.finish(0);
        let t5 = (-5f64).exp();
        assert!((m.iae[0] - (1.0 - t5)).abs() < 1e-8);
        assert!((m.ise[0] - 0.5 * (1.0 - t5 * t5)).abs() < 1e-8);
        assert!((m.itae[0] - (1.0 - 6.0 * t5)).abs() < 1e-8);
        assert!((m.effort[1] - 0.5 * (1.0 - t5 * t5)).abs() < 1e-8);
        assert!((m.chattering[2] - (1.0 - t5)).abs() < 1e-12);
        // a step of −1 (from 1 down to 0): e = y − ref > 0 never goes past the reference
        assert_eq!(m.overshoot[0], 0.0);
        // last time e > 0.02: t = ln 50
        assert!((m.settling_time[0] - 50f64.ln()).abs() < dt);
        assert!(m.overshoot[1].is_nan() && m.settling_time[2].is_nan());
    }

    #[test]
    fn overshoot_and_unsettled_final_sample() {
        let mut acc = MetricsAccumulator::new([F([2.0]); 6], [F([0.0]); 6]);
        for (t, e) in [(0.0, -2.0), (1.0, 0.3), (2.0, -0.01), (3.0, 0.01)] {
            acc.sample(t, &[F([e]); 6], &[F([e]); 6], &[F([0.0]); 6]);
        }
        let m = acc.finish(0);
        assert_eq!(m.overshoot[0], 0.3);
        assert_eq!(m.settling_time[0], 1.0);
        acc.sample(4.0, &[F([0.5]); 6], &[F([0.5]); 6], &[F([0.0]); 6]);
        assert!(acc.finish(0).settling_time[0].is_nan());
    }

    #[test]
    fn step_response_metrics_follow_the_set_point_not_a_moving_reference() {
        // a smoothed step from 0 to 1: the reference lags the set-point, the output
        // rises to 1.03 at t = 2 and stays at 1.0 from t = 4; tracking error against the
        // reference is small throughout, but the step response settles at t = 3
        let mut acc = MetricsAccumulator::new([F([1.0]); 6], [F([1.0]); 6]);
        let samples = [(0.0, 0.0, 0.0), (1.0, 0.5, 0.6), (2.0, 1.03, 0.9), (3.0, 1.021, 1.0), (4.0, 1.0, 1.0)];
        for (t, y, r) in samples {
            acc.sample(t, &[F([y - r]); 6], &[F([y]); 6], &[F([0.0]); 6]);
        }
        let m = acc.finish(0);
        assert!((m.overshoot[0] - 0.03).abs() < 1e-15, "{}", m.overshoot[0]);
        assert_eq!(m.settling_time[0], 3.0);
        assert_eq!(m.final_error[0], 0.0);
        // the tracking integrals use e = y − r: ∫|e| by trapezoids
        let iae = 0.5 * (0.0 + 0.1) + 0.5 * (0.1 + 0.13) + 0.5 * (0.13 + 0.021) + 0.5 * (0.021 + 0.0);
        assert!((m.iae[0] - iae).abs() < 1e-12, "{} vs {iae}", m.iae[0]);
    }
}
