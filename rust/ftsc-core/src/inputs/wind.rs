//! Exogenous inputs of a run: wind (mean + sinusoid gusts + Dryden turbulence) and
//! band-limited random accelerations added to `d(t)`. Equations, units, frames and
//! sources in `docs/wind.md`.
//!
//! # Dryden turbulence
//!
//! MIL-F-8785C (1980) §3.7.3 / MIL-HDBK-1797 (1997) Appendix A §4.9.2, low-altitude
//! forms (10 ft ≤ h ≤ 1000 ft), with `h` in feet internally:
//!
//! * `σ_w = 0.1 W20` (W20 = 15, 30, 45 kt for light, moderate, severe),
//!   `σ_u = σ_v = σ_w / (0.177 + 0.000823 h)^0.4`;
//! * `L_w = h`, `L_u = L_v = h / (0.177 + 0.000823 h)^1.2`;
//! * `H_u(s) = σ_u sqrt(2 L_u / (π V)) / (1 + (L_u/V) s)`,
//!   `H_v(s) = σ_v sqrt(L_v / (π V)) (1 + √3 (L_v/V) s) / (1 + (L_v/V) s)²`, same form for `w`.
//!
//! **PSD convention**: one-sided, per rad/s, `ω ∈ [0, ∞)`: `Φ(ω) = |H(iω)|²` for a
//! unit one-sided white input, so `∫₀^∞ Φ(ω) dω = σ²`:
//! `Φ_u(ω) = σ_u² (2L_u/(πV)) / (1 + (L_uω/V)²)`,
//! `Φ_v(ω) = σ_v² (L_v/(πV)) (1 + 3(L_vω/V)²) / (1 + (L_vω/V)²)²` (`Dryden::psd`, in the tests).
//! Autocovariances (`Dryden::autocovariance`, in the tests): `R_u(τ) = σ_u² e^{−V|τ|/L_u}`,
//! `R_v(τ) = σ_v² (1 − V|τ|/(2L_v)) e^{−V|τ|/L_v}`.
//!
//! **Frame**: `u` along the horizontal mean wind (world `x` when the horizontal
//! mean is zero), `v` horizontal, 90° to the left of `u` (`z × u`), `w` vertical,
//! up (world `z` is up). `V` is `turbulence.airspeed`, or when that is 0 the
//! horizontal mean wind speed, at least 1 m/s.
//!
//! # Discretisation
//!
//! Each filter is a stable state space `ẋ = A x + B n` driven by continuous white
//! noise, sampled exactly every `T_s`: `x_{i+1} = A_d x_i + L n_i`, `A_d = e^{A T_s}`,
//! `L Lᵀ = ∫₀^{T_s} e^{As} B Bᵀ e^{Aᵀs} ds`, `n_i ~ N(0, I)`, from `x_0` drawn from
//! the stationary covariance: the samples have exactly the continuous
//! autocovariance at the sample instants, with no transient. States are scaled so
//! that the stationary covariance is `I` (then `x_0 = n_0`); `A_d` and `L` are
//! closed forms ([`first_order`], [`second_order`], checked against Van Loan's
//! matrix exponential in the tests). Between samples the outputs are interpolated
//! linearly. `T_s` is `sample_period` rounded to whole steps of `dt` (at least one),
//! the same on every lane.
//!
//! # Random streams
//!
//! Lane `l` draws `rng::normal(seeds[l], 0, stream, k)` (pairs of them, through
//! [`crate::numerics::rng::Stream`]): the bits depend on the seed only, not on `N` or the lane's
//! position. Sample `i` of a one-state filter uses normal `i` of its stream, of a
//! two-state filter normals `2i` and `2i + 1`; sample 0 is the stationary start.
//! Streams: [`STREAM_TURBULENCE`] (u, v, w), [`STREAM_RANDOM`] (x, y, z, φ, θ, ψ);
//! [`STREAM_SENSORS`] and up are reserved for sensor noise.

use crate::numerics::lanes::{gather, F};
use crate::numerics::math;
use crate::numerics::rng::{normal_pair_lanes, Stream};
use crate::scenario::{Intensity, RandomDisturbanceSpec, Scenario, TurbulenceSpec, WindSpec};

/// Streams of the Dryden components u, v, w.
pub const STREAM_TURBULENCE: [u64; 3] = [1, 2, 3];
/// Streams of the random disturbance channels x, y, z, φ, θ, ψ.
pub const STREAM_RANDOM: [u64; 6] = [11, 12, 13, 14, 15, 16];
/// First stream reserved for sensor noise (1000, 1001, …).
pub const STREAM_SENSORS: u64 = 1000;

const FOOT: f64 = 0.3048;
const KNOT: f64 = 1852.0 / 3600.0;

/// Dryden parameters of one run (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dryden {
    /// `σ_u, σ_v, σ_w` (m/s).
    pub sigma: [f64; 3],
    /// `L_u, L_v, L_w` (m).
    pub length: [f64; 3],
    /// `V` (m/s).
    pub airspeed: f64,
    /// `(cos χ, sin χ)`: the horizontal direction of `u` in the world frame.
    pub direction: [f64; 2],
}

impl Dryden {
    /// `None` for `intensity = "none"`.
    pub fn new(spec: &TurbulenceSpec, mean: &[f64; 3]) -> Option<Self> {
        let w20_kt = match spec.intensity {
            Intensity::None => return None,
            Intensity::Light => 15.0,
            Intensity::Moderate => 30.0,
            Intensity::Severe => 45.0,
        };
        let sigma_w = 0.1 * w20_kt * KNOT;
        let h = spec.altitude / FOOT;
        let f = 0.177 + 0.000823 * h;
        let ln_f = math::ln(f);
        let sigma_uv = sigma_w / math::exp(0.4 * ln_f);
        let l_uv = h / math::exp(1.2 * ln_f) * FOOT;
        let l_w = h * FOOT;
        let horizontal = math::sqrt(mean[0] * mean[0] + mean[1] * mean[1]);
        let airspeed = if spec.airspeed > 0.0 { spec.airspeed } else { horizontal.max(1.0) };
        let direction = if horizontal > 0.0 { [mean[0] / horizontal, mean[1] / horizontal] } else { [1.0, 0.0] };
        Some(Self { sigma: [sigma_uv, sigma_uv, sigma_w], length: [l_uv, l_uv, l_w], airspeed, direction })
    }

