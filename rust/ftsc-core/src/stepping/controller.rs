//! The stepping controller (docs/loop.md): [`crate::control::controller`] for `n`
//! vehicles at times the caller chooses.
//!
//! A call at `t` first advances the controller's states over the interval since
//! the previous call, with that call's inputs held (the exact zero-order-hold
//! discretisations of sampled control, docs/semantics.md §18), then evaluates the
//! controller on the measured state at `t`. An interval equal (to 1e-9 relative)
//! to the scenario's control period, or else to the previous interval, reuses
//! that interval's discretisation, so a loop at a fixed rate computes exactly
//! what [`crate::simulate`] computes in sampled mode. The observers see `B
//! U_applied` of the scenario's rotors (§8, §16): the commanded speeds when the
//! rotors follow at once, else the rotor speeds the caller measures (the
//! commanded speeds when it gives none).

use crate::control::controller::{Control, Controller, Discretisation};
use crate::control::ftsc::Ftsc;
use crate::control::law::ControlLaw;
use crate::control::pid::Pid;
use crate::control::tsmc::Tsmc;
use crate::error::{Error, Result};
use crate::inputs::reference::{assemble, Reference, Trajectory};
use crate::model::plant::{AttitudeTrig, Wrench};
use crate::model::rotors::Rotors;
use crate::numerics::lanes::F;
use crate::scenario::{ControllerSpec, PlantModel, Scenario};
use crate::stepping::lanes::{
    block_scenarios, check_array, check_scenarios, check_within, gather, n_blocks, scatter, Threads, BLOCK,
};

/// Values per vehicle of a reference given by the caller: `x, y, z, ẋ, ẏ, ż,
/// ẍ, ÿ, z̈, ψ, ψ̇, ψ̈` (m, m/s, m/s², rad, rad/s, rad/s²).
pub const REFERENCE_WIDTH: usize = 12;

/// Intervals within this relative distance of a known period reuse its
/// discretisation.
const PERIOD_TOLERANCE: f64 = 1e-9;

/// What the controller commands, per vehicle, as flat row-major arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Commands {
    /// Number of vehicles.
    pub n: usize,
    /// Rotor speeds `ω_i = sqrt(max(ω_i², 0))` (n × 4, rad/s).
    pub rotor_speed: Vec<f64>,
    /// The clamped `ω_i²` of (7) (n × 4): what the rotors are asked for, exactly.
    pub rotor_speed_squared: Vec<f64>,
    /// Commanded thrust `U_F` of (5) (n, N).
    pub thrust: Vec<f64>,
    /// Commanded torques `τ` (n × 3, N·m).
    pub torque: Vec<f64>,
    /// `U_p = [Ux, Uy, Uz]` (n × 3, m/s²).
    pub virtual_control: Vec<f64>,
    /// The position reference `P_d` the evaluation used (n × 3, m).
    pub position_ref: Vec<f64>,
    /// `[φ_cmd, θ_cmd, ψ_d]` of (5) (n × 3, rad).
    pub attitude_command: Vec<f64>,
    /// The filtered attitude reference `[φ_d, θ_d, ψ_d]` (n × 3, rad).
    pub attitude_ref: Vec<f64>,
    /// `D̂ = [D̂_p, D̂_a]` of both observers (n × 6, m/s² and rad/s²; 0 where an
    /// observer is off).
    pub disturbance_estimate: Vec<f64>,
    /// The manifold `s`, channels x, y, z, φ, θ, ψ (n × 6).
    pub sliding: Vec<f64>,
    /// The error `e = X − X_d` of the measured state, channels x, y, z, φ, θ, ψ
    /// (n × 6, m and rad).
    pub error: Vec<f64>,
}

impl Commands {
    /// Whether every command a plant would hold (`ω²`, thrust, torques) is a
    /// number. One that is not has a rotor speed of `sqrt(max(NaN, 0)) = 0`:
    /// the controller's states overflowed, and it needs a reset.
    pub fn all_finite(&self) -> bool {
        self.rotor_speed_squared.iter().chain(&self.thrust).chain(&self.torque).all(|v| v.is_finite())
    }

