//! The closed loop of SPEC §9: one augmented state (plant 12, rotor speeds 4,
//! command filter 4, position DO 3, attitude DO 3, and ∫e 6 for the PID baseline
//! only), the whole controller evaluated at every RK4 stage — or, with a control
//! rate, at its sampling instants with zero-order hold between — recording and
//! metrics.
//!
//! [`ClosedLoop`] is generic over the number of lanes `N` (runs side by side, see
//! [`crate::lanes`]), the state size, the plant, the reference and the control law,
//! so a stage is straight-line code with no dynamic dispatch; [`simulate`] picks
//! the instantiation from the scenario once, outside the loop, and
//! [`simulate_block`] runs eight compatible scenarios at once. Both dispatch at run
//! time to code compiled for the CPU's vector extensions; every path gives the
//! same bits.

use crate::actuators::{rotor_speed, Actuators};
use crate::controller::{ControlLaw, Ftsc, Pid, Tsmc};
use crate::decoupling::decouple;
use crate::disturbance::Disturbance;
use crate::error::{Divergence, Error, Result};
use crate::filter::{CommandFilter, DiscreteFilter};
use crate::integrate::{rk4_step_lanes, System};
use crate::lanes::{gather, F};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::observer::{self, Observer};
use crate::plant::{AttitudeTrig, PaperPlant, Plant, PlantInput, RotationalModel, Wrench, NQ};
use crate::math;
use crate::reference::{RefSample, Reference};
use crate::scenario::{ControllerSpec, PlantModel, ReferenceSpec, Scenario};
use crate::sensors::Sensors;
use crate::reference::Trajectory;
use crate::rigid_body::RigidBody;
use crate::wind::{ExoStep, Exogenous};

/// Size of the augmented state of the FTSC and TSMC loops: plant 12, rotor
/// speeds 4 (used with motor lag), then SPEC §9's filter and observer states.
pub const NX: usize = 26;
/// The PID loop adds `∫e` over the six channels.
pub const NX_PID: usize = 32;
const ROT: usize = 12; // ω1..ω4 of lagged rotors
const XI: usize = 16; // ξ_φ, ξ_θ
const XI_DOT: usize = 18; // ξ̇_φ, ξ̇_θ
const Z_P: usize = 20; // position DO ẑ
const Z_A: usize = 23; // attitude DO ẑ
const E_INT: usize = 26; // ∫e (PID only)

/// One recorded signal: its name and, per channel, the column key, the symbol and
/// the unit (SPEC §12).
#[derive(Clone, Copy, Debug)]
pub struct Signal {
    pub name: &'static str,
    /// `(key, symbol, unit)` per channel; the column is `name.key` (`name` alone
    /// for a one-channel signal).
    pub channels: &'static [(&'static str, &'static str, &'static str)],
}

impl Signal {
    pub const fn width(&self) -> usize {
        self.channels.len()
    }
}

const XYZ_M: [(&str, &str, &str); 3] = [("x", "x", "m"), ("y", "y", "m"), ("z", "z", "m")];
const D6: [(&str, &str, &str); 6] =
    [("x", "dx", "m/s²"), ("y", "dy", "m/s²"), ("z", "dz", "m/s²"), ("phi", "dφ", "rad/s²"), ("theta", "dθ", "rad/s²"), ("psi", "dψ", "rad/s²")];

/// Recorded signals, in column order (SPEC §12).
pub const SIGNALS: [Signal; 14] = [
    Signal { name: "t", channels: &[("", "t", "s")] },
    Signal { name: "position", channels: &XYZ_M },
    Signal { name: "attitude", channels: &[("phi", "φ", "rad"), ("theta", "θ", "rad"), ("psi", "ψ", "rad")] },
    Signal { name: "velocity", channels: &[("x", "ẋ", "m/s"), ("y", "ẏ", "m/s"), ("z", "ż", "m/s")] },
    Signal { name: "attitude_rate", channels: &[("phi", "φ̇", "rad/s"), ("theta", "θ̇", "rad/s"), ("psi", "ψ̇", "rad/s")] },
    Signal { name: "position_ref", channels: &[("x", "x_d", "m"), ("y", "y_d", "m"), ("z", "z_d", "m")] },
    Signal { name: "attitude_ref", channels: &[("phi", "φ_d", "rad"), ("theta", "θ_d", "rad"), ("psi", "ψ_d", "rad")] },
    Signal { name: "virtual_control", channels: &[("x", "Ux", "m/s²"), ("y", "Uy", "m/s²"), ("z", "Uz", "m/s²")] },
    Signal { name: "thrust", channels: &[("", "U_F", "N")] },
    Signal { name: "torque", channels: &[("x", "τx", "N·m"), ("y", "τy", "N·m"), ("z", "τz", "N·m")] },
    Signal {
        name: "rotor_speed",
        channels: &[("1", "ω1", "rad/s"), ("2", "ω2", "rad/s"), ("3", "ω3", "rad/s"), ("4", "ω4", "rad/s")],
    },
    Signal { name: "disturbance", channels: &D6 },
    Signal {
        name: "disturbance_estimate",
        channels: &[
            ("x", "D̂x", "m/s²"),
            ("y", "D̂y", "m/s²"),
            ("z", "D̂z", "m/s²"),
            ("phi", "D̂φ", "rad/s²"),
            ("theta", "D̂θ", "rad/s²"),
            ("psi", "D̂ψ", "rad/s²"),
        ],
    },
    Signal {
        name: "sliding",
        channels: &[
            ("x", "s_x", "m/s"),
            ("y", "s_y", "m/s"),
            ("z", "s_z", "m/s"),
            ("phi", "s_φ", "rad/s"),
            ("theta", "s_θ", "rad/s"),
            ("psi", "s_ψ", "rad/s"),
        ],
    },
];

/// Number of recorded columns.
pub const N_COLUMNS: usize = {
    let mut n = 0;
    let mut k = 0;
    while k < SIGNALS.len() {
        n += SIGNALS[k].width();
        k += 1;
    }
    n
};

/// A run has diverged when any augmented-state component is non-finite or larger
/// than this in magnitude (SPEC is silent; with the default units 1e12 m, rad/s, …
/// is far past any physical state, and a loop that got there does not come back:
/// trigonometric terms are bounded, so a runaway can stay finite for a long time).
pub const DIVERGENCE_LIMIT: f64 = 1e12;

/// Runs per block of [`simulate_block`].
pub const BLOCK: usize = 8;

