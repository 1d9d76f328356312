//! Sinks that consume the record: CSV samples, the rig's 3-D frames, the JSON
//! summary and Rerun recordings.
//!
//! Files are written to a temporary name beside the target and renamed when
//! complete, so no output is ever left half written; a sink dropped before
//! `finish` (an error, a panic) removes its temporary file.

pub mod atomic;
pub mod csv;
pub mod frames;
pub mod guard;
pub mod rerun;
pub mod summary;

pub use atomic::{write_atomic, AtomicFile};
