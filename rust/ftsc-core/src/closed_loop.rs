//! The closed loop of SPEC §9: one augmented state (plant 12, command filter 4,
//! position DO 3, attitude DO 3), the whole controller evaluated at every RK4 stage,
//! recording and metrics.
//!
//! [`ClosedLoop`] is generic over the plant, the reference and the group law, so a
//! stage is straight-line code with no dynamic dispatch; [`simulate`] picks the
//! instantiation from the scenario once, outside the loop.

use crate::actuators::{rotor_speed, Actuators};
use crate::controller::{ControlLaw, Ftsc, Pid, Tsmc};
use crate::decoupling::{decouple, AttitudeCommand};
use crate::disturbance::Disturbance;
use crate::error::{Divergence, Error, Result};
use crate::filter::CommandFilter;
use crate::integrate::rk4_step_from;
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::observer::Observer;
use crate::plant::{AttitudeTrig, PaperPlant, Plant, RotationalModel, Wrench, NQ};
use crate::reference::{Constant, RefSample, Reference};
use crate::scenario::{ControllerSpec, PlantModel, Scenario};

/// Size of the augmented state: SPEC §9's 22, then `∫e` over the six channels
/// (used by the PID baseline only; it does not feed back into the other laws).
pub const NX: usize = 28;
const XI: usize = 12; // ξ_φ, ξ_θ
const XI_DOT: usize = 14; // ξ̇_φ, ξ̇_θ
const Z_P: usize = 16; // position DO ẑ
const Z_A: usize = 19; // attitude DO ẑ
const E_INT: usize = 22; // ∫e

/// Recorded signals and their widths, in column order (SPEC §12).
pub const SIGNALS: [(&str, usize); 14] = [
    ("t", 1),
    ("position", 3),
    ("attitude", 3),
    ("velocity", 3),
    ("attitude_rate", 3),
    ("position_ref", 3),
    ("attitude_ref", 3),
    ("virtual_control", 3),
    ("thrust", 1),
    ("torque", 3),
    ("rotor_speed", 4),
    ("disturbance", 6),
    ("disturbance_estimate", 6),
    ("sliding", 6),
];
/// Number of recorded columns.
pub const N_COLUMNS: usize = 48;

/// A run has diverged when any augmented-state component is non-finite or larger
/// than this in magnitude (SPEC is silent; with the default units 1e12 m, rad/s, …
/// is far past any physical state, and a loop that got there does not come back:
/// trigonometric terms are bounded, so a runaway can stay finite for a long time).
pub const DIVERGENCE_LIMIT: f64 = 1e12;

/// Everything the controller computes at one stage, besides the state derivative.
#[derive(Clone, Copy, Debug, Default)]
pub struct Signals {
    pub position_ref: [f64; 3],
    pub attitude_ref: [f64; 3],
    /// `e = X − X_d` over x, y, z, φ, θ, ψ
    pub error: [f64; 6],
    pub virtual_control: [f64; 3],
    pub applied: Wrench,
    pub omega_sq: [f64; 4],
    pub disturbance: [f64; 6],
    pub disturbance_estimate: [f64; 6],
    pub sliding: [f64; 6],
}

impl Signals {
    /// `(Ux, Uy, Uz, τx, τy, τz)`, the channels of the effort and chattering metrics.
    pub fn controls(&self) -> [f64; 6] {
        let (u, tq) = (&self.virtual_control, &self.applied.torque);
        [u[0], u[1], u[2], tq[0], tq[1], tq[2]]
    }

