//! drillsim: drill-string dynamics of a lab-scale rig (a driven top disc, a
//! slender rod, a bottom disc with an unbalanced mass, and the shell it
//! bumps, rolls and sticks against).
//!
//! ```text
//! scenario.toml --> scenario::Scenario --+--> rom (Lagrangian models, event-located DOP853) --+
//!                                        |                                                   +--> record::Sample stream --> sink (CSV, summary, frames, Rerun)
//! models/*.urdf --> rig (Rig, Chain) ----+--> rapier (multibody + contact hook) -------------+                      \--> analysis (metrics, phase label, spectra)
//!                                             contact (one law for both engines)                                        \--> sweep, validate, plot
//! ```
//!
//! - [`scenario`]: what the user asked for, parsed and checked once.
//! - [`rig`]: the physical rig, its URDF (writer and reader) and the
//!   discretized [`rig::chain::Chain`] the multibody is built from.
//! - [`rom`] and [`rapier`]: the engines; [`contact`]: the law they share.
//! - [`record`]: the one sample type every engine emits, and the [`record::Sink`]
//!   interface; [`sink`]: CSV, summary, frames, Rerun.
//! - [`analysis`], [`sweep`], [`validate`], [`reduce`], [`plot`]: what is
//!   built from records; [`run`]: scenario -> engine -> sinks.
pub mod analysis;
pub mod bench;
pub mod cli;
pub mod eigen;
pub mod model;
pub mod multibody;
pub mod plot;
pub mod progress;
pub mod record;
pub mod reduce;
pub mod rig;
pub mod rom;
pub mod run;
pub mod scenario;
pub mod sink;
pub mod sweep;
pub mod validate;
