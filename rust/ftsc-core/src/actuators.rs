//! Rotor-speed inverter (7) and rotor forces (6) (SPEC §4).

use nalgebra::{Matrix4, Vector4};

use crate::plant::Wrench;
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

/// Equation (7), the speed inverter: the exact inverse of (6).
pub fn inverter(v: &Vehicle) -> Matrix4<f64> {
    let (kf, km, l) = (v.kf, v.km, v.l);
    let (kml, kfl) = (km * l, kf * l);
    Matrix4::new(
        kml, 0.0, -2.0 * km, kfl, //
        kml, 2.0 * km, 0.0, -kfl, //
        kml, 0.0, 2.0 * km, kfl, //
        kml, -2.0 * km, 0.0, -kfl,
    ) / (4.0 * kf * km * l)
}

/// The actuator chain: commanded `(U_F, τ)` → `ω_i²` by (7) with the controller's
/// model → optional clamp → applied `(U_F, τ)` by (6) with the plant's parameters.
#[derive(Clone, Copy, Debug)]
pub struct Actuators {
    inverter: Matrix4<f64>,
    mixer: Matrix4<f64>,
    clamp: Option<(f64, f64)>,
    /// Saturation off and (6) of the plant equal to (6) of the model: the applied
    /// wrench is the commanded one exactly (SPEC §4), not its round trip.
    passthrough: bool,
}

impl Actuators {
    pub fn new(spec: &ActuatorSpec, model: &Vehicle, plant: &Vehicle) -> Self {
        let same = model.kf == plant.kf && model.km == plant.km && model.l == plant.l;
        Self {
            inverter: inverter(model),
            mixer: mixer(plant),
            clamp: spec.saturation.then(|| (spec.omega_min * spec.omega_min, spec.omega_max * spec.omega_max)),
            passthrough: same && !spec.saturation,
        }
    }

    /// Returns the applied wrench and the applied `ω_i²`.
    #[inline(always)]
    pub fn apply(&self, command: &Wrench) -> (Wrench, [f64; 4]) {
        let u = Vector4::new(command.thrust, command.torque[0], command.torque[1], command.torque[2]);
        let mut w2 = self.inverter * u;
        if let Some((lo, hi)) = self.clamp {
            w2 = w2.map(|x| x.clamp(lo, hi));
        }
        let applied = if self.passthrough {
            *command
        } else {
            let f = self.mixer * w2;
            Wrench { thrust: f[0], torque: [f[1], f[2], f[3]] }
        };
        (applied, [w2[0], w2[1], w2[2], w2[3]])
    }
}

/// Recorded rotor speed `ω_i = sqrt(max(ω_i², 0))`.
pub fn rotor_speed(w2: &[f64; 4]) -> [f64; 4] {
    w2.map(|x| x.max(0.0).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let a = Actuators { passthrough: false, ..Actuators::new(&spec, &v, &v) };
        let cmd = Wrench { thrust: 6.5, torque: [0.01, -0.02, 0.003] };
        let (applied, w2) = a.apply(&cmd);
        assert!((applied.thrust - cmd.thrust).abs() < 1e-12);
        for k in 0..3 {
            assert!((applied.torque[k] - cmd.torque[k]).abs() < 1e-15);
        }
        // hover: all four rotors equal, U_F = 4 kF ω²
        let (_, w2h) = a.apply(&Wrench { thrust: v.m * v.g, torque: [0.0; 3] });
        let want = v.m * v.g / (4.0 * v.kf);
        assert!(w2h.iter().all(|x| (x - want).abs() < 1e-9 * want));
        assert!(w2.iter().all(|x| *x > 0.0));
    }

    #[test]
    fn saturation_clamps_speeds_and_feeds_back_through_6() {
        let v = Vehicle::PAPER;
        let spec = ActuatorSpec { saturation: true, omega_min: 100.0, omega_max: 1000.0 };
        let a = Actuators::new(&spec, &v, &v);
        let (applied, w2) = a.apply(&Wrench { thrust: 100.0, torque: [0.0; 3] });
        assert!(w2.iter().all(|x| *x == 1e6));
        assert!((applied.thrust - 4.0 * v.kf * 1e6).abs() < 1e-12);
        assert_eq!(rotor_speed(&w2), [1000.0; 4]);
        assert_eq!(rotor_speed(&[-4.0, 4.0, 0.0, 9.0]), [0.0, 2.0, 0.0, 3.0]);
    }
}