    fn new(n: usize) -> Self {
        Self {
            n,
            rotor_speed: vec![0.0; 4 * n],
            rotor_speed_squared: vec![0.0; 4 * n],
            thrust: vec![0.0; n],
            torque: vec![0.0; 3 * n],
            virtual_control: vec![0.0; 3 * n],
            position_ref: vec![0.0; 3 * n],
            attitude_command: vec![0.0; 3 * n],
            attitude_ref: vec![0.0; 3 * n],
            disturbance_estimate: vec![0.0; 6 * n],
            sliding: vec![0.0; 6 * n],
            error: vec![0.0; 6 * n],
        }
    }

    fn write<const N: usize>(&mut self, b: usize, c: &Control<N>) {
        let n = self.n;
        scatter(&Rotors::steady_speeds(&c.w2), &mut self.rotor_speed, n, b);
        scatter(&c.w2, &mut self.rotor_speed_squared, n, b);
        scatter(&[c.command.thrust], &mut self.thrust, n, b);
        scatter(&c.command.torque, &mut self.torque, n, b);
        scatter(&c.up, &mut self.virtual_control, n, b);
        scatter(&c.position_ref, &mut self.position_ref, n, b);
        scatter(&[c.cmd[0], c.cmd[1], c.yaw_ref], &mut self.attitude_command, n, b);
        scatter(&[c.xi[0], c.xi[1], c.yaw_ref], &mut self.attitude_ref, n, b);
        let (p, a) = (&c.d_hat_p, &c.d_hat_a);
        scatter(&[p[0], p[1], p[2], a[0], a[1], a[2]], &mut self.disturbance_estimate, n, b);
        scatter(&c.s, &mut self.sliding, n, b);
        scatter(&c.e, &mut self.error, n, b);
    }
}

/// The inputs of the last evaluation, held over the next interval.
#[derive(Clone, Copy, Debug)]
struct Pending<const N: usize> {
    c: Control<N>,
    y: [F<N>; 12],
    trig: AttitudeTrig<N>,
    applied: Wrench<N>,
}

/// One block of lanes.
#[derive(Clone, Debug)]
struct Block<const N: usize, L: ControlLaw<N>> {
    controller: Controller<N, Trajectory<N>, L>,
    rotors: Rotors<N>,
    scenarios: Vec<Scenario>,
    /// The discretisation of the scenario's control period and of the last
    /// interval of another length.
    nominal: Option<Discretisation<N>>,
    last: Option<Discretisation<N>>,
    states: [F<N>; 16],
    pending: Option<Pending<N>>,
    /// The block's clock: the scenario's control period, the reset time, the
    /// last step's time and the last interval of another length.
    nominal_period: Option<f64>,
    t0: Option<f64>,
    t_last: Option<f64>,
    last_period: Option<f64>,
}

/// The interval a call advances over, and which discretisation it uses.
#[derive(Clone, Copy, Debug)]
enum Interval {
    Nominal,
    Last,
    New(f64),
}

impl<const N: usize, L: ControlLaw<N>> Block<N, L> {
    fn new(scs: &[&Scenario; N], law: L, nominal: Option<f64>) -> Result<Self> {
        let vehicles = scs.map(|s| s.vehicle);
        let plants = scs.map(|s| s.plant.vehicle(&s.vehicle));
        Ok(Self {
            controller: Controller::new(scs, Trajectory::from_spec(&scs.map(|s| s.reference))?, law),
            rotors: Rotors::new(
                &scs.map(|s| s.actuators),
                &vehicles,
                &plants,
                scs[0].plant.model == PlantModel::RigidBody,
            ),
            scenarios: scs.iter().map(|s| (*s).clone()).collect(),
            nominal: nominal.map(|p| Controller::<N, Trajectory<N>, L>::discretise(scs, p)),
            last: None,
            states: [F::splat(0.0); 16],
            pending: None,
            nominal_period: nominal,
            t0: None,
            t_last: None,
            last_period: None,
        })
    }

