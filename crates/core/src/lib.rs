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

pub mod averaged;
pub mod body;
pub mod control;
pub mod design;
pub mod dynamics;
pub mod elements;
pub mod formation;
pub mod frames;
pub mod integrators;
pub mod maintain;
pub mod mean;
pub mod perturbations;
pub mod planner;
pub mod requirement;
pub mod scenario;
pub mod shadow;
pub mod states;
pub mod sun;
pub mod sweep;

pub use body::{Body, OBLIQUITY_J2000, OBLIQUITY_PAPER, SOLAR_PRESSURE};
pub use elements::{ElementsError, KeplerElements, OrbitElements, State};
