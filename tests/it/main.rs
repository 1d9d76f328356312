//! The integration tests of drillsim, in one test binary (one link of the
//! library with Rapier and Rerun instead of one per file): physics against
//! independent references, the rig, the URDF files, the command line, sweeps,
//! recordings read back with the real Rerun client and shown in its viewer,
//! and the crate's layering.

// The binary's own parser (its definitions and its help pages), so the docs
// test parses what the docs show exactly as `drillsim` does.
#[allow(dead_code)]
#[path = "../../src/bin/drillsim/args.rs"]
mod args;
#[allow(dead_code)]
#[path = "../../src/bin/drillsim/help.rs"]
mod help;
#[allow(dead_code)]
#[path = "../../src/bin/drillsim/judge_args.rs"]
mod judge_args;

mod bifurcation;
mod calibrate;
mod cli;
mod contact_closed_forms;
mod continuation;
mod cross_validation;
mod derivation;
mod docs;
mod exact3_grid;
mod figures;
mod fuzz_inputs;
mod hardening;
mod judge;
mod layers;
mod mechanisms;
mod physics;
mod probe;
mod progress;
mod rapier_rig;
mod rapier_speed;
mod rerun_client;
mod rig_continuation;
mod rolling_contact;
mod signals;
mod support;
mod sweep;
mod tilt;
mod tilt_contact;
mod urdf_files;
mod validation;
mod viewer;