    fn reset(&mut self, t0: f64, y: &[F<N>; 12]) -> Control<N> {
        self.states = [F::splat(0.0); 16];
        self.pending = None;
        self.t0 = Some(t0);
        self.t_last = None;
        self.last_period = None;
        self.controller.initialise(t0, &mut self.states, y);
        self.controller.evaluate_outlined(F::splat(t0), &self.states, y)
    }

    /// Whether a step at `t` is allowed (after a reset, later than the last).
    fn check_time(&self, t: f64, vehicle: usize) -> Result<()> {
        let who = |what: String| if vehicle == usize::MAX { what } else { format!("{what} (vehicle {vehicle})") };
        let t0 = self.t0.ok_or_else(|| Error::config("t", t, who("call reset(state, t0) before step()".into())))?;
        match self.t_last {
            Some(prev) if !(t > prev) => {
                Err(Error::config("t", t, who(format!("must be > the previous step's t = {prev}"))))
            }
            None if !(t >= t0) => Err(Error::config("t", t, who(format!("must be >= the reset time t0 = {t0}")))),
            _ => Ok(()),
        }
    }

    /// The interval since the last step and which discretisation it uses.
    fn interval(&self, t: f64) -> Option<Interval> {
        let period = t - self.t_last?;
        let near = |p: Option<f64>| p.is_some_and(|p| (period - p).abs() <= PERIOD_TOLERANCE * p);
        Some(if near(self.nominal_period) {
            Interval::Nominal
        } else if near(self.last_period) {
            Interval::Last
        } else {
            Interval::New(period)
        })
    }

    #[inline(always)]
    fn step(
        &mut self,
        t: f64,
        y: &[F<N>; 12],
        reference: Option<[F<N>; REFERENCE_WIDTH]>,
        speeds: Option<[F<N>; 4]>,
        offset: Option<[F<N>; 3]>,
    ) -> Control<N> {
        let interval = self.interval(t);
        if let Some(Interval::New(period)) = interval {
            self.last_period = Some(period);
        }
        self.t_last = Some(t);
        if let (Some(p), Some(interval)) = (self.pending.take(), interval) {
            let z = match interval {
                Interval::Nominal => self.nominal.as_ref().expect("a nominal period"),
                Interval::Last => self.last.as_ref().expect("a previous interval"),
                Interval::New(period) => {
                    let scs: [&Scenario; N] = std::array::from_fn(|k| &self.scenarios[k]);
                    self.last.insert(Controller::<N, Trajectory<N>, L>::discretise(&scs, period))
                }
            };
            self.controller.discrete_step(z, &mut self.states, &p.c, &p.trig, &p.applied, &p.y);
        }
        let c = match (reference, offset) {
            (None, None) => self.controller.evaluate(F::splat(t), &self.states, y),
            (Some(r), _) => {
                let at = |i: usize| [r[i], r[i + 1], r[i + 2], r[9 + i / 3]];
                self.controller.evaluate_offset(&assemble(at(0), at(3), at(6)), &self.states, y, offset.as_ref())
            }
            (None, Some(o)) => {
                let r = self.controller.reference().sample(F::splat(t));
                self.controller.evaluate_offset(&r, &self.states, y, Some(&o))
            }
        };
        let speeds = speeds.unwrap_or_else(|| Rotors::steady_speeds(&c.w2));
        let applied = self.rotors.actuate(&c.command, &c.w2, &speeds).applied;
        self.pending = Some(Pending { c, y: *y, trig: AttitudeTrig::new(&y[3..6]), applied });
        c
    }
}

/// All blocks of one law and lane count.
#[derive(Clone, Debug)]
struct Lanes<const N: usize, L: ControlLaw<N>> {
    blocks: Vec<Block<N, L>>,
}

impl<const N: usize, L: ControlLaw<N>> Lanes<N, L> {
    fn new(scs: &[Scenario], nominal: Option<f64>, law: impl Fn(&[&Scenario; N]) -> L) -> Result<Self> {
        let blocks = (0..n_blocks::<N>(scs.len()))
            .map(|b| {
                let block = block_scenarios::<N>(scs, b);
                Block::new(&block, law(&block), nominal)
            })
            .collect::<Result<_>>()?;
        Ok(Self { blocks })
    }

