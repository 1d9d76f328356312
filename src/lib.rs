//! drillsim: drill-string dynamics of a lab-scale rig (a driven top disc, a
//! slender rod, a bottom disc with an unbalanced mass, and the shell it
//! bumps, rolls and sticks against).
//!
//! ```text
//! scenario.toml --> scenario::parse --> run::prepare (URDF, reduce) --> Scenario --+--> rom (Lagrangians, hybrid modes, events, DOP853) --+
//! models/*.urdf --> rig (Rig, Chain, urdf) ------------------------------------------+--> multibody (Rapier + contact hook) --------------+
//!                   model (params, contact law, drive): the value types both engines share                                                 |
//!                                                                                                                                          v
//!                   record::Sample stream --> sinks (sink: CSV, summary, frames, Rerun; plot) and analyses (analysis: metrics, phase label)
//!                                             \--> run (run_into, run_to_dir, run_many) --> sweep --> validate, bench --> cli --> main.rs
//! ```
//!
//! The modules in layers, lowest first (a module imports only from its own
//! layer and the ones below; `tests/it/layers.rs` checks it, and that the
//! files have no import cycle):
//!
//! 1. [`model`]: the lumped parameters, the contact law, the drive;
//!    [`exit`]: the exit codes by class; [`interrupt`]: the stop request of
//!    SIGINT/SIGTERM; [`fsio`]: the bounded reader of every file read.
//! 2. [`record`]: the one sample type every engine emits, the [`record::Sink`]
//!    interface, run statistics and the output schedule.
//! 3. [`analysis`] (pure functions of records) and [`rig`] (the physical
//!    rig, its URDF writer and reader, the discretized [`rig::chain::Chain`]).
//! 4. [`rom`] and [`multibody`]: the two engines; [`continuation`]: the
//!    steady states of their hybrid systems, with stability, continued in a
//!    parameter.
//! 5. [`sink`]: CSV, summary, frames, Rerun recordings (and the one atomic writer);
//!    [`progress`]: progress on stderr (a bar on a terminal, plain lines otherwise), a sink too.
//! 6. [`scenario`]: scenario files, parsed (only) and checked, one module per table.
//! 7. [`plot`], [`reduce`] (ROM identification on the multibody, the impact
//!    test), [`eigen`].
//! 8. [`run`]: prepare a scenario (read its URDF, identify its ROM) and run
//!    it into sinks; `drillsim run`'s loop.
//! 9. [`sweep`]: grids of runs, parallel, resumable, with their figures.
//!    [`bifurcation`]: `drillsim continue`, a scenario's steady states
//!    continued in one of its keys, with their tables and diagram.
//! 10. [`validate`], [`bench`] and [`calibrate`]: the checks, the timings and
//!     the calibration of a rig on declared observations; [`judge`]: a
//!     sweep's verdicts on the experiment's observations.
//! 11. [`cli`]: the work of each subcommand (`src/bin/drillsim/` holds the clap
//!     definitions and dispatches to it).
#![deny(missing_docs)]

pub mod analysis;
pub mod bench;
pub mod bifurcation;
pub mod calibrate;
pub mod cli;
pub mod continuation;
pub mod eigen;
pub mod exit;
pub mod fsio;
pub mod interrupt;
pub mod judge;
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
