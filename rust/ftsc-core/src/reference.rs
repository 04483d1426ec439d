//! Reference signals: `P_d`, `ψ_d` and their first two derivatives, analytic in t
//! (every kind of [`ReferenceSpec`]: [`Trajectory`]; formulas in `docs/references.md`).

use crate::lanes::{gather, F, M};
use crate::math;
use crate::scenario::{ReferenceSpec, YawMode, MAX_WAYPOINTS};

#[derive(Clone, Copy, Debug, Default)]
pub struct RefSample<const N: usize> {
    pub position: [F<N>; 3],
    pub velocity: [F<N>; 3],
    pub acceleration: [F<N>; 3],
    /// `ψ_d, ψ̇_d, ψ̈_d`
    pub yaw: [F<N>; 3],
    pub sin_yaw: F<N>,
    pub cos_yaw: F<N>,
}

pub trait Reference<const N: usize>: Copy + Send + Sync {
    fn sample(&self, t: F<N>) -> RefSample<N>;
    /// Set-point of `x, y, z, ψ` when the reference is a step (used for overshoot
    /// and settling time), else `None`.
    fn step_target(&self) -> Option<[F<N>; 4]>;
}

/// A set-point held from t = 0 (the paper's references).
#[derive(Clone, Copy, Debug)]
pub struct Constant<const N: usize> {
    sample: RefSample<N>,
}

impl<const N: usize> Constant<N> {
    pub fn new(position: [F<N>; 3], yaw: F<N>) -> Self {
        let (sin_yaw, cos_yaw) = math::sin_cos_f(yaw);
        let zero = [F::splat(0.0); 3];
        Self {
            sample: RefSample {
                position,
                velocity: zero,
                acceleration: zero,
                yaw: [yaw, F::splat(0.0), F::splat(0.0)],
                sin_yaw,
                cos_yaw,
            },
        }
    }

    pub fn from_spec(spec: &[ReferenceSpec; N]) -> Self {
        let pick = |s: &ReferenceSpec| match s {
            ReferenceSpec::Constant { position, yaw } => [position[0], position[1], position[2], *yaw],
            other => panic!(
                "Constant::from_spec takes constant references, not {:?}; Trajectory::from_spec takes every kind",
                other.kind_name()
            ),
        };
        let pos = |i: usize| gather(spec, move |s| pick(s)[i]);
        let yaw = gather(spec, |s| pick(s)[3]);
        Self::new([pos(0), pos(1), pos(2)], yaw)
    }
}

impl<const N: usize> Reference<N> for Constant<N> {
    #[inline(always)]
    fn sample(&self, _t: F<N>) -> RefSample<N> {
        self.sample
    }

    fn step_target(&self) -> Option<[F<N>; 4]> {
        let s = &self.sample;
        Some([s.position[0], s.position[1], s.position[2], s.yaw[0]])
    }
}

/// Any [`ReferenceSpec`] in lane form: one engine for every kind. All lanes share
/// the kind (and, for waypoints, the number of points and the order:
/// [`ReferenceSpec::same_structure`]); values, times included, differ per lane.
/// Every sample is analytic in `t`; each lane runs the same scalar operations as a
/// single lane would, so lane `k` of a block is bit-identical to the 1-lane engine.
#[derive(Clone, Copy, Debug)]
pub struct Trajectory<const N: usize> {
    kind: Kind<N>,
}

#[derive(Clone, Copy, Debug)]
enum Kind<const N: usize> {
    /// A constant reference: its sample, computed once.
    Fixed(RefSample<N>),
    Step(Step<N>),
    Helix(Helix<N>),
    Lissajous(Lissajous<N>),
    Waypoints(Spline<N>),
}

#[track_caller]
fn mismatch() -> ! {
    panic!("the lanes of a Trajectory must share the reference structure (ReferenceSpec::same_structure)")
}

impl<const N: usize> Trajectory<N> {
    /// A set-point held from t = 0 (what [`Constant`] is).
    pub fn constant(position: [F<N>; 3], yaw: F<N>) -> Self {
        Self { kind: Kind::Fixed(Constant::new(position, yaw).sample) }
    }

