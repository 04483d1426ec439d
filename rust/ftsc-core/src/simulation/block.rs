//! Blocks: [`BLOCK`] runs side by side on the lanes of one closed loop (struct
//! of arrays), for Monte Carlo batches. Which scenarios may share a block
//! ([`compatible`]) is decided here; lane `k` of a block is bit-identical to the
//! single run of its scenario.

use crate::error::Result;
use crate::inputs::disturbance::Disturbance;
use crate::inputs::sensors::Sensors;
use crate::inputs::wind::Exogenous;
use crate::model::rotors::Rotors;
use crate::scenario::{ReferenceSpec, Scenario};
use crate::simulation::dispatch;
use crate::simulation::run::Run;
use crate::simulation::{simulate_opts, RunOptions};
use std::sync::atomic::AtomicBool;

/// Runs per block of [`simulate_block`].
pub const BLOCK: usize = 8;

/// Whether scenarios can share a block: the same controller kind, plant model,
/// reference structure, integration grid (`dt`, steps, `record_every`) and
/// control rate, observer, saturation and lag switches, actuator pass-through,
/// and disturbance, wind and sensor structure. Values (gains, parameters,
/// amplitudes, initial state, references, seeds) may differ.
pub fn compatible(a: &Scenario, b: &Scenario) -> bool {
    a.n_steps() == b.n_steps() && a.simulation.record_every == b.simulation.record_every && same_lanes(a, b)
}

/// Whether scenarios can be lanes of one stepper (`ControllerStepper`,
/// `PlantStepper`): [`compatible`] but for the run's length and recording, which
/// a stepper's caller sets, not the scenario.
pub fn same_lanes(a: &Scenario, b: &Scenario) -> bool {
    std::mem::discriminant(&a.controller) == std::mem::discriminant(&b.controller)
        && a.plant.model == b.plant.model
        && ReferenceSpec::same_structure(&a.reference, &b.reference)
        && a.simulation.dt == b.simulation.dt
        && a.control_every() == b.control_every()
        && a.observer.position.enabled == b.observer.position.enabled
        && a.observer.attitude.enabled == b.observer.attitude.enabled
        && a.actuators.saturation == b.actuators.saturation
        && (a.actuators.time_constant > 0.0) == (b.actuators.time_constant > 0.0)
        && (a.plant.rotor_inertia != 0.0) == (b.plant.rotor_inertia != 0.0)
        && Rotors::<1>::passes_through(&a.actuators, &a.vehicle, &a.plant.vehicle(&a.vehicle))
            == Rotors::<1>::passes_through(&b.actuators, &b.vehicle, &b.plant.vehicle(&b.vehicle))
        && Disturbance::<1>::same_structure(&a.disturbance, &b.disturbance)
        && Exogenous::<1>::same_structure((&a.wind, &a.random_disturbance), (&b.wind, &b.random_disturbance))
        && Sensors::<1>::structure(&a.sensors) == Sensors::<1>::structure(&b.sensors)
}

/// Runs [`BLOCK`] mutually [`compatible`] scenarios side by side, metrics only;
/// lane `k` is bit-identical to `simulate_with(scs[k], false)`. A lane whose
/// scenario is not valid holds its error; when the lanes are not all valid and
/// compatible, each valid one is run on its own (the same bits).
pub fn simulate_block(scs: &[&Scenario; BLOCK]) -> [Result<Run>; BLOCK] {
    simulate_block_cancellable(scs, None)
}

/// [`simulate_block`] that stops with [`crate::Error::Cancelled`] when `cancel` is set.
pub fn simulate_block_cancellable(scs: &[&Scenario; BLOCK], cancel: Option<&AtomicBool>) -> [Result<Run>; BLOCK] {
    let valid: [Result<()>; BLOCK] = std::array::from_fn(|k| scs[k].validate());
    if valid.iter().all(Result::is_ok) && scs.iter().all(|s| compatible(scs[0], s)) {
        return run_checked_block(scs, cancel);
    }
    let opts = RunOptions { record: false, thin: 1, cancel };
    let mut valid = valid.into_iter();
    std::array::from_fn(|k| valid.next().expect("one per lane").and_then(|()| simulate_opts(scs[k], &opts)))
}

/// [`simulate_block_cancellable`] of scenarios the caller has validated and found
/// compatible (the batch runner's samples).
pub(crate) fn run_checked_block(scs: &[&Scenario; BLOCK], cancel: Option<&AtomicBool>) -> [Result<Run>; BLOCK] {
    debug_assert!(scs.iter().all(|s| compatible(scs[0], s)));
    dispatch::dispatch_block(scs, cancel)
}

/// [`simulate_block`] in a given compiled copy, whatever [`dispatch::simd_paths`]
/// chose, and of any number of lanes `N` (batches use [`BLOCK`]): for measuring
/// the copies and the block widths against each other in one process (the
/// `simd_speed` and `block_width` examples). Errs when the CPU lacks the copy's
/// features.
pub fn simulate_block_on<const N: usize>(path: dispatch::Simd, scs: &[&Scenario; N]) -> Result<[Result<Run>; N]> {
    const { assert!(N > 0, "a block has at least one lane") };
    if !dispatch::simd_available().contains(&path) {
        return Err(crate::Error::config("simd", path.name(), "this CPU lacks the copy's features"));
    }
    for (k, sc) in scs.iter().enumerate() {
        sc.validate()?;
        if !compatible(scs[0], sc) {
            return Err(crate::Error::config(
                format!("scenarios[{k}]"),
                &sc.name,
                "must have the structure of scenarios[0] to share a block",
            ));
        }
    }
    Ok(dispatch::block_on(path, scs, None))
}
