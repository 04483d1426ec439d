//! The stepping plant (docs/loop.md): the vehicle side of the closed loop
//! ([`crate::simulation::plant_side`]) for `n` vehicles, integrated by RK4 at the
//! scenario's `dt` under a held command, with its own clock `t = k dt`.
//!
//! The sensors draw one sample per [`PlantStepper::step`] call (sample 0 after a
//! reset), as sampled control draws one per update: a caller that steps once per
//! control period measures exactly what [`crate::simulate`] does in sampled
//! mode. A vehicle whose state leaves the finite range of docs/semantics.md §21
//! stops where it was and is reported, the others go on.

use crate::control::inverter::SpeedInverter;
use crate::error::{Error, Result};
use crate::inputs::sensors::Sensors;
use crate::inputs::wind::{ExoStep, Exogenous};
use crate::model::paper::PaperPlant;
use crate::model::plant::{AttitudeTrig, Plant, Wrench, NQ};
use crate::model::rigid_body::{body_rates, RigidBody};
use crate::model::rotors::{mixer, Rotors};
use crate::model::{self};
use crate::numerics::lanes::{matrix4_lanes, mul4, F};
use crate::numerics::rk4::{rk4_step_lanes, System};
use crate::scenario::{PlantModel, Scenario};
use crate::simulation::closed_loop::DIVERGENCE_LIMIT;
use crate::simulation::plant_side::{PlantSide, VehicleRates};
use crate::stepping::lanes::{
    block_scenarios, check_array, check_scenarios, gather, n_blocks, scatter, Threads, BLOCK,
};

/// Plant state (12) and rotor speeds (4).
const NS: usize = NQ + 4;

/// What a step holds, per vehicle (flat row-major arrays).
#[derive(Clone, Copy, Debug)]
pub enum PlantCommand<'a> {
    /// A controller's command exactly: `thrust` (n), `torque` (n × 3) and the
    /// clamped `ω_i²` of (7) (n × 4), as [`crate::stepping::Commands`] holds them.
    Exact {
        /// `U_F` (n, N).
        thrust: &'a [f64],
        /// `τ` (n × 3, N·m).
        torque: &'a [f64],
        /// The clamped `ω_i²` (n × 4, (rad/s)²).
        rotor_speed_squared: &'a [f64],
    },
    /// Rotor speeds (n × 4, rad/s), clamped to the rotors' limits when saturation
    /// is on.
    RotorSpeeds(&'a [f64]),
    /// Thrust (n) and torques (n × 3), turned into rotor speeds by (7) with the
    /// scenario's model and its limits, as the controller's inverter does.
    Wrench {
        /// `U_F` (n, N).
        thrust: &'a [f64],
        /// `τ` (n × 3, N·m).
        torque: &'a [f64],
    },
}

/// One block of lanes.
#[derive(Clone, Debug)]
struct Block<const N: usize, P: Plant<N>> {
    side: PlantSide<N, P>,
    inverter: SpeedInverter<N>,
    /// (6) with the plant's parameters, for rotor-speed commands.
    mixer: [[F<N>; 4]; 4],
    /// `[ω_min², ω_max²]` when saturation is on.
    limits: Option<(F<N>, F<N>)>,
    exogenous: Exogenous<N>,
    exo_on: bool,
    x: [F<N>; NS],
    /// The command held, and the exogenous inputs of the next step (drawn ahead,
    /// in the same order as stepping draws them, so that the inputs at the
    /// block's time are those the next step starts with).
    command: Wrench<N>,
    w2: [F<N>; 4],
    next_exo: Option<ExoStep<N>>,
    /// Time and state at which a lane left the finite range.
    diverged: [Option<f64>; N],
    /// The block's clock: RK4 steps and sensor samples since its reset.
    k: u64,
    samples: u64,
    /// A clock per lane instead (an independent stepper's block: its vehicles
    /// reset one by one).
    clocks: Option<Box<Clocks<N>>>,
}

/// The lanes' own clocks, generators and sensors: each lane steps as a block of
/// one lane does, so a vehicle's bits do not depend on its neighbours' episodes.
#[derive(Clone, Debug)]
struct Clocks<const N: usize> {
    /// RK4 steps and sensor samples since each lane's reset.
    k: [u64; N],
    samples: [u64; N],
    /// Each lane's generators at its start, running, and the next step's inputs.
    initial: [Exogenous<1>; N],
    exogenous: [Exogenous<1>; N],
    next: [Option<ExoStep<1>>; N],
    sensors: [Sensors<1>; N],
}

impl<const N: usize> Clocks<N> {
    fn new(scs: &[&Scenario; N], exo_on: bool) -> Self {
        let initial: [Exogenous<1>; N] = std::array::from_fn(|j| Exogenous::from_scenarios(&[scs[j]]));
        let mut exogenous = initial.clone();
        Self {
            k: [0; N],
            samples: [0; N],
            next: std::array::from_fn(|j| exo_on.then(|| exogenous[j].step(0))),
            initial,
            exogenous,
            sensors: std::array::from_fn(|j| Sensors::new(&[scs[j].sensors], &[scs[j].simulation.seed])),
        }
    }

