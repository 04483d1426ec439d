//! The closed loop of SPEC §9: one augmented state (plant 12, command filter 4,
//! position DO 3, attitude DO 3, and ∫e 6 for the PID baseline), the whole
//! controller evaluated at every RK4 stage, recording and metrics.
//!
//! [`ClosedLoop`] is generic over the number of lanes `N` (runs side by side, see
//! [`crate::lanes`]), the plant, the reference and the control law, so a stage is
//! straight-line code with no dynamic dispatch; [`simulate`] picks the
//! instantiation from the scenario once, outside the loop, and [`simulate_block`]
//! runs eight compatible scenarios at once. Both dispatch at run time to code
//! compiled for the CPU's vector extensions; every path gives the same bits.

use crate::actuators::{rotor_speed, Actuators};
use crate::controller::{ControlLaw, Ftsc, Pid, Tsmc};
use crate::decoupling::{decouple, AttitudeCommand};
use crate::disturbance::Disturbance;
use crate::error::{Divergence, Error, Result};
use crate::filter::CommandFilter;
use crate::integrate::{rk4_step_lanes, System};
use crate::lanes::{gather, F};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::observer::Observer;
use crate::plant::{AttitudeTrig, PaperPlant, Plant, PlantInput, RotationalModel, Wrench, NQ};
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

/// Runs per block of [`simulate_block`].
pub const BLOCK: usize = 8;

/// Everything the controller computes at one stage, besides the state derivative.
#[derive(Clone, Copy, Debug, Default)]
pub struct Signals<const N: usize> {
    pub position_ref: [F<N>; 3],
    pub attitude_ref: [F<N>; 3],
    /// `e = X − X_d` over x, y, z, φ, θ, ψ
    pub error: [F<N>; 6],
    pub virtual_control: [F<N>; 3],
    pub applied: Wrench<N>,
    pub omega_sq: [F<N>; 4],
    pub disturbance: [F<N>; 6],
    pub disturbance_estimate: [F<N>; 6],
    pub sliding: [F<N>; 6],
}

fn lane<const N: usize, const M: usize>(x: &[F<N>; M], k: usize) -> [f64; M] {
    x.map(|v| v.0[k])
}

impl<const N: usize> Signals<N> {
    /// `(Ux, Uy, Uz, τx, τy, τz)`, the channels of the effort and chattering metrics.
    #[inline(always)]
    pub fn controls(&self) -> [F<N>; 6] {
        let (u, tq) = (&self.virtual_control, &self.applied.torque);
        [u[0], u[1], u[2], tq[0], tq[1], tq[2]]
    }

