//! The 6-DoF rigid-body quadrotor plant (`plant.model = "rigid-body"`,
//! docs/rigid-body.md).
//!
//! # State and frames
//!
//! `q = [x, y, z, φ, θ, ψ, vx, vy, vz, p, q, r]`: position and velocity in the
//! world frame {E} (z up, as in the paper), ZYX Euler angles `η = [φ, θ, ψ]`, and
//! the body angular velocity `ω = [p, q, r]` in the body frame {B}. The body-to-world
//! rotation is the paper's (1), `R = Rz(ψ) Ry(θ) Rx(φ)`:
//!
//! ```text
//!     | cθcψ   sφsθcψ − cφsψ   cφsθcψ + sφsψ |
//! R = | cθsψ   sφsθsψ + cφcψ   cφsθsψ − sφcψ |
//!     | −sθ    sφcθ            cφcθ          |
//! ```
//!
//! whose third column `R e3` is the thrust direction of model (4)
//! ([`AttitudeTrig::thrust_acceleration`]).
//!
//! # Equations
//!
//! Translation (Newton, world frame):
//!
//! ```text
//! m v̇ = R [0, 0, T]ᵀ − m g e3 + F_drag + m d[0..3]
//! F_drag = −R diag(c_lin) Rᵀ v_air − c_quad |v_air| v_air,   v_air = v − wind
//! ```
//!
//! (the linear, per-body-axis "rotor drag" of Mahony, Kumar & Corke 2012, plus a
//! quadratic parasitic drag of the airframe).
//!
//! Euler kinematics, `η̇ = W(η) ω`, exact (no small-angle approximation) for ZYX
//! angles (e.g. Bouabdallah 2007, ch. 2; Mahony, Kumar & Corke 2012):
//!
//! ```text
//! φ̇ = p + (q sφ + r cφ) tθ,   θ̇ = q cφ − r sφ,   ψ̇ = (q sφ + r cφ)/cθ
//! ```
//!
//! singular at θ = ±90° (where ZYX angles are).
//!
//! Rotation (Euler's equations in the body frame with the diagonal inertia
//! `I = diag(Ix, Iy, Iz)` of Table 1):
//!
//! ```text
//! I ω̇ = τ − ω × (I ω) − τ_gyro + J_r Ω̇_r e3 + I d[3..6]
//! ```
//!
//! The disturbance's angular channels `d[3..6]` enter as *body* angular
//! accelerations (rad/s²): they are `dφ, dθ, dψ` of model (4) at small angles, where
//! `η̈ ≈ ω̇`.
//!
//! # The rotor gyroscopic torque
//!
//! A rotor spinning at `ω_i` about the body axis `s_i e3` (`s_i = ±1`) feels an
//! aerodynamic drag torque `−kM ω_i² s_i e3`; its motor balances it and the motor's
//! reaction on the airframe is `−kM ω_i² s_i e3`. In (6) rotors 1 and 3 give
//! `τz = +kM ω²`, so `s1 = s3 = −1` (they spin clockwise seen from above, about
//! −z) and `s2 = s4 = +1`. The rotors' angular momentum relative to the body is
//! then `h_r = J_r Σ s_i ω_i e3 = −J_r Ω_r e3` with `Ω_r = ω1 − ω2 + ω3 − ω4`
//! ([`PlantInput::rotor_speed_sum`]). The total angular momentum `I ω + h_r`
//! obeys, in the rotating body frame, `d/dt (I ω + h_r) + ω × (I ω + h_r) = τ`,
//! so with `ḣ_r = −J_r Ω̇_r e3`
//!
//! ```text
//! τ_gyro = ω × h_r = −J_r Ω_r (ω × e3) = J_r Ω_r [−q, p, 0]
//! I ω̇ = τ − ω × (I ω) + J_r Ω_r [q, −p, 0] + J_r Ω̇_r e3
//! ```
//!
//! The last term, the yaw reaction of the rotors' acceleration, is there when
//! the rotors lag (`Ω̇_r` from their lag, docs/semantics.md §16–17); rotors that
//! follow their commands at once have no finite `Ω̇_r`, and it is left out.
//!
//! This is the gyroscopic term `−J_r (ω × e3) Ω` of S. Bouabdallah, *Design and
//! control of quadrotors with application to autonomous flying*, EPFL thesis 3727,
//! 2007 (ch. 2), with his `Ω = −ω1 + ω2 − ω3 + ω4 = −Ω_r` (his rotors 2 and 4 spin
//! about +z): his `φ̈ ∋ −(J_r/Ix) θ̇ Ω`, `θ̈ ∋ +(J_r/Iy) φ̇ Ω` are ours,
//! `ṗ ∋ +(J_r/Ix) q Ω_r`, `q̇ ∋ −(J_r/Iy) p Ω_r`. R. Mahony, V. Kumar, P. Corke,
//! *Multirotor aerial vehicles: modeling, estimation, and control of quadrotor*,
//! IEEE Robotics & Automation Magazine 19(3), 2012, give the same torque as the
//! sum over rotors of `−I_rotor ω × (ϖ_i e3)` with speeds signed by their spin.
//! The gyroscopic torque is perpendicular to ω: it does no work.
//!
//! # Relation to model (4)
//!
//! `−I⁻¹ ω × (I ω) = [a1 q r, a2 p r, a3 p q]`. For small angles and rates,
//! `η̇ = ω + O(|η||ω|)`, so with `J_r = 0` and no drag the rigid body is model (4):
//! `a1 q r ≈ a1 θ̇ψ̇`, and the translational equations are (4)'s exactly.

