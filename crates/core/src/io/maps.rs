//! Maps of the sail a formation needs: the requirement LP of
//! [`crate::control::requirement`] driven over scenario files, sweep grids, seasons and Sun
//! angles, in parallel, one LP per row and no propagation.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::control::planner::SunPath;
use crate::control::requirement::{
    NodeOnly, Requirement, RequirementError, RequirementInput, RequirementSettings,
    dawn_dusk_formation, requirement, sun_at_normal_angle, sun_on_day,
};
use crate::dynamics::batch::{PoolError, in_pool};
use crate::environment::body::{ASTRONOMICAL_UNIT, Body};
use crate::environment::limits::{LimitError, Limits};
use crate::environment::shadow::ShadowModel;
use crate::environment::sun::{analytic_sun, direction_from_longitude};
use crate::io::scenario::{Scenario, ScenarioError};
use crate::io::sweep::Grid;
use crate::orbit::elements::OrbitElements;

fn invalid(field: &'static str, value: f64, requirement: &'static str) -> MapError {
    crate::control::requirement::invalid(field, value, requirement).into()
}

/// Errors of the maps.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// The requirement LP refused its input or failed.
    #[error(transparent)]
    Requirement(#[from] RequirementError),
    /// A bad scenario or grid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A bound of [`crate::environment::limits`] is exceeded (too many points).
    #[error("map {0}")]
    Limit(#[from] LimitError),
    /// The caller's cancel flag was set.
    #[error("interrupted")]
    Interrupted,
    /// The thread pool could not be started.
    #[error(transparent)]
    Pool(#[from] PoolError),
}

/// The requirement for a scenario at its t = 0, for a sail of reflectivity `reflectivity`
/// (the scenario's own sail reflectivity is not used): its body, shadow model, pressure and
/// Sun (the direction at t = 0 and one chief period later), and its chief and deputy elements
/// taken as mean elements (as the paper's design takes them), the deputy's node regressing at
/// its J2 rate.
///
/// # Errors
/// [`MapError::Scenario`] for a bad scenario, else as [`requirement`].
pub fn requirement_for_scenario(
    scenario: &Scenario,
    reflectivity: f64,
    settings: &RequirementSettings,
) -> Result<Requirement, MapError> {
    Ok(requirement(
        &scenario_input(scenario, reflectivity)?,
        settings,
    )?)
}

/// A grid of dawn-dusk Sun-synchronous formations ([`dawn_dusk_formation`]) over season,
/// radius and inclination difference, for each sail reflectivity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// The central body.
    pub body: Body,
    /// The year whose days `days` count (the analytic Sun's epoch).
    pub year: i32,
    /// Days of the year (1.0 = January 1, 00:00 TT): the season. The node follows the Sun in
    /// a Sun-synchronous orbit, so each day has its own node (LTAN 18:00).
    pub days: Vec<f64>,
    /// Orbit radii [m].
    pub radii: Vec<f64>,
    /// Inclination differences deputy - chief [rad].
    pub dincs: Vec<f64>,
    /// Sail reflectivities eps' (0: black).
    pub reflectivities: Vec<f64>,
    /// Solar radiation pressure at 1 AU [N/m²] (scaled by (1 AU / d)² with the Sun's distance).
    pub pressure: f64,
    /// Shadow model.
    pub shadow: ShadowModel,
    /// LP settings.
    pub settings: RequirementSettings,
    /// Worker threads (0: one per core).
    pub threads: usize,
}

/// Names of the columns of [`MapTable::values`], in order; units in [`MAP_UNITS`].
pub const MAP_COLUMNS: [&str; 17] = [
    "day",
    "radius",
    "dinc",
    "reflectivity",
    "area_to_mass",
    "feasible",
    "reason",
    "sun_normal_angle",
    "shadow_fraction",
    "duty",
    "node_only_area_to_mass",
    "node_only_p_per_rev",
    "node_only_e_per_rev",
    "chief_inc",
    "raan",
    "sun_a",
    "sun_b",
];

/// Units of [`MAP_COLUMNS`] ("code": [`Infeasibility::code`], 0 when feasible).
pub const MAP_UNITS: [&str; 17] = [
    "day", "m", "rad", "-", "m^2/kg", "0/1", "code", "rad", "-", "-", "m^2/kg", "m/rev", "1/rev",
    "rad", "rad", "-", "-",
];

/// The evaluated map: one row per (day, radius, dinc, reflectivity), the last varying
/// fastest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapTable {
    /// Number of rows.
    pub n_rows: usize,
    /// Row-major values, [`MAP_COLUMNS`] wide.
    pub values: Vec<f64>,
}

fn row(
    day: f64,
    radius: f64,
    dinc: f64,
    refl: f64,
    chief: &OrbitElements,
    r: &Requirement,
) -> [f64; 17] {
    let n = r.node_only;
    let pick = |f: fn(&NodeOnly) -> f64| n.as_ref().map_or(f64::NAN, f);
    [
        day,
        radius,
        dinc,
        refl,
        r.area_to_mass,
        if r.feasible() { 1.0 } else { 0.0 },
        r.infeasible.map_or(0.0, |i| f64::from(i.code())),
        r.sun_normal_angle,
        r.shadow_fraction,
        r.duty,
        pick(|n| n.area_to_mass),
        pick(|n| n.p_per_rev),
        pick(|n| n.e_per_rev),
        chief.inc,
        chief.raan,
        r.sun.a,
        r.sun.b,
    ]
}