    fn reset(&mut self, t0: f64, states: &[f64], out: &mut Commands) {
        let n = out.n;
        for (b, block) in self.blocks.iter_mut().enumerate() {
            let c = block.reset(t0, &gather(states, n, b));
            out.write(b, &c);
        }
    }

    /// Resets the one-lane blocks `vehicles` (with new scenarios if given).
    fn reset_some(
        &mut self,
        vehicles: &[usize],
        t0: f64,
        states: &[f64],
        scenarios: Option<&[Scenario]>,
        law: impl Fn(&[&Scenario; N]) -> L,
        out: &mut Commands,
    ) -> Result<()> {
        debug_assert_eq!(N, 1, "per-vehicle resets need one lane per block");
        let nominal = self.blocks.first().and_then(|b| b.nominal_period);
        for (j, &v) in vehicles.iter().enumerate() {
            if let Some(scs) = scenarios {
                let block = [&scs[j]; N];
                self.blocks[v] = Block::new(&block, law(&block), nominal)?;
            }
            let c = self.blocks[v].reset(t0, &gather(states, vehicles.len(), j));
            out.write(j, &c);
        }
        Ok(())
    }
}

/// One step of blocks `b0..`, their commands in `out` (per block, in order).
#[inline(always)]
fn step_blocks<const N: usize, L: ControlLaw<N>>(
    blocks: &mut [Block<N, L>],
    b0: usize,
    n: usize,
    call: &Call,
    out: &mut Vec<Control<N>>,
) {
    for (i, block) in blocks.iter_mut().enumerate() {
        let b = b0 + i;
        let reference = call.reference.map(|r| gather::<N, REFERENCE_WIDTH>(r, n, b));
        let speeds = call.rotor_speed.map(|r| gather::<N, 4>(r, n, b));
        let offset = call.offset.map(|r| gather::<N, 3>(r, n, b));
        let t = call.times.map_or(call.t, |ts| ts[b]);
        out.push(block.step(t, &gather(call.states, n, b), reference, speeds, offset));
    }
}

/// [`step_blocks`] compiled for the CPU's vector extensions where it has them
/// (the same bits on every path, as in [`crate::simulation::dispatch`]).
fn step_blocks_cpu<const N: usize, L: ControlLaw<N>>(
    blocks: &mut [Block<N, L>],
    b0: usize,
    n: usize,
    call: &Call,
    out: &mut Vec<Control<N>>,
) {
    #[cfg(all(target_arch = "x86_64", not(test)))]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2<const N: usize, L: ControlLaw<N>>(
            blocks: &mut [Block<N, L>],
            b0: usize,
            n: usize,
            call: &Call,
            out: &mut Vec<Control<N>>,
        ) {
            step_blocks(blocks, b0, n, call, out)
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the features were just detected on this CPU
            return unsafe { avx2(blocks, b0, n, call, out) };
        }
    }
    step_blocks(blocks, b0, n, call, out)
}

impl<const N: usize, L: ControlLaw<N>> Lanes<N, L> {
    fn step(&mut self, threads: &Threads, call: &Call, out: &mut Commands) {
        let n = out.n;
        let results: std::sync::Mutex<Vec<(usize, Vec<Control<N>>)>> = std::sync::Mutex::new(Vec::new());
        threads.for_chunks(&mut self.blocks, |b0, chunk| {
            let mut controls = Vec::with_capacity(chunk.len());
            step_blocks_cpu(chunk, b0, n, call, &mut controls);
            results.lock().unwrap_or_else(|e| e.into_inner()).push((b0, controls));
        });
        for (b0, controls) in results.into_inner().unwrap_or_else(|e| e.into_inner()) {
            for (i, c) in controls.iter().enumerate() {
                out.write(b0 + i, c);
            }
        }
    }
}

/// The arguments of one step, checked.
struct Call<'a> {
    /// One time for every block, or one per block (one-lane blocks).
    t: f64,
    times: Option<&'a [f64]>,
    states: &'a [f64],
    reference: Option<&'a [f64]>,
    rotor_speed: Option<&'a [f64]>,
    offset: Option<&'a [f64]>,
}

