//! drillsim: drill-string dynamics.
pub mod bench;
pub mod contact;
pub mod eigen;
pub mod params;
pub mod record;
pub mod rig;
pub mod rom;
pub mod run;
pub mod scenario;
pub mod sink;
