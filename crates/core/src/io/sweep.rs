//! Parameter sweeps: many scenarios, one row of metrics each, run in parallel with rayon.
//!
//! - Scenarios come as a list, or as a [`Grid`] of axes over the fields of a base scenario
//!   (the cartesian product, the last axis varying fastest).
//! - Each row holds the design report's numbers, the averaged predictions, the integrated
//!   metrics of every strategy in both views, and the wall time.
//! - Results are bit-identical whatever the thread count, and in input order: each scenario
//!   is computed independently and rows are collected by index.
//! - A failing scenario gives a row with its error and does not stop the others.
//! - Trajectories are not kept, so memory grows with the number of scenarios only.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use crate::dynamics::batch::{PoolError, in_pool};
use crate::io::scenario::{Scenario, ScenarioError, parse_error};
use crate::simulation::formation::{Run, Sampling, Strategy, compare, simulate_all_sampled};

/// One axis of a grid: a scenario field (dotted path as in the file, e.g. `deputy.inc_deg`)
/// and its values. Derived axes: `radius_m` sets both `chief.p_m` and `deputy.p_m`;
/// `dinc_deg` sets `deputy.inc_deg` = `chief.inc_deg` + value (after the other axes).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The field's dotted path.
    pub field: String,
    /// Its values, in the field's unit.
    pub values: Vec<f64>,
}

/// A grid of scenarios over a base scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// The base scenario.
    pub base: Scenario,
    /// The axes.
    pub axes: Vec<Axis>,
}

fn set_path(v: &mut Value, path: &str, x: f64) -> Result<(), ScenarioError> {
    let bad = |why: &str| ScenarioError::Invalid {
        field: path.into(),
        value: x.to_string(),
        requirement: why.to_string(),
    };
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for (j, p) in parts.iter().enumerate() {
        let obj = cur
            .as_object_mut()
            .ok_or_else(|| bad("is not a field of the scenario"))?;
        if j + 1 == parts.len() {
            // Whole numbers go in as integers, so that integer fields (samples_per_rev,
            // maintain.bins) can be swept too; float fields read integers as well.
            let num = if x.fract() == 0.0 && x.abs() < 9.0e15 {
                serde_json::Number::from(x as i64)
            } else {
                serde_json::Number::from_f64(x).ok_or_else(|| bad("must be finite"))?
            };
            obj.insert((*p).to_string(), Value::Number(num));
            return Ok(());
        }
        cur = obj
            .entry((*p).to_string())
            .or_insert_with(|| Value::Object(Default::default()));
    }
    Ok(())
}

fn get_path(v: &Value, path: &str) -> Option<f64> {
    path.split('.')
        .try_fold(v, |cur, p| cur.get(p))
        .and_then(Value::as_f64)
}

/// The axis fields that set the Sun's longitude, and so clear `sun.from_13a` in
/// [`Grid::scenarios`].
pub const SUN_LONGITUDES: [&str; 2] = ["sun.longitude_deg", "sun.longitude0_deg"];

impl Grid {
    /// Number of scenarios.
    pub fn len(&self) -> usize {
        self.axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
            .unwrap_or(usize::MAX)
    }