    /// `V / L` of component `c` (rad/s): the filter's pole.
    pub fn pole(&self, c: usize) -> f64 {
        self.airspeed / self.length[c]
    }

    #[cfg(test)]
    /// One-sided PSD of component `c` (0 = u, 1 = v, 2 = w) at `omega` (rad/s), in
    /// (m/s)² per rad/s: `∫₀^∞ psd dω = σ²`.
    pub fn psd(&self, c: usize, omega: f64) -> f64 {
        let (s, l, v) = (self.sigma[c], self.length[c], self.airspeed);
        let y2 = (l * omega / v) * (l * omega / v);
        if c == 0 {
            s * s * 2.0 * l / (std::f64::consts::PI * v) / (1.0 + y2)
        } else {
            s * s * l / (std::f64::consts::PI * v) * (1.0 + 3.0 * y2) / ((1.0 + y2) * (1.0 + y2))
        }
    }

    #[cfg(test)]
    /// Autocovariance of component `c` at lag `tau` (s), (m/s)².
    pub fn autocovariance(&self, c: usize, tau: f64) -> f64 {
        let x = self.pole(c) * tau.abs();
        let s2 = self.sigma[c] * self.sigma[c];
        if c == 0 {
            s2 * math::exp(-x)
        } else {
            s2 * (1.0 - 0.5 * x) * math::exp(-x)
        }
    }
}

/// Exact discretisation of `ẋ = −a x + sqrt(2a) n` (unit stationary variance) over
/// `T` with `x = a T`: `(ρ, q)`, `x_{i+1} = ρ x_i + q n_i`, `ρ = e^{−x}`,
/// `q = sqrt(1 − e^{−2x})`.
pub fn first_order(x: f64) -> (f64, f64) {
    (math::exp(-x), math::sqrt(-math::expm1(-2.0 * x)))
}

/// `j_k(x) = ∫₀^x u^k e^{−2u} du`, k = 0, 1, 2, without cancellation.
fn moments(x: f64) -> [f64; 3] {
    if x < 0.5 {
        // Σ_m (−2)^m x^{m+k+1} / (m! (m+k+1)): alternating, terms fall from the first
        let mut out = [0.0; 3];
        for (k, o) in out.iter_mut().enumerate() {
            let mut term = x; // x^{k+1}
            for _ in 0..k {
                term *= x;
            }
            let mut sum = 0.0;
            for m in 0..40 {
                sum += term / ((m + k + 1) as f64);
                term *= -2.0 * x / ((m + 1) as f64);
            }
            *o = sum;
        }
        out
    } else {
        let e = math::exp(-2.0 * x);
        [
            -0.5 * math::expm1(-2.0 * x),
            0.25 * (1.0 - e * (1.0 + 2.0 * x)),
            0.25 * (1.0 - e * (1.0 + 2.0 * x + 2.0 * x * x)),
        ]
    }
}

/// Exact discretisation of the Dryden v/w filter (double pole at `−a`) over `T`,
/// with `x = a T`, in the state basis where the stationary covariance is `I`:
/// `ẋ = a [[0, 1], [−1, −2]] x + [0, 2√a]ᵀ n`, output
/// `y = σ (x₁/2 + (√3/2) x₂)`. Returns `A_d` (row-major) and the lower Cholesky
/// factor `[L₁₁, L₂₁, L₂₂]` of the noise covariance
/// `Q = 4 [[j₂, j₁ − j₂], [j₁ − j₂, j₀ − 2j₁ + j₂]]`, `j_k = ∫₀^x u^k e^{−2u} du`.
pub fn second_order(x: f64) -> ([f64; 4], [f64; 3]) {
    let e = math::exp(-x);
    let ad = [e * (1.0 + x), e * x, -(e * x), e * (1.0 - x)];
    let [j0, j1, j2] = moments(x);
    let (q11, q12, q22) = (4.0 * j2, 4.0 * (j1 - j2), 4.0 * ((j0 - 2.0 * j1) + j2));
    let l11 = math::sqrt(q11);
    let l21 = q12 / l11;
    let l22 = math::sqrt((q22 - l21 * l21).max(0.0));
    (ad, [l11, l21, l22])
}

/// `round(period / dt)` steps, at least one.
fn steps_per_sample(period: f64, dt: f64) -> u64 {
    ((period / dt).round() as u64).max(1)
}

/// Samples of a `C`-output process at every `every` steps and their linear
/// interpolation at the two ends of a step.
#[derive(Clone, Debug)]
struct Grid<const N: usize, const C: usize> {
    every: u64,
    /// index of `next`
    index: u64,
    prev: [F<N>; C],
    next: [F<N>; C],
    /// `k / every` and `k % every` of the step expected next, `k = ahead`
    /// (steps come one after the other: no integer division per step)
    ahead: u64,
    quotient: u64,
    remainder: u64,
}

impl<const N: usize, const C: usize> Grid<N, C> {
    fn new(every: u64, first: [F<N>; C]) -> Self {
        Self { every, index: 0, prev: first, next: first, ahead: 0, quotient: 0, remainder: 0 }
    }

    /// The interpolated outputs at the start and the end of step `k`.
    #[inline(always)]
    fn window(&mut self, k: u64, mut sample: impl FnMut(u64) -> [F<N>; C]) -> ([F<N>; C], [F<N>; C]) {
        let (j, r) = if k == self.ahead { (self.quotient, self.remainder) } else { (k / self.every, k % self.every) };
        (self.ahead, self.quotient, self.remainder) =
            if r + 1 == self.every { (k + 1, j + 1, 0) } else { (k + 1, j, r + 1) };
        assert!(self.index <= j + 1, "Exogenous::step: steps must come in increasing order");
        while self.index < j + 1 {
            self.prev = self.next;
            self.index += 1;
            self.next = sample(self.index);
        }
        if self.every == 1 {
            return (self.prev, self.next);
        }
        // weights r/n, exact 0 and 1 at the samples, so both sides of a sample agree
        let n = self.every as f64;
        let (a0, b0) = ((self.every - r) as f64 / n, r as f64 / n);
        let (a1, b1) = ((self.every - r - 1) as f64 / n, (r + 1) as f64 / n);
        let mut start = self.prev;
        let mut end = self.prev;
        for i in 0..C {
            start[i] = self.prev[i] * a0 + self.next[i] * b0;
            end[i] = self.prev[i] * a1 + self.next[i] * b1;
        }
        (start, end)
    }
}

