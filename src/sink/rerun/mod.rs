//! Rerun recordings: the recording and its sink ([`sink`]), the layout
//! ([`blueprint`]) and the destinations ([`target`]).

pub mod blueprint;
pub mod sink;
pub mod target;

pub use sink::*;
