//! Documented bounds on the work and memory one input may ask for, and on what a physical
//! orbit may be.
//!
//! Every bound is checked before any buffer is sized or any loop starts, so that a small file
//! cannot ask for terabytes or for a run without end. The work bounds live in [`Limits`]; a
//! scenario file may raise (or lower) them in its `[limits]` table for a big machine:
//!
//! | field | default | what it bounds |
//! |---|---|---|
//! | `max_revolutions` | 100 000 | duration in revolutions of the chief (about 19 years of a 100-minute orbit) |
//! | `max_samples` | 2 000 000 | sampled rows of one run (revolutions x `samples_per_rev`) |
//! | `max_steps` | 100 000 000 | `integrator.max_steps`, and the steps an `integrator.h_max` implies |
//! | `max_grid_points` | 100 000 | scenarios of a sweep grid, points of a requirement map |
//! | `max_planner_columns` | 20 000 | the planner's LP columns, bins x (1 + tilts x azimuths) |
//! | `max_memory_mb` | 2048 | the estimated memory of a simulation [MiB] |
//!
//! The physical bounds are fixed: an orbit's perigee p / (1 + e) must clear the body's radius
//! by [`MIN_ALTITUDE`] (100 km, below which the atmosphere ends a sail's life within days;
//! Vallado, *Fundamentals of Astrodynamics*, sec. 8.6), and p must stay below
//! [`MAX_P_RADII`] body radii (far beyond that, third-body forces dominate J2 for any planet).

use serde::{Deserialize, Serialize};

/// Smallest altitude of the perigee above the body's equatorial radius [m].
pub const MIN_ALTITUDE: f64 = 100e3;

/// Largest semi-latus rectum p, in body radii.
pub const MAX_P_RADII: f64 = 1000.0;

/// Largest size of a scenario or grid text [bytes] (1 MiB): scenario files are a few kB, and
/// a parser's memory grows with the text.
pub const MAX_TEXT_BYTES: usize = 1 << 20;

/// Largest number of worker threads a sweep or a map may ask for.
pub const MAX_THREADS: usize = 256;

/// Bytes per sampled row of the chief (u, elements and time, Cartesian state).
pub const CHIEF_ROW_BYTES: f64 = 8.0 + 48.0 + 48.0;

/// Bytes per sampled row of one run's trajectory (21 columns of f64), counted twice for the
/// copy a caller may make of it.
pub const RUN_ROW_BYTES: f64 = 2.0 * 21.0 * 8.0;

/// Largest number of rows reserved up front by a buffer; larger runs grow as they go.
pub const MAX_RESERVE_ROWS: usize = 1 << 20;

/// Bounds on the work and memory of one input (see the module doc for the defaults).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Largest duration in revolutions of the chief's osculating orbit at t = 0 [-].
    pub max_revolutions: f64,
    /// Largest number of sampled rows of one run [-].
    pub max_samples: u64,
    /// Largest integrator step budget (`integrator.max_steps`, and the steps implied by
    /// `integrator.h_max`) [-].
    pub max_steps: u64,
    /// Largest number of scenarios of a grid or points of a map [-].
    pub max_grid_points: u64,
    /// Largest number of planner LP columns, bins x (1 + tilts x azimuths) [-].
    pub max_planner_columns: u64,
    /// Largest estimated memory of a simulation [MiB].
    pub max_memory_mb: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_revolutions: 100_000.0,
            max_samples: 2_000_000,
            max_steps: 100_000_000,
            max_grid_points: 100_000,
            max_planner_columns: 20_000,
            max_memory_mb: 2048.0,
        }
    }
}

/// A value beyond a bound: the field, the value and the bound, as text.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("`{field}` = {value} is too large: {requirement}")]
pub struct LimitError {
    /// Dotted path of the field, e.g. `simulation.duration_days`.
    pub field: String,
    /// The value, as text.
    pub value: String,
    /// The bound, and how to raise it.
    pub requirement: String,
}

fn over(field: &str, value: impl std::fmt::Display, requirement: String) -> LimitError {
    LimitError {
        field: field.to_string(),
        value: value.to_string(),
        requirement,
    }
}

