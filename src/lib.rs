//! drillsim: drill-string dynamics.
pub mod contact;
pub mod params;
pub mod record;
pub mod rom;
