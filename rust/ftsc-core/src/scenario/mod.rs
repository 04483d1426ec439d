//! The scenario: every input of one closed-loop run, with the paper's values as
//! defaults (Case I), its (de)serialisation and its validation. One file per
//! table, each with the rules its values obey; [`Scenario::validate`] checks the
//! tables in the order of the fields.
//!
//! The format is documented in `docs/scenario.md`; field names follow the paper's
//! symbols. Defaults live here and only here: the Python front asks for them.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

mod builtin;
mod checks;
pub mod controller;
pub mod exogenous;
pub mod reference;
pub mod simulation;
pub mod step_limits;
pub mod vehicle;

pub use builtin::defaults_json;
pub use controller::{ControllerSpec, FilterSpec, FtscGains, ObserverSpec, Observers, PidGains, TsmcGains};
pub use exogenous::{
    Channel, DisturbanceKind, DisturbanceTerm, GustSpec, Intensity, RandomDisturbanceSpec, SensorChannels, SensorSpec,
    TurbulenceSpec, WindSpec,
};
pub use reference::{Bounded, ReferenceSpec, WaypointOrder, YawMode, MAX_WAYPOINTS};
pub use simulation::Simulation;
pub use vehicle::{ActuatorSpec, Initial, PlantModel, PlantSpec, Vehicle};

/// Every input of one closed-loop run, one field per table of the format; an
/// omitted table takes its defaults ([`Scenario::default`] is the paper's Case I).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(default, deny_unknown_fields)]
pub struct Scenario {
    /// Free text, for labels and file names (default `"scenario"`).
    pub name: String,
    /// Free text (default empty).
    pub description: String,
    /// `[simulation]`: grid, recording, seed, control rate.
    pub simulation: Simulation,
    /// `[vehicle]`: the controller's model (Table 1).
    pub vehicle: Vehicle,
    /// `[plant]`: the simulated plant's model and its parameter overrides.
    pub plant: PlantSpec,
    /// `[initial]`: the initial plant output.
    pub initial: Initial,
    /// `[reference]`: `P_d(t)` and `ψ_d(t)`.
    pub reference: ReferenceSpec,
    /// `[controller]`: law, gains and attitude command filter.
    pub controller: ControllerSpec,
    /// `[observer]`: the disturbance observers.
    pub observer: Observers,
    /// `[actuators]`: rotor saturation and motor lag.
    pub actuators: ActuatorSpec,
    /// `[[disturbance]]`: deterministic terms of `d(t)`, summed per channel.
    pub disturbance: Vec<DisturbanceTerm>,
    /// Wind (rigid-body plant only: it acts through drag).
    pub wind: WindSpec,
    /// Band-limited random accelerations added to `d(t)`.
    pub random_disturbance: RandomDisturbanceSpec,
    /// Noise and bias on the states the controller sees.
    pub sensors: SensorSpec,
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
    /// Reads a scenario from JSON of the documented shape: an omitted key takes
    /// its default, but a `controller` or `reference` table given needs its
    /// `kind`, and a controller gain table given has all its keys (the Python
    /// front fills those from the kind's defaults); unknown keys and wrong types
    /// are errors naming the field path.
    pub fn from_json(text: &str) -> Result<Scenario> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let sc: Scenario = serde_path_to_error::deserialize(de)
            .map_err(|e| Error::Parse { path: e.path().to_string(), message: e.inner().to_string() })?;
        sc.validate()?;
        Ok(sc)
    }

    /// The scenario as JSON, every table written out (absent `[plant]` overrides
    /// omitted); [`Scenario::from_json`] reads it back equal.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario always serialises")
    }

    /// Number of RK4 steps: `round(T / dt)`.
    pub fn n_steps(&self) -> u64 {
        self.simulation.n_steps()
    }

    /// Number of recorded rows: every `record_every` steps and at t = 0.
    pub fn record_rows(&self) -> u64 {
        // saturating, for a scenario not validated yet (dt = 0, record_every = 0)
        (self.n_steps() / self.simulation.record_every.max(1)).saturating_add(1)
    }

    /// Controller updates every this many RK4 steps (0: continuous control).
    pub fn control_every(&self) -> u64 {
        self.simulation.control_every()
    }

    /// Checks every value against the rules of docs/semantics.md and
    /// docs/scenario.md, table by table; the error names the field, the value and
    /// the rule.
    pub fn validate(&self) -> Result<()> {
        self.simulation.validate()?;
        self.vehicle.validate("vehicle")?;
        self.plant.validate()?;
        self.initial.validate()?;
        self.reference.validate()?;
        self.controller.validate()?;
        self.observer.validate()?;
        self.actuators.validate(self.simulation.dt)?;
        exogenous::validate_disturbance(&self.disturbance)?;
        self.wind.validate(&self.plant)?;
        self.random_disturbance.validate()?;
        self.sensors.validate()?;
        self.check_step_stability()
    }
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
        assert_eq!(
            err.to_string(),
            "controller.position.p = 6: p and r must be odd integers with p > r > 0, below 1e15"
        );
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
        type Case = (fn(&mut Scenario), &'static str);
        let cases: Vec<Case> = vec![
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
