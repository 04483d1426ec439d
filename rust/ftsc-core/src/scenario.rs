//! The scenario: every input of one closed-loop run, with the paper's values as
//! defaults (Case I), its (de)serialisation and its validation.
//!
//! The schema is documented in `docs/scenario.md`; field names follow the paper's
//! symbols. Defaults live here and only here: the Python front asks for them.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    pub simulation: Simulation,
    pub vehicle: Vehicle,
    pub plant: PlantSpec,
    pub initial: Initial,
    pub reference: ReferenceSpec,
    pub controller: ControllerSpec,
    pub observer: Observers,
    pub actuators: ActuatorSpec,
    pub disturbance: Vec<DisturbanceTerm>,
    /// Wind (rigid-body plant only: it acts through drag).
    pub wind: WindSpec,
    /// Band-limited random accelerations added to `d(t)`.
    pub random_disturbance: RandomDisturbanceSpec,
    /// Noise and bias on the states the controller sees.
    pub sensors: SensorSpec,
}

#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Simulation {
    /// RK4 step (s).
    pub dt: f64,
    /// Final time T (s); the run takes `round(T / dt)` steps.
    pub duration: f64,
    /// Record every this many steps (and at t = 0).
    pub record_every: u64,
    /// Seed of every random process of the run (turbulence, random disturbances,
    /// sensor noise).
    pub seed: u64,
    /// Controller update rate (Hz); 0 evaluates the controller at every RK4 stage
    /// (continuous control, SPEC §9). Otherwise `1 / (control_rate dt)` must be an
    /// integer: the controller runs every that many steps, zero-order hold between.
    pub control_rate: f64,
}

/// Vehicle parameters (Table 1, SPEC §2).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Vehicle {
    pub m: f64,
    #[serde(rename = "L")]
    pub l: f64,
    #[serde(rename = "kF")]
    pub kf: f64,
    #[serde(rename = "kM")]
    pub km: f64,
    #[serde(rename = "Ix")]
    pub ix: f64,
    #[serde(rename = "Iy")]
    pub iy: f64,
    #[serde(rename = "Iz")]
    pub iz: f64,
    pub g: f64,
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PlantModel {
    /// Model (4) of the paper (SPEC §3).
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
    pub model: PlantModel,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub m: Option<f64>,
    #[serde(rename = "L", skip_serializing_if = "Option::is_none")]
    pub l: Option<f64>,
    #[serde(rename = "kF", skip_serializing_if = "Option::is_none")]
    pub kf: Option<f64>,
    #[serde(rename = "kM", skip_serializing_if = "Option::is_none")]
    pub km: Option<f64>,
    #[serde(rename = "Ix", skip_serializing_if = "Option::is_none")]
    pub ix: Option<f64>,
    #[serde(rename = "Iy", skip_serializing_if = "Option::is_none")]
    pub iy: Option<f64>,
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

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Initial {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub attitude: [f64; 3],
    pub attitude_rate: [f64; 3],
}

/// The reference `P_d(t)`, `ψ_d(t)` (engine: [`crate::reference::Trajectory`]).
///
/// Units: positions m, angles rad, times s, rates rad/s or m/s. Every field but
/// `kind` has a default (`{"kind": "helix"}` is a complete table); the defaults of
/// each kind are in [`defaults_json`] under `"reference"`. Formulas:
/// `docs/references.md`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// A set-point held from t = 0: `P_d`, `ψ_d` constant, derivatives zero.
    #[serde(rename = "constant")]
    Constant {
        /// m
        #[serde(default = "default_ref_position")]
        position: [f64; 3],
        /// rad
        #[serde(default = "default_ref_yaw")]
        yaw: f64,
    },
    /// From `start`, `start_yaw` to `position`, `yaw` at `t0`, through the
    /// critically damped filter `1/(T s + 1)³` (`T = smoothing`; 0: a raw step).
    /// Each coordinate is `start + (target − start) σ(t)` with
    /// `σ = 1 − e^{−τ}(1 + τ + τ²/2)`, `τ = (t − t0)/T` for `t ≥ t0`, else 0.
    #[serde(rename = "step")]
    Step {
        /// m, held before `t0`
        #[serde(default)]
        start: [f64; 3],
        /// rad, held before `t0`
        #[serde(default)]
        start_yaw: f64,
        /// m, the final set-point
        #[serde(default = "default_ref_position")]
        position: [f64; 3],
        /// rad, the final yaw
        #[serde(default = "default_ref_yaw")]
        yaw: f64,
        /// s, the time of the step
        #[serde(default)]
        t0: f64,
        /// s, the filter's time constant `T` (>= 0; 0 is a raw step)
        #[serde(default = "default_step_smoothing")]
        smoothing: f64,
    },
    /// `P_d = center + radius [cos θ, sin θ, 0] + [0, 0, climb_rate t]`,
    /// `θ = omega t + phase`; `climb_rate = 0` is a circle (`kind = "circle"` is an
    /// alias of `"helix"`; it serialises as `"helix"`). Yaw: see [`YawMode`].
    #[serde(rename = "helix", alias = "circle")]
    Helix {
        /// m
        #[serde(default = "default_curve_center")]
        center: [f64; 3],
        /// m, > 0
        #[serde(default = "default_one")]
        radius: f64,
        /// rad/s, signed (> 0 counter-clockwise seen from +z)
        #[serde(default = "default_curve_omega")]
        omega: f64,
        /// rad, the angle θ at t = 0
        #[serde(default)]
        phase: f64,
        /// m/s along +z
        #[serde(default)]
        climb_rate: f64,
        /// rad: `ψ_d = yaw + yaw_rate t` (constant mode), or the offset from the
        /// tangent (tangent mode)
        #[serde(default)]
        yaw: f64,
        /// rad/s, added to `ψ̇_d` in both modes
        #[serde(default)]
        yaw_rate: f64,
        #[serde(default)]
        yaw_mode: YawMode,
    },
    /// `P_d,i = center_i + amplitude_i sin(frequency_i t + phase_i)`, i = x, y, z;
    /// `ψ_d = yaw + yaw_rate t`.
    #[serde(rename = "lissajous")]
    Lissajous {
        /// m
        #[serde(default = "default_curve_center")]
        center: [f64; 3],
        /// m
        #[serde(default = "default_lissajous_amplitude")]
        amplitude: [f64; 3],
        /// rad/s
        #[serde(default = "default_lissajous_frequency")]
        frequency: [f64; 3],
        /// rad
        #[serde(default)]
        phase: [f64; 3],
        /// rad
        #[serde(default)]
        yaw: f64,
        /// rad/s
        #[serde(default)]
        yaw_rate: f64,
    },
    /// A figure eight in the horizontal plane: `x = center_x + size sin(omega t)`,
    /// `y = center_y + (size/2) sin(2 omega t)`, `z = center_z`;
    /// `ψ_d = yaw + yaw_rate t` (the Lissajous curve with amplitude
    /// `[size, size/2, 0]`, frequency `[omega, 2 omega, 0]`, phase 0).
    #[serde(rename = "figure8")]
    Figure8 {
        /// m
        #[serde(default = "default_curve_center")]
        center: [f64; 3],
        /// m, > 0: half the width along x
        #[serde(default = "default_one")]
        size: f64,
        /// rad/s
        #[serde(default = "default_curve_omega")]
        omega: f64,
        /// rad
        #[serde(default)]
        yaw: f64,
        /// rad/s
        #[serde(default)]
        yaw_rate: f64,
    },
    /// Through `points` (`[x, y, z, ψ]`, m and rad) at `times` (s, strictly
    /// increasing), by the optimal piecewise polynomial of `order`, per axis;
    /// the first point is held before `times[0]`, the last after the last time.
    #[serde(rename = "waypoints")]
    Waypoints {
        #[serde(default = "default_waypoint_points")]
        points: Bounded<[f64; 4], MAX_WAYPOINTS>,
        #[serde(default = "default_waypoint_times")]
        times: Bounded<f64, MAX_WAYPOINTS>,
        #[serde(default)]
        order: WaypointOrder,
    },
}