/// Everything the controller computes at one stage, besides the state derivative.
#[derive(Clone, Copy, Debug, Default)]
pub struct Signals<const N: usize> {
    /// The plant's true output `X, Ẋ` (the recorded state).
    pub output: [F<N>; 12],
    pub position_ref: [F<N>; 3],
    pub attitude_ref: [F<N>; 3],
    /// `e = X − X_d` over x, y, z, φ, θ, ψ: the controller's at a stage, the true
    /// one (what the metrics measure) at a recorded step, see [`ClosedLoop::run`].
    pub error: [F<N>; 6],
    pub virtual_control: [F<N>; 3],
    pub applied: Wrench<N>,
    pub omega_sq: [F<N>; 4],
    pub disturbance: [F<N>; 6],
    pub disturbance_estimate: [F<N>; 6],
    pub sliding: [F<N>; 6],
}

fn of_lane<const N: usize, const M: usize>(x: &[F<N>; M], k: usize) -> [f64; M] {
    x.map(|v| v.0[k])
}

impl<const N: usize> Signals<N> {
    /// `(Ux, Uy, Uz, τx, τy, τz)`, the channels of the effort and chattering metrics.
    #[inline(always)]
    pub fn controls(&self) -> [F<N>; 6] {
        let (u, tq) = (&self.virtual_control, &self.applied.torque);
        [u[0], u[1], u[2], tq[0], tq[1], tq[2]]
    }

    fn write_row(&self, t: f64, k: usize, out: &mut Vec<f64>) {
        out.push(t);
        out.extend_from_slice(&of_lane(&self.output, k));
        out.extend_from_slice(&of_lane(&self.position_ref, k));
        out.extend_from_slice(&of_lane(&self.attitude_ref, k));
        out.extend_from_slice(&of_lane(&self.virtual_control, k));
        out.push(self.applied.thrust.0[k]);
        out.extend_from_slice(&of_lane(&self.applied.torque, k));
        out.extend_from_slice(&rotor_speed(&of_lane(&self.omega_sq, k)));
        out.extend_from_slice(&of_lane(&self.disturbance, k));
        out.extend_from_slice(&of_lane(&self.disturbance_estimate, k));
        out.extend_from_slice(&of_lane(&self.sliding, k));
    }
}

/// The result of a run: recorded rows and metrics.
#[derive(Clone, Debug)]
pub struct Run {
    /// Row-major `rows × N_COLUMNS` (empty when recording is off).
    pub data: Vec<f64>,
    pub rows: usize,
    pub metrics: Metrics,
    /// RK4 steps completed.
    pub steps: u64,
    /// The step `set-point − initial` each channel x, y, z, φ, θ, ψ was asked to
    /// make (NaN where there is none: φ, θ, references that are not set-points).
    pub step: [f64; 6],
    /// The final set-point of each channel (NaN where there is none).
    pub set_point: [f64; 6],
}

/// The controller's outputs at one evaluation (held between updates in sampled mode).
#[derive(Clone, Copy, Debug, Default)]
struct Control<const N: usize> {
    /// The reference's position and `ψ_d` the evaluation used.
    position_ref: [F<N>; 3],
    yaw_ref: F<N>,
    /// `ξ_φ, ξ_θ` the evaluation used.
    xi: [F<N>; 2],
    e: [F<N>; 6],
    s: [F<N>; 6],
    d_hat_p: [F<N>; 3],
    d_hat_a: [F<N>; 3],
    up: [F<N>; 3],
    /// Roll and pitch commands of (5).
    cmd: [F<N>; 2],
    xi_ddot: [F<N>; 2],
    /// `f` of (8) at the measured rates.
    drift: [F<N>; 3],
    /// `(U_F, τ)` and its clamped `ω_i²`.
    command: Wrench<N>,
    w2: [F<N>; 4],
}

/// Inputs of one RK4 step besides the state.
#[derive(Clone, Copy, Debug)]
struct StepInputs<'a, const N: usize> {
    exo: Option<&'a ExoStep<N>>,
    /// Sensor bias + noise of this step (continuous mode).
    sensor_error: Option<&'a [F<N>; 12]>,
    /// The held control (sampled mode).
    held: Option<&'a Control<N>>,
}

/// Discretised controller dynamics of sampled mode.
#[derive(Clone, Copy, Debug)]
struct Sampled<const N: usize> {
    every: u64,
    period: f64,
    filter: DiscreteFilter<N>,
    decay_p: F<N>,
    decay_a: F<N>,
}

pub struct ClosedLoop<const N: usize, const X: usize, P: Plant<N>, R: Reference<N>, L: ControlLaw<N>> {
    plant: P,
    reference: R,
    law: L,
    actuators: Actuators<N>,
    filter: CommandFilter<N>,
    position_observer: Observer<N>,
    attitude_observer: Observer<N>,
    disturbance: Disturbance<N>,
    exogenous: Exogenous<N>,
    sensors: Sensors<N>,
    sampled: Option<Sampled<N>>,
    /// The controller's model (not the plant's when they differ).
    m: F<N>,
    g: F<N>,
    rot: RotationalModel<N>,
}

impl<const N: usize, const X: usize, P: Plant<N>, R: Reference<N>, L: ControlLaw<N>> ClosedLoop<N, X, P, R, L> {
    /// `scs` must be [`compatible`] (one structure, per-lane values).
    pub fn new(scs: &[&Scenario; N], plant: P, reference: R, law: L) -> Self {
        assert_eq!(X, if L::INTEGRAL { NX_PID } else { NX }, "state size of this law");
        let vehicles = scs.map(|s| s.vehicle);
        let plants = scs.map(|s| s.plant.vehicle(&s.vehicle));
        let filters = scs.map(|s| *s.controller.filter());
        let position_obs = scs.map(|s| s.observer.position);
        let attitude_obs = scs.map(|s| s.observer.attitude);
        let first = scs[0];
        let sampled = (first.control_every() > 0).then(|| {
            let every = first.control_every();
            let period = every as f64 * first.simulation.dt;
            Sampled {
                every,
                period,
                filter: DiscreteFilter::new(&filters, period),
                decay_p: observer::decay(&position_obs, period),
                decay_a: observer::decay(&attitude_obs, period),
            }
        });
        Self {
            plant,
            reference,
            law,
            actuators: Actuators::new(
                &scs.map(|s| s.actuators),
                &vehicles,
                &plants,
                first.plant.model == PlantModel::RigidBody,
            ),
            filter: CommandFilter::new(&filters),
            position_observer: Observer::new(&position_obs),
            attitude_observer: Observer::new(&attitude_obs),
            disturbance: Disturbance::new(&scs.map(|s| &s.disturbance[..])),
            exogenous: Exogenous::from_scenarios(scs),
            sensors: Sensors::new(&scs.map(|s| s.sensors), &scs.map(|s| s.simulation.seed)),
            sampled,
            m: gather(&vehicles, |v| v.m),
            g: gather(&vehicles, |v| v.g),
            rot: RotationalModel::new(&vehicles),
        }
    }