/// Evaluates `spec` in parallel (one LP per point and sail, no propagation), rows in order
/// and bit-identical for any thread count.
///
/// # Errors
/// [`RequirementError::Invalid`] naming the first bad axis value, or a solver failure.
pub fn map(spec: &MapSpec) -> Result<MapTable, MapError> {
    map_cancellable(spec, &AtomicBool::new(false))
}

/// [`map`], stopping with [`MapError::Interrupted`] soon after `cancel` is set (it is read
/// before each point).
///
/// # Errors
/// As [`map`], and [`MapError::Limit`] for more points than `limits.max_grid_points`.
pub fn map_cancellable(spec: &MapSpec, cancel: &AtomicBool) -> Result<MapTable, MapError> {
    Limits::default().check_points(
        "days x radii x dincs x reflectivities",
        &[
            spec.days.len(),
            spec.radii.len(),
            spec.dincs.len(),
            spec.reflectivities.len(),
        ],
    )?;
    for &d in &spec.days {
        if !d.is_finite() {
            return Err(invalid("days", d, "must be finite [day of year]"));
        }
    }
    for &r in &spec.radii {
        spec.body
            .sun_synchronous_inclination(r, 0.0)
            .map_err(|_| invalid("radii", r, "must allow a Sun-synchronous orbit [m]"))?;
    }
    for &d in &spec.dincs {
        if !(d.is_finite() && d.abs() < 0.1) {
            return Err(invalid(
                "dincs",
                d,
                "must be finite and below 0.1 rad in size",
            ));
        }
    }
    for &e in &spec.reflectivities {
        if !(0.0..=1.0).contains(&e) {
            return Err(invalid("reflectivities", e, "must be in [0, 1]"));
        }
    }
    let threads = spec.threads;
    let (nr, ni, ne) = (
        spec.radii.len(),
        spec.dincs.len(),
        spec.reflectivities.len(),
    );
    let n = spec.days.len() * nr * ni * ne;
    let rows: Result<Result<Vec<[f64; 17]>, MapError>, PoolError> = in_pool(threads, || {
        (0..n)
            .into_par_iter()
            .map(|idx| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(MapError::Interrupted);
                }
                let refl = spec.reflectivities[idx % ne];
                let dinc = spec.dincs[(idx / ne) % ni];
                let radius = spec.radii[(idx / (ne * ni)) % nr];
                let day = spec.days[idx / (ne * ni * nr)];
                let (th, jd) = sun_on_day(spec.year, day);
                let (_, dist) = analytic_sun(jd, 0.0);
                let s0 = direction_from_longitude(th, crate::environment::body::OBLIQUITY_J2000);
                let (chief, deputy) = dawn_dusk_formation(&spec.body, radius, dinc, &s0)?;
                let period = spec.body.period(radius);
                let s1 = direction_from_longitude(
                    analytic_sun(jd, period).0,
                    crate::environment::body::OBLIQUITY_J2000,
                );
                let au_d = ASTRONOMICAL_UNIT / dist;
                let inp = RequirementInput::new(
                    spec.body,
                    chief,
                    deputy,
                    SunPath { start: s0, end: s1 },
                    spec.pressure * au_d * au_d,
                    refl,
                    spec.shadow,
                );
                let r = requirement(&inp, &spec.settings)?;
                Ok(row(day, radius, dinc, refl, &chief, &r))
            })
            .collect()
    });
    let rows = rows??;
    Ok(MapTable {
        n_rows: rows.len(),
        values: rows.into_iter().flatten().collect(),
    })
}

/// The requirement of the formation of `base` with the Sun moved to each angle of `angles`
/// [rad] from the deputy's orbit normal, towards the in-plane direction at `azimuth` [rad]
/// from the node ([`sun_at_normal_angle`]; a fixed Sun), for each reflectivity of
/// `reflectivities`: rows of [`MAP_COLUMNS`] (day NaN; radius the deputy's p; dinc the
/// inclination difference), angle slowest, evaluated in parallel on `threads` threads (0: one
/// per core).
///
/// # Errors
/// [`RequirementError::Invalid`] for a non-finite angle or azimuth or a bad reflectivity, else
/// as [`requirement`].
pub fn sun_angle_curve(
    base: &RequirementInput,
    angles: &[f64],
    azimuth: f64,
    reflectivities: &[f64],
    settings: &RequirementSettings,
    threads: usize,
) -> Result<MapTable, MapError> {
    sun_angle_curve_cancellable(
        base,
        angles,
        azimuth,
        reflectivities,
        settings,
        threads,
        &AtomicBool::new(false),
    )
}