/// Most waypoints a reference may have (a fixed capacity keeps the scenario and the
/// engine `Copy`).
pub const MAX_WAYPOINTS: usize = 32;

/// Yaw of a helix.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum YawMode {
    /// `ψ_d = yaw + yaw_rate t`.
    #[default]
    Constant,
    /// `ψ_d` along the horizontal velocity, plus `yaw + yaw_rate t`:
    /// `ψ_d = θ + sign(omega) π/2 + yaw + yaw_rate t` (continuous, not wrapped),
    /// `ψ̇_d = omega + yaw_rate`, `ψ̈_d = 0`. Needs `omega ≠ 0`.
    Tangent,
}

/// The cost the waypoint polynomials minimise, per axis.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum WaypointOrder {
    /// `∫ (d³x/dt³)² dt`: quintics, C⁴ at interior points, velocity and
    /// acceleration zero at both ends.
    #[serde(rename = "min-jerk")]
    MinJerk,
    /// `∫ (d⁴x/dt⁴)² dt`: degree 7, C⁶ at interior points, velocity,
    /// acceleration and jerk zero at both ends.
    #[default]
    #[serde(rename = "min-snap")]
    MinSnap,
}

impl WaypointOrder {
    /// `k` of the cost `∫ (x⁽ᵏ⁾)² dt`.
    pub fn k(self) -> usize {
        match self {
            WaypointOrder::MinJerk => 3,
            WaypointOrder::MinSnap => 4,
        }
    }
}

impl ReferenceSpec {
    /// Whether two references can share a block: the same kind and, for
    /// waypoints, the same number of points and the same order.
    pub fn same_structure(a: &ReferenceSpec, b: &ReferenceSpec) -> bool {
        use ReferenceSpec::Waypoints as W;
        match (a, b) {
            (W { points: pa, order: oa, .. }, W { points: pb, order: ob, .. }) => pa.len() == pb.len() && oa == ob,
            _ => std::mem::discriminant(a) == std::mem::discriminant(b),
        }
    }

