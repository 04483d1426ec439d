//! The vehicle: `[vehicle]` (the controller's model, Table 1), `[plant]` (the
//! simulated plant's model and its parameter overrides), `[initial]` and
//! `[actuators]` (docs/semantics.md §2, §4, §16, §17).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scenario::checks::{finite, finite3, nonnegative, positive};

/// Vehicle parameters (Table 1, docs/semantics.md §2).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Vehicle {
    /// Mass `m` (kg).
    pub m: f64,
    /// Arm length `L` (m), rotor axis to centre.
    #[serde(rename = "L")]
    pub l: f64,
    /// Thrust coefficient `kF` (N/(rad/s)²).
    #[serde(rename = "kF")]
    pub kf: f64,
    /// Drag-torque coefficient `kM` (N·m/(rad/s)²).
    #[serde(rename = "kM")]
    pub km: f64,
    /// Moment of inertia `Ix` (kg·m²).
    #[serde(rename = "Ix")]
    pub ix: f64,
    /// Moment of inertia `Iy` (kg·m²).
    #[serde(rename = "Iy")]
    pub iy: f64,
    /// Moment of inertia `Iz` (kg·m²).
    #[serde(rename = "Iz")]
    pub iz: f64,
    /// Gravity `g` (m/s²); the plant always uses this one too.
    pub g: f64,
}

/// `plant.model`: which equations the simulated vehicle follows.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlantModel {
    /// Model (4) of the paper (docs/semantics.md §3).
    #[default]
    #[serde(rename = "paper")]
    Paper,
    /// Newton–Euler rigid body with body rates, full Euler kinematics, rotor
    /// gyroscopic torque and drag (`rigid_body` module, docs/rigid-body.md).
    #[serde(rename = "rigid-body")]
    RigidBody,
}

/// The simulated vehicle: its model and, for model mismatch, the parameters in
/// which it differs from [`Vehicle`] (the controller keeps [`Vehicle`]).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct PlantSpec {
    /// The plant's equations (default: model (4)).
    pub model: PlantModel,
    /// Plant mass (kg); `None`: [`Vehicle::m`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub m: Option<f64>,
    /// Plant arm length (m); `None`: [`Vehicle::l`].
    #[serde(rename = "L", skip_serializing_if = "Option::is_none")]
    pub l: Option<f64>,
    /// Plant thrust coefficient (N/(rad/s)²); `None`: [`Vehicle::kf`].
    #[serde(rename = "kF", skip_serializing_if = "Option::is_none")]
    pub kf: Option<f64>,
    /// Plant drag-torque coefficient (N·m/(rad/s)²); `None`: [`Vehicle::km`].
    #[serde(rename = "kM", skip_serializing_if = "Option::is_none")]
    pub km: Option<f64>,
    /// Plant `Ix` (kg·m²); `None`: [`Vehicle::ix`].
    #[serde(rename = "Ix", skip_serializing_if = "Option::is_none")]
    pub ix: Option<f64>,
    /// Plant `Iy` (kg·m²); `None`: [`Vehicle::iy`].
    #[serde(rename = "Iy", skip_serializing_if = "Option::is_none")]
    pub iy: Option<f64>,
    /// Plant `Iz` (kg·m²); `None`: [`Vehicle::iz`].
    #[serde(rename = "Iz", skip_serializing_if = "Option::is_none")]
    pub iz: Option<f64>,
    /// Rotor (and motor) inertia about its axis, kg m² (rigid-body plant).
    pub rotor_inertia: f64,
    /// Linear drag per body axis, N s/m (rigid-body plant): `F = −R diag(c) Rᵀ v_air`.
    pub drag_linear: [f64; 3],
    /// Quadratic drag, N s²/m² (rigid-body plant): `F = −c |v_air| v_air`.
    pub drag_quadratic: f64,
}

impl PlantSpec {
    /// The vehicle parameters `[plant]` may override (model mismatch).
    pub const OVERRIDES: [&'static str; 7] = ["m", "L", "kF", "kM", "Ix", "Iy", "Iz"];

    /// The plant's parameters: `nominal` with this table's overrides applied.
    pub fn vehicle(&self, nominal: &Vehicle) -> Vehicle {
        Vehicle {
            m: self.m.unwrap_or(nominal.m),
            l: self.l.unwrap_or(nominal.l),
            kf: self.kf.unwrap_or(nominal.kf),
            km: self.km.unwrap_or(nominal.km),
            ix: self.ix.unwrap_or(nominal.ix),
            iy: self.iy.unwrap_or(nominal.iy),
            iz: self.iz.unwrap_or(nominal.iz),
            g: nominal.g,
        }
    }

    /// Whether the plant feels the air (drag); wind needs it.
    pub fn has_drag(&self) -> bool {
        self.drag_linear.iter().any(|&c| c != 0.0) || self.drag_quadratic != 0.0
    }
}

/// `[initial]`: the true plant output at t = 0 (docs/semantics.md §15; default
/// zero).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Initial {
    /// `P(0)` (m, world frame).
    pub position: [f64; 3],
    /// `Ṗ(0)` (m/s, world frame).
    pub velocity: [f64; 3],
    /// `η(0) = [φ, θ, ψ]` (rad).
    pub attitude: [f64; 3],
    /// `η̇(0)` (rad/s, Euler-angle rates; the rigid body converts them to body
    /// rates).
    pub attitude_rate: [f64; 3],
}

