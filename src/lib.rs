//! drillsim: drill-string dynamics.
pub mod analysis;
pub mod bench;
pub mod contact;
pub mod eigen;
pub mod params;
pub mod plot;
pub mod rapier;
pub mod record;
pub mod reduce;
pub mod rig;
pub mod rom;
pub mod run;
pub mod scenario;
pub mod sink;
pub mod sweep;
pub mod validate;