/// The three Dryden filters of `N` lanes, output in the world frame.
#[derive(Clone, Debug)]
struct Turbulence<const N: usize> {
    streams: [[Stream; N]; 3],
    rho_u: F<N>,
    q_u: F<N>,
    ad: [[F<N>; 4]; 2],
    l: [[F<N>; 3]; 2],
    sigma_u: F<N>,
    /// `σ/2`, `σ √3/2` for v and w
    c: [[F<N>; 2]; 2],
    cos: F<N>,
    sin: F<N>,
    x_u: F<N>,
    x_vw: [[F<N>; 2]; 2],
    spare_u: F<N>,
}

impl<const N: usize> Turbulence<N> {
    fn new(p: &[Dryden; N], seeds: &[u64; N], ts: f64) -> Self {
        let streams = STREAM_TURBULENCE.map(|s| std::array::from_fn(|l| Stream::new(seeds[l], 0, s)));
        let u: [(f64, f64); N] = std::array::from_fn(|l| first_order(p[l].pole(0) * ts));
        let vw: [[([f64; 4], [f64; 3]); N]; 2] =
            [1, 2].map(|c| std::array::from_fn(|l| second_order(p[l].pole(c) * ts)));
        let half_sqrt3 = 0.5 * math::sqrt(3.0);
        Self {
            streams,
            rho_u: gather(&u, |u| u.0),
            q_u: gather(&u, |u| u.1),
            ad: std::array::from_fn(|c| std::array::from_fn(|i| gather(&vw[c], |d| d.0[i]))),
            l: std::array::from_fn(|c| std::array::from_fn(|i| gather(&vw[c], |d| d.1[i]))),
            sigma_u: gather(p, |p| p.sigma[0]),
            c: std::array::from_fn(|c| {
                [gather(p, |p| 0.5 * p.sigma[c + 1]), gather(p, |p| half_sqrt3 * p.sigma[c + 1])]
            }),
            cos: gather(p, |p| p.direction[0]),
            sin: gather(p, |p| p.direction[1]),
            x_u: F::splat(0.0),
            x_vw: [[F::splat(0.0); 2]; 2],
            spare_u: F::splat(0.0),
        }
    }

    /// Sample `i` (in order from 0) in the world frame.
    #[inline(always)]
    fn sample(&mut self, i: u64) -> [F<N>; 3] {
        let n_u = if i & 1 == 0 {
            let (a, b) = normal_pair_lanes(&self.streams[0], i >> 1);
            self.spare_u = b;
            a
        } else {
            self.spare_u
        };
        self.x_u = if i == 0 { n_u } else { self.rho_u * self.x_u + self.q_u * n_u };
        let mut y = [F::splat(0.0); 2];
        for c in 0..2 {
            let (n1, n2) = normal_pair_lanes(&self.streams[c + 1], i);
            let x = self.x_vw[c];
            self.x_vw[c] = if i == 0 {
                [n1, n2]
            } else {
                let (ad, l) = (&self.ad[c], &self.l[c]);
                [ad[0] * x[0] + ad[1] * x[1] + l[0] * n1, ad[2] * x[0] + ad[3] * x[1] + (l[1] * n1 + l[2] * n2)]
            };
            y[c] = self.c[c][0] * self.x_vw[c][0] + self.c[c][1] * self.x_vw[c][1];
        }
        let (u, v, w) = (self.sigma_u * self.x_u, y[0], y[1]);
        [u * self.cos - v * self.sin, u * self.sin + v * self.cos, w]
    }
}

/// Six first-order Gauss–Markov processes of `N` lanes.
#[derive(Clone, Debug)]
struct GaussMarkov<const N: usize> {
    streams: [[Stream; N]; 6],
    /// channels with a nonzero σ on some lane (the others stay 0, undrawn)
    active: [bool; 6],
    rho: F<N>,
    q: F<N>,
    sigma: [F<N>; 6],
    x: [F<N>; 6],
    spare: [F<N>; 6],
}

impl<const N: usize> GaussMarkov<N> {
    fn new(specs: &[&RandomDisturbanceSpec; N], seeds: &[u64; N], ts: f64) -> Self {
        let d: [(f64, f64); N] = std::array::from_fn(|l| first_order(specs[l].bandwidth * ts));
        Self {
            streams: STREAM_RANDOM.map(|s| std::array::from_fn(|l| Stream::new(seeds[l], 0, s))),
            active: std::array::from_fn(|c| specs.iter().any(|s| s.sigma[c] != 0.0)),
            rho: gather(&d, |d| d.0),
            q: gather(&d, |d| d.1),
            sigma: std::array::from_fn(|c| gather(specs, |s| s.sigma[c])),
            x: [F::splat(0.0); 6],
            spare: [F::splat(0.0); 6],
        }
    }

    #[inline(always)]
    fn sample(&mut self, i: u64) -> [F<N>; 6] {
        let mut y = [F::splat(0.0); 6];
        for c in 0..6 {
            if !self.active[c] {
                continue;
            }
            let n = if i & 1 == 0 {
                let (a, b) = normal_pair_lanes(&self.streams[c], i >> 1);
                self.spare[c] = b;
                a
            } else {
                self.spare[c]
            };
            self.x[c] = if i == 0 { n } else { self.rho * self.x[c] + self.q * n };
            // (+ 0.0 turns the −0 of a zero σ into +0: the same bits as an idle channel)
            y[c] = self.sigma[c] * self.x[c] + 0.0;
        }
        y
    }
}

#[derive(Clone, Copy, Debug)]
struct Gust<const N: usize> {
    amplitude: [F<N>; 3],
    frequency: F<N>,
    phase: F<N>,
    t_on: F<N>,
}

/// The generators of one block of runs: wind and random disturbance.
#[derive(Clone, Debug)]
pub struct Exogenous<const N: usize> {
    dt: f64,
    mean: [F<N>; 3],
    any_mean: bool,
    gusts: Vec<Gust<N>>,
    turbulence: Option<(Turbulence<N>, Grid<N, 3>)>,
    random: Option<(GaussMarkov<N>, Grid<N, 6>)>,
}