    fn write_row(&self, t: f64, x: &[F<N>; NX], k: usize, out: &mut Vec<f64>) {
        out.push(t);
        out.extend(x[0..NQ].iter().map(|v| v.0[k]));
        out.extend_from_slice(&lane(&self.position_ref, k));
        out.extend_from_slice(&lane(&self.attitude_ref, k));
        out.extend_from_slice(&lane(&self.virtual_control, k));
        out.push(self.applied.thrust.0[k]);
        out.extend_from_slice(&lane(&self.applied.torque, k));
        out.extend_from_slice(&rotor_speed(&lane(&self.omega_sq, k)));
        out.extend_from_slice(&lane(&self.disturbance, k));
        out.extend_from_slice(&lane(&self.disturbance_estimate, k));
        out.extend_from_slice(&lane(&self.sliding, k));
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

pub struct ClosedLoop<const N: usize, P: Plant<N>, R: Reference<N>, L: ControlLaw<N>> {
    plant: P,
    reference: R,
    law: L,
    actuators: Actuators<N>,
    filter: CommandFilter<N>,
    position_observer: Observer<N>,
    attitude_observer: Observer<N>,
    disturbance: Disturbance<N>,
    /// The controller's model (not the plant's when they differ).
    m: F<N>,
    g: F<N>,
    rot: RotationalModel<N>,
}

impl<const N: usize, P: Plant<N>, R: Reference<N>, L: ControlLaw<N>> ClosedLoop<N, P, R, L> {
    /// `scs` must be [`compatible`] (one structure, per-lane values).
    pub fn new(scs: &[&Scenario; N], plant: P, reference: R, law: L) -> Self {
        let vehicles = scs.map(|s| s.vehicle);
        let plants = scs.map(|s| s.plant.vehicle(&s.vehicle));
        Self {
            plant,
            reference,
            law,
            actuators: Actuators::new(&scs.map(|s| s.actuators), &vehicles, &plants),
            filter: CommandFilter::new(&scs.map(|s| *s.controller.filter())),
            position_observer: Observer::new(&scs.map(|s| s.observer.position)),
            attitude_observer: Observer::new(&scs.map(|s| s.observer.attitude)),
            disturbance: Disturbance::new(&scs.map(|s| &s.disturbance[..])),
            m: gather(&vehicles, |v| v.m),
            g: gather(&vehicles, |v| v.g),
            rot: RotationalModel::new(&vehicles),
        }
    }

    /// `e`, `ė` over x, y, z, φ, θ, ψ: position against the reference, attitude
    /// against the filter states and the yaw reference (SPEC §5, §7).
    #[inline(always)]
    fn errors(r: &RefSample<N>, x: &[F<N>; NX]) -> ([F<N>; 6], [F<N>; 6]) {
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
    fn position_command(
        &self,
        r: &RefSample<N>,
        x: &[F<N>; NX],
        feedback: &[F<N>; 6],
    ) -> ([F<N>; 3], [F<N>; 3], AttitudeCommand<N>) {
        let d_hat = self.position_observer.estimate(&x[Z_P..Z_P + 3], &x[6..9]);
        let up = [
            r.acceleration[0] - d_hat[0] - feedback[0],
            r.acceleration[1] - d_hat[1] - feedback[1],
            r.acceleration[2] - d_hat[2] - feedback[2],
        ];
        (d_hat, up, decouple(&up, self.m, self.g, r.sin_yaw, r.cos_yaw))
    }

    /// The initial augmented state: filter at `cmd(0)` at rest, `D̂(0) = 0` (SPEC §7, §8).
    pub fn initial_state(&self, q0: &[F<N>; NQ]) -> [F<N>; NX] {
        let mut x = [F::splat(0.0); NX];
        x[..NQ].copy_from_slice(q0);
        x[Z_P..Z_P + 3].copy_from_slice(&self.position_observer.initial_state(&q0[6..9]));
        x[Z_A..Z_A + 3].copy_from_slice(&self.attitude_observer.initial_state(&q0[9..12]));
        let r = self.reference.sample(F::splat(0.0));
        let (e, e_dot) = Self::errors(&r, &x);
        let (feedback, _) = self.law.feedback(&e, &e_dot, &[F::splat(0.0); 6]);
        let (_, _, cmd) = self.position_command(&r, &x, &feedback);
        x[XI] = cmd.phi;
        x[XI + 1] = cmd.theta;
        x
    }

    /// One stage (SPEC §9 order): references → D̂_p → U_p → (5) → filter → D̂_a → τ →
    /// actuators → plant with d(t) → observers. The feedback parts of both groups
    /// depend only on the state, so they are computed together first.
    #[inline(always)]
    pub fn stage(&self, t: f64, x: &[F<N>; NX]) -> ([F<N>; NX], Signals<N>) {
        let t = F::splat(t);
        let r = self.reference.sample(t);
        let (e, e_dot) = Self::errors(&r, x);
        let e_int: &[F<N>; 6] = x[E_INT..E_INT + 6].try_into().unwrap();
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
        let q: &[F<N>; NQ] = x[..NQ].try_into().unwrap();
        let trig = AttitudeTrig::new(&x[3..6]);
        let input = PlantInput { wrench: applied, d, ..Default::default() };
        let dq = self.plant.derivative(q, &trig, &input);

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

        let mut dx = [F::splat(0.0); NX];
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
        let mut metrics = MetricsAccumulator::new(step_sizes(&self.reference.step_target(), q0));
        let mut failed: [Option<Box<Divergence>>; N] = std::array::from_fn(|_| None);
        let x0 = self.initial_state(q0);
        let mut x = x0;
        let mut k: u64 = 0;
        loop {
            let t = k as f64 * dt; // multiplied, not accumulated (SPEC §9)
            let (k1, sig) = self.stage(t, &x);
            // all lanes, failed ones too (their metrics were taken when they failed)
            let u = sig.controls();
            metrics.step_control(&u);
            if k % record_every == 0 {
                metrics.sample(t, &sig.error, &u);
                if record {
                    for lane in 0..N {
                        if failed[lane].is_none() {
                            sig.write_row(t, &x, lane, &mut data[lane]);
                        }
                    }
                }
            }
            if k == n_steps {
                break;
            }
            x = rk4_step_lanes(self, t, &x, &k1, dt);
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
                    partial: Run { data: lane_data, rows, metrics: metrics.finish(lane), steps: k },
                }));
                for i in 0..NX {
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
                    Ok(Run { data: d, rows, metrics: metrics.finish(lane), steps: n_steps })
                }
            }
        })
    }
}