/// Every law × one lane or blocks of eight.
#[derive(Clone, Debug)]
enum Engine {
    Ftsc1(Lanes<1, Ftsc<1>>),
    Ftsc8(Lanes<BLOCK, Ftsc<BLOCK>>),
    Tsmc1(Lanes<1, Tsmc<1>>),
    Tsmc8(Lanes<BLOCK, Tsmc<BLOCK>>),
    Pid1(Lanes<1, Pid<1>>),
    Pid8(Lanes<BLOCK, Pid<BLOCK>>),
}

macro_rules! each_engine {
    ($engine:expr, $lanes:ident => $body:expr) => {
        match $engine {
            Engine::Ftsc1($lanes) => $body,
            Engine::Ftsc8($lanes) => $body,
            Engine::Tsmc1($lanes) => $body,
            Engine::Tsmc8($lanes) => $body,
            Engine::Pid1($lanes) => $body,
            Engine::Pid8($lanes) => $body,
        }
    };
}

/// The gains of block `scs` of the law `$variant`.
macro_rules! gains {
    ($scs:expr, $variant:ident) => {{
        let pick = |s: &&Scenario| match &s.controller {
            ControllerSpec::$variant { position, attitude, .. } => (*position, *attitude),
            _ => unreachable!("the vehicles share the controller kind (checked)"),
        };
        ($scs.map(|s| pick(&s).0), $scs.map(|s| pick(&s).1))
    }};
}

/// The controller of `n` vehicles as a stepping object (module documentation).
#[derive(Clone, Debug)]
pub struct ControllerStepper {
    n: usize,
    engine: Engine,
    /// One lane per vehicle, each with its own clock (vehicles reset one by one).
    independent: bool,
    lags: bool,
    threads: Threads,
}

/// Builds the engine of one law for `scs`; `$one` picks one lane per vehicle.
macro_rules! engine_of {
    ($scs:expr, $nominal:expr, $one:expr, $law:ident, $e1:ident, $e8:ident) => {
        if $one {
            Engine::$e1(Lanes::new($scs, $nominal, |s| {
                let (p, a) = gains!(s, $law);
                $law::new(&p, &a)
            })?)
        } else {
            Engine::$e8(Lanes::new($scs, $nominal, |s| {
                let (p, a) = gains!(s, $law);
                $law::new(&p, &a)
            })?)
        }
    };
}

impl ControllerStepper {
    /// One vehicle per scenario; the scenarios must be valid and share one
    /// structure (their values may differ). The vehicles share one clock.
    pub fn new(scenarios: &[Scenario]) -> Result<Self> {
        Self::build(scenarios, scenarios.len() == 1)
    }

    /// As [`Self::new`], one lane per vehicle, each with its own clock: vehicles
    /// can be reset one by one ([`Self::reset_vehicles`], [`Self::step_each`]),
    /// as a vector environment resets its sub-environments.
    pub fn independent(scenarios: &[Scenario]) -> Result<Self> {
        let mut out = Self::build(scenarios, true)?;
        out.independent = true;
        Ok(out)
    }

    fn build(scenarios: &[Scenario], one_lane: bool) -> Result<Self> {
        check_scenarios(scenarios)?;
        let first = &scenarios[0];
        let every = first.control_every();
        let nominal = (every > 0).then_some(every as f64 * first.simulation.dt);
        let engine = match &first.controller {
            ControllerSpec::Ftsc { .. } => engine_of!(scenarios, nominal, one_lane, Ftsc, Ftsc1, Ftsc8),
            ControllerSpec::Tsmc { .. } => engine_of!(scenarios, nominal, one_lane, Tsmc, Tsmc1, Tsmc8),
            ControllerSpec::Pid { .. } => engine_of!(scenarios, nominal, one_lane, Pid, Pid1, Pid8),
        };
        Ok(Self {
            n: scenarios.len(),
            engine,
            independent: false,
            lags: first.actuators.time_constant > 0.0,
            threads: Threads::default(),
        })
    }

