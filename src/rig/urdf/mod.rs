//! The rig's URDF: writer and reader (see [`read`]).

pub mod read;

pub use read::*;