    /// Whether the grid is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The scenarios of the grid, last axis fastest. Each is checked by parsing it back, so
    /// that an unknown field or a wrong type is an error naming it.
    ///
    /// # Errors
    /// [`ScenarioError`] for an axis that is not a scenario field.
    pub fn scenarios(&self) -> Result<Vec<Scenario>, ScenarioError> {
        let sizes: Vec<usize> = self.axes.iter().map(|a| a.values.len()).collect();
        self.base.limits.check_points("axes", &sizes)?;
        let mut base =
            serde_json::to_value(&self.base).map_err(|e| parse_error("grid", String::new(), e))?;
        // A Sun longitude and (13a) are exclusive in a scenario, and the paper's base takes th
        // from (13a): an axis over the longitude means "this longitude, not (13a)'s".
        if self
            .axes
            .iter()
            .any(|a| SUN_LONGITUDES.contains(&a.field.as_str()))
            && let Some(sun) = base.get_mut("sun").and_then(Value::as_object_mut)
        {
            sun.insert("from_13a".into(), Value::Null);
        }
        let n = self.len();
        let mut out = Vec::with_capacity(n);
        for idx in 0..n {
            let mut v = base.clone();
            let mut rem = idx;
            let mut picks = vec![0.0; self.axes.len()];
            for (k, axis) in self.axes.iter().enumerate().rev() {
                let m = axis.values.len();
                picks[k] = axis.values[rem % m];
                rem /= m;
            }
            let mut dinc = None;
            for (axis, &x) in self.axes.iter().zip(&picks) {
                match axis.field.as_str() {
                    "radius_m" => {
                        set_path(&mut v, "chief.p_m", x)?;
                        set_path(&mut v, "deputy.p_m", x)?;
                    }
                    "dinc_deg" => dinc = Some(x),
                    field => set_path(&mut v, field, x)?,
                }
            }
            if let Some(d) = dinc {
                let ci = get_path(&v, "chief.inc_deg").unwrap_or(0.0);
                set_path(&mut v, "deputy.inc_deg", ci + d)?;
            }
            let s: Scenario = serde_path_to_error::deserialize(v).map_err(|e| {
                parse_error(
                    &format!("grid point {idx}"),
                    e.path().to_string(),
                    e.into_inner(),
                )
            })?;
            out.push(s);
        }
        Ok(out)
    }
}

/// Sweep settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepOptions {
    /// Worker threads (0: rayon's default, one per core).
    pub threads: usize,
    /// Strategies to run for every scenario (the scenarios' own `simulation.strategies` are
    /// not used by sweeps).
    pub strategies: Vec<Strategy>,
    /// Wall-clock limit of one scenario [s] (None: no limit); a scenario that takes longer
    /// stops within a few milliseconds of it and is a row with the error.
    #[serde(default)]
    pub time_limit: Option<f64>,
    /// Which samples each run computes: [`Sampling::Nodes`] only what the per-period columns
    /// need (the same values, bit for bit), with NaN in the columns that need every sample
    /// (`*_max_deviation`, `first_eclipse`, `first_worse_than_no_sail`) and fewer `n_evals`.
    #[serde(default)]
    pub sampling: Sampling,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            threads: 0,
            strategies: vec![Strategy::NoSail, Strategy::Kept],
            time_limit: None,
            sampling: Sampling::Grid,
        }
    }
}

/// Names of the numeric columns of a [`SweepRow`] ([`SweepRow::values`]), in order. The
/// strategy columns are repeated per strategy with its label as prefix
/// (`no_sail.et_along_per_rev`, ...).
pub const DESIGN_COLUMNS: [&str; 14] = [
    "feasible",
    "required_area_to_mass",
    "sail_acceleration",
    "on_arc_start",
    "sun_normal_angle",
    "shadow_free",
    "sail_suffices",
    "pred_no_sail_raan_per_rev",
    "pred_with_sail_raan_per_rev",
    "pred_sail_p_per_rev",
    "pred_sail_q_per_rev",
    "pred_sail_k_per_rev",
    "pred_et_along_per_rev",
    "pred_eu_along_no_sail_per_rev",
];

/// Per-strategy columns (prefixed by the strategy label).
pub const STRATEGY_COLUMNS: [&str; 14] = [
    "et_along_per_rev",
    "et_cross_per_rev",
    "et_radial_per_rev",
    "eu_along_per_rev",
    "eu_cross_per_rev",
    "eu_radial_per_rev",
    "et_max_deviation",
    "eu_max_deviation",
    "raan_drift_per_rev",
    "p_drift_per_rev",
    "raan_ratio",
    "first_eclipse",
    "first_worse_than_no_sail",
    "n_evals",
];

/// Units of [`DESIGN_COLUMNS`], in order (SI and radians; "/rev" per orbital revolution,
/// "0/1" a flag).
pub const DESIGN_UNITS: [&str; 14] = [
    "0/1", "m^2/kg", "m/s^2", "rad", "rad", "0/1", "0/1", "rad/rev", "rad/rev", "m/rev", "1/rev",
    "1/rev", "m/rev", "m/rev",
];

