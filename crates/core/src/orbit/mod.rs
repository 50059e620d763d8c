//! Orbits: the paper's nonsingular elements and Cartesian states, the OSC frame, and the
//! first-order J2 map between mean and osculating elements. Above the environment only.

pub mod elements;
pub mod frames;
pub mod mean;
pub mod state;
