//! The controller: everything between the measured state and the commanded
//! rotor speeds, in the order of docs/semantics.md §9 — references → `D̂_p` → the
//! position input `U_p` of (25) → decoupling (5) → command filter → `D̂_a` → the
//! torques of (25) → speed inverter (7) — and the dynamics of the controller's own
//! states (command filter, disturbance observers, `∫e` of the PID baseline):
//! continuous at every RK4 stage, or, for sampled control, exactly discretised
//! with the inputs held over the period (§18).
//!
//! [`Controller`] is generic over the lanes `N`, the reference and the control
//! law, so its evaluation inlines into the RK4 stage with no dynamic dispatch.

use crate::control::command_filter::{CommandFilter, DiscreteFilter};
use crate::control::decoupling::decouple;
use crate::control::inverter::SpeedInverter;
use crate::control::law::ControlLaw;
use crate::control::observer::{self, Observer};
use crate::inputs::reference::{RefSample, Reference};
use crate::model::plant::{AttitudeTrig, RotationalModel, Wrench};
use crate::numerics::lanes::{gather, F};
use crate::scenario::Scenario;

// Offsets of the controller's states in its state slice (§15).
pub(crate) const XI: usize = 0; // ξ_φ, ξ_θ
pub(crate) const XI_DOT: usize = 2; // ξ̇_φ, ξ̇_θ
pub(crate) const Z_P: usize = 4; // position DO ẑ
pub(crate) const Z_A: usize = 7; // attitude DO ẑ
pub(crate) const E_INT: usize = 10; // ∫e (laws with an integral only)

/// Number of controller states: filter 4, observers 3 + 3, and `∫e` 6 for a law
/// with an integral.
pub const fn n_states(integral: bool) -> usize {
    if integral {
        16
    } else {
        10
    }
}

/// The controller's outputs at one evaluation (held between updates in sampled mode).
#[derive(Clone, Copy, Debug, Default)]
pub struct Control<const N: usize> {
    /// The reference's position and `ψ_d` the evaluation used.
    pub position_ref: [F<N>; 3],
    pub yaw_ref: F<N>,
    /// `ξ_φ, ξ_θ` the evaluation used (`φ_d`, `θ_d`).
    pub xi: [F<N>; 2],
    /// `e = X − X_d` and the manifold `s`, channels x, y, z, φ, θ, ψ.
    pub e: [F<N>; 6],
    pub s: [F<N>; 6],
    pub d_hat_p: [F<N>; 3],
    pub d_hat_a: [F<N>; 3],
    /// `U_p = [Ux, Uy, Uz]`.
    pub up: [F<N>; 3],
    /// Roll and pitch commands of (5).
    pub cmd: [F<N>; 2],
    pub xi_ddot: [F<N>; 2],
    /// `f` of (8) at the measured rates.
    pub drift: [F<N>; 3],
    /// `(U_F, τ)` and its clamped `ω_i²`.
    pub command: Wrench<N>,
    pub w2: [F<N>; 4],
}

/// The exact zero-order-hold discretisations of the controller's dynamics over
/// one control period (§18).
#[derive(Clone, Copy, Debug)]
pub struct Discretisation<const N: usize> {
    pub period: f64,
    filter: DiscreteFilter<N>,
    decay_p: F<N>,
    decay_a: F<N>,
}

/// The controller of `N` lanes with reference `R` and law `L`.
#[derive(Clone, Copy, Debug)]
pub struct Controller<const N: usize, R: Reference<N>, L: ControlLaw<N>> {
    reference: R,
    law: L,
    filter: CommandFilter<N>,
    position_observer: Observer<N>,
    attitude_observer: Observer<N>,
    inverter: SpeedInverter<N>,
    /// The controller's model of the vehicle (not the plant's when they differ).
    m: F<N>,
    g: F<N>,
    rot: RotationalModel<N>,
}

impl<const N: usize, R: Reference<N>, L: ControlLaw<N>> Controller<N, R, L> {
    /// Number of controller states of this law.
    pub const STATES: usize = n_states(L::INTEGRAL);

    /// `scs` share one structure (controller kind, observer and saturation
    /// switches); values differ per lane.
    pub fn new(scs: &[&Scenario; N], reference: R, law: L) -> Self {
        let vehicles = scs.map(|s| s.vehicle);
        Self {
            reference,
            law,
            filter: CommandFilter::new(&scs.map(|s| *s.controller.filter())),
            position_observer: Observer::new(&scs.map(|s| s.observer.position)),
            attitude_observer: Observer::new(&scs.map(|s| s.observer.attitude)),
            inverter: SpeedInverter::new(&scs.map(|s| s.actuators), &vehicles),
            m: gather(&vehicles, |v| v.m),
            g: gather(&vehicles, |v| v.g),
            rot: RotationalModel::new(&vehicles),
        }
    }