use crate::model::plant::{AttitudeTrig, Plant, PlantInput, RotationalModel, NQ};
use crate::numerics::lanes::{gather, F};
use crate::numerics::math;
use crate::scenario::{PlantSpec, Vehicle};

/// The rigid-body plant: Newton–Euler with full Euler kinematics, rotor
/// gyroscopic torque and drag (module doc).
#[derive(Clone, Copy, Debug)]
pub struct RigidBody<const N: usize> {
    m: F<N>,
    g: F<N>,
    rot: RotationalModel<N>,
    /// Rotor inertia `J_r`.
    jr: F<N>,
    /// Linear drag per body axis.
    c_lin: [F<N>; 3],
    c_quad: F<N>,
    /// The rotors lag and have inertia: their acceleration reacts on the yaw axis.
    reaction: bool,
}

impl<const N: usize> RigidBody<N> {
    /// With lagging rotors (`lag`) of nonzero inertia, the reaction
    /// `+J_r Ω̇_r e3` of their acceleration acts on the airframe (module doc).
    /// Every lane must have the same switch (the batch engine groups runs so).
    pub fn with_motor_lag(mut self, lag: bool) -> Self {
        self.reaction = lag && self.jr.0.iter().any(|&j| j != 0.0);
        self
    }

    /// `vehicles` are the plant's parameters (`PlantSpec::vehicle` of the
    /// nominal); `specs` give the rotor inertia and the drag coefficients.
    pub fn new(vehicles: &[Vehicle; N], specs: &[PlantSpec; N]) -> Self {
        Self {
            m: gather(vehicles, |v| v.m),
            g: gather(vehicles, |v| v.g),
            rot: RotationalModel::new(vehicles),
            jr: gather(specs, |s| s.rotor_inertia),
            c_lin: std::array::from_fn(|i| gather(specs, |s| s.drag_linear[i])),
            c_quad: gather(specs, |s| s.drag_quadratic),
            reaction: false,
        }
    }

    /// `η̇ = W(η) ω`.
    #[inline(always)]
    fn euler_rates(trig: &AttitudeTrig<N>, w: &[F<N>]) -> [F<N>; 3] {
        let (p, q, r) = (w[0], w[1], w[2]);
        let s = q * trig.sphi + r * trig.cphi;
        let psi_dot = s / trig.ctheta;
        // (q sφ + r cφ) tθ = ψ̇ sθ
        [p + psi_dot * trig.stheta, q * trig.cphi - r * trig.sphi, psi_dot]
    }

