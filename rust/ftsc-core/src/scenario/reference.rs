//! `[reference]`: the kinds of reference and their fields, defaults and
//! validation (docs/semantics.md §20; formulas in docs/references.md).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::scenario::checks::{finite, finite3, positive};

/// The reference `P_d(t)`, `ψ_d(t)` (engine: `inputs::reference::Trajectory`).
///
/// Units: positions m, angles rad, times s, rates rad/s or m/s. Every field but
/// `kind` has a default (`{"kind": "helix"}` is a complete table); the defaults of
/// each kind are in [`crate::scenario::defaults_json`] under `"reference"`. Formulas:
/// `docs/references.md`.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(tag = "kind", deny_unknown_fields)]
// the waypoints are stored inline so that a scenario and its engine stay `Copy`
#[allow(clippy::large_enum_variant)]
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
        /// Constant or tangent yaw (default constant).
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
        /// `[x, y, z, ψ]` per waypoint (m, rad): 2 to [`MAX_WAYPOINTS`].
        #[serde(default = "default_waypoint_points")]
        points: Bounded<[f64; 4], MAX_WAYPOINTS>,
        /// s, one per point, strictly increasing, within ±[`MAX_WAYPOINT_TIME`].
        #[serde(default = "default_waypoint_times")]
        times: Bounded<f64, MAX_WAYPOINTS>,
        /// The cost minimised (default min-snap).
        #[serde(default)]
        order: WaypointOrder,
    },
}

/// Waypoint times (s) are within ±this.
pub const MAX_WAYPOINT_TIME: f64 = 1e9;
/// The longest waypoint interval is at most this many times the shortest.
pub const MAX_INTERVAL_RATIO: f64 = 1e6;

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
            ReferenceSpec::Figure8 {
                center: default_curve_center(),
                size: default_one(),
                omega: default_curve_omega(),
                yaw: 0.0,
                yaw_rate: 0.0,
            },
            ReferenceSpec::Waypoints {
                points: default_waypoint_points(),
                times: default_waypoint_times(),
                order: WaypointOrder::default(),
            },
        ]
    }

    pub(crate) fn validate(&self) -> Result<()> {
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
                            format!(
                                "must be > reference.times.{} = {} (times strictly increasing, s)",
                                k - 1,
                                times[k - 1]
                            ),
                        ));
                    }
                    if t.abs() > MAX_WAYPOINT_TIME {
                        return Err(Error::config(path, t, format!("must be within ±{MAX_WAYPOINT_TIME:e} s")));
                    }
                }
                // intervals of very different lengths make the polynomial system singular
                let h: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
                let (short, long) = h.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
                if long > MAX_INTERVAL_RATIO * short {
                    return Err(Error::config(
                        "reference.times",
                        format!("{:?}", &times[..]),
                        format!(
                            "the longest interval ({long} s) must be at most {MAX_INTERVAL_RATIO:e} times the shortest \
                             ({short} s)"
                        ),
                    ));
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

impl Default for ReferenceSpec {
    fn default() -> Self {
        ReferenceSpec::Constant { position: default_ref_position(), yaw: default_ref_yaw() }
    }
}
