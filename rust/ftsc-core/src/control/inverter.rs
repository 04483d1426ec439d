//! The rotor-speed inverter (7) (docs/semantics.md §4): the controller's
//! `(U_F, τ)` to commanded `ω_i²` with the controller's model of the vehicle, the
//! exact inverse of (6), then the speed limits when saturation is on.

use nalgebra::Matrix4;

use crate::model::plant::Wrench;
use crate::numerics::lanes::{gather, matrix4_lanes, mul4, F};
use crate::scenario::{ActuatorSpec, Vehicle};

/// Equation (7), the speed inverter: the exact inverse of (6).
pub fn inverter(v: &Vehicle) -> Matrix4<f64> {
    let (kf, km, l) = (v.kf, v.km, v.l);
    let (kml, kfl) = (km * l, kf * l);
    Matrix4::new(
        kml,
        0.0,
        -2.0 * km,
        kfl, //
        kml,
        2.0 * km,
        0.0,
        -kfl, //
        kml,
        0.0,
        2.0 * km,
        kfl, //
        kml,
        -2.0 * km,
        0.0,
        -kfl,
    ) / (4.0 * kf * km * l)
}

/// (7) and the limits, per lane.
#[derive(Clone, Copy, Debug)]
pub struct SpeedInverter<const N: usize> {
    inverter: [[F<N>; 4]; 4],
    clamp: Option<(F<N>, F<N>)>,
}

impl<const N: usize> SpeedInverter<N> {
    /// Saturation must be on on all lanes or none (the batch engine groups runs so).
    pub fn new(spec: &[ActuatorSpec; N], model: &[Vehicle; N]) -> Self {
        Self {
            inverter: matrix4_lanes(std::array::from_fn(|k| inverter(&model[k]))),
            clamp: spec[0]
                .saturation
                .then(|| (gather(spec, |s| s.omega_min * s.omega_min), gather(spec, |s| s.omega_max * s.omega_max))),
        }
    }

    /// The commanded, clamped `ω_i²`: (7), then the speed limits.
    #[inline(always)]
    pub fn command(&self, command: &Wrench<N>) -> [F<N>; 4] {
        let u = [command.thrust, command.torque[0], command.torque[1], command.torque[2]];
        let mut w2 = mul4(&self.inverter, &u);
        if let Some((lo, hi)) = self.clamp {
            for w in &mut w2 {
                *w = w.clamp(lo, hi);
            }
        }
        w2
    }
}