    /// `e`, `ė` over x, y, z, φ, θ, ψ: position against the reference, attitude
    /// against the filter states `xi` and the yaw reference (SPEC §5, §7).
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

    /// The controller at time `t` on the measured output `y` and the controller
    /// states in `x` (SPEC §9 order): references → D̂_p → U_p → (5) → filter → D̂_a
    /// → τ → (7). The feedback parts of both groups depend only on the state, so
    /// they are computed together first.
    #[inline(always)]
    fn control(&self, t: F<N>, x: &[F<N>; X], y: &[F<N>; 12]) -> Control<N> {
        // a set-point is read in place (a copy of it per stage was measurable)
        let moving;
        let r = match self.reference.fixed() {
            Some(r) => r,
            None => {
                moving = self.reference.sample(t);
                &moving
            }
        };
        let xi = [x[XI], x[XI + 1]];
        let xi_dot = [x[XI_DOT], x[XI_DOT + 1]];
        let (e, e_dot) = Self::errors(r, y, &xi, &xi_dot);
        let e_int: [F<N>; 6] = if L::INTEGRAL { x[E_INT..E_INT + 6].try_into().unwrap() } else { [F::splat(0.0); 6] };
        let (feedback, s) = self.law.feedback(&e, &e_dot, &e_int);

        // D̂_p and (25) for the position group (B = I, f = 0), then (5)
        let d_hat_p = self.position_observer.estimate(&x[Z_P..Z_P + 3], &y[6..9]);
        let up = [
            r.acceleration[0] - d_hat_p[0] - feedback[0],
            r.acceleration[1] - d_hat_p[1] - feedback[1],
            r.acceleration[2] - d_hat_p[2] - feedback[2],
        ];
        let cmd = decouple(&up, self.m, self.g, r.sin_yaw, r.cos_yaw);

        let xi_ddot = [
            self.filter.acceleration(cmd.phi, xi[0], xi_dot[0]),
            self.filter.acceleration(cmd.theta, xi[1], xi_dot[1]),
        ];
        let eta_d_ddot = [xi_ddot[0], xi_ddot[1], r.yaw[2]];

        let rate = &y[9..12];
        let d_hat_a = self.attitude_observer.estimate(&x[Z_A..Z_A + 3], rate);
        let drift = self.rot.drift(rate);
        // (25) for the attitude group: τ = B⁻¹ (η̈_d − f − D̂_a − F), B⁻¹ = diag(Ix, Iy, Iz)
        let inertia = &self.rot.inertia;
        let torque = [
            inertia[0] * (eta_d_ddot[0] - drift[0] - d_hat_a[0] - feedback[3]),
            inertia[1] * (eta_d_ddot[1] - drift[1] - d_hat_a[1] - feedback[4]),
            inertia[2] * (eta_d_ddot[2] - drift[2] - d_hat_a[2] - feedback[5]),
        ];
        let command = Wrench { thrust: cmd.thrust, torque };
        let w2 = self.actuators.command(&command);
        Control { position_ref: r.position, yaw_ref: r.yaw[0], xi, e, s, d_hat_p, d_hat_a, up, cmd: [cmd.phi, cmd.theta], xi_ddot, drift, command, w2 }
    }

    /// [`Self::control`] as a call, for the paths that run once per run or per
    /// controller period (keeps the inlined copies to the RK4 stages).
    #[inline(never)]
    fn control_outlined(&self, t: F<N>, x: &[F<N>; X], y: &[F<N>; 12]) -> Control<N> {
        self.control(t, x, y)
    }

    /// `f + B U_applied` of the attitude group as the controller's model sees it (SPEC §8).
    #[inline(always)]
    fn known_attitude_acc(&self, drift: &[F<N>; 3], applied: &Wrench<N>) -> [F<N>; 3] {
        let b = &self.rot.b;
        [drift[0] + b[0] * applied.torque[0], drift[1] + b[1] * applied.torque[1], drift[2] + b[2] * applied.torque[2]]
    }

    /// The plant's output and what the controller measures of it.
    #[inline(always)]
    fn measure(&self, q: &[F<N>; NQ], error: Option<&[F<N>; 12]>) -> (AttitudeTrig<N>, [F<N>; 12], [F<N>; 12], AttitudeTrig<N>) {
        let trig = AttitudeTrig::new(&q[3..6]);
        let y_true = self.plant.output(q, &trig);
        match error {
            None => (trig, y_true, y_true, trig),
            Some(err) => {
                let y: [F<N>; 12] = std::array::from_fn(|i| y_true[i] + err[i]);
                let trig_c = if self.sensors.perturbs_attitude() { sensed_trig(&y) } else { trig };
                (trig, y_true, y, trig_c)
            }
        }
    }

    /// The initial augmented state: filter at `cmd(0)` at rest, `D̂(0) = 0` (SPEC §7,
    /// §8), lagged rotors at the speeds of the initial command; from the true output.
    pub fn initial_state(&self, q0: &[F<N>; NQ]) -> [F<N>; X] {
        let mut x = [F::splat(0.0); X];
        x[..NQ].copy_from_slice(q0);
        let (_, y, _, _) = self.measure(q0, None);
        x[Z_P..Z_P + 3].copy_from_slice(&self.position_observer.initial_state(&y[6..9]));
        x[Z_A..Z_A + 3].copy_from_slice(&self.attitude_observer.initial_state(&y[9..12]));
        let t0 = F::splat(0.0);
        let c = self.control_outlined(t0, &x, &y);
        x[XI] = c.cmd[0];
        x[XI + 1] = c.cmd[1];
        if self.actuators.lags() {
            let c = self.control_outlined(t0, &x, &y);
            x[ROT..ROT + 4].copy_from_slice(&Actuators::steady_speeds(&c.w2));
        }
        x
    }

