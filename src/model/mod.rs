//! Value types of the physics: the lumped parameters and the contact law.

pub mod contact;
pub mod drive;
pub mod params;
