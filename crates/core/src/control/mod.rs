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

/// Deterministic pseudo-random numbers, uniform on [-1, 1), for the unit tests' random
/// problems: Knuth's 64-bit linear congruential generator (MMIX multiplier and increment;
/// Knuth, *The Art of Computer Programming*, vol. 2, sec. 3.3.4), the top 53 bits of each
/// state as the mantissa.
#[cfg(test)]
pub(crate) fn test_uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}
