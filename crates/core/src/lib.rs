//! # sailform-core
//!
//! The pure-Rust core of **sailform**: design and verification of solar-sail control that
//! cancels the J2-induced relative drift of a two-satellite formation, after Zaramenskikh &
//! Ovchinnikov, "Using solar radiation pressure to compensate the effect of Earth's polar
//! oblateness on the relative motion of a satellite formation", Keldysh Institute of Applied
//! Mathematics preprint 2009, No. 5 ("the paper"; equation numbers below are the paper's).
//!
//! ## Conventions
//! - **Units.** SI everywhere inside: metres, seconds, kilograms, radians; the gravitational
//!   parameter `mu` is in m³/s², accelerations in m/s², area-to-mass ratios in m²/kg. Degrees
//!   appear only at the edges (scenario files, the Python CLI and plots), converted once in
//!   [`scenario`].
//! - **Time.** `t` is seconds since the scenario epoch. The analytic Sun ephemeris anchors that
//!   epoch to a Julian date (TT); see [`sun`].
//! - **Frames.** The geocentric frame OY1Y2Y3 (called ECI here) has Y1 towards the vernal
//!   equinox and Y3 along Earth's spin axis. Each satellite's orbital frame (OSC) has X1
//!   transverse, X2 along the orbit normal and X3 radial, exactly as in the paper; see
//!   [`frames`].
//! - **Elements.** The paper's nonsingular elements (Omega, i, p, q = e cos(omega),
//!   k = e sin(omega), u); see [`elements`]. Negative inclinations are allowed, as the paper
//!   uses them.
#![doc(html_no_source)]

//! ## Layout
//! One layer per folder, each importing only from the layers listed before it:
//!
//! | Layer | What it holds |
//! |---|---|
//! | [`environment`] | body and constants, the Sun, Earth's shadow |
//! | [`orbit`] | elements and states, the OSC frame, the mean-osculating map |
//! | [`forces`] | J2 (eq. 3), the sail (eqs. 6-7) and the attitude profile it flies |
//! | [`integrators`] | Runge-Kutta methods, the solver, dense output, roots |
//! | [`dynamics`] | the three forms of the equations of motion (eq. 1 in u and t, Cowell), events |
//! | [`theory`] | per-revolution averages (eqs. 4-5) and quadrature |
//! | [`control`] | the paper's design (eqs. 8-13), the planner, the closed loop, the requirement LP |
//! | [`simulation`] | the formation loop, both views, metrics |
//! | [`io`] | scenario files, sweep grids, the maps drivers |
//!
//! `tests/layers.rs` checks the order. The method behind the code is `docs/method.md` in the
//! repository.

pub mod control;
pub mod dynamics;
pub mod environment;
pub mod forces;
pub mod integrators;
pub mod io;
pub mod orbit;
pub mod simulation;
pub mod theory;

// The flat module paths of earlier releases, kept so that `sailform_core::body::Body`,
// `sailform_core::formation::simulate` and the like still resolve.
pub use control::{design, maintain, planner, requirement};
pub use environment::{body, limits, shadow, sun};
pub use forces as perturbations;
pub use io::{scenario, sweep};
pub use orbit::{elements, frames, mean};
pub use simulation::formation;
pub use theory::averaged;

pub use environment::body::{Body, OBLIQUITY_J2000, OBLIQUITY_PAPER, SOLAR_PRESSURE};
pub use orbit::elements::{ElementsError, KeplerElements, OrbitElements};
pub use orbit::state::State;