/// [`sun_angle_curve`], stopping with [`MapError::Interrupted`] soon after `cancel` is set.
///
/// # Errors
/// As [`sun_angle_curve`].
pub fn sun_angle_curve_cancellable(
    base: &RequirementInput,
    angles: &[f64],
    azimuth: f64,
    reflectivities: &[f64],
    settings: &RequirementSettings,
    threads: usize,
    cancel: &AtomicBool,
) -> Result<MapTable, MapError> {
    Limits::default().check_points(
        "angles x reflectivities",
        &[angles.len(), reflectivities.len()],
    )?;
    for &a in angles {
        if !a.is_finite() {
            return Err(invalid("angles", a, "must be finite [rad]"));
        }
    }
    if !azimuth.is_finite() {
        return Err(invalid("azimuth", azimuth, "must be finite [rad]"));
    }
    for &e in reflectivities {
        if !(0.0..=1.0).contains(&e) {
            return Err(invalid("reflectivities", e, "must be in [0, 1]"));
        }
    }
    let ne = reflectivities.len();
    let d = &base.deputy;
    let rows: Result<Result<Vec<[f64; 17]>, MapError>, PoolError> = in_pool(threads, || {
        (0..angles.len() * ne)
            .into_par_iter()
            .map(|idx| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(MapError::Interrupted);
                }
                let refl = reflectivities[idx % ne];
                let s = sun_at_normal_angle(d.raan, d.inc, angles[idx / ne], azimuth);
                let inp = RequirementInput {
                    sun: SunPath::fixed(s),
                    reflectivity: refl,
                    ..*base
                };
                let r = requirement(&inp, settings)?;
                let dinc = d.inc - base.chief.inc;
                Ok(row(f64::NAN, d.p, dinc, refl, &base.chief, &r))
            })
            .collect()
    });
    let rows = rows??;
    Ok(MapTable {
        n_rows: rows.len(),
        values: rows.into_iter().flatten().collect(),
    })
}

/// The [`RequirementInput`] of a scenario at t = 0 (see [`requirement_for_scenario`]) for a
/// sail of reflectivity `reflectivity`.
///
/// # Errors
/// [`MapError::Scenario`] for a bad scenario.
pub fn scenario_input(
    scenario: &Scenario,
    reflectivity: f64,
) -> Result<RequirementInput, MapError> {
    let f = scenario.resolve()?.formation;
    let inp0 = f.design_input(0.0, &f.chief, &f.deputy);
    let period = f.env.body.period(f.chief.a());
    let sun = SunPath {
        start: inp0.sun_dir,
        end: f.env.sun.direction(period),
    };
    Ok(RequirementInput::new(
        f.env.body,
        f.chief,
        f.deputy,
        sun,
        inp0.pressure,
        reflectivity,
        f.env.shadow,
    ))
}

/// The requirement for every scenario of a sweep grid ([`Grid::scenarios`], e.g. axes
/// `dinc_deg`, `radius_m`, `sun.longitude_deg`) and every reflectivity of `reflectivities`,
/// each as [`requirement_for_scenario`]: rows of [`MAP_COLUMNS`] (day NaN; radius the
/// deputy's p; dinc the inclination difference), scenario slowest, in parallel on `threads`
/// threads (0: one per core). No propagation: one LP per row.
///
/// # Errors
/// [`MapError::Scenario`] for a bad grid, else as [`requirement`].
pub fn grid(
    grid: &Grid,
    reflectivities: &[f64],
    settings: &RequirementSettings,
    threads: usize,
) -> Result<MapTable, MapError> {
    grid_cancellable(
        grid,
        reflectivities,
        settings,
        threads,
        &AtomicBool::new(false),
    )
}

/// [`grid`], stopping with [`MapError::Interrupted`] soon after `cancel` is set.
///
/// # Errors
/// As [`grid`].
pub fn grid_cancellable(
    grid: &Grid,
    reflectivities: &[f64],
    settings: &RequirementSettings,
    threads: usize,
    cancel: &AtomicBool,
) -> Result<MapTable, MapError> {
    grid.base
        .limits
        .check_points("axes x reflectivities", &[grid.len(), reflectivities.len()])?;
    for &e in reflectivities {
        if !(0.0..=1.0).contains(&e) {
            return Err(invalid("reflectivities", e, "must be in [0, 1]"));
        }
    }
    let scenarios = grid.scenarios()?;
    let ne = reflectivities.len();
    let rows: Result<Result<Vec<[f64; 17]>, MapError>, PoolError> = in_pool(threads, || {
        (0..scenarios.len() * ne)
            .into_par_iter()
            .map(|idx| {
                if cancel.load(Ordering::Relaxed) {
                    return Err(MapError::Interrupted);
                }
                let inp = scenario_input(&scenarios[idx / ne], reflectivities[idx % ne])?;
                let r = requirement(&inp, settings)?;
                let (c, d) = (&inp.chief, &inp.deputy);
                Ok(row(f64::NAN, d.p, d.inc - c.inc, inp.reflectivity, c, &r))
            })
            .collect()
    });
    let rows = rows??;
    Ok(MapTable {
        n_rows: rows.len(),
        values: rows.into_iter().flatten().collect(),
    })
}