/// What a simulation asks for, to check against [`Limits`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSize {
    /// The field that set the duration, e.g. `simulation.duration_days`.
    pub duration_field: &'static str,
    /// The duration as given (in that field's unit).
    pub duration_value: f64,
    /// The duration [s].
    pub duration: f64,
    /// The chief's period [s].
    pub period: f64,
    /// Samples per revolution.
    pub samples_per_rev: usize,
    /// Runs kept at once (each holds a trajectory).
    pub runs: usize,
    /// `integrator.max_steps`.
    pub max_steps: u64,
    /// `integrator.h_max` [rad of u] (0: unlimited).
    pub h_max: f64,
}

impl Limits {
    /// Checks that every bound is a usable number (positive, finite).
    ///
    /// # Errors
    /// [`LimitError`] naming `limits.<field>`.
    pub fn validate(&self) -> Result<(), LimitError> {
        let need = "must be finite and > 0".to_string();
        if !(self.max_revolutions.is_finite() && self.max_revolutions > 0.0) {
            return Err(over("limits.max_revolutions", self.max_revolutions, need));
        }
        if !(self.max_memory_mb.is_finite() && self.max_memory_mb > 0.0) {
            return Err(over("limits.max_memory_mb", self.max_memory_mb, need));
        }
        for (field, v) in [
            ("limits.max_samples", self.max_samples),
            ("limits.max_steps", self.max_steps),
            ("limits.max_grid_points", self.max_grid_points),
            ("limits.max_planner_columns", self.max_planner_columns),
        ] {
            if v == 0 {
                return Err(over(field, v, "must be > 0".into()));
            }
        }
        Ok(())
    }

