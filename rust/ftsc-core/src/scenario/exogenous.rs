//! The inputs from outside the loop: `[[disturbance]]` terms, `[wind]` (mean,
//! gusts, Dryden turbulence), `[random_disturbance]` and `[sensors]`
//! (docs/semantics.md §19; details in docs/wind.md).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scenario::checks::{finite, finite3, nonnegative, positive};
use crate::scenario::vehicle::{PlantModel, PlantSpec};

/// Wind: a mean, sinusoid gusts and Dryden turbulence, in the world frame (m/s).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct WindSpec {
    /// Constant wind velocity (m/s, world frame).
    pub mean: [f64; 3],
    /// Sinusoid gusts, added to the mean.
    pub gusts: Vec<GustSpec>,
    /// Dryden turbulence, added to the mean and the gusts.
    pub turbulence: TurbulenceSpec,
}

impl WindSpec {
    /// No wind at all: zero mean, no gust, no turbulence.
    pub fn is_calm(&self) -> bool {
        self.mean == [0.0; 3] && self.gusts.is_empty() && self.turbulence.intensity == Intensity::None
    }
}

/// A sinusoid gust `amplitude sin(frequency t + phase)` from `t_on` (world frame).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct GustSpec {
    /// m/s per world axis
    pub amplitude: [f64; 3],
    /// rad/s
    pub frequency: f64,
    /// rad
    pub phase: f64,
    /// s
    pub t_on: f64,
}

/// Turbulence intensity of MIL-F-8785C / MIL-HDBK-1797 (wind speed at 20 ft:
/// 15, 30, 45 knots).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Intensity {
    /// No turbulence (the default).
    #[default]
    None,
    /// Light: 15 knots at 20 ft.
    Light,
    /// Moderate: 30 knots at 20 ft.
    Moderate,
    /// Severe: 45 knots at 20 ft.
    Severe,
}

/// Dryden turbulence (low-altitude forms of MIL-F-8785C).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct TurbulenceSpec {
    /// Intensity; [`Intensity::None`] switches the turbulence off.
    pub intensity: Intensity,
    /// Altitude above ground (m) for the scale lengths and intensities.
    pub altitude: f64,
    /// Airspeed (m/s) that turns the spatial spectra into time spectra; 0 uses
    /// the horizontal mean wind speed, at least 1 m/s.
    pub airspeed: f64,
    /// Sampling period (s) of the exactly discretised filters, rounded to a whole
    /// number (>= 1) of steps of `simulation.dt`; linear interpolation between
    /// samples (docs/wind.md). Shared by the lanes of a block.
    pub sample_period: f64,
}

impl Default for TurbulenceSpec {
    fn default() -> Self {
        Self { intensity: Intensity::None, altitude: 10.0, airspeed: 0.0, sample_period: 0.01 }
    }
}

impl TurbulenceSpec {
    /// Altitude range (m) of the low-altitude Dryden forms: 10 ft to 1000 ft.
    pub const ALTITUDE_RANGE: (f64, f64) = (3.048, 304.8);
}

/// First-order band-limited white noise added to the six disturbance channels
/// (accelerations, m/s² and rad/s², like `d(t)`).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct RandomDisturbanceSpec {
    /// Standard deviation per channel x, y, z, φ, θ, ψ.
    pub sigma: [f64; 6],
    /// Corner frequency (rad/s) of the first-order shaping filter.
    pub bandwidth: f64,
    /// Sampling period (s) of the exactly discretised filter, rounded to a whole
    /// number (>= 1) of steps of `simulation.dt`; 0 samples every step. Linear
    /// interpolation between samples; keep `bandwidth * sample_period` small
    /// (docs/wind.md). Shared by the lanes of a block.
    pub sample_period: f64,
}

impl Default for RandomDisturbanceSpec {
    fn default() -> Self {
        Self { sigma: [0.0; 6], bandwidth: 10.0, sample_period: 0.0 }
    }
}

impl RandomDisturbanceSpec {
    /// Every `sigma` is 0: no random disturbance.
    pub fn is_off(&self) -> bool {
        self.sigma == [0.0; 6]
    }
}

/// One value per measured component the controller sees.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct SensorChannels {
    /// x, y, z (m).
    pub position: [f64; 3],
    /// φ, θ, ψ (rad).
    pub attitude: [f64; 3],
    /// ẋ, ẏ, ż (m/s).
    pub velocity: [f64; 3],
    /// φ̇, θ̇, ψ̇ (rad/s; Euler-angle rates, not body rates).
    pub attitude_rate: [f64; 3],
}

impl SensorChannels {
    /// The 12 values in output order `P, η, Ṗ, η̇`.
    pub fn flat(&self) -> [f64; 12] {
        let mut out = [0.0; 12];
        out[0..3].copy_from_slice(&self.position);
        out[3..6].copy_from_slice(&self.attitude);
        out[6..9].copy_from_slice(&self.velocity);
        out[9..12].copy_from_slice(&self.attitude_rate);
        out
    }
}

/// Additive sensor errors: white Gaussian noise (standard deviation, drawn once
/// per controller update, or per RK4 step in continuous mode) and a constant bias.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct SensorSpec {
    /// Standard deviation of the noise per component (`≥ 0`).
    pub noise: SensorChannels,
    /// Constant offset per component.
    pub bias: SensorChannels,
}

