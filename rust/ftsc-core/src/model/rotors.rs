//! The rotors: rotor forces (6) (docs/semantics.md §4) and a first-order motor
//! lag (§16). The commanded speeds come from the controller's inverter (7)
//! ([`crate::control::inverter`]).

use nalgebra::Matrix4;

use crate::model::plant::Wrench;
use crate::numerics::lanes::{gather, matrix4_lanes, mul4, F};
use crate::scenario::{ActuatorSpec, Vehicle};

/// Equation (6): `[U_F, τx, τy, τz] = M [ω1², ω2², ω3², ω4²]`.
pub fn mixer(v: &Vehicle) -> Matrix4<f64> {
    let (kf, km, kl) = (v.kf, v.km, v.kf * v.l);
    Matrix4::new(
        kf, kf, kf, kf, //
        0.0, kl, 0.0, -kl, //
        -kl, 0.0, kl, 0.0, //
        km, -km, km, -km,
    )
}

/// The rotors under a commanded `ω_i²`: at those speeds at once, or lagging
/// behind them, and the applied `(U_F, τ)` by (6) with the plant's parameters.
///
/// Without motor lag the rotors are at their commanded speeds at once (§4).
/// With a lag `T_m` each rotor speed is a state: `ω̇_i = (ω_cmd,i − ω_i) / T_m`
/// with `ω_cmd,i = sqrt(max(ω_i², 0))` of the clamped command (a real rotor cannot
/// turn at an imaginary speed, so a lagged rotor never goes below 0).
#[derive(Clone, Copy, Debug)]
pub struct Rotors<const N: usize> {
    mixer: [[F<N>; 4]; 4],
    /// Saturation and lag off, and (6) of the plant equal to (6) of the model: the
    /// applied wrench is the commanded one exactly (docs/semantics.md §4), not its round trip.
    passthrough: bool,
    /// `1 / T_m` when the rotors lag (on all lanes or none).
    inv_lag: Option<F<N>>,
    /// Whether the plant needs the signed rotor speed sum (gyroscopic torque).
    speed_sum: bool,
}

/// What the rotors do at one stage.
#[derive(Clone, Copy, Debug, Default)]
pub struct Actuation<const N: usize> {
    pub applied: Wrench<N>,
    /// Applied `ω_i²`.
    pub omega_sq: [F<N>; 4],
    /// `ω̇_i` of the lagged rotors (zero without lag).
    pub rotor_rate: [F<N>; 4],
    /// `Ω_r = ω1 − ω2 + ω3 − ω4` (computed only when the plant needs it).
    pub speed_sum: F<N>,
    /// `Ω̇_r = ω̇1 − ω̇2 + ω̇3 − ω̇4` of lagging rotors (zero otherwise, and
    /// computed only when the plant needs `Ω_r`).
    pub accel_sum: F<N>,
}

impl<const N: usize> Rotors<N> {
    /// `passthrough` and the lag switch must hold on all lanes or none (the batch
    /// engine groups runs so). `speed_sum`: compute `Ω_r` for the plant.
    pub fn new(spec: &[ActuatorSpec; N], model: &[Vehicle; N], plant: &[Vehicle; N], speed_sum: bool) -> Self {
        Self {
            mixer: matrix4_lanes(std::array::from_fn(|k| mixer(&plant[k]))),
            passthrough: Self::passes_through(&spec[0], &model[0], &plant[0]),
            inv_lag: (spec[0].time_constant > 0.0).then(|| gather(spec, |s| 1.0 / s.time_constant)),
            speed_sum,
        }
    }

    /// Whether the applied wrench is the commanded one for this lane.
    pub fn passes_through(spec: &ActuatorSpec, model: &Vehicle, plant: &Vehicle) -> bool {
        !spec.saturation
            && spec.time_constant == 0.0
            && model.kf == plant.kf
            && model.km == plant.km
            && model.l == plant.l
    }

    pub fn lags(&self) -> bool {
        self.inv_lag.is_some()
    }

    /// Rotor speeds at rest at the command `w2` (the lagged rotors' initial state).
    pub fn steady_speeds(w2: &[F<N>; 4]) -> [F<N>; 4] {
        w2.map(|w| w.max(F::splat(0.0)).sqrt())
    }

    /// The rotors under the command `(command, w2)` (`w2` its clamped `ω_i²` of
    /// (7)), with the lagged rotors at `speeds`.
    #[inline(always)]
    pub fn actuate(&self, command: &Wrench<N>, w2: &[F<N>; 4], speeds: &[F<N>; 4]) -> Actuation<N> {
        let zero = F::splat(0.0);
        let (omega_sq, rotor_rate, omega) = match self.inv_lag {
            None => (*w2, [zero; 4], if self.speed_sum { Self::steady_speeds(w2) } else { [zero; 4] }),
            Some(inv) => {
                let target = Self::steady_speeds(w2);
                let rate = std::array::from_fn(|i| (target[i] - speeds[i]) * inv);
                (speeds.map(|w| w * w), rate, *speeds)
            }
        };
        let applied = if self.passthrough {
            *command
        } else {
            let f = mul4(&self.mixer, &omega_sq);
            Wrench { thrust: f[0], torque: [f[1], f[2], f[3]] }
        };
        let speed_sum = if self.speed_sum { omega[0] - omega[1] + omega[2] - omega[3] } else { zero };
        let r = &rotor_rate;
        let accel_sum = if self.speed_sum && self.inv_lag.is_some() { r[0] - r[1] + r[2] - r[3] } else { zero };
        Actuation { applied, omega_sq, rotor_rate, speed_sum, accel_sum }
    }
}

