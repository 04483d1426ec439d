//! The vehicle being flown: the plant models (the paper's model (4) and the
//! rigid body) and the rotors that turn rotor speeds into thrust and torques.

pub mod paper;
pub mod plant;
pub mod rigid_body;
pub mod rotors;

use crate::model::plant::NQ;
use crate::scenario::{PlantModel, Scenario};

/// Initial plant state of a scenario: `P, η, Ṗ` and `η̇` (model (4)) or the body
/// rates that give it (rigid body).
pub fn initial_state(sc: &Scenario) -> [f64; NQ] {
    let i = &sc.initial;
    let mut q = [0.0; NQ];
    q[0..3].copy_from_slice(&i.position);
    q[3..6].copy_from_slice(&i.attitude);
    q[6..9].copy_from_slice(&i.velocity);
    q[9..12].copy_from_slice(&i.attitude_rate);
    if sc.plant.model == PlantModel::RigidBody {
        q[9..12].copy_from_slice(&rigid_body::body_rates(&i.attitude, &i.attitude_rate));
    }
    q
}
