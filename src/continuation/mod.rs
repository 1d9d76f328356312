//! Continuation of steady states (equilibria, relative equilibria and
//! periodic orbits) of piecewise-smooth systems, with their stability and
//! their special points: what exists and is stable, not what one run from
//! one start lands on.
//!
//! - [`system`]: the [`system::Hybrid`] systems it works on (modes, guards,
//!   jumps) and the saltation matrix of an event;
//! - [`flow`]: the flow map with its fundamental matrix (variational
//!   equations by DOP853, events located, saltations applied);
//! - [`orbit`]: steady states by (single) shooting with Newton, Floquet
//!   multipliers, stability;
//! - [`margin`]: the distance of a steady state from grazing, lift-off and
//!   stick onset;
//! - [`corrector`]: the pseudo-arclength corrector (Newton, chord), the
//!   tangent, the settings and points of a branch;
//! - [`branch`]: pseudo-arclength continuation with step control;
//! - [`special`]: detection and location of folds, period doublings,
//!   Neimark-Sacker and Hopf points, branch points, tangencies and changes
//!   of the event sequence;
//! - [`rom`]: the reduced-order models as such systems, in the frame turning
//!   with a speed drive;
//! - [`rig`]: the multibody rig's steady states, by shooting on the engine's
//!   own step map in the frame turning with the drive;
//! - [`two_parameter`]: a tangency of an equilibrium (a grazing) continued
//!   in two parameters;
//! - [`seed`]: starting guesses from a state near an attractor;
//! - [`benchmarks`]: the impact oscillator and the Jeffcott rotor, whose
//!   steady states are closed forms (the method's references).

pub mod benchmarks;
pub mod branch;
pub mod corrector;
pub mod flow;
pub mod margin;
pub mod orbit;
pub mod rig;
pub mod rom;
pub mod seed;
pub mod special;
pub mod system;
pub mod two_parameter;