    /// Checks a simulation's duration, samples, step budget and estimated memory. Only
    /// comparisons of finite floats are made: nothing here can overflow.
    ///
    /// # Errors
    /// [`LimitError`] naming the field that asks too much and the bound.
    pub fn check_run(&self, s: &RunSize) -> Result<(), LimitError> {
        let revs = s.duration / s.period;
        if !(revs.is_finite() && revs <= self.max_revolutions) {
            return Err(over(
                s.duration_field,
                s.duration_value,
                format!(
                    "{revs:.3e} revolutions of the chief (period {:.1} s) exceed \
                     limits.max_revolutions = {}",
                    s.period, self.max_revolutions
                ),
            ));
        }
        // One revolution more for the partial one at each end.
        let rows = (revs + 2.0) * s.samples_per_rev as f64;
        if rows > self.max_samples as f64 {
            return Err(over(
                "simulation.samples_per_rev",
                s.samples_per_rev,
                format!(
                    "{rows:.3e} samples over {revs:.1} revolutions exceed limits.max_samples = {}",
                    self.max_samples
                ),
            ));
        }
        let mb = rows * (CHIEF_ROW_BYTES + RUN_ROW_BYTES * s.runs.max(1) as f64) / 1048576.0;
        if mb > self.max_memory_mb {
            return Err(over(
                "simulation.samples_per_rev",
                s.samples_per_rev,
                format!(
                    "{rows:.3e} samples x {} runs need about {mb:.0} MiB, more than \
                     limits.max_memory_mb = {}",
                    s.runs, self.max_memory_mb
                ),
            ));
        }
        if s.max_steps > self.max_steps {
            return Err(over(
                "integrator.max_steps",
                s.max_steps,
                format!("must be at most limits.max_steps = {}", self.max_steps),
            ));
        }
        if s.h_max > 0.0 {
            let steps = revs * std::f64::consts::TAU / s.h_max;
            let budget = (s.max_steps.min(self.max_steps)) as f64;
            if steps.is_nan() || steps > budget {
                return Err(over(
                    "integrator.h_max",
                    s.h_max,
                    format!(
                        "{revs:.1} revolutions need at least {steps:.3e} steps of h_max, more \
                         than the step budget {budget:.0} (integrator.max_steps, \
                         limits.max_steps)"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks the planner's LP size, bins x (1 + tilts x azimuths) columns.
    ///
    /// # Errors
    /// [`LimitError`] naming `field` (e.g. `maintain.bins`).
    pub fn check_planner(
        &self,
        field: &str,
        bins: usize,
        tilts: usize,
        azimuths: usize,
    ) -> Result<(), LimitError> {
        let cols = bins as f64 * (1.0 + tilts as f64 * azimuths as f64);
        if cols > self.max_planner_columns as f64 {
            return Err(over(
                field,
                format!("{bins} (tilts {tilts}, azimuths {azimuths})"),
                format!(
                    "bins x (1 + tilts x azimuths) = {cols:.0} planner columns exceed \
                     limits.max_planner_columns = {}",
                    self.max_planner_columns
                ),
            ));
        }
        Ok(())
    }

    /// Checks a number of grid or map points, given as the sizes of its axes (their product
    /// is computed without overflow).
    ///
    /// # Errors
    /// [`LimitError`] naming `field`.
    pub fn check_points(&self, field: &str, sizes: &[usize]) -> Result<(), LimitError> {
        let n: f64 = sizes.iter().map(|&s| s as f64).product();
        if n > self.max_grid_points as f64 {
            let dims: Vec<String> = sizes.iter().map(ToString::to_string).collect();
            return Err(over(
                field,
                format!("{n:.0} points ({})", dims.join(" x ")),
                format!(
                    "more than limits.max_grid_points = {}",
                    self.max_grid_points
                ),
            ));
        }
        Ok(())
    }
}

/// Rows to reserve up front for a run of `duration` [s] with `period` [s] and
/// `samples_per_rev`: the expected count, clamped to [0, [`MAX_RESERVE_ROWS`]] (any
/// non-finite or huge value reserves the clamp, so no float-to-capacity conversion can
/// overflow; the buffer grows past it if needed).
pub fn reserve_rows(duration: f64, period: f64, samples_per_rev: usize) -> usize {
    let rows = (duration / period * 1.1 + 2.0) * samples_per_rev as f64;
    if rows.is_finite() && rows >= 0.0 {
        rows.min(MAX_RESERVE_ROWS as f64) as usize
    } else {
        MAX_RESERVE_ROWS
    }
}

/// Checks that an orbit of semi-latus rectum `p` [m] and eccentricity `e` clears a body of
/// radius `radius` [m] by [`MIN_ALTITUDE`] at perigee and that p is below [`MAX_P_RADII`]
/// radii. The error text says what is wrong, with a hint when p reads as kilometres.
///
/// # Errors
/// The requirement as text (the caller names the field).
pub fn check_orbit(p: f64, e: f64, radius: f64) -> Result<(), String> {
    let perigee = p / (1.0 + e);
    let floor = radius + MIN_ALTITUDE;
    if perigee < floor {
        let mut why = format!(
            "the perigee p / (1 + e) = {perigee:.6e} m must clear the body's radius \
             {radius:.0} m by {:.0} km",
            MIN_ALTITUDE / 1e3
        );
        if p * 1000.0 / (1.0 + e) >= floor && p * 1000.0 <= MAX_P_RADII * radius {
            why.push_str(&format!(
                " (did you mean km? p_m is in metres: {p} km = {:e} m)",
                p * 1000.0
            ));
        }
        return Err(why);
    }
    if p > MAX_P_RADII * radius {
        return Err(format!(
            "must be at most {MAX_P_RADII} body radii ({:.3e} m): beyond that J2 is not the \
             perturbation to cancel",
            MAX_P_RADII * radius
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reserve_rows_never_overflows() {
        assert_eq!(reserve_rows(1e308, 6000.0, 100_000), MAX_RESERVE_ROWS);
        assert_eq!(reserve_rows(f64::NAN, 6000.0, 72), MAX_RESERVE_ROWS);
        // (1 revolution x 1.1 + 2) x 72 = 223.2 rows.
        assert_eq!(reserve_rows(6000.0, 6000.0, 72), 223);
    }

    #[test]
    fn orbit_inside_the_body_is_refused_with_a_km_hint() {
        let r = 6_378_136.3;
        assert!(check_orbit(7.4e6, 0.0, r).is_ok());
        assert!(check_orbit(6.0e6, 0.0, r).is_err());
        assert!(
            check_orbit(7400.0, 0.0, r)
                .unwrap_err()
                .contains("did you mean km")
        );
        assert!(
            !check_orbit(1.0, 0.0, r)
                .unwrap_err()
                .contains("did you mean km")
        );
        assert!(check_orbit(1e308, 0.0, r).is_err());
    }
}
