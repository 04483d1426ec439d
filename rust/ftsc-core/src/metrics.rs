//! Run metrics of SPEC §12, accumulated online while the run goes, so that a batch
//! needs no trajectory in memory.
//!
//! Integrals use the trapezoid rule on the recorded grid; the chattering index sums
//! `|U_{k+1} − U_k|` over every integration step.

/// Tracking channels, in this order in every per-channel array.
pub const CHANNELS: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];
/// Control channels.
pub const CONTROLS: [&str; 6] = ["Ux", "Uy", "Uz", "tau_x", "tau_y", "tau_z"];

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
    /// max(0, max sign(step)·e): how far past the reference the channel went (its
    /// units); NaN for channels without a step reference
    pub overshoot: [f64; 6],
    /// Time of the last recorded sample with |e| > 2 % |step| (0 if none); NaN if
    /// the final sample is outside the band or the channel has no step reference
    pub settling_time: [f64; 6],
    /// ∫U² dt over (Ux, Uy, Uz, τx, τy, τz)
    pub effort: [f64; 6],
    /// Σ_k |U_{k+1} − U_k| over every step
    pub chattering: [f64; 6],
}

impl Metrics {
    pub const NAMES: [&'static str; 8] =
        ["IAE", "ISE", "ITAE", "final_error", "overshoot", "settling_time", "effort", "chattering"];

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

#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    /// Step size `reference − initial` per channel; NaN where there is no step.
    step: [f64; 6],
    prev: Option<(f64, [f64; 6], [f64; 6])>,
    prev_step_u: Option<[f64; 6]>,
    m: Metrics,
    peak: [f64; 6],
    last_outside: [f64; 6],
}

impl MetricsAccumulator {
    /// `step[k]` is the size of the step the channel is asked to make (NaN if none,
    /// or if it is zero).
    pub fn new(step: [f64; 6]) -> Self {
        let step = step.map(|s| if s == 0.0 { f64::NAN } else { s });
        Self {
            step,
            prev: None,
            prev_step_u: None,
            m: Metrics {
                iae: [0.0; 6],
                ise: [0.0; 6],
                itae: [0.0; 6],
                final_error: [f64::NAN; 6],
                overshoot: [0.0; 6],
                settling_time: [0.0; 6],
                effort: [0.0; 6],
                chattering: [0.0; 6],
            },
            peak: [0.0; 6],
            last_outside: [0.0; 6],
        }
    }

    /// A recorded sample at time `t`: errors `e` and controls `u`.
    #[inline]
    pub fn sample(&mut self, t: f64, e: &[f64; 6], u: &[f64; 6]) {
        if let Some((t0, e0, u0)) = self.prev {
            let h = 0.5 * (t - t0);
            for k in 0..6 {
                self.m.iae[k] += h * (e0[k].abs() + e[k].abs());
                self.m.ise[k] += h * (e0[k] * e0[k] + e[k] * e[k]);
                self.m.itae[k] += h * (t0 * e0[k].abs() + t * e[k].abs());
                self.m.effort[k] += h * (u0[k] * u0[k] + u[k] * u[k]);
            }
        }
        for k in 0..6 {
            let step = self.step[k];
            if step.is_finite() {
                self.peak[k] = self.peak[k].max(step.signum() * e[k]);
                if e[k].abs() > 0.02 * step.abs() {
                    self.last_outside[k] = t;
                }
            }
        }
        self.m.final_error = *e;
        self.prev = Some((t, *e, *u));
    }

    /// The controls at the start of every integration step (and at the end).
    #[inline]
    pub fn step_control(&mut self, u: &[f64; 6]) {
        if let Some(u0) = self.prev_step_u {
            for k in 0..6 {
                self.m.chattering[k] += (u[k] - u0[k]).abs();
            }
        }
        self.prev_step_u = Some(*u);
    }

    pub fn finish(&self) -> Metrics {
        let mut m = self.m;
        for k in 0..6 {
            let step = self.step[k];
            if step.is_finite() {
                m.overshoot[k] = self.peak[k];
                let outside = m.final_error[k].abs() > 0.02 * step.abs();
                m.settling_time[k] = if outside { f64::NAN } else { self.last_outside[k] };
            } else {
                m.overshoot[k] = f64::NAN;
                m.settling_time[k] = f64::NAN;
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
        let mut acc = MetricsAccumulator::new([-1.0, f64::NAN, 0.0, f64::NAN, f64::NAN, f64::NAN]);
        for k in 0..=n {
            let t = k as f64 * dt;
            let e = (-t).exp();
            acc.sample(t, &[e; 6], &[e; 6]);
            acc.step_control(&[e; 6]);
        }
        let m = acc.finish();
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
        let mut acc = MetricsAccumulator::new([2.0; 6]);
        for (t, e) in [(0.0, -2.0), (1.0, 0.3), (2.0, -0.01), (3.0, 0.01)] {
            acc.sample(t, &[e; 6], &[0.0; 6]);
        }
        let m = acc.finish();
        assert_eq!(m.overshoot[0], 0.3);
        assert_eq!(m.settling_time[0], 1.0);
        acc.sample(4.0, &[0.5; 6], &[0.0; 6]);
        assert!(acc.finish().settling_time[0].is_nan());
    }
}