impl<const N: usize> Exogenous<N> {
    /// Whether two runs can share a block: the same gust count, turbulence on or
    /// off, random disturbance on or off, and the same sample periods.
    pub fn same_structure(a: (&WindSpec, &RandomDisturbanceSpec), b: (&WindSpec, &RandomDisturbanceSpec)) -> bool {
        let on = |w: &WindSpec| w.turbulence.intensity != Intensity::None;
        a.0.gusts.len() == b.0.gusts.len()
            && on(a.0) == on(b.0)
            && (!on(a.0) || a.0.turbulence.sample_period == b.0.turbulence.sample_period)
            && a.1.is_off() == b.1.is_off()
            && (a.1.is_off() || a.1.sample_period == b.1.sample_period)
    }

    /// The generators of scenarios `scs` (validated, [`Self::same_structure`]).
    pub fn from_scenarios(scs: &[&Scenario; N]) -> Self {
        Self::new(
            &scs.map(|s| &s.wind),
            &scs.map(|s| &s.random_disturbance),
            &scs.map(|s| s.simulation.seed),
            scs[0].simulation.dt,
        )
    }

    /// Lane `l` is the run of `wind[l]`, `random[l]` and `seeds[l]`; the lanes must
    /// have the same structure ([`Self::same_structure`]; panics otherwise). Set-up
    /// draws the stationary start and the first sample of each process.
    pub fn new(wind: &[&WindSpec; N], random: &[&RandomDisturbanceSpec; N], seeds: &[u64; N], dt: f64) -> Self {
        for l in 1..N {
            assert!(
                Self::same_structure((wind[0], random[0]), (wind[l], random[l])),
                "Exogenous::new: lanes 0 and {l} differ in structure (gusts, turbulence, random disturbance, sample periods)"
            );
        }
        // (+ 0.0: a −0 mean is the calm +0)
        let mean = std::array::from_fn(|i| gather(wind, |w| w.mean[i] + 0.0));
        let gusts = (0..wind[0].gusts.len())
            .map(|j| Gust {
                amplitude: std::array::from_fn(|i| gather(wind, |w| w.gusts[j].amplitude[i])),
                frequency: gather(wind, |w| w.gusts[j].frequency),
                phase: gather(wind, |w| w.gusts[j].phase),
                t_on: gather(wind, |w| w.gusts[j].t_on),
            })
            .collect();
        let turbulence = if wind[0].turbulence.intensity != Intensity::None {
            let every = steps_per_sample(wind[0].turbulence.sample_period, dt);
            let p: [Dryden; N] =
                std::array::from_fn(|l| Dryden::new(&wind[l].turbulence, &wind[l].mean).expect("turbulence on"));
            let mut t = Turbulence::new(&p, seeds, every as f64 * dt);
            let first = t.sample(0);
            Some((t, Grid::new(every, first)))
        } else {
            None
        };
        let random = if !random[0].is_off() {
            let period = random[0].sample_period;
            let every = if period > 0.0 { steps_per_sample(period, dt) } else { 1 };
            let mut g = GaussMarkov::new(random, seeds, every as f64 * dt);
            let first = g.sample(0);
            Some((g, Grid::new(every, first)))
        } else {
            None
        };
        Self { dt, mean, any_mean: wind.iter().any(|w| w.mean != [0.0; 3]), gusts, turbulence, random }
    }

    #[cfg(test)]
    /// Steps per turbulence and random-disturbance sample (`None` when off).
    pub fn steps_per_sample(&self) -> (Option<u64>, Option<u64>) {
        (self.turbulence.as_ref().map(|t| t.1.every), self.random.as_ref().map(|r| r.1.every))
    }

    /// False when every lane is calm and has no random disturbance: the closed loop
    /// can skip the generators.
    pub fn is_active(&self) -> bool {
        self.any_mean || !self.gusts.is_empty() || self.turbulence.is_some() || self.random.is_some()
    }

    /// Called once per RK4 step `k = 0, 1, 2, …` in increasing order: the inputs on
    /// `[k dt, (k + 1) dt]`.
    #[inline(always)]
    pub fn step(&mut self, k: u64) -> ExoStep<N> {
        let dt = self.dt;
        // the stage times exactly as the integrator forms them
        let t0 = k as f64 * dt;
        let t = [t0, t0 + 0.5 * dt, t0 + dt];
        let zero3 = [F::splat(0.0); 3];
        let turbulence = self.turbulence.as_mut().map(|(proc, grid)| grid.window(k, |i| proc.sample(i)));
        let random = self.random.as_mut().map(|(proc, grid)| grid.window(k, |i| proc.sample(i)));
        let mut gust = [zero3; 3];
        if !self.gusts.is_empty() {
            for (s, g) in gust.iter_mut().enumerate() {
                *g = gust_sum(&self.gusts, t[s]);
            }
        }
        ExoStep {
            t,
            inv_dt: 1.0 / dt,
            mean: self.mean,
            turbulent: turbulence.is_some(),
            turbulence: turbulence.map_or([zero3; 2], |(a, b)| [a, b]),
            gusty: !self.gusts.is_empty(),
            gust,
            random_on: random.is_some(),
            random: random.map_or([[F::splat(0.0); 6]; 2], |(a, b)| [a, b]),
        }
    }
}

/// `Σ amplitude sin(frequency t + phase)` over the gusts on at `t` (`t ≥ t_on`).
#[inline(always)]
fn gust_sum<const N: usize>(gusts: &[Gust<N>], t: f64) -> [F<N>; 3] {
    let mut g = [F::splat(0.0); 3];
    let tf = F::splat(t);
    for gust in gusts {
        let on = tf.cmp(gust.t_on, |t, on| t >= on);
        if !on.any() {
            continue;
        }
        let s = math::sin_f(gust.frequency * t + gust.phase);
        for i in 0..3 {
            g[i] += on.select(gust.amplitude[i] * s, F::splat(0.0));
        }
    }
    g
}