    /// The `kind` name (as serialised).
    pub fn kind_name(&self) -> &'static str {
        match self {
            ReferenceSpec::Constant { .. } => "constant",
            ReferenceSpec::Step { .. } => "step",
            ReferenceSpec::Helix { .. } => "helix",
            ReferenceSpec::Lissajous { .. } => "lissajous",
            ReferenceSpec::Figure8 { .. } => "figure8",
            ReferenceSpec::Waypoints { .. } => "waypoints",
        }
    }

    /// The default reference of every kind.
    pub fn defaults() -> [ReferenceSpec; 6] {
        [
            ReferenceSpec::default(),
            ReferenceSpec::Step {
                start: [0.0; 3],
                start_yaw: 0.0,
                position: default_ref_position(),
                yaw: default_ref_yaw(),
                t0: 0.0,
                smoothing: default_step_smoothing(),
            },
            ReferenceSpec::Helix {
                center: default_curve_center(),
                radius: default_one(),
                omega: default_curve_omega(),
                phase: 0.0,
                climb_rate: 0.0,
                yaw: 0.0,
                yaw_rate: 0.0,
                yaw_mode: YawMode::Constant,
            },
            ReferenceSpec::Lissajous {
                center: default_curve_center(),
                amplitude: default_lissajous_amplitude(),
                frequency: default_lissajous_frequency(),
                phase: [0.0; 3],
                yaw: 0.0,
                yaw_rate: 0.0,
            },
            ReferenceSpec::Figure8 { center: default_curve_center(), size: default_one(), omega: default_curve_omega(), yaw: 0.0, yaw_rate: 0.0 },
            ReferenceSpec::Waypoints { points: default_waypoint_points(), times: default_waypoint_times(), order: WaypointOrder::default() },
        ]
    }

    fn validate(&self) -> Result<()> {
        match self {
            ReferenceSpec::Constant { position, yaw } => {
                finite3("reference.position", position)?;
                finite("reference.yaw", *yaw)?;
            }
            ReferenceSpec::Step { start, start_yaw, position, yaw, t0, smoothing } => {
                finite3("reference.start", start)?;
                finite("reference.start_yaw", *start_yaw)?;
                finite3("reference.position", position)?;
                finite("reference.yaw", *yaw)?;
                finite("reference.t0", *t0)?;
                let path = "reference.smoothing";
                finite(path, *smoothing)?;
                if *smoothing < 0.0 {
                    return Err(Error::config(path, smoothing, "must be >= 0 (s; 0 is a raw step)"));
                }
            }
            ReferenceSpec::Helix { center, radius, omega, phase, climb_rate, yaw, yaw_rate, yaw_mode } => {
                finite3("reference.center", center)?;
                positive("reference.radius", *radius)?;
                finite("reference.omega", *omega)?;
                finite("reference.phase", *phase)?;
                finite("reference.climb_rate", *climb_rate)?;
                finite("reference.yaw", *yaw)?;
                finite("reference.yaw_rate", *yaw_rate)?;
                if *yaw_mode == YawMode::Tangent && *omega == 0.0 {
                    return Err(Error::config(
                        "reference.omega",
                        omega,
                        "must be nonzero with reference.yaw_mode = \"tangent\" (a point at rest has no heading)",
                    ));
                }
            }
            ReferenceSpec::Lissajous { center, amplitude, frequency, phase, yaw, yaw_rate } => {
                finite3("reference.center", center)?;
                finite3("reference.amplitude", amplitude)?;
                finite3("reference.frequency", frequency)?;
                finite3("reference.phase", phase)?;
                finite("reference.yaw", *yaw)?;
                finite("reference.yaw_rate", *yaw_rate)?;
            }
            ReferenceSpec::Figure8 { center, size, omega, yaw, yaw_rate } => {
                finite3("reference.center", center)?;
                positive("reference.size", *size)?;
                finite("reference.omega", *omega)?;
                finite("reference.yaw", *yaw)?;
                finite("reference.yaw_rate", *yaw_rate)?;
            }
            ReferenceSpec::Waypoints { points, times, .. } => {
                if points.len() < 2 {
                    return Err(Error::config(
                        "reference.points",
                        format!("[{} points]", points.len()),
                        "must have at least 2 points [x, y, z, yaw]",
                    ));
                }
                if times.len() != points.len() {
                    return Err(Error::config(
                        "reference.times",
                        format!("[{} times]", times.len()),
                        format!("must have one time per point (reference.points has {})", points.len()),
                    ));
                }
                for (k, p) in points.iter().enumerate() {
                    for (c, x) in p.iter().enumerate() {
                        finite(&format!("reference.points.{k}.{c}"), *x)?;
                    }
                }
                for (k, t) in times.iter().enumerate() {
                    let path = format!("reference.times.{k}");
                    finite(&path, *t)?;
                    if k > 0 && !(*t > times[k - 1]) {
                        return Err(Error::config(
                            path,
                            t,
                            format!("must be > reference.times.{} = {} (times strictly increasing, s)", k - 1, times[k - 1]),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

fn default_ref_position() -> [f64; 3] {
    [2.0, 2.0, 2.0]
}
fn default_ref_yaw() -> f64 {
    0.5
}
fn default_step_smoothing() -> f64 {
    0.5
}
fn default_curve_center() -> [f64; 3] {
    [0.0, 0.0, 2.0]
}
fn default_one() -> f64 {
    1.0
}
fn default_curve_omega() -> f64 {
    0.5
}
fn default_lissajous_amplitude() -> [f64; 3] {
    [1.0, 1.0, 0.0]
}
fn default_lissajous_frequency() -> [f64; 3] {
    [0.5, 1.0, 0.0]
}
fn default_waypoint_points() -> Bounded<[f64; 4], MAX_WAYPOINTS> {
    Bounded::from_slice(&[[0.0, 0.0, 0.0, 0.0], [2.0, 0.0, 1.0, 0.0], [2.0, 2.0, 2.0, 0.5]])
}
fn default_waypoint_times() -> Bounded<f64, MAX_WAYPOINTS> {
    Bounded::from_slice(&[0.0, 3.0, 6.0])
}

/// A list of at most `CAP` items stored inline (so it is `Copy`); (de)serialised as
/// a plain list, longer lists are a parse error.
#[derive(Clone, Copy)]
pub struct Bounded<T: Copy, const CAP: usize> {
    len: usize,
    items: [T; CAP],
}

impl<T: Copy + Default, const CAP: usize> Bounded<T, CAP> {
    /// Panics when `items` has more than `CAP` entries.
    pub fn from_slice(items: &[T]) -> Self {
        assert!(items.len() <= CAP, "at most {CAP} entries");
        let mut out = Self { len: items.len(), items: [T::default(); CAP] };
        out.items[..items.len()].copy_from_slice(items);
        out
    }
}

impl<T: Copy, const CAP: usize> std::ops::Deref for Bounded<T, CAP> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.items[..self.len]
    }
}

impl<T: Copy + PartialEq, const CAP: usize> PartialEq for Bounded<T, CAP> {
    fn eq(&self, o: &Self) -> bool {
        **self == **o
    }
}

impl<T: Copy + std::fmt::Debug, const CAP: usize> std::fmt::Debug for Bounded<T, CAP> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl<T: Copy + Serialize, const CAP: usize> Serialize for Bounded<T, CAP> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

impl<'de, T: Copy + Default + Deserialize<'de>, const CAP: usize> Deserialize<'de> for Bounded<T, CAP> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V<T, const CAP: usize>(std::marker::PhantomData<T>);
        impl<'de, T: Copy + Default + Deserialize<'de>, const CAP: usize> serde::de::Visitor<'de> for V<T, CAP> {
            type Value = Bounded<T, CAP>;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(f, "a list of at most {CAP} entries")
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<Self::Value, A::Error> {
                let mut out = Bounded { len: 0, items: [T::default(); CAP] };
                while let Some(x) = seq.next_element::<T>()? {
                    if out.len == CAP {
                        return Err(serde::de::Error::custom(format!("a list of at most {CAP} entries is allowed")));
                    }
                    out.items[out.len] = x;
                    out.len += 1;
                }
                Ok(out)
            }
        }
        d.deserialize_seq(V::<T, CAP>(std::marker::PhantomData))
    }
}

/// FTSC gains of one channel group (SPEC §5).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FtscGains {
    pub alpha: f64,
    pub beta: f64,
    pub gamma: f64,
    pub p: f64,
    pub r: f64,
    pub tau: f64,
    pub kn: f64,
}

impl FtscGains {
    pub const PAPER_POSITION: Self = Self { alpha: 1.5, beta: 0.1, gamma: 0.8, p: 7.0, r: 5.0, tau: 0.2, kn: 1.0 };
    pub const PAPER_ATTITUDE: Self = Self { alpha: 2.0, beta: 0.1, gamma: 0.8, p: 7.0, r: 5.0, tau: 0.5, kn: 1.0 };
}

/// TSMC baseline gains of one channel group (SPEC §11).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TsmcGains {
    pub alpha: f64,
    pub beta: f64,
    pub q_over_p: f64,
    pub k1: f64,
    pub k2: f64,
    pub e_min: f64,
}