/// Recorded rotor speed `ω_i = sqrt(max(ω_i², 0))`.
pub fn rotor_speed(w2: &[f64; 4]) -> [f64; 4] {
    w2.map(|x| x.max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::control::inverter::{inverter, SpeedInverter};

    /// The actuator chain of the closed loop: (7), limits, rotors.
    struct Chain {
        inverter: SpeedInverter<1>,
        rotors: Rotors<1>,
    }

    impl Chain {
        fn new(spec: ActuatorSpec, v: Vehicle, speed_sum: bool) -> Self {
            Self { inverter: SpeedInverter::new(&[spec], &[v]), rotors: Rotors::new(&[spec], &[v], &[v], speed_sum) }
        }
    }

    /// The applied wrench and `ω_i²` of rotors without lag.
    fn apply(a: &Chain, command: &Wrench<1>) -> (Wrench<1>, [F<1>; 4]) {
        let act = a.rotors.actuate(command, &a.inverter.command(command), &[F([0.0]); 4]);
        (act.applied, act.omega_sq)
    }

    fn cmd(thrust: f64, torque: [f64; 3]) -> Wrench<1> {
        Wrench { thrust: F([thrust]), torque: torque.map(|x| F([x])) }
    }

    #[test]
    fn inverter_inverts_the_mixer() {
        let v = Vehicle::PAPER;
        let id = mixer(&v) * inverter(&v);
        assert!((id - Matrix4::identity()).abs().max() < 1e-12, "{id}");
        let id = inverter(&v) * mixer(&v);
        assert!((id - Matrix4::identity()).abs().max() < 1e-12, "{id}");
    }

    #[test]
    fn round_trip_through_speeds_is_identity() {
        let v = Vehicle::PAPER;
        let spec = ActuatorSpec::default();
        // force the (6)∘(7) path instead of the pass-through
        let mut a = Chain::new(spec, v, false);
        a.rotors.passthrough = false;
        let c = cmd(6.5, [0.01, -0.02, 0.003]);
        let (applied, w2) = apply(&a, &c);
        assert!((applied.thrust.0[0] - 6.5).abs() < 1e-12);
        for k in 0..3 {
            assert!((applied.torque[k].0[0] - c.torque[k].0[0]).abs() < 1e-15);
        }
        assert!(w2.iter().all(|x| x.0[0] > 0.0));
        // hover: all four rotors equal, U_F = 4 kF ω²
        let (_, w2h) = apply(&a, &cmd(v.m * v.g, [0.0; 3]));
        let want = v.m * v.g / (4.0 * v.kf);
        assert!(w2h.iter().all(|x| (x.0[0] - want).abs() < 1e-9 * want));
    }

    #[test]
    fn saturation_clamps_speeds_and_feeds_back_through_6() {
        let v = Vehicle::PAPER;
        let spec = ActuatorSpec { saturation: true, omega_min: 100.0, omega_max: 1000.0, time_constant: 0.0 };
        let a = Chain::new(spec, v, false);
        let (applied, w2) = apply(&a, &cmd(100.0, [0.0; 3]));
        assert!(w2.iter().all(|x| x.0[0] == 1e6));
        assert!((applied.thrust.0[0] - 4.0 * v.kf * 1e6).abs() < 1e-12);
        assert_eq!(rotor_speed(&w2.map(|x| x.0[0])), [1000.0; 4]);
        assert_eq!(rotor_speed(&[-4.0, 4.0, 0.0, 9.0]), [0.0, 2.0, 0.0, 3.0]);
    }

    #[test]
    fn lagged_rotors_follow_a_step_command_exponentially() {
        // from rest at ω0 with a constant command ω_c: ω(t) = ω_c + (ω0 − ω_c) e^(−t/T)
        use crate::numerics::rk4::rk4_step;
        let v = Vehicle::PAPER;
        let tm = 0.03;
        let spec = ActuatorSpec { saturation: true, omega_min: 0.0, omega_max: 1200.0, time_constant: tm };
        let chain = Chain::new(spec, v, true);
        let a = &chain.rotors;
        let c = cmd(2.0 * v.m * v.g, [0.0; 3]); // clamps at 1200 rad/s
        let w2 = chain.inverter.command(&c);
        let target = 1200.0;
        assert!(w2.iter().all(|w| w.0[0] == target * target));
        let (dt, w0) = (1e-3, 400.0);
        let mut w = [w0; 4];
        let rhs = |_t: f64, w: &[f64; 4]| a.actuate(&c, &w2, &w.map(|x| F([x]))).rotor_rate.map(|x| x.0[0]);
        for k in 0..200 {
            w = rk4_step(&rhs, k as f64 * dt, &w, dt);
            let t = (k + 1) as f64 * dt;
            let want = target + (w0 - target) * (-t / tm).exp();
            // RK4 at dt/T = 1/30: a global error of about 1e-9 relative
            assert!(w.iter().all(|x| (x - want).abs() < 1e-8 * target), "{w:?} vs {want}");
        }
        // the applied wrench is (6) at the rotors' speeds, and Ω_r = ω1 − ω2 + ω3 − ω4
        let speeds = [F([500.0]), F([600.0]), F([700.0]), F([800.0])];
        let act = a.actuate(&c, &w2, &speeds);
        let m =
            mixer(&v) * nalgebra::Vector4::new(500.0f64.powi(2), 600.0f64.powi(2), 700.0f64.powi(2), 800.0f64.powi(2));
        assert!((act.applied.thrust.0[0] - m[0]).abs() < 1e-12);
        assert!((act.applied.torque[2].0[0] - m[3]).abs() < 1e-15);
        assert_eq!(act.speed_sum.0[0], 500.0 - 600.0 + 700.0 - 800.0);
    }
}