/// The inputs over one RK4 step (a copy: no reference to the generators).
#[derive(Clone, Copy, Debug)]
pub struct ExoStep<const N: usize> {
    /// stage times `k dt`, `k dt + dt/2`, `k dt + dt`
    t: [f64; 3],
    inv_dt: f64,
    mean: [F<N>; 3],
    turbulent: bool,
    /// turbulence at the start and the end of the step
    turbulence: [[F<N>; 3]; 2],
    gusty: bool,
    /// gust sums at the three stage times
    gust: [[F<N>; 3]; 3],
    random_on: bool,
    random: [[F<N>; 6]; 2],
}

impl<const N: usize> ExoStep<N> {
    /// The steps of `N` one-lane generators side by side, each lane at its own
    /// stage times (lanes of an independent stepper keep their own clocks): the
    /// inputs and the stage times the lanes have alone. The lanes share the
    /// structure (which generators are on) and `dt`.
    pub fn from_lanes(lanes: &[ExoStep<1>; N]) -> (Self, [F<N>; 3]) {
        let l0 = &lanes[0];
        let mut step = ExoStep {
            t: l0.t,
            inv_dt: l0.inv_dt,
            mean: [F::splat(0.0); 3],
            turbulent: l0.turbulent,
            turbulence: [[F::splat(0.0); 3]; 2],
            gusty: l0.gusty,
            gust: [[F::splat(0.0); 3]; 3],
            random_on: l0.random_on,
            random: [[F::splat(0.0); 6]; 2],
        };
        let mut times = [F::splat(0.0); 3];
        for (k, l) in lanes.iter().enumerate() {
            for i in 0..3 {
                times[i].0[k] = l.t[i];
                step.mean[i].0[k] = l.mean[i].0[0];
                for s in 0..3 {
                    step.gust[s][i].0[k] = l.gust[s][i].0[0];
                }
            }
            for e in 0..2 {
                for i in 0..3 {
                    step.turbulence[e][i].0[k] = l.turbulence[e][i].0[0];
                }
                for i in 0..6 {
                    step.random[e][i].0[k] = l.random[e][i].0[0];
                }
            }
        }
        (step, times)
    }

    /// The step's own stage times on every lane.
    #[inline(always)]
    pub fn stage_times_splat(&self) -> [F<N>; 3] {
        self.t.map(F::splat)
    }

    /// Position of `t` in the step that starts at `t0`, in [0, 1], lane by lane.
    #[inline(always)]
    fn fraction(&self, t0: F<N>, t: F<N>) -> F<N> {
        ((t - t0) * self.inv_dt).clamp(F::splat(0.0), F::splat(1.0))
    }

    /// World-frame wind velocity (m/s) at `t` in the step: mean + turbulence
    /// (linear between samples) + gusts (exact at the RK4 stage times; quadratic
    /// through them at other `t`). (The loops call [`Self::wind_lanes`].)
    #[cfg(test)]
    pub fn wind(&self, t: f64) -> [F<N>; 3] {
        self.wind_lanes(&self.stage_times_splat(), F::splat(t))
    }

    /// [`Self::wind`] with each lane at its own time `t` in its step, whose
    /// stage times are `times`.
    #[inline(always)]
    pub fn wind_lanes(&self, times: &[F<N>; 3], t: F<N>) -> [F<N>; 3] {
        let mut w = self.mean;
        if self.turbulent {
            let s = self.fraction(times[0], t);
            let a = 1.0 - s;
            for i in 0..3 {
                w[i] += self.turbulence[0][i] * a + self.turbulence[1][i] * s;
            }
        }
        if self.gusty {
            let s = self.fraction(times[0], t);
            let (l0, l1, l2) = (2.0 * (s - 0.5) * (s - 1.0), 4.0 * s * (1.0 - s), 2.0 * s * (s - 0.5));
            let mut g: [F<N>; 3] =
                std::array::from_fn(|i| self.gust[0][i] * l0 + self.gust[1][i] * l1 + self.gust[2][i] * l2);
            // at a stage time the sum itself (the first stage that matches)
            for stage in (0..3).rev() {
                let at = t.cmp(times[stage], |a, b| a == b);
                for i in 0..3 {
                    g[i] = at.select(self.gust[stage][i], g[i]);
                }
            }
            for i in 0..3 {
                w[i] += g[i];
            }
        }
        w
    }

    /// Random accelerations (m/s², rad/s²) at `t` in the step, to add to `d(t)`.
    #[cfg(test)]
    pub fn random_disturbance(&self, t: f64) -> [F<N>; 6] {
        self.random_disturbance_lanes(&self.stage_times_splat(), F::splat(t))
    }