impl TsmcGains {
    pub const DEFAULT_POSITION: Self = Self { alpha: 1.5, beta: 0.1, q_over_p: 0.8, k1: 1.0, k2: 0.5, e_min: 1e-6 };
    pub const DEFAULT_ATTITUDE: Self = Self { alpha: 2.0, beta: 0.1, q_over_p: 0.8, k1: 1.0, k2: 2.0, e_min: 1e-6 };
}

/// Cascaded PID baseline gains of one channel group (not in the paper; for context).
///
/// The law is `B U = Ẍ_d − f − D̂ − (kp e + ki ∫e + kd ė)`: PID on the channels of
/// (8) after the same equivalent control as FTSC, so the three controllers differ
/// only in their feedback term.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    pub kp: f64,
    pub ki: f64,
    pub kd: f64,
}

impl PidGains {
    /// Outer loop: critically damped at ω = 1.5 rad/s (kp = ω², kd = 2ω). No
    /// integral by default: the equivalent control already cancels gravity, and an
    /// integral without anti-windup overshoots the paper's 2 m steps.
    pub const DEFAULT_POSITION: Self = Self { kp: 2.25, ki: 0.0, kd: 3.0 };
    /// Inner loop: critically damped at ω = 10 rad/s, no integral.
    pub const DEFAULT_ATTITUDE: Self = Self { kp: 100.0, ki: 0.0, kd: 20.0 };
}

/// Attitude command filter (SPEC §7).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct FilterSpec {
    pub omega: f64,
    pub zeta: f64,
}

