//! From scenarios to a running closed loop: picks the plant, the reference
//! engine and the control law once, outside the loop, and instantiates
//! [`ClosedLoop`] for them.

use crate::control::ftsc::Ftsc;
use crate::control::pid::Pid;
use crate::control::tsmc::Tsmc;
use crate::error::Result;
use crate::inputs::reference::Trajectory;
use crate::model;
use crate::model::paper::PaperPlant;
use crate::model::plant::NQ;
use crate::model::rigid_body::RigidBody;
use crate::numerics::lanes::F;
use crate::scenario::{ControllerSpec, PlantModel, Scenario};
use crate::simulation::closed_loop::{ClosedLoop, NX, NX_PID};
use crate::simulation::run::Run;
use crate::simulation::RunOptions;

/// Builds the closed loop of `scs` (compatible, validated) and runs it.
#[inline(always)]
pub(crate) fn run_lanes<const N: usize>(scs: &[&Scenario; N], opts: &RunOptions) -> [Result<Run>; N] {
    let first = scs[0];
    let q0: [F<N>; NQ] = std::array::from_fn(|i| F::from_fn(|k| model::initial_state(scs[k])[i]));
    let (dt, n, every) = (first.simulation.dt, first.n_steps(), first.simulation.record_every);
    let reference = match Trajectory::from_spec(&scs.map(|s| s.reference)) {
        Ok(r) => r,
        Err(e) => return std::array::from_fn(|_| Err(e.clone())),
    };
    macro_rules! gains {
        ($variant:ident) => {{
            let pick = |s: &Scenario| match &s.controller {
                ControllerSpec::$variant { position, attitude, .. } => (*position, *attitude),
                _ => unreachable!("compatible scenarios share the controller kind"),
            };
            (scs.map(|s| pick(s).0), scs.map(|s| pick(s).1))
        }};
    }
    macro_rules! with_law {
        ($plant:expr) => {{
            let plant = $plant;
            match &first.controller {
                ControllerSpec::Ftsc { .. } => {
                    let (p, a) = gains!(Ftsc);
                    ClosedLoop::<N, NX, _, _, _>::new(scs, plant, reference, Ftsc::new(&p, &a))
                        .run(&q0, dt, n, every, opts)
                }
                ControllerSpec::Tsmc { .. } => {
                    let (p, a) = gains!(Tsmc);
                    ClosedLoop::<N, NX, _, _, _>::new(scs, plant, reference, Tsmc::new(&p, &a))
                        .run(&q0, dt, n, every, opts)
                }
                ControllerSpec::Pid { .. } => {
                    let (p, a) = gains!(Pid);
                    ClosedLoop::<N, NX_PID, _, _, _>::new(scs, plant, reference, Pid::new(&p, &a))
                        .run(&q0, dt, n, every, opts)
                }
            }
        }};
    }
    let vehicles = scs.map(|s| s.plant.vehicle(&s.vehicle));
    match first.plant.model {
        PlantModel::Paper => with_law!(PaperPlant::new(&vehicles)),
        PlantModel::RigidBody => with_law!(
            RigidBody::new(&vehicles, &scs.map(|s| s.plant)).with_motor_lag(first.actuators.time_constant > 0.0)
        ),
    }
}