    /// The engine of `spec` (validated, one structure across lanes).
    pub fn from_spec(spec: &[ReferenceSpec; N]) -> Self {
        let kind = match &spec[0] {
            ReferenceSpec::Constant { .. } => return Self { kind: Kind::Fixed(Constant::from_spec(spec).sample) },
            ReferenceSpec::Step { .. } => Kind::Step(Step::from_spec(spec)),
            ReferenceSpec::Helix { .. } => Kind::Helix(Helix::from_spec(spec)),
            ReferenceSpec::Lissajous { .. } | ReferenceSpec::Figure8 { .. } => Kind::Lissajous(Lissajous::from_spec(spec)),
            ReferenceSpec::Waypoints { .. } => Kind::Waypoints(Spline::from_spec(spec)),
        };
        Self { kind }
    }
}

impl<const N: usize> Reference<N> for Trajectory<N> {
    #[inline(always)]
    fn sample(&self, t: F<N>) -> RefSample<N> {
        match &self.kind {
            Kind::Fixed(s) => *s,
            Kind::Step(s) => s.sample(t),
            Kind::Helix(h) => h.sample(t),
            Kind::Lissajous(l) => l.sample(t),
            Kind::Waypoints(w) => w.sample(t),
        }
    }

    fn step_target(&self) -> Option<[F<N>; 4]> {
        match &self.kind {
            Kind::Fixed(s) => Some([s.position[0], s.position[1], s.position[2], s.yaw[0]]),
            Kind::Step(s) => Some(s.target),
            _ => None,
        }
    }
}

/// Position and yaw samples `[x, y, z, ψ]` → a [`RefSample`].
#[inline(always)]
fn assemble<const N: usize>(p: [F<N>; 4], v: [F<N>; 4], a: [F<N>; 4]) -> RefSample<N> {
    let (sin_yaw, cos_yaw) = math::sin_cos_f(p[3]);
    RefSample {
        position: [p[0], p[1], p[2]],
        velocity: [v[0], v[1], v[2]],
        acceleration: [a[0], a[1], a[2]],
        yaw: [p[3], v[3], a[3]],
        sin_yaw,
        cos_yaw,
    }
}

/// A step through `1/(T s + 1)³` on `x, y, z, ψ`.
///
/// The filter's step response from rest is `σ(τ) = 1 − q(τ)`,
/// `q = e^{−τ}(1 + τ + τ²/2)`, `τ = (t − t0)/T` (the inverse Laplace transform of
/// `1/(s (T s + 1)³)`); `dσ/dt = e^{−τ} τ²/(2T)`, `d²σ/dt² = e^{−τ}(τ − τ²/2)/T²`.
/// σ, σ̇, σ̈ are continuous at `t0` (σ ~ τ³/6), so the reference starts from rest.
/// The sample is `target − (target − start) q`: exactly the target once `q`
/// underflows, and `q` itself is accurate in the tail (no `1 − σ` cancellation).
#[derive(Clone, Copy, Debug)]
struct Step<const N: usize> {
    target: [F<N>; 4],
    /// `target − start`
    delta: [F<N>; 4],
    t0: F<N>,
    /// `1/T` (0 on raw-step lanes)
    inv_t: F<N>,
    /// lanes with `T > 0`
    smooth: M<N>,
}

impl<const N: usize> Step<N> {
    fn from_spec(spec: &[ReferenceSpec; N]) -> Self {
        let p: [([f64; 4], [f64; 4], f64, f64); N] = std::array::from_fn(|k| match &spec[k] {
            ReferenceSpec::Step { start, start_yaw, position, yaw, t0, smoothing } => (
                [start[0], start[1], start[2], *start_yaw],
                [position[0], position[1], position[2], *yaw],
                *t0,
                *smoothing,
            ),
            _ => mismatch(),
        });
        let target = std::array::from_fn(|i| gather(&p, |l| l.1[i]));
        let start: [F<N>; 4] = std::array::from_fn(|i| gather(&p, |l| l.0[i]));
        let smoothing = gather(&p, |l| l.3);
        let smooth = smoothing.cmp(F::splat(0.0), |a, b| a > b);
        Self {
            target,
            delta: std::array::from_fn(|i| target[i] - start[i]),
            t0: gather(&p, |l| l.2),
            inv_t: smooth.select(1.0 / smoothing, F::splat(0.0)),
            smooth,
        }
    }

