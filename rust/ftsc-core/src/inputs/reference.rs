//! Reference signals: `P_d`, `ψ_d` and their first two derivatives, analytic in t
//! (every kind of [`ReferenceSpec`]: [`Trajectory`]; formulas in `docs/references.md`).

use crate::error::{Error, Result};
use crate::numerics::lanes::{gather, F, M};
use crate::numerics::math;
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
    /// The sample of a reference that does not move, to be read in place.
    fn fixed(&self) -> Option<&RefSample<N>> {
        None
    }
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

    fn fixed(&self) -> Option<&RefSample<N>> {
        Some(&self.sample)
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
    /// The engine of `spec` (validated, one structure across lanes); an error
    /// when waypoints cannot be solved (see [`solve_waypoints`]).
    pub fn from_spec(spec: &[ReferenceSpec; N]) -> Result<Self> {
        let kind = match &spec[0] {
            ReferenceSpec::Constant { .. } => return Ok(Self { kind: Kind::Fixed(Constant::from_spec(spec).sample) }),
            ReferenceSpec::Step { .. } => Kind::Step(Step::from_spec(spec)),
            ReferenceSpec::Helix { .. } => Kind::Helix(Helix::from_spec(spec)),
            ReferenceSpec::Lissajous { .. } | ReferenceSpec::Figure8 { .. } => {
                Kind::Lissajous(Lissajous::from_spec(spec))
            }
            ReferenceSpec::Waypoints { .. } => Kind::Waypoints(Spline::from_spec(spec)?),
        };
        Ok(Self { kind })
    }
}

impl<const N: usize> Trajectory<N> {
    /// The moving kinds, as a call: a few trigonometric or polynomial evaluations,
    /// cheap next to a stage, which would otherwise inline all of them into every
    /// copy of the stage of every closed-loop instantiation.
    #[inline(never)]
    fn sample_moving(&self, t: F<N>) -> RefSample<N> {
        match &self.kind {
            Kind::Fixed(s) => *s,
            Kind::Step(s) => s.sample(t),
            Kind::Helix(h) => h.sample(t),
            Kind::Lissajous(l) => l.sample(t),
            Kind::Waypoints(w) => w.sample(t),
        }
    }
}

impl<const N: usize> Reference<N> for Trajectory<N> {
    #[inline(always)]
    fn sample(&self, t: F<N>) -> RefSample<N> {
        match &self.kind {
            Kind::Fixed(s) => *s,
            _ => self.sample_moving(t),
        }
    }