    /// [`Self::random_disturbance`] with each lane at its own time (as
    /// [`Self::wind_lanes`]).
    #[inline(always)]
    pub fn random_disturbance_lanes(&self, times: &[F<N>; 3], t: F<N>) -> [F<N>; 6] {
        if !self.random_on {
            return [F::splat(0.0); 6];
        }
        let s = self.fraction(times[0], t);
        let a = 1.0 - s;
        std::array::from_fn(|i| self.random[0][i] * a + self.random[1][i] * s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::GustSpec;
    use nalgebra::{Matrix2, Matrix4};

    fn turbulent(intensity: Intensity, altitude: f64, airspeed: f64, sample_period: f64) -> WindSpec {
        WindSpec { turbulence: TurbulenceSpec { intensity, altitude, airspeed, sample_period }, ..Default::default() }
    }

    const CALM_RANDOM: RandomDisturbanceSpec =
        RandomDisturbanceSpec { sigma: [0.0; 6], bandwidth: 10.0, sample_period: 0.0 };

    #[test]
    fn dryden_parameters_follow_mil_f_8785c() {
        let spec =
            TurbulenceSpec { intensity: Intensity::Moderate, altitude: 100.0, airspeed: 0.0, sample_period: 0.01 };
        let p = Dryden::new(&spec, &[3.0, -4.0, 1.0]).unwrap();
        let h = 100.0 / 0.3048;
        let sw = 0.1 * 30.0 * 0.514_444_444_444_444_4;
        let f: f64 = 0.177 + 0.000823 * h;
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
        assert!(close(p.sigma[2], sw) && close(p.sigma[0], sw / f.powf(0.4)) && p.sigma[1] == p.sigma[0]);
        assert!(close(p.length[2], 100.0) && close(p.length[0], h / f.powf(1.2) * 0.3048));
        assert_eq!(p.airspeed, 5.0); // horizontal mean speed
        assert!(close(p.direction[0], 0.6) && close(p.direction[1], -0.8));
        // calm: x axis, V floored at 1 m/s; an explicit airspeed wins
        let q = Dryden::new(&spec, &[0.0; 3]).unwrap();
        assert_eq!((q.airspeed, q.direction), (1.0, [1.0, 0.0]));
        let r = Dryden::new(&TurbulenceSpec { airspeed: 12.0, ..spec }, &[3.0, 4.0, 0.0]).unwrap();
        assert_eq!(r.airspeed, 12.0);
        assert!(Dryden::new(&TurbulenceSpec::default(), &[1.0, 0.0, 0.0]).is_none());
        // the PSD convention: one-sided per rad/s, ∫₀^∞ Φ dω = σ² (ω = (V/L) tan θ)
        for c in 0..3 {
            let n = 200_000;
            let mut integral = 0.0;
            for k in 0..n {
                let theta = (k as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2;
                let w = p.pole(c) * theta.tan();
                integral += p.psd(c, w) * p.pole(c) / (theta.cos() * theta.cos());
            }
            integral *= std::f64::consts::FRAC_PI_2 / n as f64;
            assert!((integral / (p.sigma[c] * p.sigma[c]) - 1.0).abs() < 1e-6, "{c}: {integral}");
            assert!(close(p.autocovariance(c, 0.0), p.sigma[c] * p.sigma[c]));
        }
    }

    /// Van Loan (1978): exp([[−A, BBᵀ], [0, Aᵀ]] T) = [[·, E₁₂], [0, E₂₂]],
    /// A_d = E₂₂ᵀ, Q = A_d E₁₂.
    fn van_loan(a: Matrix2<f64>, bbt: Matrix2<f64>, t: f64) -> (Matrix2<f64>, Matrix2<f64>) {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-a * t));
        m.fixed_view_mut::<2, 2>(0, 2).copy_from(&(bbt * t));
        m.fixed_view_mut::<2, 2>(2, 2).copy_from(&(a.transpose() * t));
        let e = m.exp();
        let ad = e.fixed_view::<2, 2>(2, 2).transpose();
        let q = ad * e.fixed_view::<2, 2>(0, 2);
        (ad, q)
    }

    #[test]
    fn discretisation_is_exact() {
        let a_pole = 0.7;
        let a = Matrix2::new(0.0, a_pole, -a_pole, -2.0 * a_pole);
        let bbt = Matrix2::new(0.0, 0.0, 0.0, 4.0 * a_pole);
        // stationary covariance I: A + Aᵀ + BBᵀ = 0
        assert!((a + a.transpose() + bbt).norm() < 1e-15);
        for &t in &[1e-4, 0.01, 0.3, 0.7142857, 1.0, 3.0, 20.0] {
            let (ad, l) = second_order(a_pole * t);
            let (ad_ref, q_ref) = van_loan(a, bbt, t);
            let ad = Matrix2::new(ad[0], ad[1], ad[2], ad[3]);
            let lm = Matrix2::new(l[0], 0.0, l[1], l[2]);
            let q = lm * lm.transpose();
            assert!((ad - ad_ref).norm() < 1e-12, "T = {t}: {ad} vs {ad_ref}");
            // relative per entry (Q ~ [[T³, T²], [T², T]] for small T)
            for i in 0..2 {
                for j in 0..2 {
                    let scale = (q_ref[(i, i)] * q_ref[(j, j)]).sqrt();
                    assert!((q[(i, j)] - q_ref[(i, j)]).abs() < 1e-10 * scale, "T = {t} Q[{i}{j}] {q} vs {q_ref}");
                }
            }
            // stationarity: A_d Aᵀ_d + Q = I
            assert!((ad * ad.transpose() + q - Matrix2::identity()).norm() < 1e-12);
        }
        // both branches of the moments agree at the switch
        let (lo, hi) = (moments(0.5 - 1e-12), moments(0.5));
        for k in 0..3 {
            assert!((lo[k] - hi[k]).abs() < 1e-11 * hi[k]);
        }
        let (rho, q) = first_order(0.25);
        assert!((rho * rho + q * q - 1.0).abs() < 1e-15 && rho == (-0.25f64).exp());
    }

    /// Runs `n` steps of one lane; the wind at the start of each step (the samples
    /// when a sample is taken every step).
    fn series(wind: &WindSpec, random: &RandomDisturbanceSpec, seed: u64, dt: f64, n: usize) -> Vec<[f64; 9]> {
        let mut g = Exogenous::<1>::new(&[wind], &[random], &[seed], dt);
        (0..n as u64)
            .map(|k| {
                let s = g.step(k);
                let t = k as f64 * dt;
                let (w, r) = (s.wind(t), s.random_disturbance(t));
                [w[0].0[0], w[1].0[0], w[2].0[0], r[0].0[0], r[1].0[0], r[2].0[0], r[3].0[0], r[4].0[0], r[5].0[0]]
            })
            .collect()
    }

    /// 5 standard errors of the sample autocovariance of a stationary series
    /// with autocorrelation `rho(k)`: Bartlett, `Var ĉ ≤ (2/n) Σ_k c_k²`.
    fn tolerance(n: usize, var: f64, rho: impl Fn(usize) -> f64) -> f64 {
        let mut sum = 1.0;
        let mut k = 1;
        loop {
            let r = rho(k);
            sum += 2.0 * r * r;
            if r.abs() < 1e-9 && k > 3 {
                break;
            }
            k += 1;
        }
        5.0 * var * (2.0 * sum / n as f64).sqrt()
    }

    fn autocovariance(x: &[f64], lag: usize) -> f64 {
        let n = x.len() - lag;
        (0..n).map(|i| x[i] * x[i + lag]).sum::<f64>() / n as f64
    }

    #[test]
    fn dryden_variance_autocovariance_and_psd() {
        // altitude 100 m, V = 20 m/s, moderate: V/L_w = 0.2 rad/s, V/L_u = 0.077 rad/s
        let ts = 1.25; // = 1/(4 V/L_w): also the step (a sample every step)
        let wind = turbulent(Intensity::Moderate, 100.0, 20.0, ts);
        let p = Dryden::new(&wind.turbulence, &wind.mean).unwrap();
        let n = 1 << 20;
        let data = series(&wind, &CALM_RANDOM, 2024, ts, n);
        for c in 0..3 {
            let x: Vec<f64> = data.iter().map(|d| d[c]).collect();
            let var = p.sigma[c] * p.sigma[c];
            let rho = |k: usize| p.autocovariance(c, k as f64 * ts) / var;
            let tol = tolerance(n, var, rho);
            for lag in [0usize, 1, 3, 8, 20] {
                let got = autocovariance(&x, lag);
                let want = p.autocovariance(c, lag as f64 * ts);
                assert!((got - want).abs() < tol, "component {c} lag {lag}: {got} vs {want} ± {tol}");
            }
            // Welch: Hann windows of 1024, 50% overlap; one-sided per rad/s,
            // Φ̂ = T |Σ w x e^{−iωnT}|² / (π Σ w²), against the PSD of the samples
            // Φ_d(ω) = (T/π) Σ_k R(kT) e^{−iωkT} (→ Φ as T → 0)
            let m = 1024;
            let win: Vec<f64> =
                (0..m).map(|i| 0.5 - 0.5 * (std::f64::consts::TAU * i as f64 / m as f64).cos()).collect();
            let u: f64 = win.iter().map(|w| w * w).sum();
            for &f in &[0.1, 0.3, 1.0, 2.0] {
                let omega = f * p.pole(2);
                let (cs, sn): (Vec<f64>, Vec<f64>) = (0..m)
                    .map(|i| {
                        let ph = omega * i as f64 * ts;
                        (win[i] * ph.cos(), win[i] * ph.sin())
                    })
                    .unzip();
                let (mut sum, mut count) = (0.0, 0);
                let mut start = 0;
                while start + m <= n {
                    let seg = &x[start..start + m];
                    let re: f64 = seg.iter().zip(&cs).map(|(a, b)| a * b).sum();
                    let im: f64 = seg.iter().zip(&sn).map(|(a, b)| a * b).sum();
                    sum += ts * (re * re + im * im) / (std::f64::consts::PI * u);
                    count += 1;
                    start += m / 2;
                }
                let est = sum / count as f64;
                let mut want = p.autocovariance(c, 0.0);
                for k in 1..20_000 {
                    want += 2.0 * p.autocovariance(c, k as f64 * ts) * (omega * k as f64 * ts).cos();
                }
                want *= ts / std::f64::consts::PI;
                // 50%-overlapped Hann segments: about count/1.06 independent ones
                let sd = (1.06 / count as f64).sqrt();
                assert!((est / want - 1.0).abs() < 5.0 * sd, "component {c} ω = {omega}: {est} vs {want} (sd {sd})");
                if f <= 0.3 {
                    // sampled and continuous spectra agree well below the sampling rate
                    let cont = p.psd(c, omega);
                    assert!((want / cont - 1.0).abs() < 0.03, "{c} {omega}: {want} vs {cont}");
                }
            }
        }
        // the frame: mean along (0.6, 0.8): u and v rotate, w stays
        let rotated = WindSpec { mean: [6.0, 8.0, 0.0], ..wind.clone() };
        let a = series(&wind, &CALM_RANDOM, 5, ts, 64);
        let b = series(&rotated, &CALM_RANDOM, 5, ts, 64);
        for k in 0..64 {
            let (u, v) = (a[k][0], a[k][1]); // along x and y when the mean is calm
            assert!((b[k][0] - 6.0 - (0.6 * u - 0.8 * v)).abs() < 1e-12);
            assert!((b[k][1] - 8.0 - (0.8 * u + 0.6 * v)).abs() < 1e-12);
            assert_eq!(b[k][2], a[k][2]);
        }
    }

    #[test]
    fn gauss_markov_variance_and_correlation_time() {
        let dt = 0.02;
        let bw = 5.0;
        let random = RandomDisturbanceSpec { sigma: [1.0, 2.0, 0.5, 0.0, 3.0, 0.1], bandwidth: bw, sample_period: 0.0 };
        let n = 500_000;
        let data = series(&WindSpec::default(), &random, 77, dt, n);
        let rho = (-bw * dt).exp();
        for c in 0..6 {
            let x: Vec<f64> = data.iter().map(|d| d[3 + c]).collect();
            let var = random.sigma[c] * random.sigma[c];
            if var == 0.0 {
                assert!(x.iter().all(|v| v.to_bits() == 0));
                continue;
            }
            let tol = tolerance(n, var, |k| rho.powi(k as i32));
            let c0 = autocovariance(&x, 0);
            assert!((c0 - var).abs() < tol, "{c}: variance {c0} vs {var} ± {tol}");
            // correlation time 1/bw from the lag-10 correlation (e^{-1})
            let lag = (1.0 / (bw * dt)).round() as usize;
            let r = autocovariance(&x, lag) / c0;
            let tau = -(lag as f64 * dt) / r.ln();
            assert!((tau * bw - 1.0).abs() < 0.03, "{c}: correlation time {tau} vs {}", 1.0 / bw);
        }
    }

    #[test]
    fn seeds_lanes_and_blocks_are_deterministic() {
        let mut wind = turbulent(Intensity::Severe, 20.0, 0.0, 0.005);
        wind.mean = [4.0, 1.0, 0.0];
        wind.gusts = vec![GustSpec { amplitude: [1.0, 0.5, 0.2], frequency: 2.0, phase: 0.1, t_on: 0.03 }];
        let mut other = turbulent(Intensity::Light, 50.0, 7.0, 0.005);
        other.gusts = vec![GustSpec { amplitude: [0.0, 1.0, 0.0], frequency: 5.0, phase: 0.0, t_on: 0.0 }];
        let random =
            RandomDisturbanceSpec { sigma: [0.1, 0.2, 0.3, 0.01, 0.02, 0.0], bandwidth: 20.0, sample_period: 0.0 };
        let random2 =
            RandomDisturbanceSpec { sigma: [1.0, 0.0, 0.0, 0.0, 0.0, 0.5], bandwidth: 3.0, sample_period: 0.0 };
        let dt = 1e-3;
        let n = 300u64;
        let run1 = |w: &WindSpec, r: &RandomDisturbanceSpec, seed: u64| -> Vec<u64> {
            let mut g = Exogenous::<1>::new(&[w], &[r], &[seed], dt);
            let mut out = Vec::new();
            for k in 0..n {
                let s = g.step(k);
                let t = k as f64 * dt;
                for tt in [t, t + 0.5 * dt, t + dt] {
                    out.extend(s.wind(tt).iter().map(|x| x.0[0].to_bits()));
                    out.extend(s.random_disturbance(tt).iter().map(|x| x.0[0].to_bits()));
                }
            }
            out
        };
        let a = run1(&wind, &random, 9);
        assert_eq!(a, run1(&wind, &random, 9));
        assert_ne!(a, run1(&wind, &random, 10));
        let b = run1(&other, &random2, 123);
        // lanes of a block: each bit-identical to its single run, in either position
        let mut block = Exogenous::<2>::new(&[&wind, &other], &[&random, &random2], &[9, 123], dt);
        let mut swapped =
            Exogenous::<3>::new(&[&other, &other, &wind], &[&random2, &random2, &random], &[0, 123, 9], dt);
        let (mut ga, mut gb, mut sa, mut sb) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let (s, w) = (block.step(k), swapped.step(k));
            let t = k as f64 * dt;
            for tt in [t, t + 0.5 * dt, t + dt] {
                let (x, y) = (s.wind(tt), s.random_disturbance(tt));
                let (x3, y3) = (w.wind(tt), w.random_disturbance(tt));
                ga.extend(x.iter().map(|v| v.0[0].to_bits()));
                ga.extend(y.iter().map(|v| v.0[0].to_bits()));
                gb.extend(x.iter().map(|v| v.0[1].to_bits()));
                gb.extend(y.iter().map(|v| v.0[1].to_bits()));
                sa.extend(x3.iter().map(|v| v.0[2].to_bits()));
                sa.extend(y3.iter().map(|v| v.0[2].to_bits()));
                sb.extend(x3.iter().map(|v| v.0[1].to_bits()));
                sb.extend(y3.iter().map(|v| v.0[1].to_bits()));
            }
        }
        assert!(ga == a && gb == b && sa == a && sb == b);
    }

