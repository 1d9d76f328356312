//! Rerun recordings: the recording ([`recording`]), the sink that logs one
//! run into it ([`sink`]), the layout ([`blueprint`]) and the destinations
//! ([`target`]).

pub mod blueprint;
pub mod recording;
pub mod sink;
pub mod target;

pub use recording::{entity_part, Recording, APP_ID};
pub use sink::{RerunSink, CHUNK_ROWS, DEFAULT_FRAME_RATE};
