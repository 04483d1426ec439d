//! What a front end needs to know about the scenario format and the results,
//! built from the core's own types and constants: the recorded signals and their
//! columns, the tracking and control channels, the metrics and their shapes, the
//! batch statuses, the plant-override keys, the allowed values of every
//! string-valued field, and the constants of the semantics (settling band,
//! divergence limit). The Python front reads it once ([`schema_json`]) and
//! spells none of it again.

use serde::Serialize;
use serde_json::{json, Value};

use crate::batch::runner::Status;
use crate::scenario::reference::{MAX_INTERVAL_RATIO, MAX_WAYPOINT_TIME};
use crate::scenario::{
    Channel, ControllerSpec, DisturbanceKind, Intensity, PlantModel, PlantSpec, ReferenceSpec, WaypointOrder, YawMode,
    MAX_WAYPOINTS,
};
use crate::simulation::block::BLOCK;
use crate::simulation::closed_loop::DIVERGENCE_LIMIT;
use crate::simulation::metrics::{Metrics, CHANNELS, CONTROLS, SETTLING_BAND};
use crate::simulation::run::{Run, N_COLUMNS, SIGNALS};
use crate::simulation::MAX_RECORD_BYTES;

/// Metrics over the control channels; the others are over the tracking channels.
pub const CONTROL_METRICS: [&str; 2] = ["effort", "chattering"];

/// The serialised name of each value of a unit-only enum.
fn names<T: Serialize>(all: &[T]) -> Vec<String> {
    all.iter()
        .map(|v| match serde_json::to_value(v) {
            Ok(Value::String(s)) => s,
            other => unreachable!("a unit variant serialises as a string, not {other:?}"),
        })
        .collect()
}

// Every variant of the string-valued enums. The matches fail to compile when a
// variant is added, so these lists cannot fall behind the types.
const PLANT_MODELS: [PlantModel; 2] = [PlantModel::Paper, PlantModel::RigidBody];
const YAW_MODES: [YawMode; 2] = [YawMode::Constant, YawMode::Tangent];
const WAYPOINT_ORDERS: [WaypointOrder; 2] = [WaypointOrder::MinJerk, WaypointOrder::MinSnap];
const INTENSITIES: [Intensity; 4] = [Intensity::None, Intensity::Light, Intensity::Moderate, Intensity::Severe];
const DISTURBANCE_KINDS: [DisturbanceKind; 2] = [DisturbanceKind::Constant, DisturbanceKind::Sine];
const DISTURBANCE_CHANNELS: [Channel; 6] =
    [Channel::X, Channel::Y, Channel::Z, Channel::Phi, Channel::Theta, Channel::Psi];

#[allow(dead_code)]
fn exhaustive(p: PlantModel, y: YawMode, w: WaypointOrder, i: Intensity, d: DisturbanceKind, c: Channel) {
    match p {
        PlantModel::Paper | PlantModel::RigidBody => {}
    }
    match y {
        YawMode::Constant | YawMode::Tangent => {}
    }
    match w {
        WaypointOrder::MinJerk | WaypointOrder::MinSnap => {}
    }
    match i {
        Intensity::None | Intensity::Light | Intensity::Moderate | Intensity::Severe => {}
    }
    match d {
        DisturbanceKind::Constant | DisturbanceKind::Sine => {}
    }
    match c {
        Channel::X | Channel::Y | Channel::Z | Channel::Phi | Channel::Theta | Channel::Psi => {}
    }
}

/// The allowed values of each string-valued field (`*` stands for a list index),
/// and the aliases each accepts.
pub fn choices() -> Value {
    let controllers: Vec<&str> = ControllerSpec::defaults().iter().map(ControllerSpec::kind_name).collect();
    let references: Vec<&str> = ReferenceSpec::defaults().iter().map(ReferenceSpec::kind_name).collect();
    json!({
        "controller.kind": controllers,
        "reference.kind": references,
        "reference.yaw_mode": names(&YAW_MODES),
        "reference.order": names(&WAYPOINT_ORDERS),
        "plant.model": names(&PLANT_MODELS),
        "wind.turbulence.intensity": names(&INTENSITIES),
        "disturbance.*.kind": names(&DISTURBANCE_KINDS),
        "disturbance.*.channel": names(&DISTURBANCE_CHANNELS),
    })
}