    fn write_row(&self, t: f64, x: &[f64; NX], out: &mut Vec<f64>) {
        out.push(t);
        out.extend_from_slice(&x[0..NQ]);
        out.extend_from_slice(&self.position_ref);
        out.extend_from_slice(&self.attitude_ref);
        out.extend_from_slice(&self.virtual_control);
        out.push(self.applied.thrust);
        out.extend_from_slice(&self.applied.torque);
        out.extend_from_slice(&rotor_speed(&self.omega_sq));
        out.extend_from_slice(&self.disturbance);
        out.extend_from_slice(&self.disturbance_estimate);
        out.extend_from_slice(&self.sliding);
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
}

pub struct ClosedLoop<P: Plant, R: Reference, L: ControlLaw> {
    plant: P,
    reference: R,
    law: L,
    actuators: Actuators,
    filter: CommandFilter,
    position_observer: Observer,
    attitude_observer: Observer,
    disturbance: Disturbance,
    /// The controller's model (not the plant's when they differ).
    m: f64,
    g: f64,
    rot: RotationalModel,
}

impl<P: Plant, R: Reference, L: ControlLaw> ClosedLoop<P, R, L> {
    pub fn new(sc: &Scenario, plant: P, reference: R, law: L) -> Self {
        let f = sc.controller.filter();
        let plant_vehicle = sc.plant.vehicle(&sc.vehicle);
        Self {
            plant,
            reference,
            law,
            actuators: Actuators::new(&sc.actuators, &sc.vehicle, &plant_vehicle),
            filter: CommandFilter::new(f.omega, f.zeta),
            position_observer: Observer::new(sc.observer.position.enabled, sc.observer.position.kd),
            attitude_observer: Observer::new(sc.observer.attitude.enabled, sc.observer.attitude.kd),
            disturbance: Disturbance::new(&sc.disturbance),
            m: sc.vehicle.m,
            g: sc.vehicle.g,
            rot: RotationalModel::new(&sc.vehicle),
        }
    }

    /// `e`, `ė` over x, y, z, φ, θ, ψ: position against the reference, attitude
    /// against the filter states and the yaw reference (SPEC §5, §7).
    #[inline(always)]
    fn errors(r: &RefSample, x: &[f64; NX]) -> ([f64; 6], [f64; 6]) {
        let e = [
            x[0] - r.position[0],
            x[1] - r.position[1],
            x[2] - r.position[2],
            x[3] - x[XI],
            x[4] - x[XI + 1],
            x[5] - r.yaw[0],
        ];
        let e_dot = [
            x[6] - r.velocity[0],
            x[7] - r.velocity[1],
            x[8] - r.velocity[2],
            x[9] - x[XI_DOT],
            x[10] - x[XI_DOT + 1],
            x[11] - r.yaw[1],
        ];
        (e, e_dot)
    }

    /// `D̂_p` and (25) for the position group (B = I, f = 0), then (5).
    #[inline(always)]
    fn position_command(&self, r: &RefSample, x: &[f64; NX], feedback: &[f64; 6]) -> ([f64; 3], [f64; 3], AttitudeCommand) {
        let d_hat = self.position_observer.estimate(&x[Z_P..Z_P + 3], &x[6..9]);
        let up = [
            r.acceleration[0] - d_hat[0] - feedback[0],
            r.acceleration[1] - d_hat[1] - feedback[1],
            r.acceleration[2] - d_hat[2] - feedback[2],
        ];
        (d_hat, up, decouple(&up, self.m, self.g, r.sin_yaw, r.cos_yaw))
    }

    /// The initial augmented state: filter at `cmd(0)` at rest, `D̂(0) = 0` (SPEC §7, §8).
    pub fn initial_state(&self, q0: &[f64; NQ]) -> [f64; NX] {
        let mut x = [0.0; NX];
        x[..NQ].copy_from_slice(q0);
        x[Z_P..Z_P + 3].copy_from_slice(&self.position_observer.initial_state(&q0[6..9]));
        x[Z_A..Z_A + 3].copy_from_slice(&self.attitude_observer.initial_state(&q0[9..12]));
        let r = self.reference.sample(0.0);
        let (e, e_dot) = Self::errors(&r, &x);
        let (feedback, _) = self.law.feedback(&e, &e_dot, &[0.0; 6]);
        let (_, _, cmd) = self.position_command(&r, &x, &feedback);
        x[XI] = cmd.phi;
        x[XI + 1] = cmd.theta;
        x
    }