impl Default for FilterSpec {
    fn default() -> Self {
        Self { omega: 50.0, zeta: 1.0 }
    }
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum ControllerSpec {
    #[serde(rename = "ftsc")]
    Ftsc {
        #[serde(default = "ftsc_position")]
        position: FtscGains,
        #[serde(default = "ftsc_attitude")]
        attitude: FtscGains,
        #[serde(default)]
        filter: FilterSpec,
    },
    #[serde(rename = "tsmc")]
    Tsmc {
        #[serde(default = "tsmc_position")]
        position: TsmcGains,
        #[serde(default = "tsmc_attitude")]
        attitude: TsmcGains,
        #[serde(default)]
        filter: FilterSpec,
    },
    #[serde(rename = "pid")]
    Pid {
        #[serde(default = "pid_position")]
        position: PidGains,
        #[serde(default = "pid_attitude")]
        attitude: PidGains,
        #[serde(default)]
        filter: FilterSpec,
    },
}

fn ftsc_position() -> FtscGains {
    FtscGains::PAPER_POSITION
}
fn ftsc_attitude() -> FtscGains {
    FtscGains::PAPER_ATTITUDE
}
fn tsmc_position() -> TsmcGains {
    TsmcGains::DEFAULT_POSITION
}
fn tsmc_attitude() -> TsmcGains {
    TsmcGains::DEFAULT_ATTITUDE
}
fn pid_position() -> PidGains {
    PidGains::DEFAULT_POSITION
}
fn pid_attitude() -> PidGains {
    PidGains::DEFAULT_ATTITUDE
}

impl ControllerSpec {
    /// The default controller of every kind.
    pub fn defaults() -> [ControllerSpec; 3] {
        let filter = FilterSpec::default();
        [
            ControllerSpec::Ftsc { position: ftsc_position(), attitude: ftsc_attitude(), filter },
            ControllerSpec::Tsmc { position: tsmc_position(), attitude: tsmc_attitude(), filter },
            ControllerSpec::Pid { position: pid_position(), attitude: pid_attitude(), filter },
        ]
    }

    /// The `kind` name (as serialised).
    pub fn kind_name(&self) -> &'static str {
        match self {
            ControllerSpec::Ftsc { .. } => "ftsc",
            ControllerSpec::Tsmc { .. } => "tsmc",
            ControllerSpec::Pid { .. } => "pid",
        }
    }

    pub fn filter(&self) -> &FilterSpec {
        match self {
            ControllerSpec::Ftsc { filter, .. } | ControllerSpec::Tsmc { filter, .. } | ControllerSpec::Pid { filter, .. } => filter,
        }
    }
}

/// A disturbance observer of one group (SPEC §8).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverSpec {
    pub enabled: bool,
    pub kd: f64,
}

impl Default for ObserverSpec {
    fn default() -> Self {
        Self { enabled: false, kd: 50.0 }
    }
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Observers {
    pub position: ObserverSpec,
    pub attitude: ObserverSpec,
}

/// Rotor-speed inverter and rotors (SPEC §4).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ActuatorSpec {
    pub saturation: bool,
    /// rad/s
    pub omega_min: f64,
    /// rad/s
    pub omega_max: f64,
    /// First-order motor lag `T_m` (s): `ω̇_i = (ω_cmd,i − ω_i) / T_m`; 0 means the
    /// rotors follow their commands instantly (SPEC §4).
    pub time_constant: f64,
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self { saturation: false, omega_min: 0.0, omega_max: 2000.0, time_constant: 0.0 }
    }
}

/// Wind: a mean, sinusoid gusts and Dryden turbulence, in the world frame (m/s).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct WindSpec {
    /// Constant wind velocity (m/s, world frame).
    pub mean: [f64; 3],
    pub gusts: Vec<GustSpec>,
    pub turbulence: TurbulenceSpec,
}

impl WindSpec {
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
    #[default]
    None,
    Light,
    Moderate,
    Severe,
}

/// Dryden turbulence (low-altitude forms of MIL-F-8785C).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct TurbulenceSpec {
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
    pub fn is_off(&self) -> bool {
        self.sigma == [0.0; 6]
    }
}

/// One value per measured component the controller sees.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct SensorChannels {
    pub position: [f64; 3],
    pub attitude: [f64; 3],
    pub velocity: [f64; 3],
    pub attitude_rate: [f64; 3],
}

impl SensorChannels {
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
    pub noise: SensorChannels,
    pub bias: SensorChannels,
}

impl SensorSpec {
    pub fn is_ideal(&self) -> bool {
        self.noise.flat() == [0.0; 12] && self.bias.flat() == [0.0; 12]
    }
}

/// One of the six disturbance channels of model (4).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Channel {
    X,
    Y,
    Z,
    Phi,
    Theta,
    Psi,
}

impl Channel {
    pub fn index(self) -> usize {
        self as usize
    }
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DisturbanceKind {
    Constant,
    Sine,
}

/// One additive disturbance term (an acceleration, SPEC §3, §9).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct DisturbanceTerm {
    pub channel: Channel,
    pub kind: DisturbanceKind,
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
        Self { channel: Channel::X, kind: DisturbanceKind::Constant, amplitude: 0.0, frequency: 0.0, phase: 0.0, t_on: 0.0 }
    }
}

impl Default for Simulation {
    fn default() -> Self {
        Self { dt: 1e-3, duration: 10.0, record_every: 1, seed: 0, control_rate: 0.0 }
    }
}

impl Default for Vehicle {
    fn default() -> Self {
        Self::PAPER
    }
}

impl Vehicle {
    /// Table 1.
    pub const PAPER: Self = Self { m: 0.625, l: 0.1275, kf: 2.103e-6, km: 2.091e-8, ix: 2.3e-3, iy: 2.4e-3, iz: 2.6e-3, g: 9.81 };
}

impl Default for ReferenceSpec {
    fn default() -> Self {
        ReferenceSpec::Constant { position: default_ref_position(), yaw: default_ref_yaw() }
    }
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec::Ftsc { position: ftsc_position(), attitude: ftsc_attitude(), filter: FilterSpec::default() }
    }
}