    #[inline(always)]
    fn sample(&self, t: F<N>) -> RefSample<N> {
        let zero = F::splat(0.0);
        let dt = t - self.t0;
        let after = dt.cmp(zero, |a, b| a >= b);
        let tau = dt.max(zero) * self.inv_t;
        let e = tau.map(|x| math::exp(-x));
        let half_tau2 = tau * tau * 0.5;
        let q = e * (1.0 + tau + half_tau2);
        let q = self.smooth.select(q, after.select(zero, F::splat(1.0)));
        let ds = self.smooth.select(e * half_tau2 * self.inv_t, zero);
        let dds = self.smooth.select(e * (tau - half_tau2) * (self.inv_t * self.inv_t), zero);
        let p = std::array::from_fn(|i| self.target[i] - self.delta[i] * q);
        let v = std::array::from_fn(|i| self.delta[i] * ds);
        let a = std::array::from_fn(|i| self.delta[i] * dds);
        assemble(p, v, a)
    }
}

/// A helix (a circle when `climb_rate = 0`): `θ = ω t + φ`,
/// `P = c + r [cos θ, sin θ, 0] + [0, 0, v_z t]`, `Ṗ = [−r ω sin θ, r ω cos θ, v_z]`,
/// `P̈ = −r ω² [cos θ, sin θ, 0]`; `ψ = ψ₀ + ψ̇₀ t` where the tangent mode folds the
/// heading `θ + sign(ω) π/2` into `ψ₀ = yaw + φ + sign(ω) π/2`, `ψ̇₀ = yaw_rate + ω`.
#[derive(Clone, Copy, Debug)]
struct Helix<const N: usize> {
    center: [F<N>; 3],
    radius: F<N>,
    omega: F<N>,
    phase: F<N>,
    climb: F<N>,
    /// `r ω`, `r ω²`
    r_omega: F<N>,
    r_omega2: F<N>,
    yaw0: F<N>,
    yaw_rate: F<N>,
}

impl<const N: usize> Helix<N> {
    fn from_spec(spec: &[ReferenceSpec; N]) -> Self {
        let p: [[f64; 9]; N] = std::array::from_fn(|k| match &spec[k] {
            ReferenceSpec::Helix { center, radius, omega, phase, climb_rate, yaw, yaw_rate, yaw_mode } => {
                let (yaw0, rate) = match yaw_mode {
                    YawMode::Constant => (*yaw, *yaw_rate),
                    YawMode::Tangent => (*yaw + (*phase + omega.signum() * std::f64::consts::FRAC_PI_2), *yaw_rate + *omega),
                };
                [center[0], center[1], center[2], *radius, *omega, *phase, *climb_rate, yaw0, rate]
            }
            _ => mismatch(),
        });
        let g = |i: usize| gather(&p, |l| l[i]);
        let (radius, omega) = (g(3), g(4));
        Self {
            center: [g(0), g(1), g(2)],
            radius,
            omega,
            phase: g(5),
            climb: g(6),
            r_omega: radius * omega,
            r_omega2: radius * omega * omega,
            yaw0: g(7),
            yaw_rate: g(8),
        }
    }

    #[inline(always)]
    fn sample(&self, t: F<N>) -> RefSample<N> {
        let zero = F::splat(0.0);
        let (s, c) = math::sin_cos_f(self.omega * t + self.phase);
        let p = [
            self.center[0] + self.radius * c,
            self.center[1] + self.radius * s,
            self.center[2] + self.climb * t,
            self.yaw0 + self.yaw_rate * t,
        ];
        let v = [-(self.r_omega * s), self.r_omega * c, self.climb, self.yaw_rate];
        let a = [-(self.r_omega2 * c), -(self.r_omega2 * s), zero, zero];
        assemble(p, v, a)
    }
}