/// Units of [`STRATEGY_COLUMNS`], in order ("/period" per Keplerian period of the chief).
pub const STRATEGY_UNITS: [&str; 14] = [
    "m/period", "m/period", "m/period", "m/period", "m/period", "m/period", "m", "m", "rad/rev",
    "m/rev", "-", "s", "s", "-",
];

/// Units of grid axes named by their field's suffix, first match wins.
const AXIS_SUFFIX_UNITS: [(&str, &str); 9] = [
    ("_deg_per_day", "deg/day"),
    ("_deg_per_rev", "deg/rev"),
    ("_deg", "deg"),
    ("_days", "days"),
    ("_periods", "periods"),
    ("_revs", "revolutions"),
    ("_jd", "days"),
    ("_m", "m"),
    ("_s", "s"),
];

/// Units of grid axes whose field name does not carry one.
const AXIS_FIELD_UNITS: [(&str, &str); 5] = [
    ("area_to_mass", "m^2/kg"),
    ("solar_pressure", "N/m^2"),
    ("mu", "m^3/s^2"),
    ("radius", "m"),
    ("usage_weight", "m^2"),
];

/// The unit of a sweep column: a design column, `wall_time` [s], `<strategy>.<column>` for a
/// strategy column, or a grid axis (the derived `dinc_deg` and `radius_m`, or a dotted scenario
/// field, whose unit is in its name, `deputy.inc_deg`: deg, or known, `sail.area_to_mass`:
/// m^2/kg); `"-"` when dimensionless or unknown.
pub fn column_unit(name: &str) -> &'static str {
    if let Some(k) = DESIGN_COLUMNS.iter().position(|c| *c == name) {
        return DESIGN_UNITS[k];
    }
    if name == "wall_time" {
        return "s";
    }
    if let Some((strategy, column)) = name.split_once('.')
        && ["no_sail", "kept", "retargeted", "schedule", "maintain"].contains(&strategy)
        && let Some(k) = STRATEGY_COLUMNS.iter().position(|c| *c == column)
    {
        return STRATEGY_UNITS[k];
    }
    let field = name.rsplit('.').next().unwrap_or(name);
    if let Some((_, unit)) = AXIS_FIELD_UNITS.iter().find(|(f, _)| *f == field) {
        return unit;
    }
    AXIS_SUFFIX_UNITS
        .iter()
        .find(|(suffix, _)| field.ends_with(suffix))
        .map_or("-", |(_, unit)| unit)
}

/// One row of a sweep.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepRow {
    /// Index of the scenario in the input.
    pub index: usize,
    /// The error, if the scenario failed (its numbers are then NaN).
    pub error: Option<String>,
    /// Strategy labels, in the order of `values`' strategy blocks.
    pub strategies: Vec<String>,
    /// Numeric values: [`DESIGN_COLUMNS`], then [`STRATEGY_COLUMNS`] for each strategy.
    pub values: Vec<f64>,
    /// Wall time of the scenario [s].
    pub wall_time: f64,
}

impl SweepRow {
    /// The column names for `strategies`.
    pub fn column_names(strategies: &[String]) -> Vec<String> {
        let mut names: Vec<String> = DESIGN_COLUMNS.iter().map(|s| s.to_string()).collect();
        for s in strategies {
            names.extend(STRATEGY_COLUMNS.iter().map(|c| format!("{s}.{c}")));
        }
        names
    }
}