    /// The drag acceleration `F_drag / m`.
    #[inline(always)]
    fn drag_acceleration(&self, t: &AttitudeTrig<N>, v: &[F<N>], wind: &[F<N>; 3]) -> [F<N>; 3] {
        let va = [v[0] - wind[0], v[1] - wind[1], v[2] - wind[2]];
        // rows of R (1)
        let r0 = [
            t.ctheta * t.cpsi,
            t.sphi * t.stheta * t.cpsi - t.cphi * t.spsi,
            t.cphi * t.stheta * t.cpsi + t.sphi * t.spsi,
        ];
        let r1 = [
            t.ctheta * t.spsi,
            t.sphi * t.stheta * t.spsi + t.cphi * t.cpsi,
            t.cphi * t.stheta * t.spsi - t.sphi * t.cpsi,
        ];
        let r2 = [-t.stheta, t.sphi * t.ctheta, t.cphi * t.ctheta];
        // body-frame air velocity Rᵀ v_air, scaled by the linear drag per axis
        let mut fb = [F::<N>::default(); 3];
        for j in 0..3 {
            fb[j] = self.c_lin[j] * (r0[j] * va[0] + r1[j] * va[1] + r2[j] * va[2]);
        }
        let speed = (va[0] * va[0] + va[1] * va[1] + va[2] * va[2]).sqrt();
        let cq = self.c_quad * speed;
        let mut out = [F::<N>::default(); 3];
        for (i, row) in [r0, r1, r2].iter().enumerate() {
            let lin = row[0] * fb[0] + row[1] * fb[1] + row[2] * fb[2];
            out[i] = -(lin + cq * va[i]) / self.m;
        }
        out
    }
}

impl<const N: usize> Plant<N> for RigidBody<N> {
    #[inline(always)]
    fn derivative(&self, q: &[F<N>; NQ], trig: &AttitudeTrig<N>, input: &PlantInput<N>) -> [F<N>; NQ] {
        let (w, d) = (&input.wrench, &input.d);
        let v = &q[6..9];
        let omega = &q[9..12];
        let eta_dot = Self::euler_rates(trig, omega);
        let thrust = trig.thrust_acceleration(w.thrust, self.m, self.g);
        let drag = self.drag_acceleration(trig, v, &input.wind);
        // −I⁻¹ ω × (I ω)
        let f = self.rot.drift(omega);
        let b = &self.rot.b;
        // −τ_gyro = J_r Ω_r [q, −p, 0] (module doc)
        let h = self.jr * input.rotor_speed_sum;
        [
            v[0],
            v[1],
            v[2],
            eta_dot[0],
            eta_dot[1],
            eta_dot[2],
            thrust[0] + drag[0] + d[0],
            thrust[1] + drag[1] + d[1],
            thrust[2] + drag[2] + d[2],
            f[0] + b[0] * (w.torque[0] + h * omega[1]) + d[3],
            f[1] + b[1] * (w.torque[1] - h * omega[0]) + d[4],
            f[2] + b[2] * if self.reaction { w.torque[2] + self.jr * input.rotor_accel_sum } else { w.torque[2] }
                + d[5],
        ]
    }

    #[inline(always)]
    fn output(&self, q: &[F<N>; NQ], trig: &AttitudeTrig<N>) -> [F<N>; NQ] {
        let eta_dot = Self::euler_rates(trig, &q[9..12]);
        [q[0], q[1], q[2], q[3], q[4], q[5], q[6], q[7], q[8], eta_dot[0], eta_dot[1], eta_dot[2]]
    }
}