    /// One stage (SPEC §9 order): references → D̂_p → U_p → (5) → filter → D̂_a → τ →
    /// actuators → plant with d(t) → observers. The feedback parts of both groups
    /// depend only on the state, so they are computed together first.
    #[inline(always)]
    pub fn stage(&self, t: f64, x: &[f64; NX]) -> ([f64; NX], Signals) {
        let r = self.reference.sample(t);
        let (e, e_dot) = Self::errors(&r, x);
        let e_int: &[f64; 6] = x[E_INT..E_INT + 6].try_into().unwrap();
        let (feedback, s) = self.law.feedback(&e, &e_dot, e_int);

        let (d_hat_p, up, cmd) = self.position_command(&r, x, &feedback);

        let (xi, xi_dot) = ([x[XI], x[XI + 1]], [x[XI_DOT], x[XI_DOT + 1]]);
        let xi_ddot = [
            self.filter.acceleration(cmd.phi, xi[0], xi_dot[0]),
            self.filter.acceleration(cmd.theta, xi[1], xi_dot[1]),
        ];
        let eta_d_ddot = [xi_ddot[0], xi_ddot[1], r.yaw[2]];

        let rate = &x[9..12];
        let d_hat_a = self.attitude_observer.estimate(&x[Z_A..Z_A + 3], rate);
        let drift = self.rot.drift(rate);
        // (25) for the attitude group: τ = B⁻¹ (η̈_d − f − D̂_a − F), B⁻¹ = diag(Ix, Iy, Iz)
        let inertia = &self.rot.inertia;
        let torque = [
            inertia[0] * (eta_d_ddot[0] - drift[0] - d_hat_a[0] - feedback[3]),
            inertia[1] * (eta_d_ddot[1] - drift[1] - d_hat_a[1] - feedback[4]),
            inertia[2] * (eta_d_ddot[2] - drift[2] - d_hat_a[2] - feedback[5]),
        ];

        let (applied, omega_sq) = self.actuators.apply(&Wrench { thrust: cmd.thrust, torque });

        let d = self.disturbance.at(t);
        let q: &[f64; NQ] = x[..NQ].try_into().unwrap();
        let trig = AttitudeTrig::new(&x[3..6]);
        let dq = self.plant.derivative(q, &trig, &applied, &d);

        // B U_applied as the controller's model sees it (SPEC §8)
        let zp_dot = self
            .position_observer
            .derivative(&trig.thrust_acceleration(applied.thrust, self.m, self.g), &d_hat_p);
        let b = &self.rot.b;
        let known_a = [
            drift[0] + b[0] * applied.torque[0],
            drift[1] + b[1] * applied.torque[1],
            drift[2] + b[2] * applied.torque[2],
        ];
        let za_dot = self.attitude_observer.derivative(&known_a, &d_hat_a);

        let mut dx = [0.0; NX];
        dx[..NQ].copy_from_slice(&dq);
        dx[XI..XI + 2].copy_from_slice(&xi_dot);
        dx[XI_DOT..XI_DOT + 2].copy_from_slice(&xi_ddot);
        dx[Z_P..Z_P + 3].copy_from_slice(&zp_dot);
        dx[Z_A..Z_A + 3].copy_from_slice(&za_dot);
        dx[E_INT..E_INT + 6].copy_from_slice(&e);

        let signals = Signals {
            position_ref: r.position,
            attitude_ref: [xi[0], xi[1], r.yaw[0]],
            error: e,
            virtual_control: up,
            applied,
            omega_sq,
            disturbance: d,
            disturbance_estimate: [d_hat_p[0], d_hat_p[1], d_hat_p[2], d_hat_a[0], d_hat_a[1], d_hat_a[2]],
            sliding: s,
        };
        (dx, signals)
    }

    /// Integrates `n_steps` RK4 steps of `dt` from `q0`, recording every
    /// `record_every` steps when `record` is set; metrics are always computed.
    pub fn run(&self, q0: &[f64; NQ], dt: f64, n_steps: u64, record_every: u64, record: bool) -> Result<Run> {
        let rows_total = (n_steps / record_every + 1) as usize;
        let mut data = Vec::with_capacity(if record { rows_total * N_COLUMNS } else { 0 });
        let mut metrics = MetricsAccumulator::new(self.step_sizes(q0));
        let mut x = self.initial_state(q0);
        let mut f = |t: f64, x: &[f64; NX]| self.stage(t, x).0;
        let mut k: u64 = 0;
        loop {
            let t = k as f64 * dt; // multiplied, not accumulated (SPEC §9)
            let (k1, sig) = self.stage(t, &x);
            let u = sig.controls();
            metrics.step_control(&u);
            if k % record_every == 0 {
                metrics.sample(t, &sig.error, &u);
                if record {
                    sig.write_row(t, &x, &mut data);
                }
            }
            if k == n_steps {
                break;
            }
            x = rk4_step_from(&mut f, t, &x, &k1, dt);
            k += 1;
            if !x.iter().all(|v| v.abs() <= DIVERGENCE_LIMIT) {
                let rows = data.len() / N_COLUMNS;
                return Err(Error::Diverged(Box::new(Divergence {
                    t: k as f64 * dt,
                    state: x[..NQ].try_into().unwrap(),
                    partial: Run { data, rows, metrics: metrics.finish(), steps: k },
                })));
            }
        }
        let rows = data.len() / N_COLUMNS;
        Ok(Run { data, rows, metrics: metrics.finish(), steps: n_steps })
    }