    #[test]
    fn gusts_start_at_t_on() {
        let wind = WindSpec {
            mean: [1.0, 0.0, -0.5],
            gusts: vec![GustSpec { amplitude: [2.0, -1.0, 0.5], frequency: 3.0, phase: 0.4, t_on: 0.0104 }],
            ..Default::default()
        };
        let dt = 1e-3;
        let mut g = Exogenous::<1>::new(&[&wind], &[&CALM_RANDOM], &[0], dt);
        assert!(g.is_active());
        for k in 0..30u64 {
            let s = g.step(k);
            let t = k as f64 * dt;
            for tt in [t, t + 0.5 * dt, t + dt] {
                let w = s.wind(tt);
                if tt < 0.0104 {
                    assert_eq!(w.map(|x| x.0[0]), [1.0, 0.0, -0.5]);
                } else {
                    let sn = (3.0 * tt + 0.4).sin();
                    let want = [1.0 + 2.0 * sn, -sn, -0.5 + 0.5 * sn];
                    for i in 0..3 {
                        assert!((w[i].0[0] - want[i]).abs() < 1e-15, "{tt}");
                    }
                }
            }
        }
        assert!(!Exogenous::<1>::new(&[&WindSpec::default()], &[&CALM_RANDOM], &[0], dt).is_active());
    }