/// Body rates `ω = W(η) η̇` of ZYX Euler angles: `p = φ̇ − ψ̇ sθ`,
/// `q = θ̇ cφ + ψ̇ cθ sφ`, `r = −θ̇ sφ + ψ̇ cθ cφ` (the inverse of the kinematics in
/// this module).
pub fn body_rates(eta: &[f64; 3], eta_dot: &[f64; 3]) -> [f64; 3] {
    let (sphi, cphi) = math::sin_cos(eta[0]);
    let (stheta, ctheta) = math::sin_cos(eta[1]);
    let [dphi, dtheta, dpsi] = *eta_dot;
    [dphi - dpsi * stheta, dtheta * cphi + dpsi * ctheta * sphi, -dtheta * sphi + dpsi * ctheta * cphi]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::paper::PaperPlant;
    use crate::model::plant::Wrench;
    use crate::model::rotors::mixer;
    use crate::numerics::rk4::rk4_step;
    use crate::scenario::PlantModel;
    use nalgebra::{Matrix3, Vector3, Vector4};

    const V: Vehicle = Vehicle::PAPER;

    fn spec(jr: f64, lin: [f64; 3], quad: f64) -> PlantSpec {
        PlantSpec {
            model: PlantModel::RigidBody,
            rotor_inertia: jr,
            drag_linear: lin,
            drag_quadratic: quad,
            ..Default::default()
        }
    }

    fn lanes1<const C: usize>(x: [f64; C]) -> [F<1>; C] {
        x.map(|v| F([v]))
    }

    struct In {
        thrust: f64,
        torque: [f64; 3],
        omega_r: f64,
        wind: [f64; 3],
        d: [f64; 6],
    }

    impl In {
        fn hover(v: &Vehicle) -> Self {
            In { thrust: v.m * v.g, torque: [0.0; 3], omega_r: 0.0, wind: [0.0; 3], d: [0.0; 6] }
        }
        fn lanes(&self) -> PlantInput<1> {
            PlantInput {
                wrench: Wrench { thrust: F([self.thrust]), torque: lanes1(self.torque) },
                rotor_speed_sum: F([self.omega_r]),
                rotor_accel_sum: F([0.0]),
                wind: lanes1(self.wind),
                d: lanes1(self.d),
            }
        }
    }

    fn deriv(p: &impl Plant<1>, x: &[f64; NQ], u: &In) -> [f64; NQ] {
        let q = lanes1(*x);
        p.derivative(&q, &AttitudeTrig::new(&q[3..6]), &u.lanes()).map(|v| v.0[0])
    }

    fn out(p: &impl Plant<1>, x: &[f64; NQ]) -> [f64; NQ] {
        let q = lanes1(*x);
        p.output(&q, &AttitudeTrig::new(&q[3..6])).map(|v| v.0[0])
    }

    fn simulate(
        p: &impl Plant<1>,
        x0: [f64; NQ],
        u: &In,
        dt: f64,
        n: usize,
        mut each: impl FnMut(&[f64; NQ]),
    ) -> [f64; NQ] {
        let f = |_t: f64, x: &[f64; NQ]| deriv(p, x, u);
        let mut x = x0;
        each(&x);
        for k in 0..n {
            x = rk4_step(&f, k as f64 * dt, &x, dt);
            each(&x);
        }
        x
    }

    /// Body-to-world rotation (1), from std trigonometry.
    fn rot(eta: &[f64]) -> Matrix3<f64> {
        let (sf, cf) = eta[0].sin_cos();
        let (st, ct) = eta[1].sin_cos();
        let (sp, cp) = eta[2].sin_cos();
        let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cf, -sf, 0.0, sf, cf);
        let ry = Matrix3::new(ct, 0.0, st, 0.0, 1.0, 0.0, -st, 0.0, ct);
        let rz = Matrix3::new(cp, -sp, 0.0, sp, cp, 0.0, 0.0, 0.0, 1.0);
        rz * ry * rx
    }

    fn max_abs(a: &[f64], b: &[f64]) -> f64 {
        a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
    }

    /// A small state of size `eps` (angles and rates) and the matching inputs.
    fn small_case(eps: f64) -> ([f64; NQ], In) {
        let mut x = [1.0, -2.0, 3.0, 0.0, 0.0, 0.0, 0.2, -0.1, 0.3, 0.0, 0.0, 0.0];
        for i in 0..3 {
            x[3 + i] = eps * [0.7, -0.5, 0.9][i];
            x[9 + i] = eps * [0.8, 0.6, -1.1][i];
        }
        let u = In {
            thrust: 1.1 * V.m * V.g,
            torque: [1e-3 * eps, -2e-3 * eps, 1.5e-3 * eps],
            omega_r: 0.0,
            wind: [0.0; 3],
            d: [0.1, -0.2, 0.05, 0.3 * eps, -0.2 * eps, 0.1 * eps],
        };
        (x, u)
    }

    #[test]
    fn small_angles_derivative_is_model_4_to_second_order() {
        let rb = RigidBody::new(&[V], &[spec(0.0, [0.0; 3], 0.0)]);
        let pp = PaperPlant::new(&[V]);
        let mut errs = vec![];
        for eps in [0.04, 0.02, 0.01, 0.005] {
            let (x, u) = small_case(eps);
            // model (4) reads the rates as η̇
            let a = deriv(&rb, &x, &u);
            let b = deriv(&pp, &x, &u);
            // translation and rate equations agree (J_r = 0, no drag)
            assert!(max_abs(&a[..3], &b[..3]) == 0.0 && max_abs(&a[6..], &b[6..]) < 1e-14, "{a:?} {b:?}");
            // kinematics: η̇ − ω = [r θ, −r φ, q φ] + O(ε³)
            let (phi, theta) = (x[3], x[4]);
            let (q, r) = (x[10], x[11]);
            let lead = [r * theta, -r * phi, q * phi];
            for i in 0..3 {
                let diff = a[3 + i] - b[3 + i];
                assert!((diff - lead[i]).abs() < 5.0 * eps * eps * eps, "eps {eps} row {i}: {diff} vs {}", lead[i]);
            }
            errs.push(max_abs(&a, &b));
        }
        for w in errs.windows(2) {
            let ratio = w[0] / w[1];
            assert!((ratio - 4.0).abs() < 0.2, "error should scale as ε²: {errs:?}");
        }
    }

    /// Largest difference of X and Ẋ between the rigid body and model (4) over 1 s.
    fn trajectory_gap(eps: f64) -> (f64, f64) {
        let rb = RigidBody::new(&[V], &[spec(0.0, [0.0; 3], 0.0)]);
        let pp = PaperPlant::new(&[V]);
        let (mut x0, mut u) = small_case(eps);
        u.thrust = V.m * V.g;
        u.d = [0.0; 6];
        x0[6..9].copy_from_slice(&[0.0; 3]);
        // model (4) starts from the same X, Ẋ
        let p0 = out(&rb, &x0);
        let (dt, n) = (1e-3, 1000);
        let mut xs = vec![];
        simulate(&rb, x0, &u, dt, n, |x| xs.push(out(&rb, x)));
        let mut k = 0;
        let (mut gap, mut size) = (0.0f64, 0.0f64);
        simulate(&pp, p0, &u, dt, n, |x| {
            gap = gap.max(max_abs(&xs[k], x));
            size = size.max(max_abs(&xs[k][3..6], &[0.0; 3]));
            k += 1;
        });
        (gap, size)
    }

    #[test]
    fn small_angle_trajectories_follow_model_4() {
        let cases: Vec<(f64, (f64, f64))> = [0.08, 0.04, 0.02].iter().map(|&e| (e, trajectory_gap(e))).collect();
        for &(eps, (gap, size)) in &cases {
            // attitudes of order ε, differences of order ε²
            assert!(size > eps && size < 10.0 * eps, "{cases:?}");
            assert!(gap < 1.3 * eps * eps, "{cases:?}");
        }
        for w in cases.windows(2) {
            let ratio = w[0].1 .0 / w[1].1 .0;
            assert!(ratio > 3.5 && ratio < 4.5, "gap should scale as ε²: {cases:?}");
        }
    }

    /// Translational energy `½ m |v|² + m g z`, rotational energy `½ ωᵀ I ω`,
    /// body `|I ω + h_r|`, and the world angular momentum `R (I ω + h_r)`, with the
    /// rotors' momentum `h_r = −J_r Ω_r e3` (module doc).
    fn invariants(jr: f64, omega_r: f64, x: &[f64; NQ]) -> ([f64; 3], Vector3<f64>) {
        let i = Matrix3::from_diagonal(&Vector3::new(V.ix, V.iy, V.iz));
        let w = Vector3::new(x[9], x[10], x[11]);
        let vel = Vector3::new(x[6], x[7], x[8]);
        let hb = i * w - Vector3::new(0.0, 0.0, jr * omega_r);
        ([0.5 * V.m * vel.norm_squared() + V.m * V.g * x[2], 0.5 * w.dot(&(i * w)), hb.norm()], rot(&x[3..6]) * hb)
    }

    /// Largest relative drifts of the invariants (translational and rotational
    /// energy, world momentum vector, body momentum length) over 10 s of a free
    /// tumble at step `dt`, the largest |θ| and |ψ| on the way, and the final state.
    fn tumble(jr: f64, omega_r: f64, dt: f64) -> ([f64; 4], f64, f64, [f64; NQ]) {
        let rb = RigidBody::new(&[V], &[spec(jr, [0.0; 3], 0.0)]);
        let u = In { thrust: 0.0, omega_r, ..In::hover(&V) };
        let x0 = [0.0, 0.0, 50.0, 0.1, -0.05, 0.3, 1.0, -0.5, 2.0, 1.0, 0.8, 6.0];
        let (s0, h0) = invariants(jr, omega_r, &x0);
        let (mut drift, mut theta_max, mut psi_max) = ([0.0f64; 4], 0.0f64, 0.0f64);
        let n = (10.0 / dt).round() as usize;
        let x = simulate(&rb, x0, &u, dt, n, |x| {
            let (s, h) = invariants(jr, omega_r, x);
            let rel =
                [(s[0] - s0[0]) / s0[0], (s[1] - s0[1]) / s0[1], (h - h0).norm() / h0.norm(), (s[2] - s0[2]) / s0[2]];
            for k in 0..4 {
                drift[k] = drift[k].max(rel[k].abs());
            }
            theta_max = theta_max.max(x[4].abs());
            psi_max = psi_max.max(x[5].abs());
        });
        (drift, theta_max, psi_max, x)
    }

    #[test]
    fn free_tumble_conserves_energy_and_angular_momentum() {
        for (jr, omega_r) in [(0.0, 0.0), (6e-5, 150.0)] {
            let (drift, theta_max, psi_max, x) = tumble(jr, omega_r, 1e-3);
            // it tumbles: many turns in yaw, a wobbling tilt, away from θ = ±90°
            assert!(psi_max > 30.0 && theta_max > 0.1 && theta_max < 1.0, "{psi_max} {theta_max}");
            // ballistic translation: RK4 is exact on a parabola (up to rounding)
            assert!((x[2] - (50.0 + 2.0 * 10.0 - 0.5 * 9.81 * 100.0)).abs() < 1e-9, "{}", x[2]);
            let [e_tr, e_rot, h_world, h_body] = drift;
            assert!(e_tr < 1e-11 && e_rot < 1e-12 && h_world < 2e-9 && h_body < 1e-11, "jr {jr}: {drift:?}");
            // the world momentum's drift is RK4's truncation error: 2⁴ times larger at twice the step
            let (drift2, ..) = tumble(jr, omega_r, 2e-3);
            let ratio = drift2[2] / h_world;
            assert!(ratio > 15.0 && ratio < 17.0, "jr {jr}: {drift:?} {drift2:?}");
        }
    }

    #[test]
    fn hover_is_an_equilibrium() {
        let rb = RigidBody::new(&[V], &[spec(6e-5, [0.3, 0.2, 0.4], 0.05)]);
        let wh = (V.m * V.g / (4.0 * V.kf)).sqrt();
        let f = mixer(&V) * Vector4::from_element(wh * wh);
        let u =
            In { thrust: f[0], torque: [f[1], f[2], f[3]], omega_r: wh - wh + wh - wh, wind: [0.0; 3], d: [0.0; 6] };
        let x = [1.0, 2.0, 3.0, 0.0, 0.0, 0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let dq = deriv(&rb, &x, &u);
        assert!(dq.iter().all(|x| x.abs() < 1e-12), "{dq:?}");
        // drifting with the wind is hover too
        let mut x = x;
        x[6..9].copy_from_slice(&[2.0, -1.0, 0.5]);
        let dq = deriv(&rb, &x, &In { wind: [2.0, -1.0, 0.5], ..u });
        assert!(dq[6..].iter().all(|x| x.abs() < 1e-12), "{dq:?}");
        assert_eq!(&dq[..3], &[2.0, -1.0, 0.5]);
    }

    #[test]
    fn no_drag_at_zero_airspeed() {
        let rb = RigidBody::new(&[V], &[spec(0.0, [0.3, 0.2, 0.4], 0.05)]);
        let wind = [3.0, -2.0, 0.5];
        let x = [0.0, 0.0, 0.0, 0.2, -0.3, 1.1, wind[0], wind[1], wind[2], 0.1, 0.2, -0.3];
        let u = In { thrust: 5.0, torque: [0.0; 3], omega_r: 0.0, wind, d: [0.1, 0.2, -0.3, 0.0, 0.0, 0.0] };
        let dq = deriv(&rb, &x, &u);
        let want = rot(&x[3..6]) * Vector3::new(0.0, 0.0, 5.0 / V.m) - Vector3::new(0.0, 0.0, V.g)
            + Vector3::new(0.1, 0.2, -0.3);
        for i in 0..3 {
            assert!((dq[6 + i] - want[i]).abs() < 1e-14, "{dq:?} {want}");
        }
        // a nonzero airspeed does drag: opposite to it for isotropic drag
        let rb = RigidBody::new(&[V], &[spec(0.0, [0.3; 3], 0.05)]);
        let dq2 = deriv(&rb, &x, &In { wind: [0.0; 3], ..u });
        let va = Vector3::new(wind[0], wind[1], wind[2]);
        let want2 = want - va * ((0.3 + 0.05 * va.norm()) / V.m);
        for i in 0..3 {
            assert!((dq2[6 + i] - want2[i]).abs() < 1e-14, "{dq2:?} {want2}");
        }
    }

    /// Steady velocity under hover thrust and a constant world force `force` (as
    /// the disturbance acceleration `force / m`), from rest.
    fn terminal_velocity(psi: f64, s: PlantSpec, wind: [f64; 3], force: [f64; 3]) -> [f64; 3] {
        let rb = RigidBody::new(&[V], &[s]);
        let u = In { wind, d: [force[0] / V.m, force[1] / V.m, force[2] / V.m, 0.0, 0.0, 0.0], ..In::hover(&V) };
        let x0 = [0.0, 0.0, 0.0, 0.0, 0.0, psi, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let x = simulate(&rb, x0, &u, 1e-2, 8000, |_| {});
        [x[6], x[7], x[8]]
    }

    #[test]
    fn terminal_velocity_under_drag() {
        let c = [0.5, 0.3, 0.4];
        let f = [0.2, -0.1, 0.0];
        // linear drag, body axes along the world's: v = F / c per axis
        let v = terminal_velocity(0.0, spec(0.0, c, 0.0), [0.0; 3], f);
        for i in 0..3 {
            assert!((v[i] - f[i] / c[i]).abs() < 1e-9, "{v:?}");
        }
        // yawed, in a wind: v = w + R diag(c)⁻¹ Rᵀ F
        let (psi, wind) = (0.6, [1.0, 0.5, 0.0]);
        let v = terminal_velocity(psi, spec(0.0, c, 0.0), wind, f);
        let r = rot(&[0.0, 0.0, psi]);
        let cinv = Matrix3::from_diagonal(&Vector3::new(1.0 / c[0], 1.0 / c[1], 1.0 / c[2]));
        let want = Vector3::from(wind) + r * cinv * r.transpose() * Vector3::from(f);
        assert!(max_abs(&v, want.as_slice()) < 1e-9, "{v:?} {want}");
        // quadratic drag: |v| = sqrt(|F| / c) along F
        let cq = 0.08;
        let v = terminal_velocity(0.3, spec(0.0, [0.0; 3], cq), [0.0; 3], f);
        let fv = Vector3::from(f);
        let want = fv / fv.norm() * (fv.norm() / cq).sqrt();
        assert!(max_abs(&v, want.as_slice()) < 1e-9, "{v:?} {want}");
    }

    #[test]
    fn gyroscopic_torque_sign_and_size() {
        let jr = 6e-5;
        let rb = RigidBody::new(&[V], &[spec(jr, [0.0; 3], 0.0)]);
        let rb0 = RigidBody::new(&[V], &[spec(0.0, [0.0; 3], 0.0)]);
        let speeds = [620.0, 580.0, 610.0, 590.0];
        let omega_r = speeds[0] - speeds[1] + speeds[2] - speeds[3];
        let m = mixer(&V);
        let f = m * Vector4::from_iterator(speeds.iter().map(|w| w * w));
        let u = In { thrust: f[0], torque: [f[1], f[2], f[3]], omega_r, wind: [0.0; 3], d: [0.0; 6] };
        let w = Vector3::new(0.3, -0.7, 0.4);
        let x = [0.0, 0.0, 0.0, 0.1, 0.2, 0.3, 0.0, 0.0, 0.0, w[0], w[1], w[2]];
        let dw = Vector3::from_column_slice(&deriv(&rb, &x, &u)[9..12]);
        let dw0 = Vector3::from_column_slice(&deriv(&rb0, &x, &u)[9..12]);

        // independently: the spin of rotor i about +z is s_i = −sign of its yaw
        // reaction in (6); the rotors' momentum is h = J_r Σ s_i ω_i e3, and
        // I ω̇ = τ − ω × (I ω + h)
        let s: Vec<f64> = (0..4).map(|i| -m[(3, i)].signum()).collect();
        assert_eq!(s, [-1.0, 1.0, -1.0, 1.0]);
        let reaction: f64 = (0..4).map(|i| -V.km * speeds[i] * speeds[i] * s[i]).sum();
        assert!((reaction - f[3]).abs() < 1e-15);
        let h = Vector3::new(0.0, 0.0, jr * (0..4).map(|i| s[i] * speeds[i]).sum::<f64>());
        let i = Matrix3::from_diagonal(&Vector3::new(V.ix, V.iy, V.iz));
        let want = i.try_inverse().unwrap() * (Vector3::new(f[1], f[2], f[3]) - w.cross(&(i * w + h)));
        assert!((dw - want).norm() < 1e-12, "{dw} vs {want}");

        // the hand-derived term: J_r Ω_r [q, −p, 0] / I
        let gyro = dw - dw0;
        let hand = Vector3::new(jr * omega_r * w[1] / V.ix, -jr * omega_r * w[0] / V.iy, 0.0);
        assert!((gyro - hand).norm() < 1e-12 && hand.norm() > 0.5, "{gyro} vs {hand}");
        // Ω_r > 0 and q < 0: rolls negative; p > 0: pitches negative
        assert!(omega_r > 0.0 && gyro[0] < 0.0 && gyro[1] < 0.0);
        // and it does no work
        assert!(w.dot(&(i * gyro)).abs() < 1e-15);
    }

    #[test]
    fn lanes_are_the_single_runs() {
        let mut v2 = V;
        (v2.m, v2.ix, v2.iy, v2.iz, v2.g) = (0.7, 2.1e-3, 2.6e-3, 3.1e-3, 9.8);
        let vs = [V, v2];
        let specs = [spec(6e-5, [0.3, 0.2, 0.4], 0.05), spec(3e-5, [0.1, 0.5, 0.2], 0.0)];
        let xs = [
            [1.0, 2.0, 3.0, 0.2, -0.3, 1.1, 0.5, -0.4, 0.3, 0.6, -0.2, 1.4],
            [-1.0, 0.5, 7.0, -0.6, 0.4, -2.5, -0.2, 0.9, -0.1, -1.3, 0.8, 0.2],
        ];
        let us = [
            In {
                thrust: 6.0,
                torque: [1e-3, -2e-3, 5e-4],
                omega_r: 40.0,
                wind: [1.0, -2.0, 0.3],
                d: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6],
            },
            In {
                thrust: 7.5,
                torque: [-3e-3, 1e-3, -1e-4],
                omega_r: -25.0,
                wind: [-0.5, 0.2, 0.0],
                d: [-0.3, 0.1, 0.0, -0.2, 0.3, -0.1],
            },
        ];
        let two = RigidBody::new(&vs, &specs);
        let q: [F<2>; NQ] = std::array::from_fn(|i| F([xs[0][i], xs[1][i]]));
        let l = |f: &dyn Fn(&In) -> f64| F([f(&us[0]), f(&us[1])]);
        let input = PlantInput {
            wrench: Wrench { thrust: l(&|u| u.thrust), torque: std::array::from_fn(|i| l(&|u| u.torque[i])) },
            rotor_speed_sum: l(&|u| u.omega_r),
            rotor_accel_sum: F([0.0; 2]),
            wind: std::array::from_fn(|i| l(&|u| u.wind[i])),
            d: std::array::from_fn(|i| l(&|u| u.d[i])),
        };
        let trig = AttitudeTrig::new(&q[3..6]);
        let d2 = two.derivative(&q, &trig, &input);
        let o2 = two.output(&q, &trig);
        for k in 0..2 {
            let one = RigidBody::new(&[vs[k]], &[specs[k]]);
            let d1 = deriv(&one, &xs[k], &us[k]);
            let o1 = out(&one, &xs[k]);
            for i in 0..NQ {
                assert_eq!(d2[i].0[k].to_bits(), d1[i].to_bits(), "lane {k} derivative {i}");
                assert_eq!(o2[i].0[k].to_bits(), o1[i].to_bits(), "lane {k} output {i}");
            }
        }
    }
}
