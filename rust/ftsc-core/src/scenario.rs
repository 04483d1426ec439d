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
}

impl PlantSpec {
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
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq, Default)]
#[serde(default, deny_unknown_fields)]
pub struct Initial {
    pub position: [f64; 3],
    pub velocity: [f64; 3],
    pub attitude: [f64; 3],
    pub attitude_rate: [f64; 3],
}

#[derive(Serialize, Deserialize, Clone, Copy, Debug, PartialEq)]
#[serde(tag = "kind", deny_unknown_fields)]
pub enum ReferenceSpec {
    /// A set-point held from t = 0: `P_d`, `ψ_d` constant, derivatives zero.
    #[serde(rename = "constant")]
    Constant {
        #[serde(default = "default_ref_position")]
        position: [f64; 3],
        #[serde(default = "default_ref_yaw")]
        yaw: f64,
    },
}

fn default_ref_position() -> [f64; 3] {
    [2.0, 2.0, 2.0]
}
fn default_ref_yaw() -> f64 {
    0.5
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
}

impl Default for ActuatorSpec {
    fn default() -> Self {
        Self { saturation: false, omega_min: 0.0, omega_max: 2000.0 }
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
        Self { dt: 1e-3, duration: 10.0, record_every: 1 }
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
            name: "case1".into(),
            description: "Case I: FTSC, no disturbance".into(),
            simulation: Simulation::default(),
            vehicle: Vehicle::default(),
            plant: PlantSpec::default(),
            initial: Initial::default(),
            reference: ReferenceSpec::default(),
            controller: ControllerSpec::default(),
            observer: Observers::default(),
            actuators: ActuatorSpec::default(),
            disturbance: Vec::new(),
        }
    }
}

impl Scenario {
    /// One of the paper's four runs (SPEC §10) — `case1`, `case1-tsmc`, `case2`,
    /// `case2-do` — or `case1-pid`, Case I with the PID baseline.
    pub fn paper(name: &str) -> Option<Scenario> {
        let mut sc = Scenario { name: name.to_string(), ..Scenario::default() };
        match name {
            "case1" => {}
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
        match &self.reference {
            ReferenceSpec::Constant { position, yaw } => {
                finite3("reference.position", position)?;
                finite("reference.yaw", *yaw)?;
            }
        }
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
/// the default gain tables of each controller kind, and a default disturbance term.
pub fn defaults_json() -> String {
    let ftsc = ControllerSpec::default();
    let tsmc = ControllerSpec::Tsmc { position: tsmc_position(), attitude: tsmc_attitude(), filter: FilterSpec::default() };
    let pid = ControllerSpec::Pid { position: pid_position(), attitude: pid_attitude(), filter: FilterSpec::default() };
    serde_json::json!({
        "scenario": Scenario::default(),
        "controller": { "ftsc": ftsc, "tsmc": tsmc, "pid": pid },
        "disturbance": DisturbanceTerm::default(),
    })
    .to_string()
}