    /// Number of vehicles.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Spreads the vehicles' blocks over `threads` threads (1: the caller's
    /// thread, the default; 0: all cores). The results do not depend on it.
    pub fn set_threads(&mut self, threads: usize) -> Result<()> {
        self.threads = Threads::new(threads)?;
        Ok(())
    }

    /// Whether the scenario's rotors lag (then the observers want the measured
    /// rotor speeds at each step).
    pub fn rotors_lag(&self) -> bool {
        self.lags
    }

    /// Starts over at `t0` from the vehicles' true `states` (n × 12): the filter at
    /// rest at the initial command, `D̂ = 0`, `∫e = 0` (docs/semantics.md §15).
    /// Returns that initial command (its rotor speeds are where lagging rotors
    /// start).
    pub fn reset(&mut self, t0: f64, states: &[f64]) -> Result<Commands> {
        if !t0.is_finite() {
            return Err(Error::config("t", t0, "must be finite"));
        }
        check_array("state", states, self.n, 12)?;
        check_within("state", states, 12)?;
        let mut out = Commands::new(self.n);
        each_engine!(&mut self.engine, lanes => lanes.reset(t0, states, &mut out));
        Ok(out)
    }

    /// Resets `vehicles` only (an independent stepper): each at `t0` from its row
    /// of `states` (len(vehicles) × 12), with its row of `scenarios` replacing its
    /// parameters when given (same structure). Returns their initial commands, in
    /// the order of `vehicles`.
    pub fn reset_vehicles(
        &mut self,
        vehicles: &[usize],
        t0: f64,
        states: &[f64],
        scenarios: Option<&[Scenario]>,
    ) -> Result<Commands> {
        if !self.independent {
            return Err(Error::config(
                "vehicles",
                format!("{vehicles:?}"),
                "resetting some vehicles needs an independent stepper",
            ));
        }
        if !t0.is_finite() {
            return Err(Error::config("t", t0, "must be finite"));
        }
        let k = vehicles.len();
        if let Some(&bad) = vehicles.iter().find(|&&v| v >= self.n) {
            return Err(Error::config("vehicles", bad, format!("must be < n = {}", self.n)));
        }
        if let Some((i, &v)) = vehicles.iter().enumerate().find(|&(i, v)| vehicles[..i].contains(v)) {
            return Err(Error::config(format!("vehicles[{i}]"), v, "is given twice"));
        }
        check_array("state", states, k, 12)?;
        if let Some(scs) = scenarios {
            if scs.len() != k {
                return Err(Error::config("scenarios", scs.len(), format!("must be one per vehicle reset ({k})")));
            }
            check_scenarios(scs)?;
            let kind = |c: &ControllerSpec| std::mem::discriminant(c);
            let ours = each_engine!(&self.engine, lanes => lanes.blocks[0].scenarios[0].clone());
            if scs.iter().any(|s| {
                !crate::simulation::block::same_lanes(&ours, s) || kind(&s.controller) != kind(&ours.controller)
            }) {
                return Err(Error::config("scenarios", "[…]", "must have the structure of the stepper's vehicles"));
            }
        }
        let mut out = Commands::new(k);
        match &mut self.engine {
            Engine::Ftsc1(l) => l.reset_some(
                vehicles,
                t0,
                states,
                scenarios,
                |s| {
                    let (p, a) = gains!(s, Ftsc);
                    Ftsc::new(&p, &a)
                },
                &mut out,
            )?,
            Engine::Tsmc1(l) => l.reset_some(
                vehicles,
                t0,
                states,
                scenarios,
                |s| {
                    let (p, a) = gains!(s, Tsmc);
                    Tsmc::new(&p, &a)
                },
                &mut out,
            )?,
            Engine::Pid1(l) => l.reset_some(
                vehicles,
                t0,
                states,
                scenarios,
                |s| {
                    let (p, a) = gains!(s, Pid);
                    Pid::new(&p, &a)
                },
                &mut out,
            )?,
            _ => unreachable!("an independent stepper has one lane per block"),
        }
        Ok(out)
    }