    /// One stage: the controller (or the held one), rotors, plant with `d(t)` and
    /// wind, observers.
    #[inline(always)]
    fn stage(&self, t: f64, x: &[F<N>; X], inp: &StepInputs<N>) -> ([F<N>; X], Signals<N>) {
        let tl = F::splat(t);
        let q: &[F<N>; NQ] = x[..NQ].try_into().unwrap();
        let (trig, y_true, y, trig_c) = self.measure(q, inp.sensor_error);
        let computed;
        let c = match inp.held {
            Some(held) => held,
            None => {
                computed = self.control(tl, x, &y);
                &computed
            }
        };
        let rotors: &[F<N>; 4] = x[ROT..ROT + 4].try_into().unwrap();
        let act = self.actuators.actuate(&c.command, &c.w2, rotors);

        let mut d = self.disturbance.at(t);
        let mut wind = [F::splat(0.0); 3];
        if let Some(exo) = inp.exo {
            let random = exo.random_disturbance(t);
            for i in 0..6 {
                d[i] = d[i] + random[i];
            }
            wind = exo.wind(t);
        }
        let input = PlantInput { wrench: act.applied, rotor_speed_sum: act.speed_sum, wind, d };
        let dq = self.plant.derivative(q, &trig, &input);

        let mut dx = [F::splat(0.0); X];
        dx[..NQ].copy_from_slice(&dq);
        if self.actuators.lags() {
            dx[ROT..ROT + 4].copy_from_slice(&act.rotor_rate);
        }
        if inp.held.is_none() {
            // B U_applied as the controller's model sees it (SPEC §8)
            let zp_dot = self
                .position_observer
                .derivative(&trig_c.thrust_acceleration(act.applied.thrust, self.m, self.g), &c.d_hat_p);
            let za_dot = self.attitude_observer.derivative(&self.known_attitude_acc(&c.drift, &act.applied), &c.d_hat_a);
            dx[XI..XI + 2].copy_from_slice(&[x[XI_DOT], x[XI_DOT + 1]]);
            dx[XI_DOT..XI_DOT + 2].copy_from_slice(&c.xi_ddot);
            dx[Z_P..Z_P + 3].copy_from_slice(&zp_dot);
            dx[Z_A..Z_A + 3].copy_from_slice(&za_dot);
            if L::INTEGRAL {
                dx[E_INT..E_INT + 6].copy_from_slice(&c.e);
            }
        }

        let signals = Signals {
            output: y_true,
            position_ref: c.position_ref,
            attitude_ref: [c.xi[0], c.xi[1], c.yaw_ref],
            error: c.e,
            virtual_control: c.up,
            applied: act.applied,
            omega_sq: act.omega_sq,
            disturbance: d,
            disturbance_estimate: [c.d_hat_p[0], c.d_hat_p[1], c.d_hat_p[2], c.d_hat_a[0], c.d_hat_a[1], c.d_hat_a[2]],
            sliding: c.s,
        };
        (dx, signals)
    }

    /// At a recorded step with sensor errors or a held control, the error of the
    /// true output against the reference at `t` (the controller's own differs),
    /// and in sampled mode the reference at `t` rather than the held one.
    fn true_error(&self, t: f64, sig: &mut Signals<N>) {
        if self.sampled.is_some() {
            let r = self.reference.sample(F::splat(t));
            sig.position_ref = r.position;
            sig.attitude_ref[2] = r.yaw[0];
        }
        let (y, rp, ra) = (&sig.output, &sig.position_ref, &sig.attitude_ref);
        sig.error = [y[0] - rp[0], y[1] - rp[1], y[2] - rp[2], y[3] - ra[0], y[4] - ra[1], y[5] - ra[2]];
    }

    /// Sampled mode, at an update instant: evaluates the controller on the
    /// measured state, then advances the discrete controller states in `x` to the
    /// next instant (exact ZOH discretisations; `∫e` by the rectangle rule).
    #[inline(never)]
    fn update(&self, sampled: &Sampled<N>, t: f64, x: &mut [F<N>; X], error: Option<&[F<N>; 12]>) -> Control<N> {
        let q: &[F<N>; NQ] = x[..NQ].try_into().unwrap();
        let (_, _, y, trig_c) = self.measure(q, error);
        let c = self.control_outlined(F::splat(t), x, &y);
        let rotors: [F<N>; 4] = x[ROT..ROT + 4].try_into().unwrap();
        let applied = self.actuators.actuate(&c.command, &c.w2, &rotors).applied;
        let zp = self.position_observer.discrete_step(
            sampled.decay_p,
            &x[Z_P..Z_P + 3],
            &trig_c.thrust_acceleration(applied.thrust, self.m, self.g),
            &y[6..9],
        );
        let za = self
            .attitude_observer
            .discrete_step(sampled.decay_a, &x[Z_A..Z_A + 3], &self.known_attitude_acc(&c.drift, &applied), &y[9..12]);
        for i in 0..2 {
            (x[XI + i], x[XI_DOT + i]) = sampled.filter.step(c.cmd[i], x[XI + i], x[XI_DOT + i]);
        }
        x[Z_P..Z_P + 3].copy_from_slice(&zp);
        x[Z_A..Z_A + 3].copy_from_slice(&za);
        if L::INTEGRAL {
            for i in 0..6 {
                x[E_INT + i] = x[E_INT + i] + c.e[i] * sampled.period;
            }
        }
        c
    }