impl Default for Scenario {
    fn default() -> Self {
        Scenario {
            name: "scenario".into(),
            description: String::new(),
            simulation: Simulation::default(),
            vehicle: Vehicle::default(),
            plant: PlantSpec::default(),
            initial: Initial::default(),
            reference: ReferenceSpec::default(),
            controller: ControllerSpec::default(),
            observer: Observers::default(),
            actuators: ActuatorSpec::default(),
            disturbance: Vec::new(),
            wind: WindSpec::default(),
            random_disturbance: RandomDisturbanceSpec::default(),
            sensors: SensorSpec::default(),
        }
    }
}

impl Scenario {
    /// One of the paper's four runs (SPEC §10) — `case1`, `case1-tsmc`, `case2`,
    /// `case2-do` — or `case1-pid`, Case I with the PID baseline.
    pub fn paper(name: &str) -> Option<Scenario> {
        let mut sc = Scenario { name: name.to_string(), ..Scenario::default() };
        match name {
            "case1" => sc.description = "Case I: FTSC, no disturbance".into(),
            "case1-tsmc" => {
                sc.description = "Case I: TSMC baseline, no disturbance".into();
                sc.controller = ControllerSpec::Tsmc {
                    position: TsmcGains::DEFAULT_POSITION,
                    attitude: TsmcGains::DEFAULT_ATTITUDE,
                    filter: FilterSpec::default(),
                };
            }
            "case1-pid" => {
                sc.description = "Case I: cascaded PID baseline, no disturbance".into();
                sc.controller = ControllerSpec::Pid {
                    position: PidGains::DEFAULT_POSITION,
                    attitude: PidGains::DEFAULT_ATTITUDE,
                    filter: FilterSpec::default(),
                };
            }
            "case2" | "case2-do" => {
                let term = |channel, kind, amplitude, frequency| DisturbanceTerm {
                    channel,
                    kind,
                    amplitude,
                    frequency,
                    phase: 0.0,
                    t_on: 3.0,
                };
                sc.disturbance = vec![
                    term(Channel::X, DisturbanceKind::Constant, 2.0, 0.0),
                    term(Channel::Y, DisturbanceKind::Sine, 4.0, 5.0),
                    term(Channel::Z, DisturbanceKind::Sine, 3.0, 4.0),
                ];
                if name == "case2" {
                    sc.description = "Case II: disturbance [2, 4 sin 5t, 3 sin 4t] from t = 3 s, FTSC without DO".into();
                } else {
                    sc.description = "Case II: disturbance [2, 4 sin 5t, 3 sin 4t] from t = 3 s, FTSC with DO (kd = 50)".into();
                    sc.observer.position = ObserverSpec { enabled: true, kd: 50.0 };
                    sc.observer.attitude = ObserverSpec { enabled: true, kd: 50.0 };
                }
            }
            _ => return None,
        }
        Some(sc)
    }