/// `P_i = c_i + A_i sin(f_i t + φ_i)`, `Ṗ_i = A_i f_i cos(·)`, `P̈_i = −A_i f_i² sin(·)`,
/// `ψ = ψ₀ + ψ̇₀ t`; a figure eight is `A = [a, a/2, 0]`, `f = [ω, 2ω, 0]`, `φ = 0`.
#[derive(Clone, Copy, Debug)]
struct Lissajous<const N: usize> {
    center: [F<N>; 3],
    amplitude: [F<N>; 3],
    frequency: [F<N>; 3],
    phase: [F<N>; 3],
    /// `A f`, `A f²`
    af: [F<N>; 3],
    af2: [F<N>; 3],
    yaw: F<N>,
    yaw_rate: F<N>,
}

impl<const N: usize> Lissajous<N> {
    fn from_spec(spec: &[ReferenceSpec; N]) -> Self {
        // center, amplitude, frequency, phase, [yaw, yaw_rate, _]
        let p: [[[f64; 3]; 5]; N] = std::array::from_fn(|k| match &spec[k] {
            ReferenceSpec::Lissajous { center, amplitude, frequency, phase, yaw, yaw_rate } => {
                [*center, *amplitude, *frequency, *phase, [*yaw, *yaw_rate, 0.0]]
            }
            ReferenceSpec::Figure8 { center, size, omega, yaw, yaw_rate } => {
                [*center, [*size, *size * 0.5, 0.0], [*omega, *omega * 2.0, 0.0], [0.0; 3], [*yaw, *yaw_rate, 0.0]]
            }
            _ => mismatch(),
        });
        if spec.iter().any(|s| std::mem::discriminant(s) != std::mem::discriminant(&spec[0])) {
            mismatch();
        }
        let g = |j: usize| -> [F<N>; 3] { std::array::from_fn(|i| gather(&p, |l| l[j][i])) };
        let (amplitude, frequency) = (g(1), g(2));
        Self {
            center: g(0),
            amplitude,
            frequency,
            phase: g(3),
            af: std::array::from_fn(|i| amplitude[i] * frequency[i]),
            af2: std::array::from_fn(|i| amplitude[i] * frequency[i] * frequency[i]),
            yaw: g(4)[0],
            yaw_rate: g(4)[1],
        }
    }

    #[inline(always)]
    fn sample(&self, t: F<N>) -> RefSample<N> {
        let zero = F::splat(0.0);
        let mut p = [zero; 4];
        let mut v = [zero; 4];
        let mut a = [zero; 4];
        for i in 0..3 {
            let (s, c) = math::sin_cos_f(self.frequency[i] * t + self.phase[i]);
            p[i] = self.center[i] + self.amplitude[i] * s;
            v[i] = self.af[i] * c;
            a[i] = -(self.af2[i] * s);
        }
        p[3] = self.yaw + self.yaw_rate * t;
        v[3] = self.yaw_rate;
        assemble(p, v, a)
    }
}

/// Coefficients per segment: up to degree 7.
const NC: usize = 8;
const MAX_SEGMENTS: usize = MAX_WAYPOINTS - 1;