    /// Integrates `n_steps` RK4 steps of `dt` from `q0` on every lane, recording
    /// every `record_every` steps when `record` is set; metrics are always
    /// computed. A lane that diverges is reported as such and restarted from its
    /// initial state so that it cannot slow the other lanes down; its restart is
    /// never recorded.
    #[inline(always)]
    pub fn run(&self, q0: &[F<N>; NQ], dt: f64, n_steps: u64, record_every: u64, record: bool) -> [Result<Run>; N] {
        let rows_total = (n_steps / record_every + 1) as usize;
        let mut data: [Vec<f64>; N] =
            std::array::from_fn(|_| Vec::with_capacity(if record { rows_total * N_COLUMNS } else { 0 }));
        let target = self.reference.step_target();
        let (step, set_point) = (step_sizes(&target, q0), set_points(&target));
        let mut metrics = MetricsAccumulator::new(step, set_point);
        let mut failed: [Option<Box<Divergence>>; N] = std::array::from_fn(|_| None);
        let x0 = self.initial_state(q0);
        let mut x = x0;
        let mut exogenous = self.exogenous.clone();
        let exo_on = exogenous.is_active();
        let ideal = self.sensors.is_ideal();
        let mut held: Option<Control<N>> = None;
        let mut k: u64 = 0;
        loop {
            let t = k as f64 * dt; // multiplied, not accumulated (SPEC §9)
            let mut sensor_error = None;
            match &self.sampled {
                None if !ideal => sensor_error = Some(self.sensors.errors(k)),
                None => {}
                Some(sampled) if k % sampled.every == 0 => {
                    let error = (!ideal).then(|| self.sensors.errors(k / sampled.every));
                    held = Some(self.update(sampled, t, &mut x, error.as_ref()));
                }
                Some(_) => {}
            }
            let exo_step;
            let exo = if exo_on {
                exo_step = exogenous.step(k);
                Some(&exo_step)
            } else {
                None
            };
            let inp = StepInputs { exo, sensor_error: sensor_error.as_ref(), held: held.as_ref() };
            let (k1, mut sig) = self.stage(t, &x, &inp);
            // all lanes, failed ones too (their metrics were taken when they failed)
            let u = sig.controls();
            metrics.step_control(&u);
            if k % record_every == 0 {
                if !ideal || self.sampled.is_some() {
                    self.true_error(t, &mut sig);
                }
                let y: &[F<N>; 6] = sig.output[..6].try_into().unwrap();
                metrics.sample(t, &sig.error, y, &u);
                if record {
                    for lane in 0..N {
                        if failed[lane].is_none() {
                            sig.write_row(t, lane, &mut data[lane]);
                        }
                    }
                }
            }
            if k == n_steps {
                break;
            }
            x = rk4_step_lanes(&Step { cl: self, inp: &inp }, t, &x, &k1, dt);
            k += 1;
            // lanes whose state is still finite and bounded (NaN compares false)
            let mut bounded = [true; N];
            for v in &x {
                for lane in 0..N {
                    bounded[lane] &= v.0[lane].abs() <= DIVERGENCE_LIMIT;
                }
            }
            if bounded.iter().all(|&b| b) {
                continue;
            }
            for lane in 0..N {
                if failed[lane].is_some() || bounded[lane] {
                    continue;
                }
                let lane_data = std::mem::take(&mut data[lane]);
                let rows = lane_data.len() / N_COLUMNS;
                failed[lane] = Some(Box::new(Divergence {
                    t: k as f64 * dt,
                    state: std::array::from_fn(|i| x[i].0[lane]),
                    partial: Run {
                        data: lane_data,
                        rows,
                        metrics: metrics.finish(lane),
                        steps: k,
                        step: of_lane(&step, lane),
                        set_point: of_lane(&set_point, lane),
                    },
                }));
                for i in 0..X {
                    x[i].0[lane] = x0[i].0[lane];
                }
            }
            if failed.iter().all(Option::is_some) {
                break;
            }
        }
        let mut data = data.into_iter();
        std::array::from_fn(|lane| {
            let d = data.next().expect("one recording per lane");
            match failed[lane].take() {
                Some(div) => Err(Error::Diverged(div)),
                None => {
                    let rows = d.len() / N_COLUMNS;
                    Ok(Run {
                        data: d,
                        rows,
                        metrics: metrics.finish(lane),
                        steps: n_steps,
                        step: of_lane(&step, lane),
                        set_point: of_lane(&set_point, lane),
                    })
                }
            }
        })
    }
}

/// The trigonometry of measured angles (a call: rare, and large inlined).
#[inline(never)]
fn sensed_trig<const N: usize>(y: &[F<N>; 12]) -> AttitudeTrig<N> {
    AttitudeTrig::new(&y[3..6])
}

/// The right-hand side of one RK4 step: the closed loop with that step's inputs.
struct Step<'a, const N: usize, const X: usize, P: Plant<N>, R: Reference<N>, L: ControlLaw<N>> {
    cl: &'a ClosedLoop<N, X, P, R, L>,
    inp: &'a StepInputs<'a, N>,
}

impl<const N: usize, const X: usize, P: Plant<N>, R: Reference<N>, L: ControlLaw<N>> System<F<N>, X> for Step<'_, N, X, P, R, L> {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &[F<N>; X]) -> [F<N>; X] {
        self.cl.stage(t, x, self.inp).0
    }
}

/// Steps asked of x, y, z, ψ by a set-point reference (NaN for φ, θ, whose
/// references come from the filter).
fn step_sizes<const N: usize>(target: &Option<[F<N>; 4]>, q0: &[F<N>; NQ]) -> [F<N>; 6] {
    let none = F::splat(f64::NAN);
    match target {
        Some(p) => [p[0] - q0[0], p[1] - q0[1], p[2] - q0[2], none, none, p[3] - q0[5]],
        None => [none; 6],
    }
}

/// The set-points of x, y, z, ψ of a set-point reference (NaN for φ, θ).
fn set_points<const N: usize>(target: &Option<[F<N>; 4]>) -> [F<N>; 6] {
    let none = F::splat(f64::NAN);
    match target {
        Some(p) => [p[0], p[1], p[2], none, none, p[3]],
        None => [none; 6],
    }
}

/// Initial plant state of a scenario: `P, η, Ṗ` and `η̇` (model (4)) or the body
/// rates that give it (rigid body).
pub fn initial_plant_state(sc: &Scenario) -> [f64; NQ] {
    let i = &sc.initial;
    let mut q = [0.0; NQ];
    q[0..3].copy_from_slice(&i.position);
    q[3..6].copy_from_slice(&i.attitude);
    q[6..9].copy_from_slice(&i.velocity);
    q[9..12].copy_from_slice(&i.attitude_rate);
    if sc.plant.model == PlantModel::RigidBody {
        q[9..12].copy_from_slice(&body_rates(&i.attitude, &i.attitude_rate));
    }
    q
}

/// Body rates `ω = W(η) η̇` of ZYX Euler angles: `p = φ̇ − ψ̇ sθ`,
/// `q = θ̇ cφ + ψ̇ cθ sφ`, `r = −θ̇ sφ + ψ̇ cθ cφ` (the inverse of the kinematics in
/// [`crate::rigid_body`]).
pub fn body_rates(eta: &[f64; 3], eta_dot: &[f64; 3]) -> [f64; 3] {
    let (sphi, cphi) = math::sin_cos(eta[0]);
    let (stheta, ctheta) = math::sin_cos(eta[1]);
    let [dphi, dtheta, dpsi] = *eta_dot;
    [dphi - dpsi * stheta, dtheta * cphi + dpsi * ctheta * sphi, -dtheta * sphi + dpsi * ctheta * cphi]
}


/// Largest recording [`simulate_with`] accepts, in bytes.
pub const MAX_RECORD_BYTES: u64 = 4 << 30;

/// Bytes the recording of a scenario takes.
pub fn record_bytes(sc: &Scenario) -> u64 {
    sc.record_rows() * (N_COLUMNS as u64) * 8
}

