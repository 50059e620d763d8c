//! Perturbing forces: one [`Perturbation`] trait, one force per file, and the sail's attitude
//! profile ([`attitude`]) they act with.
//!
//! A force returns its acceleration in ECI ([`Perturbation::acceleration`]); the Gauss forms
//! use its OSC components (F1, F2, F3) from [`Perturbation::acceleration_osc`], which by
//! default rotates the ECI vector and which J2 overrides with the paper's eq. (3) directly.
//! Both read a [`Context`] built once per right-hand-side evaluation.

pub mod attitude;
mod j2;
mod sail;

pub use attitude::{
    Arc, ArcSchedule, Attitude, NoSail, Pointing, SailCommand, SailControl, ScheduleError, Segment,
    SlewPiece, SlewedSchedule, great_circle, sun_cone_frame,
};

pub use j2::{
    J2, j2_acceleration_eci, j2_acceleration_osc, j2_acceleration_osc_trig, j2_potential,
};
pub use sail::{Sail, SailSpec, sail_acceleration};

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// What force models may read; built once per right-hand-side evaluation. SI units, ECI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Context {
    /// Time since the epoch [s].
    pub t: f64,
    /// Satellite position [m].
    pub r: Vector3<f64>,
    /// Satellite velocity [m/s].
    pub v: Vector3<f64>,
    /// Unit vector towards the Sun, S.
    pub sun_dir: Vector3<f64>,
    /// Solar radiation pressure at the satellite [N/m²] (P at 1 AU scaled by (1 AU / d)²).
    pub pressure: f64,
    /// Illumination factor in [0, 1] from the shadow model.
    pub illumination: f64,
    /// The sail's commanded area and attitude (zero area when off or when there is no sail).
    pub sail: SailCommand,
}

/// The orbital geometry the Gauss forms already know: the OSC matrix (rows X1, X2, X3), the
/// radius r [m], the inclination i and the argument of latitude u [rad].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OscGeometry {
    /// Rows X1, X2, X3 of the paper's OSC matrix.
    pub osc: Matrix3<f64>,
    /// Radius [m].
    pub r: f64,
    /// Inclination [rad].
    pub inc: f64,
    /// Argument of latitude [rad].
    pub u: f64,
}

/// A perturbing acceleration.
pub trait Perturbation {
    /// Acceleration in ECI [m/s²].
    fn acceleration(&self, ctx: &Context) -> Vector3<f64>;

    /// Acceleration components (F1 transverse, F2 normal, F3 radial) in OSC [m/s²].
    fn acceleration_osc(&self, ctx: &Context, geo: &OscGeometry) -> Vector3<f64> {
        geo.osc * self.acceleration(ctx)
    }
}

/// The registered forces, read straight from a scenario (`kind = "j2"` / `"sail"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Force {
    /// The J2 zonal harmonic (eq. 3).
    J2(J2),
    /// Radiation pressure on the flat sail (eq. 6-7).
    Sail(Sail),
}

impl Perturbation for Force {
    fn acceleration(&self, ctx: &Context) -> Vector3<f64> {
        match self {
            Force::J2(f) => f.acceleration(ctx),
            Force::Sail(f) => f.acceleration(ctx),
        }
    }

    fn acceleration_osc(&self, ctx: &Context, geo: &OscGeometry) -> Vector3<f64> {
        match self {
            Force::J2(f) => f.acceleration_osc(ctx, geo),
            Force::Sail(f) => f.acceleration_osc(ctx, geo),
        }
    }
}