    pub const PAPER_NAMES: [&'static str; 4] = ["case1", "case1-tsmc", "case2", "case2-do"];
    /// The paper's runs and the PID baseline of Case I.
    pub const BUILTIN_NAMES: [&'static str; 5] = ["case1", "case1-tsmc", "case1-pid", "case2", "case2-do"];

    /// Reads a scenario from JSON of the documented shape; omitted keys take their
    /// defaults, unknown keys and wrong types are errors naming the field path.
    pub fn from_json(text: &str) -> Result<Scenario> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let sc: Scenario = serde_path_to_error::deserialize(de).map_err(|e| Error::Parse {
            path: e.path().to_string(),
            message: e.inner().to_string(),
        })?;
        sc.validate()?;
        Ok(sc)
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises")
    }

    /// Number of RK4 steps: `round(T / dt)`.
    pub fn n_steps(&self) -> u64 {
        (self.simulation.duration / self.simulation.dt).round() as u64
    }

    /// Number of recorded rows: every `record_every` steps and at t = 0.
    pub fn record_rows(&self) -> u64 {
        self.n_steps() / self.simulation.record_every + 1
    }

    /// Checks every value against what SPEC.md allows; the error names the field,
    /// the value and the rule.
    pub fn validate(&self) -> Result<()> {
        let s = &self.simulation;
        positive("simulation.dt", s.dt)?;
        positive("simulation.duration", s.duration)?;
        if s.dt > s.duration {
            return Err(Error::config("simulation.dt", s.dt, format!("must not exceed simulation.duration = {}", s.duration)));
        }
        if s.duration / s.dt > 1e9 {
            return Err(Error::config("simulation.dt", s.dt, "gives more than 1e9 steps; use a larger dt or a shorter duration"));
        }
        if s.record_every < 1 {
            return Err(Error::config("simulation.record_every", s.record_every, "must be an integer >= 1"));
        }
        validate_vehicle("vehicle", &self.vehicle)?;
        positive("vehicle.g", self.vehicle.g)?;
        let p = &self.plant;
        for (key, v) in [("m", p.m), ("L", p.l), ("kF", p.kf), ("kM", p.km), ("Ix", p.ix), ("Iy", p.iy), ("Iz", p.iz)] {
            if let Some(v) = v {
                positive(&format!("plant.{key}"), v)?;
            }
        }
        let i = &self.initial;
        for (key, v) in [("position", i.position), ("velocity", i.velocity), ("attitude", i.attitude), ("attitude_rate", i.attitude_rate)] {
            finite3(&format!("initial.{key}"), &v)?;
        }
        self.reference.validate()?;
        match &self.controller {
            ControllerSpec::Ftsc { position, attitude, filter } => {
                validate_ftsc("controller.position", position)?;
                validate_ftsc("controller.attitude", attitude)?;
                validate_filter(filter)?;
            }
            ControllerSpec::Tsmc { position, attitude, filter } => {
                validate_tsmc("controller.position", position)?;
                validate_tsmc("controller.attitude", attitude)?;
                validate_filter(filter)?;
            }
            ControllerSpec::Pid { position, attitude, filter } => {
                validate_pid("controller.position", position)?;
                validate_pid("controller.attitude", attitude)?;
                validate_filter(filter)?;
            }
        }
        for (group, o) in [("position", &self.observer.position), ("attitude", &self.observer.attitude)] {
            let path = format!("observer.{group}.kd");
            finite(&path, o.kd)?;
            if o.enabled && o.kd <= 0.0 {
                return Err(Error::config(path, o.kd, "must be > 0 when the observer is enabled"));
            }
        }
        let a = &self.actuators;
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
        for (k, d) in self.disturbance.iter().enumerate() {
            finite(&format!("disturbance.{k}.amplitude"), d.amplitude)?;
            finite(&format!("disturbance.{k}.frequency"), d.frequency)?;
            finite(&format!("disturbance.{k}.phase"), d.phase)?;
            finite(&format!("disturbance.{k}.t_on"), d.t_on)?;
        }
        self.validate_extensions()
    }

    /// Controller updates every this many RK4 steps (0: continuous control).
    pub fn control_every(&self) -> u64 {
        let rate = self.simulation.control_rate;
        if rate > 0.0 {
            (1.0 / (rate * self.simulation.dt)).round() as u64
        } else {
            0
        }
    }

    /// The parts beyond the paper: rigid body, motor lag, wind, sensors, sampled control.
    fn validate_extensions(&self) -> Result<()> {
        let s = &self.simulation;
        let path = "simulation.control_rate";
        finite(path, s.control_rate)?;
        if s.control_rate < 0.0 {
            return Err(Error::config(path, s.control_rate, "must be >= 0 (Hz; 0 is continuous control)"));
        }
        if s.control_rate > 0.0 {
            let ratio = 1.0 / (s.control_rate * s.dt);
            if ratio < 0.5 || (ratio - ratio.round()).abs() > 1e-6 * ratio.round() {
                return Err(Error::config(
                    path,
                    s.control_rate,
                    format!(
                        "1/control_rate must be a whole number of steps of simulation.dt = {} (e.g. {} Hz: every {} steps)",
                        s.dt,
                        1.0 / (s.dt * ratio.round().max(1.0)),
                        ratio.round().max(1.0),
                    ),
                ));
            }
        }
        if s.seed >= 1 << 53 {
            return Err(Error::config("simulation.seed", s.seed, "must be an integer in [0, 2^53)"));
        }
        let p = &self.plant;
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
        let a = &self.actuators;
        let path = "actuators.time_constant";
        nonnegative(path, a.time_constant)?;
        if a.time_constant > 0.0 && a.time_constant < s.dt {
            return Err(Error::config(
                path,
                a.time_constant,
                format!("must be 0 (no lag) or >= simulation.dt = {} (RK4 is unstable on faster modes)", s.dt),
            ));
        }
        let w = &self.wind;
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
        if !w.is_calm() && !(p.model == PlantModel::RigidBody && p.has_drag()) {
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
        let r = &self.random_disturbance;
        for (k, v) in r.sigma.iter().enumerate() {
            nonnegative(&format!("random_disturbance.sigma.{k}"), *v)?;
        }
        positive("random_disturbance.bandwidth", r.bandwidth)?;
        nonnegative("random_disturbance.sample_period", r.sample_period)?;
        let sn = &self.sensors;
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

fn finite(path: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::config(path, v, "must be a finite number"))
    }
}

fn finite3(path: &str, v: &[f64; 3]) -> Result<()> {
    for (k, x) in v.iter().enumerate() {
        finite(&format!("{path}.{k}"), *x)?;
    }
    Ok(())
}

fn nonnegative(path: &str, v: f64) -> Result<()> {
    finite(path, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Error::config(path, v, "must be >= 0"))
    }
}

fn positive(path: &str, v: f64) -> Result<()> {
    finite(path, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Error::config(path, v, "must be > 0"))
    }
}

fn validate_vehicle(prefix: &str, v: &Vehicle) -> Result<()> {
    for (key, x) in [("m", v.m), ("L", v.l), ("kF", v.kf), ("kM", v.km), ("Ix", v.ix), ("Iy", v.iy), ("Iz", v.iz)] {
        positive(&format!("{prefix}.{key}"), x)?;
    }
    Ok(())
}

fn is_odd_integer(x: f64) -> bool {
    x.is_finite() && x.fract() == 0.0 && x.abs() < 1e15 && (x as i64).rem_euclid(2) == 1
}