    /// The command at `t` for the measured `states` (n × 12), after advancing the
    /// controller's states over the interval since the previous step. `reference`
    /// (n × [`REFERENCE_WIDTH`]) replaces the scenario's reference at `t`;
    /// `rotor_speed` (n × 4, rad/s) are the rotor speeds measured at `t` (used
    /// with lagging rotors). States, references and rotor speeds must be within
    /// ±1e12, the range a plant stops a vehicle at (docs/semantics.md §21); a
    /// command may still come out not finite ([`Commands::all_finite`]). On an
    /// error nothing changes.
    pub fn step(
        &mut self,
        t: f64,
        states: &[f64],
        reference: Option<&[f64]>,
        rotor_speed: Option<&[f64]>,
    ) -> Result<Commands> {
        self.step_call(t, None, states, reference, rotor_speed, None)
    }

    /// [`Self::step`] with a time per vehicle (`times`, n; an independent stepper)
    /// and an optional residual `offset` (n × 3, m/s²) added to each vehicle's
    /// position input `U_p` before the decoupling (5). For a loop whose plant
    /// keeps its states in range (ftsc's environments): the ±1e12 range is not
    /// checked, so look at [`Commands::all_finite`].
    pub fn step_each(
        &mut self,
        times: &[f64],
        states: &[f64],
        reference: Option<&[f64]>,
        rotor_speed: Option<&[f64]>,
        offset: Option<&[f64]>,
    ) -> Result<Commands> {
        if times.len() != self.n {
            return Err(Error::config(
                "t",
                format!("[{} times]", times.len()),
                format!("must have one time per vehicle ({})", self.n),
            ));
        }
        if !self.independent && times.windows(2).any(|w| w[0] != w[1]) {
            return Err(Error::config("t", "[…]", "vehicles with their own times need an independent stepper"));
        }
        self.step_call(times[0], Some(times), states, reference, rotor_speed, offset)
    }

    fn step_call(
        &mut self,
        t: f64,
        times: Option<&[f64]>,
        states: &[f64],
        reference: Option<&[f64]>,
        rotor_speed: Option<&[f64]>,
        offset: Option<&[f64]>,
    ) -> Result<Commands> {
        let n = self.n;
        for (i, &ti) in times.unwrap_or(&[t]).iter().enumerate() {
            if !ti.is_finite() {
                return Err(Error::config(
                    if times.is_some() { format!("t[{i}]") } else { "t".into() },
                    ti,
                    "must be finite",
                ));
            }
        }
        // every block's clock, before anything moves
        let single = times.is_none();
        each_engine!(&self.engine, lanes => {
            for (b, block) in lanes.blocks.iter().enumerate() {
                let tb = times.map_or(t, |ts| ts[b.min(ts.len() - 1)]);
                block.check_time(tb, if single { usize::MAX } else { b })?;
            }
        });
        check_array("state", states, n, 12)?;
        // a caller's own loop (step) must measure what a plant can be; a loop of
        // ftsc's (step_each) is fed by a plant that keeps its states in range
        let bounded = times.is_none();
        if bounded {
            check_within("state", states, 12)?;
        }
        if let Some(r) = reference {
            check_array("reference", r, n, REFERENCE_WIDTH)?;
            if bounded {
                check_within("reference", r, REFERENCE_WIDTH)?;
            }
        }
        if let Some(o) = offset {
            check_array("offset", o, n, 3)?;
        }
        if let Some(w) = rotor_speed {
            check_array("rotor_speed", w, n, 4)?;
            if let Some(at) = w.iter().position(|v| *v < 0.0) {
                return Err(Error::config(
                    format!("rotor_speed[{}][{}]", at / 4, at % 4),
                    w[at],
                    "must be >= 0 (rad/s)",
                ));
            }
            if bounded {
                check_within("rotor_speed", w, 4)?;
            }
        }
        let call = Call { t, times, states, reference, rotor_speed, offset };
        let mut out = Commands::new(n);
        step_engine(&mut self.engine, &self.threads, &call, &mut out);
        Ok(out)
    }
}

fn step_engine(engine: &mut Engine, threads: &Threads, call: &Call, out: &mut Commands) {
    each_engine!(engine, lanes => lanes.step(threads, call, out))
}