/// Whether scenarios can share a block: the same controller kind, plant model,
/// reference structure, integration grid and control rate, observer, saturation
/// and lag switches, actuator pass-through, and disturbance, wind and sensor
/// structure. Values (gains, parameters, amplitudes, initial state, references,
/// seeds) may differ.
pub fn compatible(a: &Scenario, b: &Scenario) -> bool {
    std::mem::discriminant(&a.controller) == std::mem::discriminant(&b.controller)
        && a.plant.model == b.plant.model
        && ReferenceSpec::same_structure(&a.reference, &b.reference)
        && a.simulation.dt == b.simulation.dt
        && a.n_steps() == b.n_steps()
        && a.simulation.record_every == b.simulation.record_every
        && a.control_every() == b.control_every()
        && a.observer.position.enabled == b.observer.position.enabled
        && a.observer.attitude.enabled == b.observer.attitude.enabled
        && a.actuators.saturation == b.actuators.saturation
        && (a.actuators.time_constant > 0.0) == (b.actuators.time_constant > 0.0)
        && Actuators::<1>::passes_through(&a.actuators, &a.vehicle, &a.plant.vehicle(&a.vehicle))
            == Actuators::<1>::passes_through(&b.actuators, &b.vehicle, &b.plant.vehicle(&b.vehicle))
        && Disturbance::<1>::same_structure(&a.disturbance, &b.disturbance)
        && Exogenous::<1>::same_structure((&a.wind, &a.random_disturbance), (&b.wind, &b.random_disturbance))
        && Sensors::<1>::structure(&a.sensors) == Sensors::<1>::structure(&b.sensors)
}

/// Builds the closed loop of `scs` (compatible, validated) and runs it.
#[inline(always)]
fn run_lanes<const N: usize>(scs: &[&Scenario; N], record: bool) -> [Result<Run>; N] {
    let first = scs[0];
    let q0: [F<N>; NQ] = std::array::from_fn(|i| F::from_fn(|k| initial_plant_state(scs[k])[i]));
    let (dt, n, every) = (first.simulation.dt, first.n_steps(), first.simulation.record_every);
    let reference = Trajectory::from_spec(&scs.map(|s| s.reference));
    macro_rules! gains {
        ($variant:ident) => {{
            let pick = |s: &Scenario| match &s.controller {
                ControllerSpec::$variant { position, attitude, .. } => (*position, *attitude),
                _ => unreachable!("compatible scenarios share the controller kind"),
            };
            (scs.map(|s| pick(s).0), scs.map(|s| pick(s).1))
        }};
    }
    macro_rules! with_law {
        ($plant:expr) => {{
            let plant = $plant;
            match &first.controller {
                ControllerSpec::Ftsc { .. } => {
                    let (p, a) = gains!(Ftsc);
                    ClosedLoop::<N, NX, _, _, _>::new(scs, plant, reference, Ftsc::new(&p, &a)).run(&q0, dt, n, every, record)
                }
                ControllerSpec::Tsmc { .. } => {
                    let (p, a) = gains!(Tsmc);
                    ClosedLoop::<N, NX, _, _, _>::new(scs, plant, reference, Tsmc::new(&p, &a)).run(&q0, dt, n, every, record)
                }
                ControllerSpec::Pid { .. } => {
                    let (p, a) = gains!(Pid);
                    ClosedLoop::<N, NX_PID, _, _, _>::new(scs, plant, reference, Pid::new(&p, &a)).run(&q0, dt, n, every, record)
                }
            }
        }};
    }
    let vehicles = scs.map(|s| s.plant.vehicle(&s.vehicle));
    match first.plant.model {
        PlantModel::Paper => with_law!(PaperPlant::new(&vehicles)),
        PlantModel::RigidBody => with_law!(RigidBody::new(&vehicles, &scs.map(|s| s.plant))),
    }
}

/// `run_lanes` compiled for the CPU at hand: the same source instantiated with the
/// vector extensions enabled (AVX-512 for blocks, AVX2 for both; a single run is
/// fastest with AVX2) or for the baseline. Only IEEE operations are used (the
/// explicit fused multiply-adds of `math` are single correctly rounded operations,
/// instructions here and a software routine on the baseline), so every path gives
/// the same bits at every vector width.
fn dispatch_one(sc: &Scenario, record: bool) -> Result<Run> {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2(scs: &[&Scenario; 1], record: bool) -> [Result<Run>; 1] {
            run_lanes(scs, record)
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the feature was just detected on this CPU
            let [out] = unsafe { avx2(&[sc], record) };
            return out;
        }
    }
    let [out] = run_lanes(&[sc], record);
    out
}

/// [`dispatch_one`] for blocks: AVX-512 where the CPU has it.
fn dispatch_block(scs: &[&Scenario; BLOCK]) -> [Result<Run>; BLOCK] {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
        fn avx512(scs: &[&Scenario; BLOCK]) -> [Result<Run>; BLOCK] {
            run_lanes(scs, false)
        }
        #[target_feature(enable = "avx2,fma")]
        fn avx2(scs: &[&Scenario; BLOCK]) -> [Result<Run>; BLOCK] {
            run_lanes(scs, false)
        }
        if std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl")
        {
            // SAFETY: the features were just detected on this CPU
            return unsafe { avx512(scs) };
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: as above
            return unsafe { avx2(scs) };
        }
    }
    run_lanes(scs, false)
}

/// Runs a scenario. With `record` off only the metrics are kept.
pub fn simulate_with(sc: &Scenario, record: bool) -> Result<Run> {
    sc.validate()?;
    if record && record_bytes(sc) > MAX_RECORD_BYTES {
        return Err(Error::config(
            "simulation.record_every",
            sc.simulation.record_every,
            format!(
                "the recording would take {:.1} GiB ({} steps); record less often (at most {} GiB)",
                record_bytes(sc) as f64 / (1u64 << 30) as f64,
                sc.n_steps(),
                MAX_RECORD_BYTES >> 30
            ),
        ));
    }
    dispatch_one(sc, record)
}

/// Runs a scenario and records its signals.
pub fn simulate(sc: &Scenario) -> Result<Run> {
    simulate_with(sc, true)
}