fn b2f(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

fn run_one(
    index: usize,
    scenario: &Scenario,
    opts: &SweepOptions,
    cancel: &AtomicBool,
) -> SweepRow {
    let started = Instant::now();
    let labels: Vec<String> = opts
        .strategies
        .iter()
        .map(|s| s.label().to_string())
        .collect();
    let width = DESIGN_COLUMNS.len() + labels.len() * STRATEGY_COLUMNS.len();
    let fail = |e: String| SweepRow {
        index,
        error: Some(e),
        strategies: labels.clone(),
        values: vec![f64::NAN; width],
        wall_time: started.elapsed().as_secs_f64(),
    };
    let resolved = match scenario.resolve() {
        Ok(r) => r,
        Err(e) => return fail(e.to_string()),
    };
    let f = &resolved.formation;
    let design = match f.design() {
        Ok(d) => d,
        Err(e) => return fail(e.to_string()),
    };
    let mut values = Vec::with_capacity(width);
    values.extend([
        b2f(design.feasible),
        design.required_area_to_mass,
        design.sail_acceleration,
        design.on_arc[0],
        design.conditions.sun_normal_angle,
        b2f(design.shadow_free),
        design.sail_suffices.map_or(f64::NAN, b2f),
        design.drift_no_sail.raan,
        design.drift_with_sail.raan,
        design.drift_sail.p,
        design.drift_sail.q,
        design.drift_sail.k,
        design.along_track_equal_time_per_rev,
        design.along_track_equal_u_no_sail_per_rev,
    ]);
    let mut timed_out = false;
    let mut progress = |_: f64| {
        if cancel.load(Ordering::Relaxed) {
            return false;
        }
        match opts.time_limit {
            Some(limit) if started.elapsed().as_secs_f64() > limit => {
                timed_out = true;
                false
            }
            _ => true,
        }
    };
    // Trajectories are needed only for the "worse than no sail" comparison, and only while
    // this scenario runs.
    let runs: Vec<Run> =
        match simulate_all_sampled(f, &opts.strategies, opts.sampling, true, &mut progress) {
            Ok(r) => r,
            Err(e) => {
                let msg = match opts.time_limit {
                    Some(limit) if timed_out => {
                        format!("time limit of {limit} s per scenario exceeded ({e})")
                    }
                    _ => e.to_string(),
                };
                let mut row = fail(msg);
                row.values[..DESIGN_COLUMNS.len()].copy_from_slice(&values);
                return row;
            }
        };
    let cmp = compare(&runs, f.samples_per_rev);
    for run in &runs {
        let m = &run.metrics;
        let ratio = if run.strategy == "no_sail" {
            cmp.j2_raan_ratio
        } else {
            cmp.sail_raan_ratio
                .iter()
                .find(|(s, _)| *s == run.strategy)
                .and_then(|x| x.1)
        };
        let worse = cmp
            .first_worse_than_no_sail
            .iter()
            .find(|(s, _)| *s == run.strategy)
            .and_then(|x| x.1);
        values.extend([
            m.equal_time.mean_change_per_period[0],
            m.equal_time.mean_change_per_period[1],
            m.equal_time.mean_change_per_period[2],
            m.equal_u.mean_change_per_period[0],
            m.equal_u.mean_change_per_period[1],
            m.equal_u.mean_change_per_period[2],
            m.equal_time.max_deviation,
            m.equal_u.max_deviation,
            m.raan_drift_per_rev,
            m.element_diff_change_per_rev[2],
            ratio.unwrap_or(f64::NAN),
            m.first_eclipse.unwrap_or(f64::NAN),
            worse.unwrap_or(f64::NAN),
            (m.chief_stats.n_evals + m.deputy_stats.n_evals) as f64,
        ]);
    }
    SweepRow {
        index,
        error: None,
        strategies: labels,
        values,
        wall_time: started.elapsed().as_secs_f64(),
    }
}

/// The result of a sweep: rows in input order (rows not run because of a cancel are absent:
/// `rows[k].index` tells which scenario each row is).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// Column names of `values`.
    pub columns: Vec<String>,
    /// The rows, in input order.
    pub rows: Vec<SweepRow>,
    /// Whether the sweep was cancelled before all rows finished.
    pub cancelled: bool,
}

/// Errors of [`sweep`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// The thread pool could not be built.
    #[error(transparent)]
    Pool(#[from] PoolError),
    /// The time limit is not a finite positive number of seconds.
    #[error("sweep time_limit = {value} is invalid: must be finite and > 0 s")]
    TimeLimit {
        /// The value [s].
        value: f64,
    },
}