    /// Lane `j`'s generators and sensors as scenario `sc` (its seed) draws them.
    fn reseed(&mut self, j: usize, sc: &Scenario) {
        self.initial[j] = Exogenous::from_scenarios(&[sc]);
        self.sensors[j] = Sensors::new(&[sc.sensors], &[sc.simulation.seed]);
    }

    /// Lane `j` back to its clock's start.
    fn restart(&mut self, j: usize, exo_on: bool) {
        self.k[j] = 0;
        self.samples[j] = 0;
        self.exogenous[j] = self.initial[j].clone();
        self.next[j] = exo_on.then(|| self.exogenous[j].step(0));
    }

    /// The next step's inputs of all lanes, with their stage times.
    #[inline(always)]
    fn next_step(&self) -> Option<(ExoStep<N>, [F<N>; 3])> {
        self.next[0]?;
        Some(ExoStep::from_lanes(&std::array::from_fn(|j| self.next[j].expect("every lane draws ahead"))))
    }

    /// Each lane's time `k dt`.
    fn times(&self, dt: f64) -> F<N> {
        F::from_fn(|j| self.k[j] as f64 * dt)
    }
}

impl<const N: usize, P: Plant<N>> Block<N, P> {
    fn new(scs: &[&Scenario; N], plant: P) -> Self {
        let side = PlantSide::new(scs, plant);
        let plants = scs.map(|s| s.plant.vehicle(&s.vehicle));
        let a = scs.map(|s| s.actuators);
        Self {
            exogenous: side.exogenous.clone(),
            exo_on: side.exogenous.is_active(),
            inverter: SpeedInverter::new(&a, &scs.map(|s| s.vehicle)),
            mixer: matrix4_lanes(std::array::from_fn(|k| mixer(&plants[k]))),
            limits: a[0].saturation.then(|| {
                (F::from_fn(|k| a[k].omega_min * a[k].omega_min), F::from_fn(|k| a[k].omega_max * a[k].omega_max))
            }),
            side,
            x: [F::splat(0.0); NS],
            command: Wrench::default(),
            w2: [F::splat(0.0); 4],
            next_exo: None,
            diverged: [None; N],
            k: 0,
            samples: 0,
            clocks: None,
        }
    }

    /// A block whose lanes keep their own clocks (module documentation).
    fn with_clocks(scs: &[&Scenario; N], plant: P) -> Self {
        let mut block = Self::new(scs, plant);
        block.clocks = Some(Box::new(Clocks::new(scs, block.exo_on)));
        block
    }

    /// Back to its clock's start at plant state `q` and rotor speeds `w`.
    fn restart(&mut self, q: [F<N>; NQ], w: [F<N>; 4]) {
        self.x[..NQ].copy_from_slice(&q);
        self.x[NQ..].copy_from_slice(&w);
        self.w2 = w.map(|v| v * v);
        self.command = Wrench::default();
        self.exogenous = self.side.exogenous.clone();
        self.next_exo = self.exo_on.then(|| self.exogenous.step(0));
        self.diverged = [None; N];
        self.k = 0;
        self.samples = 0;
        if let Some(c) = self.clocks.as_mut() {
            for j in 0..N {
                c.restart(j, self.exo_on);
            }
        }
    }

    /// Lane `j` alone back to its clock's start at plant state `q` and rotor
    /// speeds `w` (a block with clocks).
    fn restart_lane(&mut self, j: usize, q: &[f64; NQ], w: &[f64; 4]) {
        for i in 0..NQ {
            self.x[i].0[j] = q[i];
        }
        for i in 0..4 {
            self.x[NQ + i].0[j] = w[i];
            self.w2[i].0[j] = w[i] * w[i];
        }
        self.command.thrust.0[j] = 0.0;
        for i in 0..3 {
            self.command.torque[i].0[j] = 0.0;
        }
        self.diverged[j] = None;
        self.clocks.as_mut().expect("a block with clocks").restart(j, self.exo_on);
    }

    /// A state's plant part and rotor speeds.
    #[inline(always)]
    fn parts(x: &[F<N>; NS]) -> (&[F<N>; NQ], &[F<N>; 4]) {
        (x[..NQ].try_into().unwrap(), x[NQ..].try_into().unwrap())
    }

    /// The state's derivative from the vehicle's rates (the rotor speeds' only
    /// when they lag).
    #[inline(always)]
    fn derivative(&self, r: &VehicleRates<N>) -> [F<N>; NS] {
        let mut dx = [F::splat(0.0); NS];
        dx[..NQ].copy_from_slice(&r.dq);
        if self.side.rotors.lags() {
            dx[NQ..].copy_from_slice(&r.act.rotor_rate);
        }
        dx
    }

    /// The right-hand side of one RK4 step: the vehicle under the held command.
    #[inline(always)]
    fn rhs(&self, t: f64, x: &[F<N>; NS], exo: Option<&ExoStep<N>>) -> [F<N>; NS] {
        let (q, rotors) = Self::parts(x);
        let trig = AttitudeTrig::new(&q[3..6]);
        self.derivative(&self.side.rates(t, q, &trig, rotors, &self.command, &self.w2, exo))
    }