    /// The discretisations for a control period of `period` seconds.
    pub fn discretise(scs: &[&Scenario; N], period: f64) -> Discretisation<N> {
        Discretisation {
            period,
            filter: DiscreteFilter::new(&scs.map(|s| *s.controller.filter()), period),
            decay_p: observer::decay(&scs.map(|s| s.observer.position), period),
            decay_a: observer::decay(&scs.map(|s| s.observer.attitude), period),
        }
    }

    pub fn reference(&self) -> &R {
        &self.reference
    }

    /// `e`, `ė` over x, y, z, φ, θ, ψ: position against the reference, attitude
    /// against the filter states `xi` and the yaw reference (§5, §7).
    #[inline(always)]
    fn errors(r: &RefSample<N>, y: &[F<N>; 12], xi: &[F<N>; 2], xi_dot: &[F<N>; 2]) -> ([F<N>; 6], [F<N>; 6]) {
        let e = [
            y[0] - r.position[0],
            y[1] - r.position[1],
            y[2] - r.position[2],
            y[3] - xi[0],
            y[4] - xi[1],
            y[5] - r.yaw[0],
        ];
        let e_dot = [
            y[6] - r.velocity[0],
            y[7] - r.velocity[1],
            y[8] - r.velocity[2],
            y[9] - xi_dot[0],
            y[10] - xi_dot[1],
            y[11] - r.yaw[1],
        ];
        (e, e_dot)
    }

    /// The controller at time `t` on the measured output `y` with its states `s`
    /// (§9 order): references → D̂_p → U_p → (5) → filter → D̂_a → τ → (7). The
    /// feedback parts of both groups depend only on the state, so they are
    /// computed together first.
    #[inline(always)]
    pub fn evaluate(&self, t: F<N>, s: &[F<N>], y: &[F<N>; 12]) -> Control<N> {
        // a set-point is read in place (a copy of it per stage was measurable)
        let moving;
        let r = match self.reference.fixed() {
            Some(r) => r,
            None => {
                moving = self.reference.sample(t);
                &moving
            }
        };
        self.evaluate_at(r, s, y)
    }

    /// [`Self::evaluate`] against the reference sample `r` (the reference and its
    /// derivatives at the time of the evaluation).
    #[inline(always)]
    pub fn evaluate_at(&self, r: &RefSample<N>, s: &[F<N>], y: &[F<N>; 12]) -> Control<N> {
        self.evaluate_offset(r, s, y, None)
    }

    /// [`Self::evaluate_at`] with `offset` added to the position input `U_p` of
    /// (25) before the decoupling (5): a residual on the paper's controller, as a
    /// learning agent may add one (the observers see what is applied, as always).
    #[inline(always)]
    pub fn evaluate_offset(
        &self,
        r: &RefSample<N>,
        s: &[F<N>],
        y: &[F<N>; 12],
        offset: Option<&[F<N>; 3]>,
    ) -> Control<N> {
        let xi = [s[XI], s[XI + 1]];
        let xi_dot = [s[XI_DOT], s[XI_DOT + 1]];
        let (e, e_dot) = Self::errors(r, y, &xi, &xi_dot);
        let e_int: [F<N>; 6] = if L::INTEGRAL { s[E_INT..E_INT + 6].try_into().unwrap() } else { [F::splat(0.0); 6] };
        let (feedback, sliding) = self.law.feedback(&e, &e_dot, &e_int);

        // (25) for the position group, B = I, f = 0: U_p = ẍ_d − D̂_p − F; then (5)
        let d_hat_p = self.position_observer.estimate(&s[Z_P..Z_P + 3], &y[6..9]);
        let mut up = [
            r.acceleration[0] - d_hat_p[0] - feedback[0],
            r.acceleration[1] - d_hat_p[1] - feedback[1],
            r.acceleration[2] - d_hat_p[2] - feedback[2],
        ];
        if let Some(o) = offset {
            for i in 0..3 {
                up[i] += o[i];
            }
        }
        let cmd = decouple(&up, self.m, self.g, r.sin_yaw, r.cos_yaw);

        let xi_ddot = [
            self.filter.acceleration(cmd.phi, xi[0], xi_dot[0]),
            self.filter.acceleration(cmd.theta, xi[1], xi_dot[1]),
        ];
        let eta_d_ddot = [xi_ddot[0], xi_ddot[1], r.yaw[2]];

        let rate = &y[9..12];
        let d_hat_a = self.attitude_observer.estimate(&s[Z_A..Z_A + 3], rate);
        let drift = self.rot.drift(rate);
        // (25) for the attitude group: τ = B⁻¹ (η̈_d − f − D̂_a − F), B⁻¹ = diag(Ix, Iy, Iz)
        let inertia = &self.rot.inertia;
        let torque = [
            inertia[0] * (eta_d_ddot[0] - drift[0] - d_hat_a[0] - feedback[3]),
            inertia[1] * (eta_d_ddot[1] - drift[1] - d_hat_a[1] - feedback[4]),
            inertia[2] * (eta_d_ddot[2] - drift[2] - d_hat_a[2] - feedback[5]),
        ];
        let command = Wrench { thrust: cmd.thrust, torque };
        let w2 = self.inverter.command(&command);
        Control {
            position_ref: r.position,
            yaw_ref: r.yaw[0],
            xi,
            e,
            s: sliding,
            d_hat_p,
            d_hat_a,
            up,
            cmd: [cmd.phi, cmd.theta],
            xi_ddot,
            drift,
            command,
            w2,
        }
    }