/// Runs `scenarios` in parallel. `done` counts finished scenarios (for progress bars);
/// setting `cancel` stops promptly: running scenarios stop at their next revolution, and
/// the rows finished so far are returned.
///
/// # Errors
/// [`SweepError::Pool`] if the pool cannot be created. Scenario failures are rows.
pub fn sweep(
    scenarios: &[Scenario],
    opts: &SweepOptions,
    done: &AtomicUsize,
    cancel: &AtomicBool,
) -> Result<SweepResult, SweepError> {
    // More threads than scenarios only cost memory (in_pool caps them at MAX_THREADS).
    let threads = match opts.threads {
        0 => 0,
        n => n.min(scenarios.len().max(1)),
    };
    if let Some(limit) = opts.time_limit
        && !(limit.is_finite() && limit > 0.0)
    {
        return Err(SweepError::TimeLimit { value: limit });
    }
    let labels: Vec<String> = opts
        .strategies
        .iter()
        .map(|s| s.label().to_string())
        .collect();
    let rows: Vec<Option<SweepRow>> = in_pool(threads, || {
        scenarios
            .par_iter()
            .enumerate()
            .map(|(i, s)| {
                if cancel.load(Ordering::Relaxed) {
                    return None;
                }
                // A panic is a bug; as a last defence it becomes this row's error and the
                // other rows are kept.
                let row = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    run_one(i, s, opts, cancel)
                }))
                .unwrap_or_else(|payload| {
                    let msg = payload
                        .downcast_ref::<&str>()
                        .map(|m| (*m).to_string())
                        .or_else(|| payload.downcast_ref::<String>().cloned())
                        .unwrap_or_default();
                    SweepRow {
                        index: i,
                        error: Some(format!(
                            "internal error in sailform-core (a bug: please report this \
                             scenario): {msg}"
                        )),
                        strategies: labels.clone(),
                        values: vec![f64::NAN; SweepRow::column_names(&labels).len()],
                        wall_time: 0.0,
                    }
                });
                if cancel.load(Ordering::Relaxed)
                    && row
                        .error
                        .as_deref()
                        .is_some_and(|e| e.starts_with("interrupted"))
                {
                    return None;
                }
                done.fetch_add(1, Ordering::Relaxed);
                Some(row)
            })
            .collect()
    })?;
    let cancelled = rows.iter().any(Option::is_none);
    Ok(SweepResult {
        columns: SweepRow::column_names(&labels),
        rows: rows.into_iter().flatten().collect(),
        cancelled,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_units_follow_the_names() {
        // The units the row's definition gives (SweepRow::values): the design's A/m0 in
        // m^2/kg, drifts per period in metres, times in seconds, axes from their field names.
        assert_eq!(column_unit("required_area_to_mass"), "m^2/kg");
        assert_eq!(column_unit("kept.et_along_per_rev"), "m/period");
        assert_eq!(column_unit("no_sail.first_eclipse"), "s");
        assert_eq!(column_unit("wall_time"), "s");
        assert_eq!(column_unit("deputy.inc_deg"), "deg");
        assert_eq!(column_unit("sun.rate_deg_per_day"), "deg/day");
        assert_eq!(column_unit("sail.area_to_mass"), "m^2/kg");
        assert_eq!(column_unit("radius_m"), "m");
        assert_eq!(column_unit("bogus.et_along_per_rev"), "-");
        assert_eq!(column_unit("maintain.tilts"), "-");
    }

    #[test]
    fn grid_expands_last_axis_fastest_with_derived_axes() {
        let g = Grid {
            base: Scenario::paper(),
            axes: vec![
                Axis {
                    field: "radius_m".into(),
                    values: vec![7.0e6, 7.5e6],
                },
                Axis {
                    field: "dinc_deg".into(),
                    values: vec![0.05, 0.1, 0.2],
                },
            ],
        };
        let s = g.scenarios().unwrap();
        assert_eq!(s.len(), 6);
        assert_eq!(s[0].chief.p_m, 7.0e6);
        assert_eq!(s[0].deputy.p_m, 7.0e6);
        assert!((s[2].deputy.inc_deg - (-69.9 + 0.2)).abs() < 1e-12);
        assert_eq!(s[3].chief.p_m, 7.5e6);
        let bad = Grid {
            axes: vec![Axis {
                field: "chief.bogus".into(),
                values: vec![1.0],
            }],
            ..g
        };
        assert!(bad.scenarios().unwrap_err().to_string().contains("bogus"));
    }
}