    /// [`Self::rhs`] with each lane at its own time `t` (a block with clocks).
    #[inline(always)]
    fn rhs_lanes(&self, t: F<N>, x: &[F<N>; NS], exo: Option<(&ExoStep<N>, &[F<N>; 3])>) -> [F<N>; NS] {
        let (q, rotors) = Self::parts(x);
        let trig = AttitudeTrig::new(&q[3..6]);
        self.derivative(&self.side.rates_lanes(t, q, &trig, rotors, &self.command, &self.w2, exo))
    }

    #[inline(always)]
    fn advance(&mut self, n_steps: u64, dt: f64) {
        if self.clocks.is_some() {
            return self.advance_clocked(n_steps, dt);
        }
        let k0 = self.k;
        self.k += n_steps;
        self.samples += 1;
        for k in k0..k0 + n_steps {
            let t = k as f64 * dt; // multiplied, not accumulated (docs/semantics.md §9)
            let exo = self.next_exo.take();
            let f = Stage { block: self, exo: exo.as_ref() };
            let k1 = f.rhs(t, &self.x);
            let next = rk4_step_lanes(&f, t, &self.x, &k1, dt);
            self.next_exo = self.exo_on.then(|| self.exogenous.step(k + 1));
            self.accept(&next, &[k + 1; N], dt);
        }
    }

    /// Takes the step to `next` on every lane still in the finite range; a lane
    /// that leaves it stops where it was, at its time `ends[lane] dt`.
    #[inline(always)]
    fn accept(&mut self, next: &[F<N>; NS], ends: &[u64; N], dt: f64) {
        for lane in 0..N {
            if self.diverged[lane].is_some() {
                continue; // stays where it left the range
            }
            if next.iter().all(|v| v.0[lane].abs() <= DIVERGENCE_LIMIT) {
                for i in 0..NS {
                    self.x[i].0[lane] = next[i].0[lane];
                }
            } else {
                self.diverged[lane] = Some(ends[lane] as f64 * dt);
            }
        }
    }

    /// [`Self::advance`] of a block with clocks: lane `j` takes the steps
    /// `k_j, k_j + 1, …` of its own clock. The integrator runs from `t = 0` and
    /// each lane adds its `k_j dt`, which forms the stage times `k_j dt + dt/2`,
    /// `k_j dt + dt` exactly as a lane alone forms them.
    #[inline(always)]
    fn advance_clocked(&mut self, n_steps: u64, dt: f64) {
        for i in 0..n_steps {
            let c = self.clocks.as_deref().expect("a block with clocks");
            let k: [u64; N] = std::array::from_fn(|j| c.k[j] + i);
            let t0 = F::from_fn(|j| k[j] as f64 * dt); // multiplied, not accumulated (docs/semantics.md §9)
            let exo = c.next_step();
            let f = ClockedStage { block: self, t0, exo: exo.as_ref().map(|(e, ts)| (e, ts)) };
            let k1 = f.rhs(0.0, &self.x);
            let next = rk4_step_lanes(&f, 0.0, &self.x, &k1, dt);
            let c = self.clocks.as_deref_mut().expect("a block with clocks");
            if self.exo_on {
                for j in 0..N {
                    c.next[j] = Some(c.exogenous[j].step(k[j] + 1));
                }
            }
            self.accept(&next, &k.map(|k| k + 1), dt);
        }
        let c = self.clocks.as_deref_mut().expect("a block with clocks");
        for j in 0..N {
            c.k[j] += n_steps;
            c.samples[j] += 1;
        }
    }

    /// The vehicle now, at its time `k dt` (each lane's own with clocks), under the
    /// held command (with the inputs the next step starts from).
    fn rates_now(&self, dt: f64) -> VehicleRates<N> {
        let (q, rotors) = Self::parts(&self.x);
        let trig = AttitudeTrig::new(&q[3..6]);
        match self.clocks.as_deref() {
            None => {
                self.side.rates(self.k as f64 * dt, q, &trig, rotors, &self.command, &self.w2, self.next_exo.as_ref())
            }
            Some(c) => {
                let exo = c.next_step();
                let exo = exo.as_ref().map(|(e, ts)| (e, ts));
                self.side.rates_lanes(c.times(dt), q, &trig, rotors, &self.command, &self.w2, exo)
            }
        }
    }

    /// The rotor speeds now: the lagging rotors' state, else the held command's
    /// (its clamped `ω_i²`, which is what the rotors apply without lag).
    fn rotor_speeds(&self) -> [F<N>; 4] {
        if self.side.rotors.lags() {
            *Self::parts(&self.x).1
        } else {
            Rotors::steady_speeds(&self.w2)
        }
    }

    /// The sensors' errors of the current sample, lane by lane (`None`: ideal).
    fn sensor_errors(&self) -> Option<[F<N>; 12]> {
        if self.side.sensors.is_ideal() {
            return None;
        }
        Some(match self.clocks.as_deref() {
            None => self.side.sensors.errors(self.samples),
            Some(c) => {
                let lanes: [[F<1>; 12]; N] = std::array::from_fn(|j| c.sensors[j].errors(c.samples[j]));
                std::array::from_fn(|i| F::from_fn(|j| lanes[j][i].0[0]))
            }
        })
    }
}

