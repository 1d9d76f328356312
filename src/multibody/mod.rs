//! The multibody engine: the rig in Rapier. Its settings ([`settings`]), the
//! multibody built from a chain and stepped ([`sim`]), the shell contact
//! ([`hook`]), what it reports and the run loop ([`observe`]), the start
//! at rest in the static equilibrium ([`settle`]), and state snapshots
//! ([`state`]).

pub mod hook;
pub mod observe;
pub mod settings;
pub mod settle;
pub mod sim;
pub mod state;

pub use observe::simulate;
pub use settings::RapierSettings;
pub use sim::{ContactForces, RigSim};
pub use state::RigState;