fn validate_ftsc(prefix: &str, g: &FtscGains) -> Result<()> {
    for (key, v) in [("alpha", g.alpha), ("beta", g.beta), ("tau", g.tau), ("kn", g.kn)] {
        positive(&format!("{prefix}.{key}"), v)?;
    }
    let gamma = format!("{prefix}.gamma");
    finite(&gamma, g.gamma)?;
    if !(g.gamma > 0.0 && g.gamma < 1.0) {
        return Err(Error::config(gamma, g.gamma, "must satisfy 0 < gamma < 1"));
    }
    let rule = "p and r must be odd integers with p > r > 0";
    for (key, v) in [("p", g.p), ("r", g.r)] {
        if !(is_odd_integer(v) && v > 0.0) {
            return Err(Error::config(format!("{prefix}.{key}"), v, rule));
        }
    }
    if g.p <= g.r {
        return Err(Error::config(format!("{prefix}.p"), g.p, format!("{rule} (r = {})", g.r)));
    }
    Ok(())
}

fn validate_tsmc(prefix: &str, g: &TsmcGains) -> Result<()> {
    for (key, v) in [("alpha", g.alpha), ("beta", g.beta), ("k1", g.k1), ("k2", g.k2), ("e_min", g.e_min)] {
        positive(&format!("{prefix}.{key}"), v)?;
    }
    let path = format!("{prefix}.q_over_p");
    finite(&path, g.q_over_p)?;
    if !(g.q_over_p > 0.0 && g.q_over_p < 1.0) {
        return Err(Error::config(path, g.q_over_p, "must satisfy 0 < q_over_p < 1"));
    }
    Ok(())
}

fn validate_pid(prefix: &str, g: &PidGains) -> Result<()> {
    positive(&format!("{prefix}.kp"), g.kp)?;
    positive(&format!("{prefix}.kd"), g.kd)?;
    let path = format!("{prefix}.ki");
    finite(&path, g.ki)?;
    if g.ki < 0.0 {
        return Err(Error::config(path, g.ki, "must be >= 0"));
    }
    Ok(())
}

fn validate_filter(f: &FilterSpec) -> Result<()> {
    positive("controller.filter.omega", f.omega)?;
    positive("controller.filter.zeta", f.zeta)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_case1_and_round_trip() {
        let sc = Scenario::default();
        sc.validate().unwrap();
        let back = Scenario::from_json(&sc.to_json()).unwrap();
        assert_eq!(back, sc);
        assert_eq!(Scenario::from_json("{}").unwrap().controller, sc.controller);
        assert_eq!(sc.n_steps(), 10_000);
    }

    #[test]
    fn paper_runs_validate() {
        for name in Scenario::BUILTIN_NAMES {
            let sc = Scenario::paper(name).unwrap();
            sc.validate().unwrap();
            assert_eq!(Scenario::from_json(&sc.to_json()).unwrap(), sc);
        }
        assert!(Scenario::paper("case3").is_none());
    }

    #[test]
    fn even_p_is_rejected_with_the_field_path() {
        let err = Scenario::from_json(r#"{"controller": {"kind": "ftsc", "position": {"alpha":1.5,"beta":0.1,"gamma":0.8,"p":6,"r":5,"tau":0.2,"kn":1}}}"#)
            .unwrap_err();
        assert_eq!(err.to_string(), "controller.position.p = 6: p and r must be odd integers with p > r > 0");
    }

    #[test]
    fn unknown_key_names_its_path() {
        let err = Scenario::from_json(r#"{"simulation": {"dtt": 1}}"#).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("simulation"), "{msg}");
        assert!(msg.contains("dtt"), "{msg}");
        // a gain table is all or nothing here (the Python front fills in defaults key by key)
        let err = Scenario::from_json(r#"{"controller": {"kind": "ftsc", "position": {"alpha": 1}}}"#).unwrap_err();
        let msg = err.to_string();
        assert!(msg.starts_with("controller") && msg.contains("missing field `beta`"), "{msg}");
    }

    #[test]
    fn out_of_range_values_are_rejected() {
        let cases: Vec<(fn(&mut Scenario), &str)> = vec![
            (|s| s.simulation.dt = 0.0, "simulation.dt = 0: must be > 0"),
            (|s| s.simulation.record_every = 0, "simulation.record_every = 0"),
            (|s| s.vehicle.m = -1.0, "vehicle.m = -1: must be > 0"),
            (|s| s.plant.iz = Some(0.0), "plant.Iz = 0: must be > 0"),
            (|s| s.initial.position[1] = f64::NAN, "initial.position.1 = NaN: must be a finite number"),
            (|s| s.observer.attitude = ObserverSpec { enabled: true, kd: -2.0 }, "observer.attitude.kd = -2"),
            (|s| s.actuators.omega_max = -1.0, "actuators.omega_max = -1"),
        ];
        for (mutate, want) in cases {
            let mut sc = Scenario::default();
            mutate(&mut sc);
            let msg = sc.validate().unwrap_err().to_string();
            assert!(msg.starts_with(want), "{msg} does not start with {want}");
        }
    }
}

/// The defaults the Python front merges user input onto: the default scenario,
/// the default gain tables of each controller kind, the default reference of each
/// reference kind, and a default disturbance term.
pub fn defaults_json() -> String {
    serde_json::json!({
        "scenario": Scenario::default(),
        "controller": ControllerSpec::defaults()
            .iter()
            .map(|c| (c.kind_name().to_string(), serde_json::to_value(c).expect("a controller always serialises")))
            .collect::<serde_json::Map<_, _>>(),
        "reference": ReferenceSpec::defaults()
            .iter()
            .map(|r| (r.kind_name().to_string(), serde_json::to_value(r).expect("a reference always serialises")))
            .collect::<serde_json::Map<_, _>>(),
        "disturbance": DisturbanceTerm::default(),
        "gust": GustSpec::default(),
    })
    .to_string()
}