/// The right-hand side of a block's RK4 step. A type rather than a closure: a
/// closure's body is a function of its own, compiled for the baseline CPU (SSE2,
/// `mul_add` a libm call) even when called from [`step_blocks_cpu`]'s AVX2 copy;
/// this `rhs` inlines into that copy (as the closed loop's stage does).
struct Stage<'a, const N: usize, P: Plant<N>> {
    block: &'a Block<N, P>,
    exo: Option<&'a ExoStep<N>>,
}

impl<const N: usize, P: Plant<N>> System<F<N>, NS> for Stage<'_, N, P> {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &[F<N>; NS]) -> [F<N>; NS] {
        self.block.rhs(t, x, self.exo)
    }
}

/// [`Stage`] of a block with clocks: the integrator's time `t` counts from each
/// lane's `t0 = k_j dt`.
struct ClockedStage<'a, const N: usize, P: Plant<N>> {
    block: &'a Block<N, P>,
    t0: F<N>,
    exo: Option<(&'a ExoStep<N>, &'a [F<N>; 3])>,
}

impl<const N: usize, P: Plant<N>> System<F<N>, NS> for ClockedStage<'_, N, P> {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &[F<N>; NS]) -> [F<N>; NS] {
        self.block.rhs_lanes(self.t0 + t, x, self.exo)
    }
}

/// All blocks of one plant model and lane count.
#[derive(Clone, Debug)]
struct Lanes<const N: usize, P: Plant<N>> {
    blocks: Vec<Block<N, P>>,
}

impl<const N: usize, P: Plant<N>> Lanes<N, P> {
    fn reset(&mut self, n: usize, initial: &[f64], speeds: &[f64]) {
        for (b, block) in self.blocks.iter_mut().enumerate() {
            block.restart(gather(initial, n, b), gather(speeds, n, b));
        }
    }

    fn state(&self, n: usize, out: &mut [f64]) {
        for (b, block) in self.blocks.iter().enumerate() {
            let q: &[F<N>; NQ] = block.x[..NQ].try_into().unwrap();
            let y = block.side.plant.output(q, &AttitudeTrig::new(&q[3..6]));
            scatter(&y, out, n, b);
        }
    }

    fn measured(&self, n: usize, out: &mut [f64]) {
        for (b, block) in self.blocks.iter().enumerate() {
            let q: &[F<N>; NQ] = block.x[..NQ].try_into().unwrap();
            let (_, _, y, _) = block.side.measure(q, block.sensor_errors().as_ref());
            scatter(&y, out, n, b);
        }
    }

    fn raw_state(&self, n: usize, out: &mut [f64]) {
        for (b, block) in self.blocks.iter().enumerate() {
            let q: [F<N>; NQ] = block.x[..NQ].try_into().unwrap();
            scatter(&q, out, n, b);
        }
    }

    fn inputs(&self, n: usize, dt: f64, out: &mut Inputs) {
        for (b, block) in self.blocks.iter().enumerate() {
            let r = block.rates_now(dt);
            scatter(&block.rotor_speeds(), &mut out.rotor_speed, n, b);
            scatter(&[r.act.applied.thrust], &mut out.thrust, n, b);
            scatter(&r.act.applied.torque, &mut out.torque, n, b);
            scatter(&r.d, &mut out.disturbance, n, b);
            scatter(&r.wind, &mut out.wind, n, b);
        }
    }

    fn rotor_speed(&self, n: usize, out: &mut [f64]) {
        for (b, block) in self.blocks.iter().enumerate() {
            scatter(&block.rotor_speeds(), out, n, b);
        }
    }