impl<const N: usize, P: Plant<N>, R: Reference<N>, L: ControlLaw<N>> System<F<N>, NX> for ClosedLoop<N, P, R, L> {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &[F<N>; NX]) -> [F<N>; NX] {
        self.stage(t, x).0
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

/// Whether scenarios can share a block: the same controller kind, plant model,
/// integration grid, observer and saturation switches, actuator pass-through and
/// disturbance structure. Values (gains, parameters, amplitudes, initial state,
/// references) may differ.
pub fn compatible(a: &Scenario, b: &Scenario) -> bool {
    std::mem::discriminant(&a.controller) == std::mem::discriminant(&b.controller)
        && a.plant.model == b.plant.model
        && crate::scenario::ReferenceSpec::same_structure(&a.reference, &b.reference)
        && a.simulation.dt == b.simulation.dt
        && a.n_steps() == b.n_steps()
        && a.simulation.record_every == b.simulation.record_every
        && a.observer.position.enabled == b.observer.position.enabled
        && a.observer.attitude.enabled == b.observer.attitude.enabled
        && a.actuators.saturation == b.actuators.saturation
        && Actuators::<1>::passes_through(&a.actuators, &a.vehicle, &a.plant.vehicle(&a.vehicle))
            == Actuators::<1>::passes_through(&b.actuators, &b.vehicle, &b.plant.vehicle(&b.vehicle))
        && Disturbance::<1>::same_structure(&a.disturbance, &b.disturbance)
}

/// Builds the closed loop of `scs` (compatible, validated) and runs it.
#[inline(always)]
fn run_lanes<const N: usize>(scs: &[&Scenario; N], record: bool) -> [Result<Run>; N] {
    let first = scs[0];
    let q0: [F<N>; NQ] = std::array::from_fn(|i| F::from_fn(|k| initial_plant_state(scs[k])[i]));
    let (dt, n, every) = (first.simulation.dt, first.n_steps(), first.simulation.record_every);
    let plant = match first.plant.model {
        PlantModel::Paper => PaperPlant::new(&scs.map(|s| s.plant.vehicle(&s.vehicle))),
        PlantModel::RigidBody => todo!("rigid-body plant"),
    };
    let reference = Constant::from_spec(&scs.map(|s| s.reference));
    macro_rules! gains {
        ($variant:ident) => {{
            let pick = |s: &Scenario| match &s.controller {
                ControllerSpec::$variant { position, attitude, .. } => (*position, *attitude),
                _ => unreachable!("compatible scenarios share the controller kind"),
            };
            (scs.map(|s| pick(s).0), scs.map(|s| pick(s).1))
        }};
    }
    match &first.controller {
        ControllerSpec::Ftsc { .. } => {
            let (p, a) = gains!(Ftsc);
            ClosedLoop::new(scs, plant, reference, Ftsc::new(&p, &a)).run(&q0, dt, n, every, record)
        }
        ControllerSpec::Tsmc { .. } => {
            let (p, a) = gains!(Tsmc);
            ClosedLoop::new(scs, plant, reference, Tsmc::new(&p, &a)).run(&q0, dt, n, every, record)
        }
        ControllerSpec::Pid { .. } => {
            let (p, a) = gains!(Pid);
            ClosedLoop::new(scs, plant, reference, Pid::new(&p, &a)).run(&q0, dt, n, every, record)
        }
    }
}

/// `run_lanes` compiled for the CPU at hand: the same source instantiated with the
/// vector extensions enabled (AVX-512 for blocks, AVX2 for both; a single run is
/// fastest with AVX2) or for the baseline. No FMA is ever enabled, and IEEE
/// operations give the same bits at every vector width.
fn dispatch<const N: usize>(scs: &[&Scenario; N], record: bool) -> [Result<Run>; N] {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2")]
        fn avx512<const N: usize>(scs: &[&Scenario; N], record: bool) -> [Result<Run>; N] {
            run_lanes(scs, record)
        }
        #[target_feature(enable = "avx2")]
        fn avx2<const N: usize>(scs: &[&Scenario; N], record: bool) -> [Result<Run>; N] {
            run_lanes(scs, record)
        }
        if N > 1
            && std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx512vl")
        {
            // SAFETY: the features were just detected on this CPU
            return unsafe { avx512(scs, record) };
        }
        if std::is_x86_feature_detected!("avx2") {
            // SAFETY: as above
            return unsafe { avx2(scs, record) };
        }
    }
    run_lanes(scs, record)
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
    let [out] = dispatch(&[sc], record);
    out
}

/// Runs a scenario and records its signals.
pub fn simulate(sc: &Scenario) -> Result<Run> {
    simulate_with(sc, true)
}

/// Runs [`BLOCK`] validated, mutually [`compatible`] scenarios side by side,
/// metrics only; lane `k` is bit-identical to `simulate_with(scs[k], false)`.
pub fn simulate_block(scs: &[&Scenario; BLOCK]) -> [Result<Run>; BLOCK] {
    debug_assert!(scs.iter().all(|s| compatible(scs[0], s)));
    dispatch(scs, false)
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
}
