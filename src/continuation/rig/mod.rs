//! The multibody rig's steady states, seen from the drive: the synchronous
//! whirl (free, or sliding on the wall) as a fixed point of the rig's step
//! map and the rolling backward whirl as a periodic orbit, by shooting on
//! Rapier's fixed-step map itself, with their multipliers, continued in a
//! parameter.
//!
//! Under a speed drive the rig is symmetric about the shell's axis (gravity
//! along it, the pre-bend turning with the drive), and Rapier's reduced
//! coordinates of the rod's ball joints are relative to their parent link
//! (the rotation vector of each joint, its angular rate in the parent's
//! joint frame): with the drive's own angle and rate left out they *are* the
//! coordinates in the frame turning with the drive ([`DriveFrame`]). A
//! synchronous whirl is constant there; a rolling backward whirl is periodic
//! with the period of the whirl seen from the drive.
//!
//! The map is the engine's (no model of the rig's equations is made): the
//! fixed point `Phi(z) = z` of `steps` steps of the rig's own `dt`, or for
//! an orbit of `steps` steps of `T / steps` with the period `T` unknown and a
//! phase condition. Each evaluation starts a fresh [`RigSim`] (so that no
//! solver warm start is carried from one evaluation to the next: every
//! column of a Jacobian starts alike), and the Jacobian is by forward
//! differences, its columns in parallel (the same numbers for any thread
//! count). The multipliers are the eigenvalues of `dPhi/dz`: for an
//! equilibrium those of `exp(A h steps)`, whose moduli below one are the
//! engine's damping, numerical damping included (a verdict that moves with
//! `spring_implicitness` or `dt` is the engine's, not the rig's: compare
//! two settings before trusting it).
//!
//! - [`map`]: the rig at a parameter value ([`RigModel`]), its state in
//!   the drive frame ([`DriveFrame`]) and one evaluation of the map
//!   ([`flow`]) with what it does ([`RigObserved`]);
//! - [`branch`]: the shooting problem, its corrector and the branch
//!   ([`continue_rig`], [`RigSteady`], [`RigSettings`]).

pub mod branch;
pub mod map;

pub use branch::{continue_rig, RigBranch, RigSettings, RigSteady};
pub use map::{flow, DriveFrame, RigFamily, RigKind, RigModel, RigObserved};