    /// Resets `vehicles` (rows of `initial` and `speeds`) under `scenarios`
    /// (every vehicle's, the new ones in place): vehicle `j`'s parameters rebuilt
    /// when `rebuild[j]`, its generators and sensors redrawn (a new seed) when
    /// `reseed`.
    #[allow(clippy::too_many_arguments)]
    fn reset_some(
        &mut self,
        vehicles: &[usize],
        scenarios: &[Scenario],
        rebuild: &[bool],
        reseed: bool,
        initial: &[f64],
        speeds: &[f64],
        plant: impl Fn(&[&Scenario; N]) -> P,
    ) {
        let n = scenarios.len();
        if self.blocks[0].clocks.is_none() {
            // one lane per block: each vehicle is its block
            for (j, &v) in vehicles.iter().enumerate() {
                if reseed {
                    let block = [&scenarios[v]; N];
                    self.blocks[v] = Block::new(&block, plant(&block));
                }
                self.blocks[v].restart(gather(initial, vehicles.len(), j), gather(speeds, vehicles.len(), j));
            }
            return;
        }
        if rebuild.iter().any(|&r| r) {
            // each block once: its parameters from its lanes' scenarios, its lanes'
            // states and clocks kept (the vehicles reset restart just below)
            let mut blocks: Vec<usize> =
                vehicles.iter().zip(rebuild).filter(|(_, &r)| r).map(|(&v, _)| v / N).collect();
            blocks.sort_unstable();
            blocks.dedup();
            for b in blocks {
                let scs = block_scenarios::<N>(scenarios, b);
                let old = std::mem::replace(&mut self.blocks[b], Block::with_clocks(&scs, plant(&scs)));
                let new = &mut self.blocks[b];
                new.x = old.x;
                new.command = old.command;
                new.w2 = old.w2;
                new.diverged = old.diverged;
                let (c, old_c) = (new.clocks.as_deref_mut().unwrap(), old.clocks.unwrap());
                (c.k, c.samples, c.exogenous, c.next) = (old_c.k, old_c.samples, old_c.exogenous, old_c.next);
            }
        }
        if reseed {
            for &v in vehicles {
                let c = self.blocks[v / N].clocks.as_deref_mut().expect("a block with clocks");
                let pads = if v == n - 1 { v % N..N } else { v % N..v % N + 1 };
                for lane in pads {
                    c.reseed(lane, &scenarios[v]);
                }
            }
        }
        for (j, &v) in vehicles.iter().enumerate() {
            let q: [f64; NQ] = initial[NQ * j..NQ * (j + 1)].try_into().unwrap();
            let w: [f64; 4] = speeds[4 * j..4 * (j + 1)].try_into().unwrap();
            let block = &mut self.blocks[v / N];
            block.restart_lane(v % N, &q, &w);
            if v == n - 1 {
                // the last block's padding lanes repeat its last vehicle
                for pad in (v % N + 1)..N {
                    block.restart_lane(pad, &q, &w);
                }
            }
        }
    }

    fn times(&self, n: usize, dt: f64, out: &mut [f64]) {
        for (b, block) in self.blocks.iter().enumerate() {
            let t = block.clocks.as_deref().map_or(F::<N>::splat(block.k as f64 * dt), |c| c.times(dt));
            scatter(&[t], out, n, b);
        }
    }

    fn diverged(&self, n: usize, out: &mut [Option<f64>]) {
        for (b, block) in self.blocks.iter().enumerate() {
            for (k, at) in block.diverged.iter().enumerate() {
                if b * N + k < n {
                    out[b * N + k] = *at;
                }
            }
        }
    }

    /// Blocks of `scs`, whose lanes keep their own clocks when `clocked`.
    fn new(scs: &[Scenario], clocked: bool, plant: impl Fn(&[&Scenario; N]) -> P) -> Self {
        let blocks = (0..n_blocks::<N>(scs.len()))
            .map(|b| {
                let block = block_scenarios::<N>(scs, b);
                if clocked {
                    Block::with_clocks(&block, plant(&block))
                } else {
                    Block::new(&block, plant(&block))
                }
            })
            .collect();
        Self { blocks }
    }
}

#[derive(Clone, Debug)]
enum Engine {
    Paper1(Lanes<1, PaperPlant<1>>),
    Paper8(Lanes<BLOCK, PaperPlant<BLOCK>>),
    Rigid1(Lanes<1, RigidBody<1>>),
    Rigid8(Lanes<BLOCK, RigidBody<BLOCK>>),
}

macro_rules! each_engine {
    ($engine:expr, $lanes:ident => $body:expr) => {
        match $engine {
            Engine::Paper1($lanes) => $body,
            Engine::Paper8($lanes) => $body,
            Engine::Rigid1($lanes) => $body,
            Engine::Rigid8($lanes) => $body,
        }
    };
}

/// The plant of `n` vehicles as a stepping object (module documentation).
#[derive(Clone, Debug)]
pub struct PlantStepper {
    n: usize,
    dt: f64,
    rigid: bool,
    engine: Engine,
    /// One lane per vehicle, each with its own clock (vehicles reset one by one).
    independent: bool,
    scenarios: Vec<Scenario>,
    threads: Threads,
}

impl PlantStepper {
    /// One vehicle per scenario (valid, one structure; each keeps its own seed
    /// for turbulence, random disturbances and sensor noise). Starts reset.
    pub fn new(scenarios: &[Scenario]) -> Result<Self> {
        Self::build(scenarios, false)
    }

    /// As [`Self::new`], one lane per vehicle, each with its own clock: vehicles
    /// can be reset one by one ([`Self::reset_vehicles`]), as a vector environment
    /// resets its sub-environments.
    pub fn independent(scenarios: &[Scenario]) -> Result<Self> {
        let mut out = Self::build(scenarios, true)?;
        out.independent = true;
        Ok(out)
    }

