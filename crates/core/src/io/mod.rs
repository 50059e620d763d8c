//! The edges of the crate: scenario files (the only place degrees are accepted), sweep grids
//! and the maps drivers. At the top: nothing below imports from here.

pub mod maps;
pub mod scenario;
pub mod sweep;
