//! Choosing the sail's profile: the paper's design (eqs. 8-13), the planner, the closed loop,
//! the requirement LP, and the [`Policy`] the simulation asks at each node passage. Above the
//! dynamics and the averaged theory; below the simulation.

pub mod design;
mod fractions;
pub mod horizon;
pub mod maintain;
pub mod planner;
pub mod policy;
pub mod requirement;
mod simplex;
mod sizing;
pub mod slew;

// The profile types live with the forces that fly them; re-exported here, where the code
// that chooses a profile is, for the public paths `sailform_core::control::ArcSchedule` etc.
pub use crate::forces::attitude::{
    Arc, ArcSchedule, Attitude, NoSail, SailCommand, SailControl, ScheduleError, Segment,
};

pub use policy::{ControlError, Policy, Strategy};
