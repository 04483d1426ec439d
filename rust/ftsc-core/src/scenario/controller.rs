//! `[controller]` and `[observer]`: the law and its gains (FTSC, TSMC, PID), the
//! attitude command filter and the disturbance observers (docs/semantics.md §5,
//! §7, §8, §11, §14).

use serde::{Deserialize, Serialize};

use crate::error::{short, Error, Result};
use crate::scenario::checks::{finite, positive};

/// FTSC gains of one channel group (docs/semantics.md §5).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FtscGains {
    /// `α` of the manifold (21), the linear error term (`> 0`).
    pub alpha: f64,
    /// `β` of (21), weight of `sig(e, γ)` (`> 0`).
    pub beta: f64,
    /// `γ` of (21), exponent of the error, `0 < γ < 1`.
    pub gamma: f64,
    /// `p` of (25): the reaching exponent is `r/p`. An odd integer `> r`, held as
    /// `f64`.
    pub p: f64,
    /// `r` of (25): an odd integer, `0 < r < p`.
    pub r: f64,
    /// `τ` of (25), the scale of `s` in `sig(s/τ, r/p)` (`> 0`).
    pub tau: f64,
    /// `k_n` of (25), the linear reaching gain on `s` (`> 0`).
    pub kn: f64,
}

impl FtscGains {
    /// The paper's position-group gains (docs/semantics.md §5).
    pub const PAPER_POSITION: Self = Self { alpha: 1.5, beta: 0.1, gamma: 0.8, p: 7.0, r: 5.0, tau: 0.2, kn: 1.0 };
    /// The paper's attitude-group gains (docs/semantics.md §5).
    pub const PAPER_ATTITUDE: Self = Self { alpha: 2.0, beta: 0.1, gamma: 0.8, p: 7.0, r: 5.0, tau: 0.5, kn: 1.0 };
}

/// TSMC baseline gains of one channel group (docs/semantics.md §11).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TsmcGains {
    /// `α` of the surface `s = ė + α e + β sig(e, q/p)` (`> 0`).
    pub alpha: f64,
    /// `β` of the surface (`> 0`).
    pub beta: f64,
    /// The terminal exponent `q/p`, `0 < q/p < 1`.
    pub q_over_p: f64,
    /// `k1`, the linear reaching gain on `s` (`> 0`).
    pub k1: f64,
    /// `k2`, the switching gain on `sign(s)` (`> 0`).
    pub k2: f64,
    /// Floor `e_min` on `|e|` in the slope `|e|^(q/p − 1)`, keeping it finite at
    /// `e = 0` (`> 0`, channel units).
    pub e_min: f64,
}

impl TsmcGains {
    /// Position-group defaults (docs/semantics.md §11; the paper gives none).
    pub const DEFAULT_POSITION: Self = Self { alpha: 1.5, beta: 0.1, q_over_p: 0.8, k1: 1.0, k2: 0.5, e_min: 1e-6 };
    /// Attitude-group defaults (docs/semantics.md §11).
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
    /// Proportional gain on `e` (`> 0`).
    pub kp: f64,
    /// Integral gain on `∫e` (`≥ 0`; default 0, no integral action).
    pub ki: f64,
    /// Derivative gain on `ė` (`> 0`).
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

/// Attitude command filter (docs/semantics.md §7).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct FilterSpec {
    /// Natural frequency `ω_c` (rad/s, `> 0`; default 50).
    pub omega: f64,
    /// Damping ratio `ζ_c` (`> 0`; default 1, critical).
    pub zeta: f64,
}

impl Default for FilterSpec {
    fn default() -> Self {
        Self { omega: 50.0, zeta: 1.0 }
    }
}

impl FilterSpec {
    /// The faster pole of `ξ̈ + 2ζω ξ̇ + ω² ξ`, the rate the step limits judge
    /// (docs/semantics.md §25): `ω (ζ + √(ζ² − 1))` when overdamped, else `ω`.
    pub fn fast_pole(&self) -> f64 {
        if self.zeta < 1.0 {
            self.omega
        } else if (self.zeta * self.zeta).is_finite() {
            self.omega * (self.zeta + (self.zeta * self.zeta - 1.0).sqrt())
        } else {
            // ζ² overflows; ζ + √(ζ² − 1) is 2ζ to the last bit there
            self.omega * (2.0 * self.zeta)
        }
    }
}