impl SensorSpec {
    /// No noise and no bias: the controller sees the true output.
    pub fn is_ideal(&self) -> bool {
        self.noise.flat() == [0.0; 12] && self.bias.flat() == [0.0; 12]
    }
}

/// One of the six disturbance channels of model (4).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Channel {
    /// x (m/s²).
    X,
    /// y (m/s²).
    Y,
    /// z (m/s², world z up).
    Z,
    /// Roll φ (rad/s²).
    Phi,
    /// Pitch θ (rad/s²).
    Theta,
    /// Yaw ψ (rad/s²).
    Psi,
}

impl Channel {
    /// Index in `d` and every per-channel array (x = 0 … ψ = 5).
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Time shape of a disturbance term (docs/semantics.md §19).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DisturbanceKind {
    /// `amplitude`.
    Constant,
    /// `amplitude · sin(frequency · t + phase)`, absolute time `t`.
    Sine,
}

/// One additive disturbance term (an acceleration, docs/semantics.md §3, §9).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct DisturbanceTerm {
    /// The channel of `d` it adds to (terms on one channel add up).
    pub channel: Channel,
    /// Its time shape.
    pub kind: DisturbanceKind,
    /// m/s² on x, y, z; rad/s² on φ, θ, ψ.
    pub amplitude: f64,
    /// rad/s (sine only)
    pub frequency: f64,
    /// rad (sine only)
    pub phase: f64,
    /// s; the term is zero before.
    pub t_on: f64,
}

impl Default for DisturbanceTerm {
    fn default() -> Self {
        Self {
            channel: Channel::X,
            kind: DisturbanceKind::Constant,
            amplitude: 0.0,
            frequency: 0.0,
            phase: 0.0,
            t_on: 0.0,
        }
    }
}

pub(crate) fn validate_disturbance(terms: &[DisturbanceTerm]) -> Result<()> {
    for (k, d) in terms.iter().enumerate() {
        finite(&format!("disturbance.{k}.amplitude"), d.amplitude)?;
        finite(&format!("disturbance.{k}.frequency"), d.frequency)?;
        finite(&format!("disturbance.{k}.phase"), d.phase)?;
        finite(&format!("disturbance.{k}.t_on"), d.t_on)?;
    }
    Ok(())
}

impl WindSpec {
    /// `plant`: wind acts through the rigid body's drag only.
    pub(crate) fn validate(&self, plant: &PlantSpec) -> Result<()> {
        let w = self;
        finite3("wind.mean", &w.mean)?;
        for (k, g) in w.gusts.iter().enumerate() {
            finite3(&format!("wind.gusts.{k}.amplitude"), &g.amplitude)?;
            finite(&format!("wind.gusts.{k}.frequency"), g.frequency)?;
            finite(&format!("wind.gusts.{k}.phase"), g.phase)?;
            finite(&format!("wind.gusts.{k}.t_on"), g.t_on)?;
        }
        positive("wind.turbulence.altitude", w.turbulence.altitude)?;
        nonnegative("wind.turbulence.airspeed", w.turbulence.airspeed)?;
        positive("wind.turbulence.sample_period", w.turbulence.sample_period)?;
        let (lo, hi) = TurbulenceSpec::ALTITUDE_RANGE;
        if w.turbulence.intensity != Intensity::None && !(lo..=hi).contains(&w.turbulence.altitude) {
            return Err(Error::config(
                "wind.turbulence.altitude",
                w.turbulence.altitude,
                format!("the low-altitude Dryden model (MIL-F-8785C) holds from {lo} m to {hi} m (10 ft to 1000 ft)"),
            ));
        }
        let feels_air = plant.model == PlantModel::RigidBody && plant.has_drag();
        if !w.is_calm() && !feels_air {
            let (path, value) = if w.mean != [0.0; 3] {
                ("wind.mean", format!("{:?}", w.mean))
            } else if !w.gusts.is_empty() {
                ("wind.gusts", format!("[{} gusts]", w.gusts.len()))
            } else {
                ("wind.turbulence.intensity", format!("{:?}", w.turbulence.intensity).to_lowercase())
            };
            return Err(Error::config(
                path,
                value,
                "wind acts through drag: it needs plant.model = \"rigid-body\" and a nonzero plant.drag_linear or plant.drag_quadratic",
            ));
        }
        Ok(())
    }
}

impl RandomDisturbanceSpec {
    pub(crate) fn validate(&self) -> Result<()> {
        for (k, v) in self.sigma.iter().enumerate() {
            nonnegative(&format!("random_disturbance.sigma.{k}"), *v)?;
        }
        positive("random_disturbance.bandwidth", self.bandwidth)?;
        nonnegative("random_disturbance.sample_period", self.sample_period)
    }
}

impl SensorSpec {
    pub(crate) fn validate(&self) -> Result<()> {
        let sn = self;
        for (key, noise, bias) in [
            ("position", sn.noise.position, sn.bias.position),
            ("attitude", sn.noise.attitude, sn.bias.attitude),
            ("velocity", sn.noise.velocity, sn.bias.velocity),
            ("attitude_rate", sn.noise.attitude_rate, sn.bias.attitude_rate),
        ] {
            for k in 0..3 {
                nonnegative(&format!("sensors.noise.{key}.{k}"), noise[k])?;
            }
            finite3(&format!("sensors.bias.{key}"), &bias)?;
        }
        Ok(())
    }
}