/// The waypoint polynomials: per segment and axis `x, y, z, ψ`,
/// `p(s) = Σ_j c_j s^j` on the normalised time `s = (t − t_i)/h_i ∈ [0, 1]`,
/// `h_i = t_{i+1} − t_i`; `ṗ = p'(s)/h_i`, `p̈ = p''(s)/h_i²`.
///
/// Minimising `∫ (x⁽ᵏ⁾)² dt` through fixed points at fixed times (k = 3 min-jerk,
/// k = 4 min-snap) has, by the Euler–Lagrange equation, `x⁽²ᵏ⁾ = 0` on each
/// segment (degree `2k − 1`), and the natural conditions at interior points make
/// `x', …, x⁽²ᵏ⁻²⁾` continuous (C^{2k−2}: the "D^k spline", de Boor, *A Practical
/// Guide to Splines*; for quadrotors Mellinger & Kumar, ICRA 2011, who pose it as a
/// QP, and Richter, Bry & Roy, ISRR 2013, for the unconstrained closed form). With
/// derivatives 1…k−1 zero at both ends there are `2k n` linear conditions for the
/// `2k n` coefficients of `n` segments: 2 positions per segment, `2k − 2`
/// continuity conditions at each of the `n − 1` interior points and `k − 1` per end.
/// The system is solved once per lane at setup (LU with partial pivoting).
#[derive(Clone, Copy, Debug)]
struct Spline<const N: usize> {
    n_seg: usize,
    times: [F<N>; MAX_WAYPOINTS],
    inv_h: [F<N>; MAX_SEGMENTS],
    /// `[segment][axis][power]`
    coef: [[[F<N>; NC]; 4]; MAX_SEGMENTS],
    first: [F<N>; 4],
    last: [F<N>; 4],
}

/// `d^m/ds^m s^j` at s = 1: `j!/(j − m)!` (0 for j < m).
fn falling(j: usize, m: usize) -> f64 {
    if j < m {
        0.0
    } else {
        ((j - m + 1)..=j).map(|x| x as f64).product()
    }
}

/// The coefficients `[segment][axis][power]` of one lane's waypoint polynomials.
fn solve_waypoints(points: &[[f64; 4]], times: &[f64], k: usize) -> Vec<[[f64; NC]; 4]> {
    let n = points.len() - 1;
    let nc = 2 * k;
    let size = nc * n;
    let mut a = nalgebra::DMatrix::<f64>::zeros(size, size);
    let mut b = nalgebra::DMatrix::<f64>::zeros(size, 4);
    let h: Vec<f64> = (0..n).map(|i| times[i + 1] - times[i]).collect();
    let col = |seg: usize, j: usize| seg * nc + j;
    let mut row = 0;
    for i in 0..n {
        // p_i(0) = P_i, p_i(1) = P_{i+1}
        a[(row, col(i, 0))] = 1.0;
        b.row_mut(row).copy_from_slice(&points[i]);
        row += 1;
        for j in 0..nc {
            a[(row, col(i, j))] = 1.0;
        }
        b.row_mut(row).copy_from_slice(&points[i + 1]);
        row += 1;
    }
    for i in 1..n {
        // p_{i−1}^(m)(1)/h_{i−1}^m = p_i^(m)(0)/h_i^m, both sides times h̄^m
        // (h̄ = min h: both factors <= 1, one of them 1)
        let hb = h[i - 1].min(h[i]);
        for m in 1..=(nc - 2) {
            let left = (hb / h[i - 1]).powi(m as i32);
            let right = (hb / h[i]).powi(m as i32);
            for j in m..nc {
                a[(row, col(i - 1, j))] = falling(j, m) * left;
            }
            a[(row, col(i, m))] = -falling(m, m) * right;
            row += 1;
        }
    }
    for m in 1..k {
        a[(row, col(0, m))] = falling(m, m);
        row += 1;
        for j in m..nc {
            a[(row, col(n - 1, j))] = falling(j, m);
        }
        row += 1;
    }
    debug_assert_eq!(row, size);
    let x = a.lu().solve(&b).expect("strictly increasing waypoint times give a regular system");
    (0..n)
        .map(|i| {
            std::array::from_fn(|axis| {
                let mut c = [0.0; NC];
                for j in 0..nc {
                    c[j] = x[(col(i, j), axis)];
                }
                // exact where the conditions fix a coefficient alone
                c[0] = points[i][axis];
                if i == 0 {
                    for cm in c.iter_mut().take(k).skip(1) {
                        *cm = 0.0;
                    }
                }
                c
            })
        })
        .collect()
}