    /// [`Self::evaluate`] as a call, for the paths that run once per run or per
    /// control period (keeps the inlined copies to the RK4 stages).
    #[inline(never)]
    pub fn evaluate_outlined(&self, t: F<N>, s: &[F<N>], y: &[F<N>; 12]) -> Control<N> {
        self.evaluate(t, s, y)
    }

    /// The initial controller states on the true output `y` at `t0`: the filter
    /// at rest at the initial command `cmd(t0)`, `D̂(t0) = 0` (§7, §8, §15).
    pub fn initialise(&self, t0: f64, s: &mut [F<N>], y: &[F<N>; 12]) {
        s[Z_P..Z_P + 3].copy_from_slice(&self.position_observer.initial_state(&y[6..9]));
        s[Z_A..Z_A + 3].copy_from_slice(&self.attitude_observer.initial_state(&y[9..12]));
        let c = self.evaluate_outlined(F::splat(t0), s, y);
        s[XI] = c.cmd[0];
        s[XI + 1] = c.cmd[1];
    }

    /// `f + B U_applied` of the attitude group as the controller's model sees it (§8).
    #[inline(always)]
    fn known_attitude_acc(&self, drift: &[F<N>; 3], applied: &Wrench<N>) -> [F<N>; 3] {
        let b = &self.rot.b;
        [drift[0] + b[0] * applied.torque[0], drift[1] + b[1] * applied.torque[1], drift[2] + b[2] * applied.torque[2]]
    }

    /// Continuous control: the time derivative `ds` of the controller states `s`
    /// after the evaluation `c`, with the wrench the rotors `applied` and the
    /// measured attitude's trigonometry `trig` (observers see `B U_applied` through
    /// the controller's model, §8).
    #[inline(always)]
    pub fn derivative(&self, s: &[F<N>], c: &Control<N>, trig: &AttitudeTrig<N>, applied: &Wrench<N>, ds: &mut [F<N>]) {
        let zp_dot =
            self.position_observer.derivative(&trig.thrust_acceleration(applied.thrust, self.m, self.g), &c.d_hat_p);
        let za_dot = self.attitude_observer.derivative(&self.known_attitude_acc(&c.drift, applied), &c.d_hat_a);
        ds[XI..XI + 2].copy_from_slice(&[s[XI_DOT], s[XI_DOT + 1]]);
        ds[XI_DOT..XI_DOT + 2].copy_from_slice(&c.xi_ddot);
        ds[Z_P..Z_P + 3].copy_from_slice(&zp_dot);
        ds[Z_A..Z_A + 3].copy_from_slice(&za_dot);
        if L::INTEGRAL {
            ds[E_INT..E_INT + 6].copy_from_slice(&c.e);
        }
    }

    /// Sampled control: advances the states `s` over one period after the
    /// evaluation `c` on the measured output `y`, its inputs held (exact ZOH
    /// discretisations; `∫e` by the rectangle rule).
    pub fn discrete_step(
        &self,
        z: &Discretisation<N>,
        s: &mut [F<N>],
        c: &Control<N>,
        trig: &AttitudeTrig<N>,
        applied: &Wrench<N>,
        y: &[F<N>; 12],
    ) {
        let zp = self.position_observer.discrete_step(
            z.decay_p,
            &s[Z_P..Z_P + 3],
            &trig.thrust_acceleration(applied.thrust, self.m, self.g),
            &y[6..9],
        );
        let za = self.attitude_observer.discrete_step(
            z.decay_a,
            &s[Z_A..Z_A + 3],
            &self.known_attitude_acc(&c.drift, applied),
            &y[9..12],
        );
        for i in 0..2 {
            (s[XI + i], s[XI_DOT + i]) = z.filter.step(c.cmd[i], s[XI + i], s[XI_DOT + i]);
        }
        s[Z_P..Z_P + 3].copy_from_slice(&zp);
        s[Z_A..Z_A + 3].copy_from_slice(&za);
        if L::INTEGRAL {
            for i in 0..6 {
                s[E_INT + i] += c.e[i] * z.period;
            }
        }
    }
}