/// The whole schema as JSON (see the module documentation).
pub fn schema_json() -> String {
    let signals: Vec<Value> = SIGNALS
        .iter()
        .map(|s| {
            let keys: Vec<&str> = s.channels.iter().map(|c| c.0).collect();
            let symbols: Vec<&str> = s.channels.iter().map(|c| c.1).collect();
            let units: Vec<&str> = s.channels.iter().map(|c| c.2).collect();
            json!({"name": s.name, "width": s.width(), "keys": keys, "symbols": symbols, "units": units})
        })
        .collect();
    let columns: Vec<String> = Run::column_names().collect();
    debug_assert_eq!(columns.len(), N_COLUMNS);
    let metrics: Vec<Value> = Metrics::NAMES
        .iter()
        .map(|m| json!({"name": m, "over": if CONTROL_METRICS.contains(m) { "controls" } else { "channels" }}))
        .collect();
    json!({
        "signals": signals,
        "columns": columns,
        "channels": CHANNELS,
        "controls": CONTROLS,
        "metrics": metrics,
        "status": Status::NAMES,
        "plant_overrides": PlantSpec::OVERRIDES,
        "choices": choices(),
        "aliases": {"reference.kind": {"circle": "helix"}},
        "table_lists": ["disturbance", "wind.gusts"],
        "free_length_lists": ["reference.points", "reference.times"],
        "settling_band": SETTLING_BAND,
        "divergence_limit": DIVERGENCE_LIMIT,
        "block": BLOCK,
        "max_waypoints": MAX_WAYPOINTS,
        "max_waypoint_time": MAX_WAYPOINT_TIME,
        "max_interval_ratio": MAX_INTERVAL_RATIO,
        "max_record_bytes": MAX_RECORD_BYTES,
    })
    .to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Scenario;

    #[test]
    fn every_choice_parses_and_others_do_not() {
        let c = choices();
        for (path, values) in c.as_object().unwrap() {
            for v in values.as_array().unwrap().iter().map(|v| v.as_str().unwrap()).chain(["nonsense"]) {
                let mut doc = serde_json::to_value(Scenario::default()).unwrap();
                match path.as_str() {
                    "controller.kind" => doc["controller"] = json!({"kind": v}),
                    "reference.kind" => doc["reference"] = json!({"kind": v}),
                    "reference.yaw_mode" => doc["reference"] = json!({"kind": "helix", "yaw_mode": v}),
                    "reference.order" => doc["reference"] = json!({"kind": "waypoints", "order": v}),
                    "plant.model" => doc["plant"]["model"] = json!(v),
                    "wind.turbulence.intensity" => doc["wind"]["turbulence"]["intensity"] = json!(v),
                    "disturbance.*.kind" => doc["disturbance"] = json!([{"kind": v}]),
                    "disturbance.*.channel" => doc["disturbance"] = json!([{"channel": v}]),
                    other => panic!("no test for {other}"),
                }
                let parsed = serde_json::from_value::<Scenario>(doc);
                assert_eq!(parsed.is_ok(), v != "nonsense", "{path} = {v}: {parsed:?}");
            }
        }
    }

    #[test]
    fn plant_overrides_are_the_optional_keys_of_the_plant_table() {
        let spec = PlantSpec {
            m: Some(1.0),
            l: Some(1.0),
            kf: Some(1.0),
            km: Some(1.0),
            ix: Some(1.0),
            iy: Some(1.0),
            iz: Some(1.0),
            ..PlantSpec::default()
        };
        let all: Vec<String> = serde_json::to_value(spec).unwrap().as_object().unwrap().keys().cloned().collect();
        let bare: Vec<String> =
            serde_json::to_value(PlantSpec::default()).unwrap().as_object().unwrap().keys().cloned().collect();
        let mut optional: Vec<&String> = all.iter().filter(|k| !bare.contains(k)).collect();
        optional.sort();
        let mut want: Vec<&str> = PlantSpec::OVERRIDES.to_vec();
        want.sort();
        assert_eq!(optional, want);
    }

    #[test]
    fn columns_match_the_recorded_width() {
        let v: Value = serde_json::from_str(&schema_json()).unwrap();
        assert_eq!(v["columns"].as_array().unwrap().len(), N_COLUMNS);
        assert_eq!(v["columns"][0], "t");
        assert_eq!(v["columns"][4], "attitude.phi");
        assert_eq!(v["metrics"].as_array().unwrap().len(), Metrics::NAMES.len());
    }
}
