//! The vehicle side of the loop: the plant, its rotors, the disturbance `d(t)`,
//! wind and random inputs, and the sensors — everything between the held command
//! and the measured state. The closed loop evaluates it at every RK4 stage, and
//! the stepping plant ([`crate::stepping`]) integrates it alone, so both compute
//! the same bits.

use crate::inputs::disturbance::Disturbance;
use crate::inputs::sensors::Sensors;
use crate::inputs::wind::{ExoStep, Exogenous};
use crate::model::plant::{AttitudeTrig, Plant, PlantInput, Wrench, NQ};
use crate::model::rotors::{Actuation, Rotors};
use crate::numerics::lanes::F;
use crate::scenario::{PlantModel, Scenario};

/// What the vehicle does at one stage under a command.
#[derive(Clone, Copy, Debug)]
pub struct VehicleRates<const N: usize> {
    /// Time derivative of the plant state.
    pub dq: [F<N>; NQ],
    /// The rotors: applied wrench, `ω_i²`, `ω̇_i` (zero without lag).
    pub act: Actuation<N>,
    /// The disturbance accelerations `d` (explicit terms plus random inputs).
    pub d: [F<N>; 6],
    /// The wind velocity (world frame, m/s).
    pub wind: [F<N>; 3],
}

/// The vehicle side of `N` lanes of compatible scenarios.
#[derive(Clone, Debug)]
pub struct PlantSide<const N: usize, P: Plant<N>> {
    pub plant: P,
    pub rotors: Rotors<N>,
    pub disturbance: Disturbance<N>,
    /// The generators' initial state (each run steps its own copy).
    pub exogenous: Exogenous<N>,
    pub sensors: Sensors<N>,
}

impl<const N: usize, P: Plant<N>> PlantSide<N, P> {
    pub fn new(scs: &[&Scenario; N], plant: P) -> Self {
        let vehicles = scs.map(|s| s.vehicle);
        let plants = scs.map(|s| s.plant.vehicle(&s.vehicle));
        Self {
            plant,
            rotors: Rotors::new(
                &scs.map(|s| s.actuators),
                &vehicles,
                &plants,
                scs[0].plant.model == PlantModel::RigidBody,
            ),
            disturbance: Disturbance::new(&scs.map(|s| &s.disturbance[..])),
            exogenous: Exogenous::from_scenarios(scs),
            sensors: Sensors::new(&scs.map(|s| s.sensors), &scs.map(|s| s.simulation.seed)),
        }
    }

    /// The plant's output and what the controller measures of it: the attitude's
    /// trigonometry, the true output `X, Ẋ`, the measured one (with `error`) and
    /// the trigonometry of the measured attitude.
    #[inline(always)]
    pub fn measure(
        &self,
        q: &[F<N>; NQ],
        error: Option<&[F<N>; 12]>,
    ) -> (AttitudeTrig<N>, [F<N>; 12], [F<N>; 12], AttitudeTrig<N>) {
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

    /// The vehicle at time `t`, plant state `q` (attitude trigonometry `trig`),
    /// rotor speeds `rotors`, under the command `(command, w2)` (`w2` its clamped
    /// `ω_i²` of (7)), with this step's exogenous inputs.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn rates(
        &self,
        t: f64,
        q: &[F<N>; NQ],
        trig: &AttitudeTrig<N>,
        rotors: &[F<N>; 4],
        command: &Wrench<N>,
        w2: &[F<N>; 4],
        exo: Option<&ExoStep<N>>,
    ) -> VehicleRates<N> {
        let times = exo.map(ExoStep::stage_times_splat);
        self.rates_given(F::splat(t), self.disturbance.at(t), q, trig, rotors, command, w2, exo.zip(times.as_ref()))
    }

    /// [`Self::rates`] with each lane at its own time `t`, and `exo` with each
    /// lane's stage times (lanes of an independent stepper, each with its own
    /// clock: every lane computes what it computes alone).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn rates_lanes(
        &self,
        t: F<N>,
        q: &[F<N>; NQ],
        trig: &AttitudeTrig<N>,
        rotors: &[F<N>; 4],
        command: &Wrench<N>,
        w2: &[F<N>; 4],
        exo: Option<(&ExoStep<N>, &[F<N>; 3])>,
    ) -> VehicleRates<N> {
        self.rates_given(t, self.disturbance.at_lanes(t), q, trig, rotors, command, w2, exo)
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn rates_given(
        &self,
        t: F<N>,
        mut d: [F<N>; 6],
        q: &[F<N>; NQ],
        trig: &AttitudeTrig<N>,
        rotors: &[F<N>; 4],
        command: &Wrench<N>,
        w2: &[F<N>; 4],
        exo: Option<(&ExoStep<N>, &[F<N>; 3])>,
    ) -> VehicleRates<N> {
        let act = self.rotors.actuate(command, w2, rotors);
        let mut wind = [F::splat(0.0); 3];
        if let Some((exo, times)) = exo {
            let random = exo.random_disturbance_lanes(times, t);
            for i in 0..6 {
                d[i] += random[i];
            }
            wind = exo.wind_lanes(times, t);
        }
        let input =
            PlantInput { wrench: act.applied, rotor_speed_sum: act.speed_sum, rotor_accel_sum: act.accel_sum, wind, d };
        let dq = self.plant.derivative(q, trig, &input);
        VehicleRates { dq, act, d, wind }
    }
}

/// The trigonometry of measured angles (a call: rare, and large inlined).
#[inline(never)]
fn sensed_trig<const N: usize>(y: &[F<N>; 12]) -> AttitudeTrig<N> {
    AttitudeTrig::new(&y[3..6])
}