    #[test]
    fn interpolation_is_continuous_and_hits_the_samples() {
        let wind = turbulent(Intensity::Moderate, 10.0, 8.0, 0.01);
        let random = RandomDisturbanceSpec { sigma: [1.0; 6], bandwidth: 10.0, sample_period: 0.003 };
        let dt = 1e-3;
        let mut g = Exogenous::<1>::new(&[&wind], &[&random], &[3], dt);
        assert_eq!(g.steps_per_sample(), (Some(10), Some(3)));
        // the samples, straight from the processes
        let mut turb = g.turbulence.as_ref().unwrap().0.clone();
        let samples: Vec<[F<1>; 3]> = (0..30).map(|i| turb.sample(i)).collect();
        let mut prev_end: Option<([F<1>; 3], [F<1>; 6])> = None;
        for k in 0..250u64 {
            let s = g.step(k);
            let t = k as f64 * dt;
            let (w0, r0) = (s.wind(t), s.random_disturbance(t));
            if let Some((w, r)) = prev_end {
                for i in 0..3 {
                    assert!((w0[i].0[0] - w[i].0[0]).abs() < 1e-15, "wind jump at step {k}");
                }
                for i in 0..6 {
                    assert!((r0[i].0[0] - r[i].0[0]).abs() < 1e-15, "random jump at step {k}");
                }
            }
            if k % 10 == 0 {
                assert_eq!(w0.map(|x| x.0[0]), samples[(k / 10) as usize].map(|x| x.0[0]));
            }
            // linear inside the step
            let (wm, we) = (s.wind(t + 0.5 * dt), s.wind(t + dt));
            for i in 0..3 {
                assert!((wm[i].0[0] - 0.5 * (w0[i].0[0] + we[i].0[0])).abs() < 1e-14);
            }
            prev_end = Some((we, s.random_disturbance(t + dt)));
        }
    }

    #[test]
    fn structure_and_validation() {
        let w = turbulent(Intensity::Light, 10.0, 0.0, 0.01);
        let calm = WindSpec::default();
        let r = RandomDisturbanceSpec { sigma: [1.0; 6], ..CALM_RANDOM };
        assert!(Exogenous::<1>::same_structure((&w, &CALM_RANDOM), (&w, &CALM_RANDOM)));
        assert!(!Exogenous::<1>::same_structure((&w, &CALM_RANDOM), (&calm, &CALM_RANDOM)));
        assert!(!Exogenous::<1>::same_structure((&w, &CALM_RANDOM), (&w, &r)));
        let mut sc = Scenario::paper("case1").unwrap();
        sc.random_disturbance.sample_period = -1.0;
        assert!(sc.validate().is_err());
        sc.random_disturbance.sample_period = 0.0;
        sc.wind.turbulence.sample_period = 0.0;
        assert!(sc.validate().is_err());
        sc.wind.turbulence.sample_period = 0.01;
        sc.validate().unwrap();
    }
}
