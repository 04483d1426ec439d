//! The built-in scenarios of the core: the paper's runs (docs/semantics.md §10)
//! and the PID baseline of Case I, and the defaults the Python front merges
//! user input onto.

use crate::scenario::controller::{ControllerSpec, FilterSpec, ObserverSpec, PidGains, TsmcGains};
use crate::scenario::exogenous::{Channel, DisturbanceKind, DisturbanceTerm, GustSpec};
use crate::scenario::reference::ReferenceSpec;
use crate::scenario::Scenario;

impl Scenario {
    /// One of the paper's four runs (docs/semantics.md §10) — `case1`, `case1-tsmc`, `case2`,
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
                    sc.description =
                        "Case II: disturbance [2, 4 sin 5t, 3 sin 4t] from t = 3 s, FTSC without DO".into();
                } else {
                    sc.description =
                        "Case II: disturbance [2, 4 sin 5t, 3 sin 4t] from t = 3 s, FTSC with DO (kd = 50)".into();
                    sc.observer.position = ObserverSpec { enabled: true, kd: 50.0 };
                    sc.observer.attitude = ObserverSpec { enabled: true, kd: 50.0 };
                }
            }
            _ => return None,
        }
        Some(sc)
    }

    /// The paper's four runs (docs/semantics.md §10), names for [`Scenario::paper`].
    pub const PAPER_NAMES: [&'static str; 4] = ["case1", "case1-tsmc", "case2", "case2-do"];
    /// The paper's runs and the PID baseline of Case I.
    pub const BUILTIN_NAMES: [&'static str; 5] = ["case1", "case1-tsmc", "case1-pid", "case2", "case2-do"];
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