    /// Steps asked of x, y, z, ψ by a set-point reference (NaN for φ, θ, whose
    /// references come from the filter).
    fn step_sizes(&self, q0: &[f64; NQ]) -> [f64; 6] {
        match self.reference.step_target() {
            Some(p) => [p[0] - q0[0], p[1] - q0[1], p[2] - q0[2], f64::NAN, f64::NAN, p[3] - q0[5]],
            None => [f64::NAN; 6],
        }
    }
}

/// Initial plant state `P, η, Ṗ, η̇` of a scenario.
pub fn initial_plant_state(sc: &Scenario) -> [f64; NQ] {
    let i = &sc.initial;
    let mut q = [0.0; NQ];
    q[0..3].copy_from_slice(&i.position);
    q[3..6].copy_from_slice(&i.attitude);
    q[6..9].copy_from_slice(&i.velocity);
    q[9..12].copy_from_slice(&i.attitude_rate);
    q
}

/// Largest recording [`simulate_with`] accepts, in bytes.
pub const MAX_RECORD_BYTES: u64 = 4 << 30;

/// Bytes the recording of a scenario takes.
pub fn record_bytes(sc: &Scenario) -> u64 {
    (sc.n_steps() / sc.simulation.record_every + 1) * (N_COLUMNS as u64) * 8
}

/// Runs a validated scenario. With `record` off only the metrics are kept.
pub fn simulate_with(sc: &Scenario, record: bool) -> Result<Run> {
    sc.validate()?;
    let (dt, n, every) = (sc.simulation.dt, sc.n_steps(), sc.simulation.record_every);
    if record && record_bytes(sc) > MAX_RECORD_BYTES {
        return Err(Error::config(
            "simulation.record_every",
            every,
            format!(
                "the recording would take {:.1} GiB ({} steps); record less often (at most {} GiB)",
                record_bytes(sc) as f64 / (1u64 << 30) as f64,
                n,
                MAX_RECORD_BYTES >> 30
            ),
        ));
    }
    let q0 = initial_plant_state(sc);
    let plant = match sc.plant.model {
        PlantModel::Paper => PaperPlant::new(&sc.plant.vehicle(&sc.vehicle)),
    };
    let reference = Constant::from_spec(&sc.reference);
    match &sc.controller {
        ControllerSpec::Ftsc { position, attitude, .. } => {
            ClosedLoop::new(sc, plant, reference, Ftsc::new(position, attitude)).run(&q0, dt, n, every, record)
        }
        ControllerSpec::Tsmc { position, attitude, .. } => {
            ClosedLoop::new(sc, plant, reference, Tsmc::new(position, attitude)).run(&q0, dt, n, every, record)
        }
        ControllerSpec::Pid { position, attitude, .. } => {
            ClosedLoop::new(sc, plant, reference, Pid::new(position, attitude)).run(&q0, dt, n, every, record)
        }
    }
}

/// Runs a scenario and records its signals.
pub fn simulate(sc: &Scenario) -> Result<Run> {
    simulate_with(sc, true)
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
        let cmd = decouple(&[up[0], up[1], up[2]], sc.vehicle.m, sc.vehicle.g, 0.5f64.sin(), 0.5f64.cos());
        assert!((row[16] - cmd.phi).abs() < 1e-15 && (row[17] - cmd.theta).abs() < 1e-15);
        assert!(cmd.phi.abs() > 0.01 && cmd.theta.abs() > 0.01);
    }
}