impl Default for Vehicle {
    fn default() -> Self {
        Self::PAPER
    }
}

impl Vehicle {
    /// Table 1.
    pub const PAPER: Self =
        Self { m: 0.625, l: 0.1275, kf: 2.103e-6, km: 2.091e-8, ix: 2.3e-3, iy: 2.4e-3, iz: 2.6e-3, g: 9.81 };
}

/// Rotor-speed inverter and rotors (docs/semantics.md §4).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ActuatorSpec {
    /// Clamp each commanded `ωi²` of (7) to `[omega_min², omega_max²]`; off, they
    /// go unclamped, a negative one included (docs/semantics.md §4).
    pub saturation: bool,
    /// Lowest rotor speed (rad/s, `≥ 0`), with `saturation`.
    pub omega_min: f64,
    /// Highest rotor speed (rad/s, `> omega_min`), with `saturation`.
    pub omega_max: f64,
    /// First-order motor lag `T_m` (s): `ω̇_i = (ω_cmd,i − ω_i) / T_m`; 0 means the
    /// rotors follow their commands instantly (docs/semantics.md §4).
    pub time_constant: f64,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self { saturation: false, omega_min: 0.0, omega_max: 2000.0, time_constant: 0.0 }
    }
}

impl Vehicle {
    pub(crate) fn validate(&self, prefix: &str) -> Result<()> {
        for (key, x) in [
            ("m", self.m),
            ("L", self.l),
            ("kF", self.kf),
            ("kM", self.km),
            ("Ix", self.ix),
            ("Iy", self.iy),
            ("Iz", self.iz),
        ] {
            positive(&format!("{prefix}.{key}"), x)?;
        }
        positive(&format!("{prefix}.g"), self.g)
    }
}

impl PlantSpec {
    pub(crate) fn validate(&self) -> Result<()> {
        let p = self;
        for (key, v) in [("m", p.m), ("L", p.l), ("kF", p.kf), ("kM", p.km), ("Ix", p.ix), ("Iy", p.iy), ("Iz", p.iz)] {
            if let Some(v) = v {
                positive(&format!("plant.{key}"), v)?;
            }
        }
        nonnegative("plant.rotor_inertia", p.rotor_inertia)?;
        for (k, c) in p.drag_linear.iter().enumerate() {
            nonnegative(&format!("plant.drag_linear.{k}"), *c)?;
        }
        nonnegative("plant.drag_quadratic", p.drag_quadratic)?;
        if p.model == PlantModel::Paper {
            let needs = "needs plant.model = \"rigid-body\" (model (4) has no such term)";
            if p.rotor_inertia != 0.0 {
                return Err(Error::config("plant.rotor_inertia", p.rotor_inertia, needs));
            }
            if p.drag_linear != [0.0; 3] {
                return Err(Error::config("plant.drag_linear", format!("{:?}", p.drag_linear), needs));
            }
            if p.drag_quadratic != 0.0 {
                return Err(Error::config("plant.drag_quadratic", p.drag_quadratic, needs));
            }
        }
        Ok(())
    }
}

impl Initial {
    pub(crate) fn validate(&self) -> Result<()> {
        let i = self;
        for (key, v) in [
            ("position", i.position),
            ("velocity", i.velocity),
            ("attitude", i.attitude),
            ("attitude_rate", i.attitude_rate),
        ] {
            finite3(&format!("initial.{key}"), &v)?;
        }
        Ok(())
    }
}

impl ActuatorSpec {
    /// `dt`: the RK4 step, which a motor lag must not undercut.
    pub(crate) fn validate(&self, dt: f64) -> Result<()> {
        let a = self;
        finite("actuators.omega_min", a.omega_min)?;
        finite("actuators.omega_max", a.omega_max)?;
        if a.omega_min < 0.0 {
            return Err(Error::config("actuators.omega_min", a.omega_min, "must be >= 0 (rad/s)"));
        }
        if a.omega_max <= a.omega_min {
            return Err(Error::config(
                "actuators.omega_max",
                a.omega_max,
                format!("must be > actuators.omega_min = {}", a.omega_min),
            ));
        }
        let path = "actuators.time_constant";
        nonnegative(path, a.time_constant)?;
        if a.time_constant > 0.0 && a.time_constant < dt {
            return Err(Error::config(
                path,
                a.time_constant,
                format!("must be 0 (no lag) or >= simulation.dt = {dt} (RK4 is unstable on faster modes)"),
            ));
        }
        Ok(())
    }
}