    #[inline(always)]
    fn fixed(&self) -> Option<&RefSample<N>> {
        match &self.kind {
            Kind::Fixed(s) => Some(s),
            _ => None,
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
/// The sample of `[x, y, z, ψ]`, its rate and its acceleration.
pub(crate) fn assemble<const N: usize>(p: [F<N>; 4], v: [F<N>; 4], a: [F<N>; 4]) -> RefSample<N> {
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
/// The sample is `start + (target − start) σ` while `q >= 1/2` and
/// `target − (target − start) q` after: exactly the start before `t0`, exactly the
/// target once `q` underflows, and accurate in the tail (`q` is computed directly).
#[derive(Clone, Copy, Debug)]
struct Step<const N: usize> {
    start: [F<N>; 4],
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
            start,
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
        // start + Δσ while q >= 1/2, target − Δq after: exact at both ends
        let early = q.cmp(F::splat(0.5), |a, b| a >= b);
        let sigma = 1.0 - q;
        let p = std::array::from_fn(|i| {
            early.select(self.start[i] + self.delta[i] * sigma, self.target[i] - self.delta[i] * q)
        });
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
                    YawMode::Tangent => {
                        (*yaw + (*phase + omega.signum() * std::f64::consts::FRAC_PI_2), *yaw_rate + *omega)
                    }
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

/// The coefficients `[segment][axis][power]` of one lane's waypoint polynomials;
/// an error naming `reference.times` when the system cannot be solved to finite
/// coefficients (validation's bounds on the times make that rare).
fn solve_waypoints(points: &[[f64; 4]], times: &[f64], k: usize) -> Result<Vec<[[f64; NC]; 4]>> {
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
    let unsolvable = || {
        Error::config(
            "reference.times",
            format!("{times:?}"),
            "give a waypoint system that cannot be solved to finite polynomials; space the times more evenly",
        )
    };
    let x = a.lu().solve(&b).ok_or_else(unsolvable)?;
    if x.iter().any(|v| !v.is_finite()) {
        return Err(unsolvable());
    }
    Ok((0..n)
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
        .collect())
}

impl<const N: usize> Spline<N> {
    fn from_spec(spec: &[ReferenceSpec; N]) -> Result<Self> {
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
                ReferenceSpec::Waypoints { points, times, order: o } if points.len() == n_pts && *o == order => {
                    (points, times)
                }
                _ => mismatch(),
            };
            assert_eq!(times.len(), n_pts, "validated: one time per waypoint");
            let coef = solve_waypoints(points, times, order.k())?;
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
        Ok(out)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{defaults_json, Bounded, Scenario, WaypointOrder};

    const EPS: f64 = f64::EPSILON;

    fn at(tr: &Trajectory<1>, t: f64) -> RefSample<1> {
        tr.sample(F([t]))
    }
    /// `[x, y, z, ψ]` and their first and second derivatives.
    fn p4(s: &RefSample<1>) -> [f64; 4] {
        [s.position[0].0[0], s.position[1].0[0], s.position[2].0[0], s.yaw[0].0[0]]
    }
    fn v4(s: &RefSample<1>) -> [f64; 4] {
        [s.velocity[0].0[0], s.velocity[1].0[0], s.velocity[2].0[0], s.yaw[1].0[0]]
    }
    fn a4(s: &RefSample<1>) -> [f64; 4] {
        [s.acceleration[0].0[0], s.acceleration[1].0[0], s.acceleration[2].0[0], s.yaw[2].0[0]]
    }
    #[test]
    fn waypoint_times_that_cannot_be_solved_are_named_errors() {
        // what used to panic in the solver: now rejected by validation, and the
        // solver itself returns an error rather than panicking
        let spec: ReferenceSpec = serde_json::from_str(
            r#"{"kind": "waypoints", "points": [[0,0,0,0],[1,0,0,0],[2,0,0,0]], "times": [0, 1, 1e20]}"#,
        )
        .unwrap();
        let msg = spec.validate().unwrap_err().to_string();
        assert!(msg.starts_with("reference.times.2 = 100000000000000000000: must be within"), "{msg}");
        let pts = [[0.0; 4], [1.0, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 0.0]];
        for times in [[0.0, 1.0, 1e20], [0.0, 1e-300, 1.0]] {
            let err = solve_waypoints(&pts, &times, 4).unwrap_err().to_string();
            assert!(err.starts_with("reference.times = ["), "{err}");
        }
        let spread: ReferenceSpec = serde_json::from_str(
            r#"{"kind": "waypoints", "points": [[0,0,0,0],[1,0,0,0],[2,0,0,0]], "times": [0, 1e-7, 1]}"#,
        )
        .unwrap();
        assert!(spread.validate().unwrap_err().to_string().contains("at most 1e6 times the shortest"));
        // at the edge of the rule the polynomials are still finite
        let edge = [0.0, 1.0, 1e6 + 1.0];
        assert!(solve_waypoints(&pts, &edge, 4).unwrap().iter().flatten().flatten().all(|c| c.is_finite()));
    }

    fn one(spec: ReferenceSpec) -> Trajectory<1> {
        Trajectory::from_spec(&[spec]).unwrap()
    }

    /// Velocity against `(p(t+h) − p(t−h))/(2h)`, acceleration against
    /// `(p(t+h) − 2p(t) + p(t−h))/h²`, on `x, y, z, ψ`, and `sin ψ`, `cos ψ`.
    ///
    /// Tolerances: Taylor's theorem bounds the truncation errors by
    /// `h²/6 max|p'''|` and `h²/12 max|p''''|` (`d3`, `d4` bound those); each sample
    /// of p is within `4ε P` of its exact value (`P` bounds `|p|` and the sum of the
    /// terms it is computed from), so rounding adds at most `4ε P/h` and `16ε P/h²`.
    /// h = 1e-5 for the first difference and 1e-3 for the second balance the two.
    /// The sum of both bounds is used, doubled.
    fn check_fd(tr: &Trajectory<1>, ts: &[f64], d3: f64, d4: f64, big_p: f64) {
        let (h1, h2) = (1e-5, 1e-3);
        let tol_v = 2.0 * (h1 * h1 / 6.0 * d3 + 4.0 * EPS * big_p / h1);
        let tol_a = 2.0 * (h2 * h2 / 12.0 * d4 + 16.0 * EPS * big_p / (h2 * h2));
        for &t in ts {
            let s = at(tr, t);
            let (p, v, a) = (p4(&s), v4(&s), a4(&s));
            let (pp1, pm1) = (p4(&at(tr, t + h1)), p4(&at(tr, t - h1)));
            let (pp2, pm2) = (p4(&at(tr, t + h2)), p4(&at(tr, t - h2)));
            for i in 0..4 {
                let fd_v = (pp1[i] - pm1[i]) / (2.0 * h1);
                let fd_a = (pp2[i] - 2.0 * p[i] + pm2[i]) / (h2 * h2);
                assert!(
                    (fd_v - v[i]).abs() <= tol_v,
                    "t = {t}, axis {i}: velocity {} vs difference {fd_v} (tol {tol_v})",
                    v[i]
                );
                assert!(
                    (fd_a - a[i]).abs() <= tol_a,
                    "t = {t}, axis {i}: acceleration {} vs difference {fd_a} (tol {tol_a})",
                    a[i]
                );
            }
            let (sy, cy) = math::sin_cos(p[3]);
            assert_eq!(s.sin_yaw.0[0].to_bits(), sy.to_bits());
            assert_eq!(s.cos_yaw.0[0].to_bits(), cy.to_bits());
            assert!((sy * sy + cy * cy - 1.0).abs() < 4.0 * EPS);
        }
    }

    fn grid(t0: f64, t1: f64, n: usize) -> Vec<f64> {
        (0..=n).map(|k| t0 + (t1 - t0) * k as f64 / n as f64).collect()
    }

    fn step_spec(smoothing: f64) -> ReferenceSpec {
        ReferenceSpec::Step {
            start: [0.5, -1.0, 0.2],
            start_yaw: -0.3,
            position: [2.0, 1.5, 3.0],
            yaw: 0.9,
            t0: 0.7,
            smoothing,
        }
    }
    fn helix_spec(yaw_mode: YawMode, omega: f64) -> ReferenceSpec {
        ReferenceSpec::Helix {
            center: [1.0, -2.0, 1.5],
            radius: 1.5,
            omega,
            phase: 0.4,
            climb_rate: 0.3,
            yaw: 0.2,
            yaw_rate: 0.1,
            yaw_mode,
        }
    }
    fn lissajous_spec() -> ReferenceSpec {
        ReferenceSpec::Lissajous {
            center: [0.5, 1.0, 2.0],
            amplitude: [1.2, -0.8, 0.5],
            frequency: [0.7, 1.3, -0.4],
            phase: [0.1, 2.0, -1.0],
            yaw: 0.3,
            yaw_rate: -0.2,
        }
    }
    fn figure8_spec() -> ReferenceSpec {
        ReferenceSpec::Figure8 { center: [1.0, 2.0, 3.0], size: 1.5, omega: 0.9, yaw: 0.4, yaw_rate: 0.05 }
    }
    fn waypoint_spec(order: WaypointOrder) -> ReferenceSpec {
        ReferenceSpec::Waypoints {
            points: Bounded::from_slice(&[
                [0.0, 0.0, 1.0, 0.0],
                [1.0, 2.0, 1.5, 0.5],
                [3.0, 1.0, 2.5, 1.5],
                [2.5, -1.0, 2.0, 1.0],
                [0.0, 0.5, 1.0, -0.5],
            ]),
            times: Bounded::from_slice(&[0.5, 1.5, 3.5, 4.0, 6.0]),
            order,
        }
    }

    fn spline(tr: &Trajectory<1>) -> &Spline<1> {
        match &tr.kind {
            Kind::Waypoints(w) => w,
            _ => panic!("not waypoints"),
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        // step: |σ'''| <= 1/T³ and |σ''''| <= 3/T⁴ (maxima at τ = 0), times the step
        // (|Δ| <= 2.8); sampled away from the kink of σ''' at t0
        let t_const = 0.5;
        let step = one(step_spec(t_const));
        let ts: Vec<f64> = grid(0.0, 6.0, 97).into_iter().filter(|t| (t - 0.7).abs() > 2e-3).collect();
        check_fd(&step, &ts, 2.8 / t_const.powi(3), 3.0 * 2.8 / t_const.powi(4), 4.0);
        check_fd(&one(step_spec(0.0)), &ts, 0.0, 0.0, 4.0);
        // helix: |p'''| <= r|ω|³, |p''''| <= r ω⁴ (the yaw is linear)
        for (mode, omega) in [(YawMode::Constant, 0.8), (YawMode::Tangent, 0.8), (YawMode::Tangent, -1.7)] {
            let r: f64 = 1.5;
            check_fd(
                &one(helix_spec(mode, omega)),
                &grid(0.0, 12.0, 101),
                r * omega.abs().powi(3),
                r * omega.powi(4),
                10.0,
            );
        }
        // Lissajous: |A| f³ and |A| f⁴ per axis
        check_fd(&one(lissajous_spec()), &grid(0.0, 12.0, 101), 0.8 * 1.3f64.powi(3), 0.8 * 1.3f64.powi(4), 10.0);
        // figure eight: y has (a/2)(2ω)³ = 4aω³, (a/2)(2ω)⁴ = 8aω⁴
        let (a, w): (f64, f64) = (1.5, 0.9);
        check_fd(&one(figure8_spec()), &grid(0.0, 12.0, 101), 4.0 * a * w.powi(3), 8.0 * a * w.powi(4), 10.0);
        // waypoints: bounds on the third and fourth derivatives from the polynomials
        // themselves (doubled), P from the coefficient sums
        for order in [WaypointOrder::MinJerk, WaypointOrder::MinSnap] {
            let tr = one(waypoint_spec(order));
            let sp = spline(&tr);
            let (mut d3, mut d4, mut big_p) = (0.0f64, 0.0f64, 0.0f64);
            for seg in 0..sp.n_seg {
                for axis in 0..4 {
                    for s in grid(0.0, 1.0, 200) {
                        d3 = d3.max(sp.derivative(0, seg, axis, 3, s).abs());
                        d4 = d4.max(sp.derivative(0, seg, axis, 4, s).abs());
                    }
                    big_p = big_p.max(sp.coef[seg][axis].iter().map(|c| c.0[0].abs()).sum());
                }
            }
            // sampled across the interior points, away from the end points (where
            // the held constant meets a nonzero jerk)
            let ts: Vec<f64> = grid(0.5, 6.0, 113).into_iter().filter(|t| *t > 0.502 && *t < 5.998).collect();
            check_fd(&tr, &ts, 2.0 * d3, 2.0 * d4, big_p);
        }
    }

    #[test]
    fn constant_is_a_precomputed_sample() {
        let spec = ReferenceSpec::Constant { position: [1.0, 2.0, 3.0], yaw: 0.7 };
        let tr = one(spec);
        let c = Constant::from_spec(&[spec]);
        for t in [0.0, 1.5, 1e6] {
            let (a, b) = (at(&tr, t), c.sample(F([t])));
            assert_eq!(format!("{a:?}"), format!("{b:?}"));
        }
        assert_eq!(tr.step_target().unwrap().map(|x| x.0[0]), [1.0, 2.0, 3.0, 0.7]);
        assert!(matches!(tr.kind, Kind::Fixed(_)));
        assert_eq!(
            format!("{:?}", Constant::<1>::new([F([1.0]), F([2.0]), F([3.0])], F([0.7])).sample(F([4.0]))),
            format!("{:?}", at(&tr, 0.0))
        );
    }

    #[test]
    fn step_filter_matches_its_closed_form_and_the_cascade() {
        let (t0, tc) = (0.7, 0.5);
        let tr = one(step_spec(tc));
        let (start, target) = ([0.5, -1.0, 0.2, -0.3], [2.0, 1.5, 3.0, 0.9]);
        assert_eq!(tr.step_target().unwrap().map(|x| x.0[0]), target);
        // closed form (libm's exp, independent of crate::numerics::math)
        for t in grid(0.0, 8.0, 400) {
            let s = at(&tr, t);
            let tau = ((t - t0) / tc).max(0.0);
            let sigma = 1.0 - libm::exp(-tau) * (1.0 + tau + tau * tau / 2.0);
            for i in 0..4 {
                let want = start[i] + (target[i] - start[i]) * sigma;
                assert!((p4(&s)[i] - want).abs() < 1e-14, "t = {t}: {} vs {want}", p4(&s)[i]);
            }
        }
        // exact before t0 and long after
        assert_eq!(p4(&at(&tr, 0.3)), start);
        assert_eq!(p4(&at(&tr, t0)), start);
        assert_eq!(p4(&at(&tr, 1e3)), target);
        assert_eq!(v4(&at(&tr, 1e3)), [0.0; 4]);
        // the cascade of three first-order lags x_{k+1}' = (x_k − x_{k+1})/T driven
        // by a unit step at t0, from rest, by RK4 (dt = 1e-3: error ~ dt⁴/T⁵ ≈ 3e-11)
        let f = |x: [f64; 3]| [(1.0 - x[0]) / tc, (x[0] - x[1]) / tc, (x[1] - x[2]) / tc];
        let dt = 1e-3;
        let mut x = [0.0; 3];
        for k in 1..=5000 {
            let k1 = f(x);
            let k2 = f(std::array::from_fn(|i| x[i] + 0.5 * dt * k1[i]));
            let k3 = f(std::array::from_fn(|i| x[i] + 0.5 * dt * k2[i]));
            let k4 = f(std::array::from_fn(|i| x[i] + dt * k3[i]));
            x = std::array::from_fn(|i| x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
            if k % 100 == 0 {
                let t = t0 + k as f64 * dt;
                let s = at(&tr, t);
                let d = target[0] - start[0];
                let (y, dy, ddy) = (x[2], (x[1] - x[2]) / tc, ((x[0] - x[1]) - (x[1] - x[2])) / (tc * tc));
                assert!((p4(&s)[0] - (start[0] + d * y)).abs() < 1e-9, "t = {t}");
                assert!((v4(&s)[0] - d * dy).abs() < 1e-8, "t = {t}");
                assert!((a4(&s)[0] - d * ddy).abs() < 1e-7, "t = {t}");
            }
        }
        // a raw step
        let raw = one(step_spec(0.0));
        assert_eq!(p4(&at(&raw, 0.69)), start);
        assert_eq!(p4(&at(&raw, 0.7)), target);
        assert_eq!((v4(&at(&raw, 0.7)), a4(&at(&raw, 0.7))), ([0.0; 4], [0.0; 4]));
    }

    #[test]
    fn curves_follow_their_formulas() {
        // helix, tangent yaw: ψ is the direction of the horizontal velocity
        for omega in [0.8, -1.7] {
            let tr = one(helix_spec(YawMode::Tangent, omega));
            for t in grid(0.0, 10.0, 50) {
                let s = at(&tr, t);
                let v = v4(&s);
                let heading = libm::atan2(v[1], v[0]);
                let off = p4(&s)[3] - 0.2 - 0.1 * t - heading; // yaw offset and yaw_rate removed
                let wrapped = off - (off / std::f64::consts::TAU).round() * std::f64::consts::TAU;
                assert!(wrapped.abs() < 1e-12, "t = {t}: {wrapped}");
                assert!((p4(&s)[2] - (1.5 + 0.3 * t)).abs() < 1e-15);
                let th = omega * t + 0.4;
                assert!((p4(&s)[0] - (1.0 + 1.5 * libm::cos(th))).abs() < 1e-14);
            }
        }
        // figure eight: x = a sin ωt, y = (a/2) sin 2ωt, z constant
        let tr = one(figure8_spec());
        for t in grid(0.0, 10.0, 50) {
            let p = p4(&at(&tr, t));
            assert!((p[0] - (1.0 + 1.5 * libm::sin(0.9 * t))).abs() < 1e-14);
            assert!((p[1] - (2.0 + 0.75 * libm::sin(1.8 * t))).abs() < 1e-14);
            assert_eq!(p[2], 3.0);
            assert!((p[3] - (0.4 + 0.05 * t)).abs() < 1e-15);
        }
        assert!(tr.step_target().is_none());
        assert!(one(helix_spec(YawMode::Constant, 1.0)).step_target().is_none());
        assert!(one(waypoint_spec(WaypointOrder::MinSnap)).step_target().is_none());
    }

    #[test]
    fn waypoint_polynomials_interpolate_are_smooth_and_start_and_end_at_rest() {
        let ReferenceSpec::Waypoints { points, times, .. } = waypoint_spec(WaypointOrder::MinJerk) else {
            unreachable!()
        };
        for order in [WaypointOrder::MinJerk, WaypointOrder::MinSnap] {
            let k = order.k();
            let tr = one(waypoint_spec(order));
            let sp = spline(&tr);
            let n = sp.n_seg;
            assert_eq!(n, points.len() - 1);
            // through every point at its time, exactly (c_0 is the point; the ends are held)
            for (i, t) in times.iter().enumerate() {
                assert_eq!(p4(&at(&tr, *t)), points[i], "{order:?} point {i}");
            }
            // and the end of each segment reaches the next point
            for i in 0..n {
                for axis in 0..4 {
                    let end = sp.derivative(0, i, axis, 0, 1.0);
                    assert!((end - points[i + 1][axis]).abs() < 1e-10, "{order:?} segment {i} axis {axis}: {end}");
                }
            }
            // C^{2k−2} at the interior points, both sides evaluated analytically;
            // the derivative 2k − 1 jumps (the test can see a discontinuity)
            let mut jump = 0.0f64;
            for i in 1..n {
                for axis in 0..4 {
                    for m in 0..=(2 * k - 2) {
                        let (l, r) = (sp.derivative(0, i - 1, axis, m, 1.0), sp.derivative(0, i, axis, m, 0.0));
                        assert!(
                            (l - r).abs() <= 1e-9 * (1.0 + l.abs().max(r.abs())),
                            "{order:?} point {i} axis {axis} d^{m}: {l} vs {r}"
                        );
                    }
                    let m = 2 * k - 1;
                    jump = jump.max((sp.derivative(0, i - 1, axis, m, 1.0) - sp.derivative(0, i, axis, m, 0.0)).abs());
                }
            }
            assert!(jump > 1e-2, "{order:?}: derivative {} is continuous too", 2 * k - 1);
            // derivatives 1…k−1 vanish at both ends
            for axis in 0..4 {
                for m in 1..k {
                    assert_eq!(sp.derivative(0, 0, axis, m, 0.0), 0.0);
                    let d = sp.derivative(0, n - 1, axis, m, 1.0);
                    assert!(d.abs() < 1e-9, "{order:?} end axis {axis} d^{m} = {d}");
                }
            }
            // held before and after, at rest
            for t in [-1.0, 0.0, 0.5] {
                let s = at(&tr, t);
                assert_eq!((p4(&s), v4(&s), a4(&s)), (points[0], [0.0; 4], [0.0; 4]));
            }
            for t in [6.0, 7.0, 1e9] {
                let s = at(&tr, t);
                assert_eq!((p4(&s), v4(&s), a4(&s)), (points[4], [0.0; 4], [0.0; 4]));
            }
            // velocity and acceleration continuous across the hold at the ends
            let s = at(&tr, 0.5 + 1e-9);
            assert!(v4(&s).iter().chain(a4(&s).iter()).all(|x| x.abs() < 1e-6));
        }
    }

    #[test]
    fn two_points_give_the_textbook_rest_to_rest_polynomials() {
        let (p0, p1) = ([1.0, -2.0, 0.5, 0.2], [3.0, 1.0, 2.5, -0.4]);
        let (ta, tb) = (1.0, 3.0);
        let big_t = tb - ta;
        type Poly = fn(f64) -> [f64; 3];
        // σ(τ), σ'(τ), σ''(τ)
        let jerk: Poly = |u| {
            [
                10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5),
                30.0 * u * u - 60.0 * u.powi(3) + 30.0 * u.powi(4),
                60.0 * u - 180.0 * u * u + 120.0 * u.powi(3),
            ]
        };
        let snap: Poly = |u| {
            [
                35.0 * u.powi(4) - 84.0 * u.powi(5) + 70.0 * u.powi(6) - 20.0 * u.powi(7),
                140.0 * u.powi(3) - 420.0 * u.powi(4) + 420.0 * u.powi(5) - 140.0 * u.powi(6),
                420.0 * u * u - 1680.0 * u.powi(3) + 2100.0 * u.powi(4) - 840.0 * u.powi(5),
            ]
        };
        for (order, poly) in [(WaypointOrder::MinJerk, jerk), (WaypointOrder::MinSnap, snap)] {
            let tr = one(ReferenceSpec::Waypoints {
                points: Bounded::from_slice(&[p0, p1]),
                times: Bounded::from_slice(&[ta, tb]),
                order,
            });
            for t in grid(ta, tb, 64) {
                let u = (t - ta) / big_t;
                let [s, ds, dds] = poly(u);
                let smp = at(&tr, t);
                for i in 0..4 {
                    let d = p1[i] - p0[i];
                    assert!((p4(&smp)[i] - (p0[i] + d * s)).abs() < 1e-13, "{order:?} t = {t}");
                    assert!((v4(&smp)[i] - d * ds / big_t).abs() < 1e-12, "{order:?} t = {t}");
                    assert!((a4(&smp)[i] - d * dds / (big_t * big_t)).abs() < 1e-11, "{order:?} t = {t}");
                }
            }
        }
    }

    /// `(spec of lane 0, spec of lane 1)` per kind: the same structure, other values.
    fn lane_pairs() -> Vec<(ReferenceSpec, ReferenceSpec)> {
        let mut w1 = waypoint_spec(WaypointOrder::MinSnap);
        if let ReferenceSpec::Waypoints { points, times, .. } = &mut w1 {
            *times = Bounded::from_slice(&[0.0, 2.0, 2.5, 4.5, 5.0]);
            *points =
                Bounded::from_slice(&points.iter().map(|p| [p[1], p[0] * 2.0, p[2] + 1.0, -p[3]]).collect::<Vec<_>>());
        }
        let mut w0j = waypoint_spec(WaypointOrder::MinJerk);
        let mut w1j = w1;
        for w in [&mut w0j, &mut w1j] {
            if let ReferenceSpec::Waypoints { order, .. } = w {
                *order = WaypointOrder::MinJerk;
            }
        }
        vec![
            (
                ReferenceSpec::Constant { position: [1.0, 2.0, 3.0], yaw: 0.1 },
                ReferenceSpec::Constant { position: [-1.0, 0.5, 2.0], yaw: -0.4 },
            ),
            (
                step_spec(0.5),
                ReferenceSpec::Step {
                    start: [0.0; 3],
                    start_yaw: 0.1,
                    position: [1.0, 1.0, 1.0],
                    yaw: -1.0,
                    t0: 0.2,
                    smoothing: 1.3,
                },
            ),
            // a raw step on one lane, smoothed on the other
            (step_spec(0.0), step_spec(0.3)),
            (helix_spec(YawMode::Constant, 0.8), helix_spec(YawMode::Tangent, -1.1)),
            (
                lissajous_spec(),
                ReferenceSpec::Lissajous {
                    center: [0.0; 3],
                    amplitude: [1.0; 3],
                    frequency: [0.2, 0.3, 0.4],
                    phase: [0.0; 3],
                    yaw: 0.0,
                    yaw_rate: 0.5,
                },
            ),
            (
                figure8_spec(),
                ReferenceSpec::Figure8 { center: [0.0; 3], size: 2.5, omega: -0.3, yaw: 0.0, yaw_rate: 0.0 },
            ),
            (waypoint_spec(WaypointOrder::MinSnap), w1),
            (w0j, w1j),
        ]
    }

    fn bits<const N: usize>(s: &RefSample<N>, k: usize) -> Vec<u64> {
        let mut v: Vec<u64> = Vec::new();
        for f in
            s.position.iter().chain(&s.velocity).chain(&s.acceleration).chain(&s.yaw).chain([&s.sin_yaw, &s.cos_yaw])
        {
            v.push(f.0[k].to_bits());
        }
        v
    }

    #[test]
    fn lanes_are_bit_identical_to_single_runs() {
        for (a, b) in lane_pairs() {
            assert!(ReferenceSpec::same_structure(&a, &b), "{a:?} / {b:?}");
            let two = Trajectory::<2>::from_spec(&[a, b]).unwrap();
            let (ta, tb) = (one(a), one(b));
            assert_eq!(two.step_target().is_some(), ta.step_target().is_some());
            if let (Some(t2), Some(t1a), Some(t1b)) = (two.step_target(), ta.step_target(), tb.step_target()) {
                assert_eq!(t2.map(|x| x.0), std::array::from_fn(|i| [t1a[i].0[0], t1b[i].0[0]]));
            }
            for k in 0..400 {
                // different times per lane, across every segment and hold
                let (t0, t1) = (-0.5 + 0.0173 * k as f64, 7.0 - 0.0191 * k as f64);
                let s2 = two.sample(F([t0, t1]));
                assert_eq!(bits(&s2, 0), bits(&at(&ta, t0), 0), "{a:?} t = {t0}");
                assert_eq!(bits(&s2, 1), bits(&at(&tb, t1), 0), "{b:?} t = {t1}");
            }
        }
        let c = ReferenceSpec::default();
        assert!(!ReferenceSpec::same_structure(&c, &step_spec(0.5)));
        assert!(!ReferenceSpec::same_structure(&lissajous_spec(), &figure8_spec()));
        let short = ReferenceSpec::Waypoints {
            points: Bounded::from_slice(&[[0.0; 4], [1.0; 4]]),
            times: Bounded::from_slice(&[0.0, 1.0]),
            order: WaypointOrder::MinSnap,
        };
        assert!(!ReferenceSpec::same_structure(&short, &waypoint_spec(WaypointOrder::MinSnap)));
        assert!(!ReferenceSpec::same_structure(
            &waypoint_spec(WaypointOrder::MinJerk),
            &waypoint_spec(WaypointOrder::MinSnap)
        ));
    }

    fn with(reference: ReferenceSpec) -> Scenario {
        Scenario { reference, ..Scenario::default() }
    }

    #[test]
    fn bad_values_name_their_field() {
        let wp = |points: &[[f64; 4]], times: &[f64]| ReferenceSpec::Waypoints {
            points: Bounded::from_slice(points),
            times: Bounded::from_slice(times),
            order: WaypointOrder::MinJerk,
        };
        let mut h = helix_spec(YawMode::Constant, 1.0);
        let cases: Vec<(ReferenceSpec, &str)> = vec![
            (step(|_, _, sm| *sm = -1.0), "reference.smoothing = -1: must be >= 0"),
            (step(|_, t0, _| *t0 = f64::NAN), "reference.t0 = NaN: must be a finite number"),
            (step(|st, _, _| st[1] = f64::INFINITY), "reference.start.1 = inf"),
            (
                {
                    set_helix(&mut h, -1.0, 1.0, YawMode::Constant);
                    h
                },
                "reference.radius = -1: must be > 0",
            ),
            (
                {
                    set_helix(&mut h, 1.0, 0.0, YawMode::Tangent);
                    h
                },
                "reference.omega = 0: must be nonzero with reference.yaw_mode = \"tangent\"",
            ),
            (
                {
                    set_helix(&mut h, 1.0, f64::NAN, YawMode::Constant);
                    h
                },
                "reference.omega = NaN",
            ),
            (
                ReferenceSpec::Figure8 { center: [0.0; 3], size: 0.0, omega: 1.0, yaw: 0.0, yaw_rate: 0.0 },
                "reference.size = 0: must be > 0",
            ),
            (
                ReferenceSpec::Lissajous {
                    center: [0.0; 3],
                    amplitude: [1.0; 3],
                    frequency: [1.0, 1.0, f64::NAN],
                    phase: [0.0; 3],
                    yaw: 0.0,
                    yaw_rate: 0.0,
                },
                "reference.frequency.2 = NaN",
            ),
            (wp(&[[0.0; 4]], &[0.0]), "reference.points = [1 points]: must have at least 2 points"),
            (
                wp(&[[0.0; 4], [1.0; 4]], &[0.0, 1.0, 2.0]),
                "reference.times = [3 times]: must have one time per point (reference.points has 2)",
            ),
            (wp(&[[0.0; 4], [1.0, 1.0, 1.0, f64::NAN]], &[0.0, 1.0]), "reference.points.1.3 = NaN"),
            (
                wp(&[[0.0; 4], [1.0; 4], [2.0; 4]], &[0.0, 3.0, 3.0]),
                "reference.times.2 = 3: must be > reference.times.1 = 3",
            ),
            (
                wp(&[[0.0; 4], [1.0; 4], [2.0; 4]], &[0.0, 3.0, 1.0]),
                "reference.times.2 = 1: must be > reference.times.1 = 3",
            ),
        ];
        for (spec, want) in cases {
            let msg = with(spec).validate().unwrap_err().to_string();
            assert!(msg.starts_with(want), "{msg} does not start with {want}");
        }
        // parse errors: the order's names, the capacity, unknown keys
        let parse = |r: &str| Scenario::from_json(&format!(r#"{{"reference": {r}}}"#)).unwrap_err().to_string();
        let msg = parse(r#"{"kind": "waypoints", "order": "min-crackle"}"#);
        assert!(
            msg.starts_with("reference")
                && msg.contains("min-crackle")
                && msg.contains("min-jerk")
                && msg.contains("min-snap"),
            "{msg}"
        );
        let many =
            format!(r#"{{"kind": "waypoints", "points": [{}]}}"#, vec!["[0,0,0,0]"; MAX_WAYPOINTS + 1].join(","));
        let msg = parse(&many);
        assert!(msg.starts_with("reference") && msg.contains("at most 32"), "{msg}");
        let msg = parse(r#"{"kind": "helix", "radiuss": 1}"#);
        assert!(msg.starts_with("reference") && msg.contains("radiuss"), "{msg}");
        let msg = parse(r#"{"kind": "helix", "yaw_mode": "sideways"}"#);
        assert!(msg.starts_with("reference") && msg.contains("tangent"), "{msg}");
    }

    /// The test step with `start`, `t0`, `smoothing` changed.
    fn step(f: impl FnOnce(&mut [f64; 3], &mut f64, &mut f64)) -> ReferenceSpec {
        let mut s = step_spec(0.5);
        if let ReferenceSpec::Step { start, t0, smoothing, .. } = &mut s {
            f(start, t0, smoothing);
        }
        s
    }
    fn set_helix(h: &mut ReferenceSpec, r: f64, w: f64, mode: YawMode) {
        if let ReferenceSpec::Helix { radius, omega, yaw_mode, .. } = h {
            (*radius, *omega, *yaw_mode) = (r, w, mode);
        }
    }

    #[test]
    fn every_kind_round_trips_and_parses_from_its_kind_alone() {
        let mut all: Vec<ReferenceSpec> = ReferenceSpec::defaults().to_vec();
        all.extend(lane_pairs().into_iter().flat_map(|(a, b)| [a, b]));
        for r in all {
            let sc = with(r);
            sc.validate().unwrap();
            assert_eq!(Scenario::from_json(&sc.to_json()).unwrap(), sc, "{r:?}");
        }
        let defaults: serde_json::Value = serde_json::from_str(&defaults_json()).unwrap();
        let table = defaults["reference"].as_object().unwrap();
        assert_eq!(table.len(), 6);
        for r in ReferenceSpec::defaults() {
            let name = r.kind_name();
            let sc = Scenario::from_json(&format!(r#"{{"reference": {{"kind": "{name}"}}}}"#)).unwrap();
            assert_eq!(sc.reference, r, "{name}");
            let from_table = Scenario::from_json(&format!(r#"{{"reference": {}}}"#, table[name])).unwrap();
            assert_eq!(from_table.reference, r, "{name}");
            // every default works in the engine
            let s = one(r).sample(F([1.0]));
            assert!(p4(&s).iter().all(|x| x.is_finite()));
        }
        // "circle" is "helix"
        let sc = Scenario::from_json(r#"{"reference": {"kind": "circle", "radius": 2}}"#).unwrap();
        assert!(
            matches!(sc.reference, ReferenceSpec::Helix { radius, climb_rate, .. } if radius == 2.0 && climb_rate == 0.0)
        );
        assert!(sc.to_json().contains(r#""kind":"helix""#));
    }
}