/// Runs [`BLOCK`] validated, mutually [`compatible`] scenarios side by side,
/// metrics only; lane `k` is bit-identical to `simulate_with(scs[k], false)`.
pub fn simulate_block(scs: &[&Scenario; BLOCK]) -> [Result<Run>; BLOCK] {
    debug_assert!(scs.iter().all(|s| compatible(scs[0], s)));
    dispatch_block(scs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::FtscGains;

    #[test]
    fn runaway_gain_stops_with_a_divergence_and_keeps_the_partial_run() {
        let mut sc = Scenario::paper("case1").unwrap();
        if let ControllerSpec::Ftsc { attitude, .. } = &mut sc.controller {
            *attitude = FtscGains { kn: 1e6, ..FtscGains::PAPER_ATTITUDE };
        }
        match simulate(&sc) {
            Err(Error::Diverged(d)) => {
                assert!(d.t > 0.0 && d.t < 1.0, "{}", d.t);
                assert!(d.state.iter().any(|v| !(v.abs() <= DIVERGENCE_LIMIT)));
                assert_eq!(d.partial.rows as u64, d.partial.steps);
                assert!(d.partial.data.iter().all(|v| v.is_finite()));
            }
            other => panic!("expected a divergence, got {other:?}"),
        }
    }

    #[test]
    fn recording_grid_and_repeatability() {
        let mut sc = Scenario::paper("case2-do").unwrap();
        sc.simulation.duration = 1.0;
        let full = simulate(&sc).unwrap();
        assert_eq!(full.rows, 1001);
        sc.simulation.record_every = 7;
        let sparse = simulate(&sc).unwrap();
        assert_eq!(sparse.rows, 1000 / 7 + 1);
        for (k, row) in sparse.data.chunks(N_COLUMNS).enumerate() {
            assert_eq!(row, &full.data[7 * k * N_COLUMNS..(7 * k + 1) * N_COLUMNS]);
        }
        let again = simulate(&sc).unwrap();
        assert_eq!(again.data, sparse.data);
        let metrics_only = simulate_with(&sc, false).unwrap();
        assert!(metrics_only.data.is_empty());
        // NaN-aware: Debug of f64 round-trips, so equal text is equal bits
        assert_eq!(format!("{:?}", metrics_only.metrics), format!("{:?}", sparse.metrics));
    }

    #[test]
    fn filter_starts_at_the_initial_command() {
        // SPEC §7: ξ(0) = cmd(0), so η_d(0) is the decoupled command at the initial state
        let sc = Scenario::paper("case1").unwrap();
        let run = simulate(&sc).unwrap();
        let row = &run.data[..N_COLUMNS];
        let up = &row[19..22]; // t, position, attitude, velocity, rate, refs, then U_p
        let l = |x: f64| F([x]);
        let cmd = decouple(&[l(up[0]), l(up[1]), l(up[2])], l(sc.vehicle.m), l(sc.vehicle.g), l(0.5f64.sin()), l(0.5f64.cos()));
        let (phi, theta) = (cmd.phi.0[0], cmd.theta.0[0]);
        assert!((row[16] - phi).abs() < 1e-15 && (row[17] - theta).abs() < 1e-15);
        assert!(phi.abs() > 0.01 && theta.abs() > 0.01);
    }

    #[test]
    fn a_block_is_bit_identical_to_single_runs() {
        use crate::batch::{Distribution, Sampler, Variation};
        let mut base = Scenario::paper("case2-do").unwrap();
        base.simulation.duration = 0.5;
        let vary = vec![
            Variation { path: "plant.m".into(), dist: Distribution::Relative { fraction: 0.2 } },
            Variation { path: "controller.position.alpha".into(), dist: Distribution::Uniform { low: 1.0, high: 2.0 } },
            Variation { path: "initial.attitude.0".into(), dist: Distribution::Uniform { low: -0.2, high: 0.2 } },
            Variation { path: "disturbance.1.frequency".into(), dist: Distribution::Uniform { low: 2.0, high: 6.0 } },
            Variation { path: "disturbance.0.t_on".into(), dist: Distribution::Uniform { low: 0.0, high: 0.4 } },
        ];
        let s = Sampler::new(&base, vary).unwrap();
        let scs: Vec<Scenario> = (0..BLOCK as u64).map(|i| s.sample(1, i).1.unwrap()).collect();
        let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
        assert!(scs.iter().all(|sc| compatible(&scs[0], sc)));
        let block = simulate_block(&refs);
        for (k, out) in block.iter().enumerate() {
            let one = simulate_with(&scs[k], false).unwrap();
            let lane = out.as_ref().unwrap();
            assert_eq!(format!("{:?}", lane.metrics), format!("{:?}", one.metrics), "lane {k}");
        }
        // a diverging lane is reported, the others are untouched
        let mut wild = scs.clone();
        if let ControllerSpec::Ftsc { attitude, .. } = &mut wild[3].controller {
            attitude.kn = 1e6;
        }
        let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &wild[k]);
        let block = simulate_block(&refs);
        assert!(matches!(block[3], Err(Error::Diverged(_))));
        for k in [0, 1, 2, 4, 5, 6, 7] {
            let one = simulate_with(&scs[k], false).unwrap();
            assert_eq!(format!("{:?}", block[k].as_ref().unwrap().metrics), format!("{:?}", one.metrics));
        }
    }

    // ---- beyond the paper (issue #5) ----

    use crate::scenario::{Intensity, ReferenceSpec};

    /// Column `c` of every row of a recorded run.
    fn column(run: &Run, c: usize) -> Vec<f64> {
        run.data.chunks(N_COLUMNS).map(|row| row[c]).collect()
    }

    fn rigid(mut sc: Scenario) -> Scenario {
        sc.plant.model = PlantModel::RigidBody;
        sc
    }

    #[test]
    fn rigid_body_loop_reduces_to_the_paper_loop_for_small_manoeuvres() {
        // the same closed loop on (4) and on the rigid body: the gap is second order
        // in the size of the manoeuvre (η̇ = ω and the Euler-rate terms agree to first order)
        let gap = |size: f64| {
            let mut sc = Scenario::paper("case1").unwrap();
            sc.simulation.duration = 4.0;
            sc.reference = ReferenceSpec::Constant { position: [size, -size, 0.5 * size], yaw: size };
            let paper = simulate(&sc).unwrap();
            let body = simulate(&rigid(sc)).unwrap();
            let mut worst: f64 = 0.0;
            for c in 1..7 {
                for (a, b) in column(&paper, c).iter().zip(column(&body, c)) {
                    worst = worst.max((a - b).abs());
                }
            }
            worst / size
        };
        let (big, small) = (gap(0.2), gap(0.05));
        assert!(big < 0.05, "relative gap {big}");
        // quartering the size shrinks the relative gap about fourfold
        assert!(small < big / 3.0, "{small} vs {big}");
    }

    #[test]
    fn rigid_body_hovers_at_the_hover_rotor_speed_with_lagging_motors() {
        let mut sc = rigid(Scenario::paper("case1").unwrap());
        sc.simulation.duration = 2.0;
        sc.initial.position = [1.0, 2.0, 3.0];
        sc.reference = ReferenceSpec::Constant { position: [1.0, 2.0, 3.0], yaw: 0.0 };
        sc.actuators.time_constant = 0.05;
        sc.plant.rotor_inertia = 6e-6;
        let run = simulate(&sc).unwrap();
        let v = sc.vehicle;
        let hover = (v.m * v.g / (4.0 * v.kf)).sqrt();
        for row in run.data.chunks(N_COLUMNS) {
            for c in 1..13 {
                assert!(row[c] == [1.0, 2.0, 3.0][..].get(c - 1).copied().unwrap_or(0.0) || (c > 3 && row[c].abs() < 1e-12), "col {c}: {}", row[c]);
            }
            for w in &row[26..30] {
                assert!((w - hover).abs() < 1e-9 * hover, "{w} vs {hover}");
            }
        }
    }

    /// Largest gap in position between two runs on the same recording grid.
    fn position_gap(a: &Run, b: &Run) -> f64 {
        let mut worst: f64 = 0.0;
        for c in 1..4 {
            for (x, y) in column(a, c).iter().zip(column(b, c)) {
                worst = worst.max((x - y).abs());
            }
        }
        worst
    }

    #[test]
    fn sampled_control_converges_to_continuous_control() {
        // zero-order hold: the gap to continuous control is first order in the period
        let gaps = |sc: &Scenario, rates: &[f64]| -> Vec<f64> {
            let cont = simulate(sc).unwrap();
            rates
                .iter()
                .map(|&hz| {
                    let mut s = sc.clone();
                    s.simulation.control_rate = hz;
                    position_gap(&cont, &simulate(&s).unwrap())
                })
                .collect()
        };
        let mut pid = rigid(Scenario::paper("case1-pid").unwrap());
        pid.simulation.duration = 3.0;
        pid.actuators.time_constant = 0.02;
        let g = gaps(&pid, &[250.0, 500.0, 1000.0]);
        for w in g.windows(2) {
            assert!((1.8..2.2).contains(&(w[0] / w[1])), "{g:?}");
        }
        assert!(g[2] < 0.02, "{g:?}");
        // FTSC's transient is far more sensitive to the hold (measured 0.12 m at
        // 1 kHz, 0.018 m at 10 kHz), but converges too
        let mut ftsc = Scenario::paper("case1").unwrap();
        ftsc.simulation.duration = 3.0;
        ftsc.simulation.dt = 1e-4;
        let g = gaps(&ftsc, &[1000.0, 2000.0, 10000.0]);
        assert!(g[0] > g[1] && g[1] > g[2] && g[2] < 0.03, "{g:?}");
        assert!(g[0] / g[2] > 5.0, "{g:?}");
    }

    #[test]
    fn a_position_bias_offsets_the_true_position_by_minus_the_bias() {
        let mut sc = Scenario::paper("case1").unwrap();
        sc.sensors.bias.position = [0.05, 0.0, -0.02];
        let run = simulate(&sc).unwrap();
        let last = &run.data[(run.rows - 1) * N_COLUMNS..];
        assert!((last[1] - (2.0 - 0.05)).abs() < 1e-3, "{}", last[1]);
        assert!((last[3] - (2.0 + 0.02)).abs() < 1e-3, "{}", last[3]);
        // the metrics measure the true error
        assert!((run.metrics.final_error[0] + 0.05).abs() < 1e-3, "{:?}", run.metrics.final_error);
    }

    #[test]
    fn constant_wind_tilts_the_hovering_vehicle_to_balance_its_drag() {
        // isotropic linear drag c: at rest in wind w the drag is c w, which the DO
        // estimates and the thrust balances by pitching to atan(c w / (m g))
        let mut sc = rigid(Scenario::paper("case2-do").unwrap());
        sc.disturbance.clear();
        sc.simulation.duration = 6.0;
        sc.initial.position = [0.0, 0.0, 2.0];
        sc.reference = ReferenceSpec::Constant { position: [0.0, 0.0, 2.0], yaw: 0.0 };
        sc.plant.drag_linear = [0.2; 3];
        sc.wind.mean = [4.0, 0.0, 0.0];
        let run = simulate(&sc).unwrap();
        let last = &run.data[(run.rows - 1) * N_COLUMNS..];
        let v = sc.vehicle;
        // pitching nose down (θ < 0) tilts the thrust against +x
        let want = -(0.2f64 * 4.0 / (v.m * v.g)).atan();
        assert!((last[5] - want).abs() < 1e-4, "pitch {} vs {want}", last[5]);
        assert!(last[1].abs() < 1e-3 && last[4].abs() < 1e-4, "x {} roll {}", last[1], last[4]);
        // the DO's estimate is the drag acceleration c w / m
        assert!((last[36] - 0.2 * 4.0 / v.m).abs() < 1e-3, "{}", last[36]);
    }

    #[test]
    fn stochastic_runs_are_seeded_and_blocks_match_single_runs() {
        let mut base = rigid(Scenario::paper("case2-do").unwrap());
        base.simulation.duration = 1.0;
        base.plant.drag_linear = [0.1, 0.1, 0.15];
        base.wind.mean = [5.0, 0.0, 0.0];
        base.wind.turbulence.intensity = Intensity::Moderate;
        base.random_disturbance.sigma = [0.1, 0.1, 0.0, 0.5, 0.5, 0.0];
        base.sensors.noise.velocity = [0.01; 3];
        base.sensors.noise.attitude = [1e-3; 3];
        base.actuators.time_constant = 0.02;
        base.actuators.saturation = true;
        base.simulation.control_rate = 500.0;
        base.simulation.seed = 7;
        let a = simulate(&base).unwrap();
        assert_eq!(simulate(&base).unwrap().data, a.data);
        let mut other = base.clone();
        other.simulation.seed = 8;
        assert_ne!(simulate(&other).unwrap().data, a.data);
        let scs: Vec<Scenario> = (0..BLOCK as u64)
            .map(|i| {
                let mut s = base.clone();
                s.simulation.seed = 100 + i;
                s.wind.mean[0] = 3.0 + i as f64 * 0.5;
                s
            })
            .collect();
        assert!(scs.iter().all(|s| compatible(&scs[0], s)));
        let refs: [&Scenario; BLOCK] = std::array::from_fn(|k| &scs[k]);
        for (k, out) in simulate_block(&refs).iter().enumerate() {
            let one = simulate_with(&scs[k], false).unwrap();
            assert_eq!(format!("{:?}", out.as_ref().unwrap().metrics), format!("{:?}", one.metrics), "lane {k}");
        }
    }

    #[test]
    fn moving_references_are_tracked() {
        let mut sc = rigid(Scenario::paper("case2-do").unwrap());
        sc.disturbance.clear();
        sc.simulation.duration = 12.0;
        sc.initial.position = [2.0, 0.0, 1.0];
        {
            let v = serde_json::json!({"kind": "helix", "center": [0.0, 0.0, 1.0], "radius": 2.0, "omega": 0.5, "climb_rate": 0.2});
            sc.reference = serde_json::from_value(v).unwrap();
        }
        let run = simulate(&sc).unwrap();
        let last = &run.data[(run.rows - 1) * N_COLUMNS..];
        for i in 0..3 {
            assert!((last[1 + i] - last[13 + i]).abs() < 1e-3, "axis {i}: {} vs {}", last[1 + i], last[13 + i]);
        }
        assert!((last[15] - (1.0 + 0.2 * 12.0)).abs() < 1e-9, "{}", last[15]);
    }
}