/// `[controller]`: the control law (`kind`), its gains per channel group and the
/// attitude command filter every kind has. `kind` is required; an omitted gain
/// table or filter takes its defaults, but a gain table given has all its keys.
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum ControllerSpec {
    /// `kind = "ftsc"`: the paper's finite-time synergetic controller (§5).
    #[serde(rename = "ftsc")]
    Ftsc {
        /// Gains of channels x, y, z (default: the paper's).
        #[serde(default = "ftsc_position")]
        position: FtscGains,
        /// Gains of channels φ, θ, ψ (default: the paper's).
        #[serde(default = "ftsc_attitude")]
        attitude: FtscGains,
        /// Attitude command filter (§7).
        #[serde(default)]
        filter: FilterSpec,
    },
    /// `kind = "tsmc"`: the terminal sliding-mode baseline (§11).
    #[serde(rename = "tsmc")]
    Tsmc {
        /// Gains of channels x, y, z.
        #[serde(default = "tsmc_position")]
        position: TsmcGains,
        /// Gains of channels φ, θ, ψ.
        #[serde(default = "tsmc_attitude")]
        attitude: TsmcGains,
        /// Attitude command filter (§7).
        #[serde(default)]
        filter: FilterSpec,
    },
    /// `kind = "pid"`: the cascaded PID baseline (§14).
    #[serde(rename = "pid")]
    Pid {
        /// Gains of channels x, y, z (the outer loop).
        #[serde(default = "pid_position")]
        position: PidGains,
        /// Gains of channels φ, θ, ψ (the inner loop).
        #[serde(default = "pid_attitude")]
        attitude: PidGains,
        /// Attitude command filter (§7).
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

    /// The attitude command filter, whatever the kind.
    pub fn filter(&self) -> &FilterSpec {
        match self {
            ControllerSpec::Ftsc { filter, .. }
            | ControllerSpec::Tsmc { filter, .. }
            | ControllerSpec::Pid { filter, .. } => filter,
        }
    }
}

/// A disturbance observer of one group (docs/semantics.md §8).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct ObserverSpec {
    /// Whether the observer runs; off, `D̂ = 0` and its states stay frozen.
    pub enabled: bool,
    /// Observer gain `k_d` (1/s; default 50, `> 0` when enabled): the estimate
    /// follows a constant disturbance at this rate.
    pub kd: f64,
}

impl Default for ObserverSpec {
    fn default() -> Self {
        Self { enabled: false, kd: 50.0 }
    }
}

/// `[observer]`: one disturbance observer per channel group (docs/semantics.md §8).
#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Observers {
    /// Observer of x, y, z (estimates `dx, dy, dz`, m/s²).
    pub position: ObserverSpec,
    /// Observer of φ, θ, ψ (estimates `dφ, dθ, dψ`, rad/s²).
    pub attitude: ObserverSpec,
}

impl Default for ControllerSpec {
    fn default() -> Self {
        ControllerSpec::Ftsc { position: ftsc_position(), attitude: ftsc_attitude(), filter: FilterSpec::default() }
    }
}

impl ControllerSpec {
    pub(crate) fn validate(&self) -> Result<()> {
        match self {
            ControllerSpec::Ftsc { position, attitude, filter } => {
                validate_ftsc("controller.position", position)?;
                validate_ftsc("controller.attitude", attitude)?;
                validate_filter(filter)
            }
            ControllerSpec::Tsmc { position, attitude, filter } => {
                validate_tsmc("controller.position", position)?;
                validate_tsmc("controller.attitude", attitude)?;
                validate_filter(filter)
            }
            ControllerSpec::Pid { position, attitude, filter } => {
                validate_pid("controller.position", position)?;
                validate_pid("controller.attitude", attitude)?;
                validate_filter(filter)
            }
        }
    }
}

impl Observers {
    pub(crate) fn validate(&self) -> Result<()> {
        for (group, o) in [("position", &self.position), ("attitude", &self.attitude)] {
            let path = format!("observer.{group}.kd");
            finite(&path, o.kd)?;
            if o.enabled && o.kd <= 0.0 {
                return Err(Error::config(path, o.kd, "must be > 0 when the observer is enabled"));
            }
        }
        Ok(())
    }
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
    let rule = "p and r must be odd integers with p > r > 0, below 1e15";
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
    positive("controller.filter.zeta", f.zeta)?;
    if !f.fast_pole().is_finite() {
        // else the step limits would judge an infinite rate and ask for dt <= 0
        return Err(Error::config(
            "controller.filter",
            format!("{{omega = {}, zeta = {}}}", short(f.omega), short(f.zeta)),
            "makes the filter's faster pole ω(ζ + √(ζ² − 1)) overflow (it must be a finite rate, 1/s)",
        ));
    }
    Ok(())
}