    /// One lane for one vehicle, else blocks of lanes; an independent stepper's
    /// blocks keep a clock per lane.
    fn build(scenarios: &[Scenario], independent: bool) -> Result<Self> {
        check_scenarios(scenarios)?;
        let first = &scenarios[0];
        let one = scenarios.len() == 1;
        let engine = match (first.plant.model, one) {
            (PlantModel::Paper, true) => Engine::Paper1(Lanes::new(scenarios, false, paper_plant)),
            (PlantModel::Paper, false) => Engine::Paper8(Lanes::new(scenarios, independent, paper_plant)),
            (PlantModel::RigidBody, true) => Engine::Rigid1(Lanes::new(scenarios, false, rigid_body)),
            (PlantModel::RigidBody, false) => Engine::Rigid8(Lanes::new(scenarios, independent, rigid_body)),
        };
        let mut out = Self {
            n: scenarios.len(),
            dt: first.simulation.dt,
            rigid: first.plant.model == PlantModel::RigidBody,
            engine,
            independent: false,
            scenarios: scenarios.to_vec(),
            threads: Threads::default(),
        };
        out.reset(None, None)?;
        Ok(out)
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

    /// The RK4 step (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The plant's clock, `k dt` after `k` RK4 steps since the reset (the first
    /// vehicle's, for an independent stepper).
    pub fn t(&self) -> f64 {
        self.times()[0]
    }

    /// Every vehicle's clock.
    pub fn times(&self) -> Vec<f64> {
        let mut out = vec![0.0; self.n];
        each_engine!(&self.engine, lanes => lanes.times(self.n, self.dt, &mut out));
        out
    }

    /// Back to `t = 0` at `states` (n × 12: position, attitude, velocity,
    /// attitude rates; default: each scenario's `[initial]`), rotors at
    /// `rotor_speed` (n × 4; default: the hover speeds of each vehicle), the
    /// generators and the sensors at their first sample. On an error nothing
    /// changes.
    pub fn reset(&mut self, states: Option<&[f64]>, rotor_speed: Option<&[f64]>) -> Result<()> {
        if let Some(s) = states {
            check_array("state", s, self.n, 12)?;
        }
        if let Some(w) = rotor_speed {
            check_array("rotor_speed", w, self.n, 4)?;
            if let Some(at) = w.iter().position(|v| *v < 0.0) {
                return Err(Error::config(
                    format!("rotor_speed[{}][{}]", at / 4, at % 4),
                    w[at],
                    "must be >= 0 (rad/s)",
                ));
            }
        }
        let n = self.n;
        let initial = initial_rows(&self.scenarios, states, self.rigid);
        let speeds = rotor_speed.map_or_else(|| hover_speeds(&self.scenarios), <[f64]>::to_vec);
        each_engine!(&mut self.engine, lanes => lanes.reset(n, &initial, &speeds));
        Ok(())
    }

    /// Resets `vehicles` only (an independent stepper) to `t = 0`, each with its
    /// row of `scenarios` replacing its parameters (same structure) when given,
    /// at its row of `states` and `rotor_speed` (len(vehicles) × 12 and × 4;
    /// defaults as in [`Self::reset`]), its generators and sensors at their first
    /// sample: the vehicle's next episode is a function of its scenario and its
    /// commands alone. On an error nothing changes.
    pub fn reset_vehicles(
        &mut self,
        vehicles: &[usize],
        scenarios: Option<&[Scenario]>,
        states: Option<&[f64]>,
        rotor_speed: Option<&[f64]>,
    ) -> Result<()> {
        if !self.independent {
            return Err(Error::config(
                "vehicles",
                format!("{vehicles:?}"),
                "resetting some vehicles needs an independent stepper",
            ));
        }
        let k = vehicles.len();
        if let Some(&bad) = vehicles.iter().find(|&&v| v >= self.n) {
            return Err(Error::config("vehicles", bad, format!("must be < n = {}", self.n)));
        }
        if let Some(s) = states {
            check_array("state", s, k, 12)?;
        }
        if let Some(w) = rotor_speed {
            check_array("rotor_speed", w, k, 4)?;
            if let Some(at) = w.iter().position(|v| *v < 0.0) {
                return Err(Error::config(
                    format!("rotor_speed[{}][{}]", at / 4, at % 4),
                    w[at],
                    "must be >= 0 (rad/s)",
                ));
            }
        }
        let new: Vec<Scenario> = match scenarios {
            Some(scs) => {
                if scs.len() != k {
                    return Err(Error::config("scenarios", scs.len(), format!("must be one per vehicle reset ({k})")));
                }
                check_scenarios(scs)?;
                if let Some(bad) = scs.iter().position(|s| !crate::simulation::block::same_lanes(&self.scenarios[0], s))
                {
                    return Err(Error::config(
                        format!("scenarios[{bad}]"),
                        &scs[bad].name,
                        "must have the structure of the stepper's vehicles",
                    ));
                }
                scs.to_vec()
            }
            None => vehicles.iter().map(|&v| self.scenarios[v].clone()).collect(),
        };
        let initial = initial_rows(&new, states, self.rigid);
        let speeds = rotor_speed.map_or_else(|| hover_speeds(&new), <[f64]>::to_vec);
        // a vehicle whose new scenario differs from its old one in the seed alone
        // keeps its lane's parameters: only its generators and sensors are redrawn
        let rebuild: Vec<bool> = match scenarios {
            None => vec![false; k],
            Some(_) => vehicles
                .iter()
                .zip(&new)
                .map(|(&v, sc)| {
                    let mut same = self.scenarios[v].clone();
                    same.simulation.seed = sc.simulation.seed;
                    same != *sc
                })
                .collect(),
        };
        let reseed = scenarios.is_some();
        // every vehicle's scenario, the new ones in place
        let mut all = self.scenarios.clone();
        for (j, &v) in vehicles.iter().enumerate() {
            all[v] = new[j].clone();
        }
        match &mut self.engine {
            Engine::Paper1(l) => l.reset_some(vehicles, &all, &rebuild, reseed, &initial, &speeds, paper_plant),
            Engine::Paper8(l) => l.reset_some(vehicles, &all, &rebuild, reseed, &initial, &speeds, paper_plant),
            Engine::Rigid1(l) => l.reset_some(vehicles, &all, &rebuild, reseed, &initial, &speeds, rigid_body),
            Engine::Rigid8(l) => l.reset_some(vehicles, &all, &rebuild, reseed, &initial, &speeds, rigid_body),
        }
        for (j, &v) in vehicles.iter().enumerate() {
            self.scenarios[v] = new[j].clone();
        }
        Ok(())
    }

    /// Holds `command` for `n_steps` RK4 steps. Vehicles that diverge are
    /// reported by [`Self::diverged`]; on an error in the arguments nothing
    /// changes.
    pub fn step(&mut self, command: PlantCommand, n_steps: u64) -> Result<()> {
        let n = self.n;
        match command {
            PlantCommand::Exact { thrust, torque, rotor_speed_squared } => {
                check_array("thrust", thrust, n, 1)?;
                check_array("torque", torque, n, 3)?;
                check_array("rotor_speed_squared", rotor_speed_squared, n, 4)?;
            }
            PlantCommand::RotorSpeeds(w) => {
                check_array("rotor_speed", w, n, 4)?;
                if let Some(at) = w.iter().position(|v| *v < 0.0) {
                    return Err(Error::config(
                        format!("rotor_speed[{}][{}]", at / 4, at % 4),
                        w[at],
                        "must be >= 0 (rad/s)",
                    ));
                }
            }
            PlantCommand::Wrench { thrust, torque } => {
                check_array("thrust", thrust, n, 1)?;
                check_array("torque", torque, n, 3)?;
            }
        }
        let k = (self.times().iter().cloned().fold(0.0, f64::max) / self.dt).round() as u64;
        if k.checked_add(n_steps).is_none_or(|k| k > 1 << 53) {
            return Err(Error::config("duration", n_steps, "takes the plant's clock past 2^53 steps"));
        }
        step_engine(&mut self.engine, &self.threads, n, &command, n_steps, self.dt);
        Ok(())
    }

    /// The true state of every vehicle (n × 12: position, attitude, velocity,
    /// attitude rates, as [`crate::stepping::ControllerStepper`] takes it).
    pub fn state(&self) -> Vec<f64> {
        let mut out = vec![0.0; 12 * self.n];
        each_engine!(&self.engine, lanes => lanes.state(self.n, &mut out));
        out
    }

    /// The state as the controller measures it: the true state plus the sensors'
    /// bias and noise of the current sample.
    pub fn measured(&self) -> Vec<f64> {
        let mut out = vec![0.0; 12 * self.n];
        each_engine!(&self.engine, lanes => lanes.measured(self.n, &mut out));
        out
    }

    /// The raw plant state (n × 12; the rigid body keeps body rates `p, q, r` in
    /// place of the Euler-angle rates).
    pub fn raw_state(&self) -> Vec<f64> {
        let mut out = vec![0.0; 12 * self.n];
        each_engine!(&self.engine, lanes => lanes.raw_state(self.n, &mut out));
        out
    }

    /// What acts on the vehicles now, under the held command, at the end of the
    /// last step.
    pub fn inputs(&self) -> Inputs {
        let n = self.n;
        let mut out = Inputs {
            rotor_speed: vec![0.0; 4 * n],
            thrust: vec![0.0; n],
            torque: vec![0.0; 3 * n],
            disturbance: vec![0.0; 6 * n],
            wind: vec![0.0; 3 * n],
        };
        let dt = self.dt;
        each_engine!(&self.engine, lanes => lanes.inputs(n, dt, &mut out));
        out
    }

    /// The rotor speeds now (n × 4, rad/s): [`Self::inputs`]' `rotor_speed` alone,
    /// for callers that read it every step (a vector environment's observation).
    pub fn rotor_speed(&self) -> Vec<f64> {
        let mut out = vec![0.0; 4 * self.n];
        each_engine!(&self.engine, lanes => lanes.rotor_speed(self.n, &mut out));
        out
    }

    /// For every vehicle, the time it left the finite range (`None`: it did not).
    pub fn diverged(&self) -> Vec<Option<f64>> {
        let mut out = vec![None; self.n];
        each_engine!(&self.engine, lanes => lanes.diverged(self.n, &mut out));
        out
    }
}

/// Model (4) of a block's scenarios.
fn paper_plant<const N: usize>(s: &[&Scenario; N]) -> PaperPlant<N> {
    PaperPlant::new(&s.map(|s| s.plant.vehicle(&s.vehicle)))
}

/// The rigid body of a block's scenarios (motor lag as the first has it: one structure).
fn rigid_body<const N: usize>(s: &[&Scenario; N]) -> RigidBody<N> {
    RigidBody::new(&s.map(|s| s.plant.vehicle(&s.vehicle)), &s.map(|s| s.plant))
        .with_motor_lag(s[0].actuators.time_constant > 0.0)
}

/// The initial plant states of `scs` (rows of `states`, in the controller's
/// convention, converted for the rigid body; default: their `[initial]`).
fn initial_rows(scs: &[Scenario], states: Option<&[f64]>, rigid: bool) -> Vec<f64> {
    (0..scs.len())
        .flat_map(|i| match states {
            None => model::initial_state(&scs[i]).to_vec(),
            Some(s) => {
                let mut q: [f64; NQ] = s[12 * i..12 * i + 12].try_into().unwrap();
                if rigid {
                    let rates = body_rates(&[q[3], q[4], q[5]], &[q[9], q[10], q[11]]);
                    q[9..12].copy_from_slice(&rates);
                }
                q.to_vec()
            }
        })
        .collect()
}

/// Each vehicle's hover rotor speed `sqrt(m g / (4 kF))`, four times.
fn hover_speeds(scs: &[Scenario]) -> Vec<f64> {
    scs.iter()
        .flat_map(|sc| {
            let v = sc.plant.vehicle(&sc.vehicle);
            [(v.m * v.g / (4.0 * v.kf)).sqrt(); 4]
        })
        .collect()
}

/// What acts on the vehicles (flat row-major arrays).
#[derive(Clone, Debug, PartialEq)]
pub struct Inputs {
    /// Rotor speeds (n × 4, rad/s).
    pub rotor_speed: Vec<f64>,
    /// The applied thrust (n, N; docs/semantics.md §4, §16).
    pub thrust: Vec<f64>,
    /// The applied torques (n × 3, N·m).
    pub torque: Vec<f64>,
    /// The disturbance accelerations `d`, channels x, y, z, φ, θ, ψ (n × 6, m/s²
    /// and rad/s²).
    pub disturbance: Vec<f64>,
    /// The wind velocity (n × 3, m/s, world frame).
    pub wind: Vec<f64>,
}

/// Sets each block's held command and integrates it (blocks `b0..`).
#[inline(always)]
fn step_blocks<const N: usize, P: Plant<N>>(
    blocks: &mut [Block<N, P>],
    b0: usize,
    n: usize,
    command: &PlantCommand,
    n_steps: u64,
    dt: f64,
) {
    for (i, block) in blocks.iter_mut().enumerate() {
        let b = b0 + i;
        match *command {
            PlantCommand::Exact { thrust, torque, rotor_speed_squared } => {
                let [f]: [F<N>; 1] = gather(thrust, n, b);
                block.command = Wrench { thrust: f, torque: gather(torque, n, b) };
                block.w2 = gather(rotor_speed_squared, n, b);
            }
            PlantCommand::RotorSpeeds(w) => {
                let speeds: [F<N>; 4] = gather(w, n, b);
                let mut w2 = speeds.map(|v| v * v);
                if let Some((lo, hi)) = block.limits {
                    w2 = w2.map(|v| v.clamp(lo, hi));
                }
                let u = mul4(&block.mixer, &w2);
                block.command = Wrench { thrust: u[0], torque: [u[1], u[2], u[3]] };
                block.w2 = w2;
            }
            PlantCommand::Wrench { thrust, torque } => {
                let [f]: [F<N>; 1] = gather(thrust, n, b);
                block.command = Wrench { thrust: f, torque: gather(torque, n, b) };
                block.w2 = block.inverter.command(&block.command);
            }
        }
        block.advance(n_steps, dt);
    }
}

/// [`step_blocks`] compiled for the CPU's vector extensions where it has them
/// (the same bits on every path, as in [`crate::simulation::dispatch`]).
#[allow(clippy::too_many_arguments)]
fn step_blocks_cpu<const N: usize, P: Plant<N>>(
    blocks: &mut [Block<N, P>],
    b0: usize,
    n: usize,
    command: &PlantCommand,
    n_steps: u64,
    dt: f64,
) {
    #[cfg(all(target_arch = "x86_64", not(test)))]
    {
        #[target_feature(enable = "avx2,fma")]
        fn avx2<const N: usize, P: Plant<N>>(
            blocks: &mut [Block<N, P>],
            b0: usize,
            n: usize,
            command: &PlantCommand,
            n_steps: u64,
            dt: f64,
        ) {
            step_blocks(blocks, b0, n, command, n_steps, dt)
        }
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the features were just detected on this CPU
            return unsafe { avx2(blocks, b0, n, command, n_steps, dt) };
        }
    }
    step_blocks(blocks, b0, n, command, n_steps, dt)
}

fn step_engine(engine: &mut Engine, threads: &Threads, n: usize, command: &PlantCommand, n_steps: u64, dt: f64) {
    each_engine!(engine, lanes => threads.for_chunks(&mut lanes.blocks, |b0, chunk| {
        step_blocks_cpu(chunk, b0, n, command, n_steps, dt)
    }))
}