impl<const N: usize> Spline<N> {
    fn from_spec(spec: &[ReferenceSpec; N]) -> Self {
        let (n_pts, order) = match &spec[0] {
            ReferenceSpec::Waypoints { points, order, .. } => (points.len(), *order),
            _ => mismatch(),
        };
        let zero = F::splat(0.0);
        let mut out = Self {
            n_seg: n_pts - 1,
            times: [zero; MAX_WAYPOINTS],
            inv_h: [zero; MAX_SEGMENTS],
            coef: [[[zero; NC]; 4]; MAX_SEGMENTS],
            first: [zero; 4],
            last: [zero; 4],
        };
        for (lane, s) in spec.iter().enumerate() {
            let (points, times) = match s {
                ReferenceSpec::Waypoints { points, times, order: o } if points.len() == n_pts && *o == order => (points, times),
                _ => mismatch(),
            };
            assert_eq!(times.len(), n_pts, "validated: one time per waypoint");
            let coef = solve_waypoints(points, times, order.k());
            for i in 0..n_pts {
                out.times[i].0[lane] = times[i];
            }
            for (i, c) in coef.iter().enumerate() {
                out.inv_h[i].0[lane] = 1.0 / (times[i + 1] - times[i]);
                for axis in 0..4 {
                    for j in 0..NC {
                        out.coef[i][axis][j].0[lane] = c[axis][j];
                    }
                }
            }
            for axis in 0..4 {
                out.first[axis].0[lane] = points[0][axis];
                out.last[axis].0[lane] = points[n_pts - 1][axis];
            }
        }
        out
    }

    /// The segment holding `t` in `lane`, clamped to the first and last.
    #[inline(always)]
    fn segment(&self, lane: usize, t: f64) -> usize {
        let mut i = 0;
        while i + 1 < self.n_seg && t >= self.times[i + 1].0[lane] {
            i += 1;
        }
        i
    }

    #[inline(always)]
    fn sample(&self, t: F<N>) -> RefSample<N> {
        let zero = F::splat(0.0);
        let mut p = [zero; 4];
        let mut v = [zero; 4];
        let mut a = [zero; 4];
        for lane in 0..N {
            let tl = t.0[lane];
            if !(tl > self.times[0].0[lane]) {
                for axis in 0..4 {
                    p[axis].0[lane] = self.first[axis].0[lane];
                }
                continue;
            }
            if tl >= self.times[self.n_seg].0[lane] {
                for axis in 0..4 {
                    p[axis].0[lane] = self.last[axis].0[lane];
                }
                continue;
            }
            let i = self.segment(lane, tl);
            let ih = self.inv_h[i].0[lane];
            let s = (tl - self.times[i].0[lane]) * ih;
            for axis in 0..4 {
                let c = &self.coef[i][axis];
                // Horner for p, p', p'' (the coefficients of p' are j c_j, of p'' j (j−1) c_j)
                let mut p0 = c[NC - 1].0[lane];
                let mut p1 = (NC - 1) as f64 * c[NC - 1].0[lane];
                let mut p2 = ((NC - 1) * (NC - 2)) as f64 * c[NC - 1].0[lane];
                for j in (0..NC - 1).rev() {
                    let cj = c[j].0[lane];
                    p0 = p0 * s + cj;
                    if j >= 1 {
                        p1 = p1 * s + j as f64 * cj;
                    }
                    if j >= 2 {
                        p2 = p2 * s + (j * (j - 1)) as f64 * cj;
                    }
                }
                p[axis].0[lane] = p0;
                v[axis].0[lane] = p1 * ih;
                a[axis].0[lane] = p2 * (ih * ih);
            }
        }
        assemble(p, v, a)
    }

    /// `d^m/dt^m` of segment `seg`, axis `axis`, at normalised time `s` (tests).
    #[cfg(test)]
    fn derivative(&self, lane: usize, seg: usize, axis: usize, m: usize, s: f64) -> f64 {
        let c = &self.coef[seg][axis];
        let mut acc = 0.0;
        for j in (m..NC).rev() {
            acc = acc * s + falling(j, m) * c[j].0[lane];
        }
        acc * self.inv_h[seg].0[lane].powi(m as i32)
    }
}
