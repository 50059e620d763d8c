//! The formation simulation: both satellites integrated, sampled in both views (equal time and
//! equal u), and measured. It asks a [`crate::control::Policy`] for each revolution's profile and
//! names no design, planner or observer.

pub mod attitude;
pub mod formation;
pub mod states;
