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
//! - The closed loop runs with each scenario's own `[maintain]` settings; its rows also say
//!   how long the formation held within the limit ([`LOOP_COLUMNS`]) and why it stopped
//!   holding ([`SweepRow::reason_codes`]).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use crate::control::design::DesignReport;
use crate::dynamics::batch::{PoolError, in_pool};
use crate::forces::attitude::Attitude;
use crate::io::scenario::{MaintainFile, Scenario, ScenarioError, parse_error};
use crate::simulation::formation::{
    Comparison, Formation, Run, RunSpec, Sampling, Strategy, Trajectory, col, compare,
    simulate_runs_sampled,
};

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

/// What a sweep runs for every scenario: a strategy and the sail it flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepStrategy {
    /// No sail.
    NoSail,
    /// The paper's design made at t = 0 and kept.
    Kept,
    /// The paper's design re-run at every node passage.
    Retargeted,
    /// The closed loop with the scenario's `[maintain]` settings and its sail as it is.
    Maintain,
    /// The closed loop with a black sail (reflectivity 0, eq. 7).
    MaintainBlack,
    /// The closed loop with a reflective sail: the scenario's `sail.reflectivity` if it is
    /// > 0, else 1 (a perfect mirror, eq. 6), as the scenario's `maintain.sails`.
    MaintainReflective,
}

impl SweepStrategy {
    /// Every strategy, in the order of their documentation.
    pub const ALL: [SweepStrategy; 6] = [
        SweepStrategy::NoSail,
        SweepStrategy::Kept,
        SweepStrategy::Retargeted,
        SweepStrategy::Maintain,
        SweepStrategy::MaintainBlack,
        SweepStrategy::MaintainReflective,
    ];

    /// The label: the prefix of the strategy's columns.
    pub fn label(self) -> &'static str {
        match self {
            SweepStrategy::NoSail => "no_sail",
            SweepStrategy::Kept => "kept",
            SweepStrategy::Retargeted => "retargeted",
            SweepStrategy::Maintain => "maintain",
            SweepStrategy::MaintainBlack => "maintain_black",
            SweepStrategy::MaintainReflective => "maintain_reflective",
        }
    }

    /// Whether it is the closed loop (its rows carry [`LOOP_COLUMNS`] too).
    pub fn is_loop(self) -> bool {
        matches!(
            self,
            SweepStrategy::Maintain
                | SweepStrategy::MaintainBlack
                | SweepStrategy::MaintainReflective
        )
    }

    /// The run this strategy flies on `scenario` (resolved as `f`).
    ///
    /// # Errors
    /// [`ScenarioError`] for the scenario's `[maintain]` settings, or a closed loop without
    /// `sail.area_to_mass`.
    pub fn run_spec(self, scenario: &Scenario, f: &Formation) -> Result<RunSpec, ScenarioError> {
        let spec = |strategy, sail| RunSpec {
            label: self.label().to_string(),
            strategy,
            sail,
        };
        let lp = || -> Result<Strategy, ScenarioError> {
            if f.sail.area_to_mass.is_none() {
                return Err(ScenarioError::Invalid {
                    field: "sail.area_to_mass".into(),
                    value: "missing".into(),
                    requirement: "the maintain strategy needs the sail's actual A/m0 [m^2/kg]"
                        .into(),
                });
            }
            Ok(Strategy::Maintain(scenario.maintain.settings()?))
        };
        // The reflective and black sails as the scenario's `maintain.sails` defines them.
        let variant = |name: &str| -> Result<f64, ScenarioError> {
            let file = MaintainFile {
                sails: Some(vec![name.to_string()]),
                ..MaintainFile::default()
            };
            Ok(file.sail_variants(f.sail.reflectivity)?[0].1)
        };
        Ok(match self {
            SweepStrategy::NoSail => spec(Strategy::NoSail, f.sail),
            SweepStrategy::Kept => spec(Strategy::Kept, f.sail),
            SweepStrategy::Retargeted => spec(Strategy::Retargeted, f.sail),
            SweepStrategy::Maintain => spec(lp()?, f.sail),
            SweepStrategy::MaintainBlack | SweepStrategy::MaintainReflective => {
                let name = if self == SweepStrategy::MaintainBlack {
                    "black"
                } else {
                    "reflective"
                };
                let mut sail = f.sail;
                sail.reflectivity = variant(name)?;
                spec(lp()?, sail)
            }
        })
    }
}

impl std::fmt::Display for SweepStrategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// An unknown sweep strategy name.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "sweep strategy {0:?} is unknown: use \"no_sail\", \"kept\", \"retargeted\", \"maintain\", \
     \"maintain_black\" or \"maintain_reflective\""
)]
pub struct UnknownStrategy(pub String);

impl std::str::FromStr for SweepStrategy {
    type Err = UnknownStrategy;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        SweepStrategy::ALL
            .into_iter()
            .find(|x| x.label() == s)
            .ok_or_else(|| UnknownStrategy(s.to_string()))
    }
}

/// The limit a closed loop's hold is judged against by default [m] (each component of the
/// equal-time deviation from the first revolution).
pub const DEFAULT_LIMIT_M: f64 = 50.0;

fn default_limit() -> f64 {
    DEFAULT_LIMIT_M
}

/// Sweep settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepOptions {
    /// Worker threads (0: rayon's default, one per core).
    pub threads: usize,
    /// Strategies to run for every scenario (the scenarios' own `simulation.strategies` are
    /// not used by sweeps).
    pub strategies: Vec<SweepStrategy>,
    /// Wall-clock limit of one scenario [s] (None: no limit); a scenario that takes longer
    /// stops within a few milliseconds of it and is a row with the error.
    #[serde(default)]
    pub time_limit: Option<f64>,
    /// The limit on each component of the equal-time deviation from the first revolution
    /// that the closed loop's `held_days` is judged against [m] (default 50).
    #[serde(default = "default_limit")]
    pub limit_m: f64,
    /// Which samples each run computes: [`Sampling::Nodes`] only what the per-period columns
    /// need (the same values, bit for bit), with NaN in the columns that need every sample
    /// (`*_max_deviation`, `first_eclipse`, `first_worse_than_no_sail`) and fewer `n_evals`.
    /// Rows with a closed-loop strategy keep the grid (their hold columns judge every sample).
    #[serde(default)]
    pub sampling: Sampling,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            threads: 0,
            strategies: vec![SweepStrategy::NoSail, SweepStrategy::Kept],
            time_limit: None,
            limit_m: DEFAULT_LIMIT_M,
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

/// Units of [`DESIGN_COLUMNS`] ("0/1": a flag stored as 0.0 or 1.0; "/rev" per orbital
/// revolution).
pub const DESIGN_UNITS: [&str; 14] = [
    "0/1", "m^2/kg", "m/s^2", "rad", "rad", "0/1", "0/1", "rad/rev", "rad/rev", "m/rev", "1/rev",
    "1/rev", "m/rev", "m/rev",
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

/// Units of [`STRATEGY_COLUMNS`] ("/period": per Keplerian period of the chief).
pub const STRATEGY_UNITS: [&str; 14] = [
    "m/period", "m/period", "m/period", "m/period", "m/period", "m/period", "m", "m", "rad/rev",
    "m/rev", "-", "s", "s", "-",
];

/// The closed loop's columns, after its [`STRATEGY_COLUMNS`] (prefixed by its label):
/// - `held_days`: time until a component of the equal-time deviation from the first
///   revolution first exceeds [`SweepOptions::limit_m`], or the duration if it never does;
/// - `max_deviation_m`: the largest component of that deviation over the run;
/// - `first_exceeded_days`: the first exceedance (NaN: never);
/// - `mean_area_to_mass`: the revolution-averaged effective A cos(beta) / m0 flown, averaged
///   over the run; `max_area_to_mass`: the largest effective A cos(beta) / m0 on any arc;
/// - `duty`: the fraction of the run with the sail on (mean of the revolutions');
/// - `plans`: the number of revolutions planned.
pub const LOOP_COLUMNS: [&str; 7] = [
    "held_days",
    "max_deviation_m",
    "first_exceeded_days",
    "mean_area_to_mass",
    "max_area_to_mass",
    "duty",
    "plans",
];

/// Units of [`LOOP_COLUMNS`].
pub const LOOP_UNITS: [&str; 7] = ["days", "m", "days", "m^2/kg", "m^2/kg", "-", "-"];

/// The closed loop's text column (after its numbers): `reason_code`, see
/// [`SweepRow::reason_codes`].
pub const REASON_CODE: &str = "reason_code";

/// `reason_code` of a closed loop that held within the limit for the whole run.
pub const HELD: &str = "held";

/// `reason_code` of a closed loop that exceeded the limit while the planner reported no limit
/// up to then.
pub const NO_LIMIT_REPORTED: &str = "no_limit_reported";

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
/// strategy column (with a closed loop's [`LOOP_COLUMNS`] and `reason_code`), or a grid axis (the derived `dinc_deg` and `radius_m`, or a dotted scenario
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
        && let Ok(s) = strategy.parse::<SweepStrategy>()
    {
        if let Some((_, unit)) = strategy_block(s).find(|(c, _)| *c == column) {
            return unit;
        }
        if s.is_loop() && column == REASON_CODE {
            return "-";
        }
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
    /// Numeric values: [`DESIGN_COLUMNS`], then [`STRATEGY_COLUMNS`] for each strategy,
    /// followed by [`LOOP_COLUMNS`] for a closed loop.
    pub values: Vec<f64>,
    /// One machine-readable reason per closed-loop strategy, in order
    /// ([`SweepRow::text_column_names`]): [`HELD`] when it held for the whole run; else the
    /// planner limit's `code` reported in the most revolutions up to the first exceedance
    /// (`missed:<element>` for a missed target, e.g. `missed:a`; `sail_too_small`, `shadow`,
    /// ...), or [`NO_LIMIT_REPORTED`]; empty for a failed run.
    pub reason_codes: Vec<String>,
    /// Wall time of the scenario [s].
    pub wall_time: f64,
}

fn strategy_block(s: SweepStrategy) -> impl Iterator<Item = (&'static str, &'static str)> {
    let lp: &[&str] = if s.is_loop() { &LOOP_COLUMNS } else { &[] };
    let lu: &[&str] = if s.is_loop() { &LOOP_UNITS } else { &[] };
    STRATEGY_COLUMNS
        .iter()
        .zip(STRATEGY_UNITS.iter())
        .chain(lp.iter().zip(lu.iter()))
        .map(|(c, u)| (*c, *u))
}

impl SweepRow {
    /// The numeric column names for `strategies`.
    pub fn column_names(strategies: &[SweepStrategy]) -> Vec<String> {
        Self::columns(strategies).into_iter().map(|c| c.0).collect()
    }

    /// The numeric columns for `strategies` as (name, unit).
    pub fn columns(strategies: &[SweepStrategy]) -> Vec<(String, &'static str)> {
        let mut out: Vec<(String, &'static str)> = DESIGN_COLUMNS
            .iter()
            .zip(DESIGN_UNITS.iter())
            .map(|(c, u)| ((*c).to_string(), *u))
            .collect();
        for &s in strategies {
            out.extend(strategy_block(s).map(|(c, u)| (format!("{}.{c}", s.label()), u)));
        }
        out
    }

    /// The text column names for `strategies`: `<label>.reason_code` per closed loop.
    pub fn text_column_names(strategies: &[SweepStrategy]) -> Vec<String> {
        strategies
            .iter()
            .filter(|s| s.is_loop())
            .map(|s| format!("{}.{REASON_CODE}", s.label()))
            .collect()
    }
}

/// What a closed-loop row reports beyond the strategy columns: [`LOOP_COLUMNS`] and the
/// reason code, from the run (its trajectory kept) judged against `limit_m` [m].
#[derive(Debug, Clone, PartialEq)]
pub struct Hold {
    /// [`LOOP_COLUMNS`], in order.
    pub values: [f64; 7],
    /// The reason code ([`SweepRow::reason_codes`]).
    pub reason_code: String,
}

/// The limit's code as the planner's serialisation names it, with the element of a missed
/// target (`missed:a`).
fn limit_code(limit: &crate::control::planner::PlanLimit) -> String {
    let v = serde_json::to_value(limit).unwrap_or_default();
    let code = v.get("code").and_then(Value::as_str).unwrap_or("unknown");
    match v.get("channel").and_then(Value::as_str) {
        Some(ch) => format!("{code}:{ch}"),
        None => code.to_string(),
    }
}

/// cos(beta) of an attitude fixed relative to the Sun (None for a normal fixed in the orbital
/// frame, whose beta depends on the orbit).
fn cos_beta(a: &Attitude) -> Option<f64> {
    match *a {
        Attitude::SunTilt { cos_beta } | Attitude::SunCone { cos_beta, .. } => Some(cos_beta),
        #[allow(unreachable_patterns)]
        _ => None,
    }
}

impl Hold {
    /// Judges `run` (a closed loop whose trajectory was kept; `spr` samples per revolution,
    /// `duration` [s] the run's) against `limit_m` [m].
    pub fn of(run: &Run, spr: usize, duration: f64, limit_m: f64) -> Hold {
        const DAY: f64 = 86_400.0;
        let first = run
            .trajectory
            .as_ref()
            .and_then(|t| first_exceeded(t, spr, limit_m));
        let max_dev = run
            .metrics
            .equal_time
            .deviation_envelope
            .iter()
            .flatten()
            .fold(f64::NAN, |m, &x| m.max(x));
        let ev = &run.plan_events;
        let n = ev.len() as f64;
        let mean = |f: &dyn Fn(&crate::control::maintain::PlanEvent) -> f64| {
            if ev.is_empty() {
                0.0
            } else {
                ev.iter().map(f).sum::<f64>() / n
            }
        };
        let peak = ev
            .iter()
            .flat_map(|e| e.arcs.iter())
            .filter(|a| a.area_to_mass > 0.0)
            .filter_map(|a| cos_beta(&a.attitude).map(|c| a.area_to_mass * c))
            .fold(0.0, f64::max);
        let reason_code = match first {
            None => HELD.to_string(),
            Some(t) => {
                // The code reported in the most revolutions up to the first exceedance (each
                // kind once per revolution; ties go to the first seen), and at least the
                // first revolution's.
                let upto = ev.partition_point(|e| e.t <= t).max(1).min(ev.len());
                let mut counts: Vec<(String, usize)> = Vec::new();
                for e in &ev[..upto] {
                    let mut seen: Vec<String> = Vec::new();
                    for code in e.limits.iter().map(limit_code) {
                        if seen.contains(&code) {
                            continue;
                        }
                        match counts.iter_mut().find(|c| c.0 == code) {
                            Some(c) => c.1 += 1,
                            None => counts.push((code.clone(), 1)),
                        }
                        seen.push(code);
                    }
                }
                let best = counts.iter().map(|c| c.1).max().unwrap_or(0);
                counts
                    .into_iter()
                    .find(|c| c.1 == best)
                    .map_or_else(|| NO_LIMIT_REPORTED.to_string(), |c| c.0)
            }
        };
        Hold {
            values: [
                first.unwrap_or(duration) / DAY,
                max_dev,
                first.map_or(f64::NAN, |t| t / DAY),
                mean(&|e| e.mean_effective_area_to_mass),
                peak,
                mean(&|e| e.duty),
                n,
            ],
            reason_code,
        }
    }
}

/// The first sampled time [s] at which a component of the equal-time relative position minus
/// the same sample of the first revolution exceeds `limit_m` [m] in size (None: never).
pub fn first_exceeded(traj: &Trajectory, spr: usize, limit_m: f64) -> Option<f64> {
    (spr..traj.n_rows).find_map(|row| {
        let over = (0..3).any(|k| {
            let d = traj.get(row, col::REL_ET + k) - traj.get(row % spr, col::REL_ET + k);
            d.abs() > limit_m
        });
        over.then(|| traj.get(row, col::T))
    })
}

fn b2f(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

/// The [`DESIGN_COLUMNS`] of a row.
fn design_values(design: &DesignReport) -> [f64; 14] {
    [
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
    ]
}

/// The [`STRATEGY_COLUMNS`] of one run of a row, with the comparison `cmp` of its runs.
fn strategy_values(run: &Run, cmp: &Comparison) -> [f64; 14] {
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
    [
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
    ]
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
    let width = SweepRow::column_names(&opts.strategies).len();
    let n_texts = SweepRow::text_column_names(&opts.strategies).len();
    // A failed row reports its error as the text of its `error` column: the one place where a
    // typed error becomes a message, since the row goes out as a table cell.
    let fail = |e: &dyn std::fmt::Display| SweepRow {
        index,
        error: Some(e.to_string()),
        strategies: labels.clone(),
        values: vec![f64::NAN; width],
        reason_codes: vec![String::new(); n_texts],
        wall_time: started.elapsed().as_secs_f64(),
    };
    let resolved = match scenario.resolve() {
        Ok(r) => r,
        Err(e) => return fail(&e),
    };
    let f = &resolved.formation;
    let design = match f.design() {
        Ok(d) => d,
        Err(e) => return fail(&e),
    };
    let mut values = Vec::with_capacity(width);
    values.extend(design_values(&design));
    let specs: Result<Vec<RunSpec>, ScenarioError> = opts
        .strategies
        .iter()
        .map(|s| s.run_spec(scenario, f))
        .collect();
    let specs = match specs {
        Ok(s) => s,
        Err(e) => {
            let mut row = fail(&e);
            row.values[..DESIGN_COLUMNS.len()].copy_from_slice(&values);
            return row;
        }
    };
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
    // Trajectories are needed only for the "worse than no sail" comparison and the closed
    // loop's first exceedance, and only while this scenario runs.
    // The closed loop's hold columns judge every sample: a row with a loop keeps the grid.
    let sampling = if opts.strategies.iter().any(|s| s.is_loop()) {
        Sampling::Grid
    } else {
        opts.sampling
    };
    let runs: Vec<Run> = match simulate_runs_sampled(f, &specs, sampling, true, &mut progress) {
        Ok(r) => r,
        Err(e) => {
            let msg = match opts.time_limit {
                Some(limit) if timed_out => {
                    format!("time limit of {limit} s per scenario exceeded ({e})")
                }
                _ => e.to_string(),
            };
            let mut row = fail(&msg);
            row.values[..DESIGN_COLUMNS.len()].copy_from_slice(&values);
            return row;
        }
    };
    let cmp = compare(&runs, f.samples_per_rev);
    let mut reason_codes = Vec::with_capacity(n_texts);
    for (run, strategy) in runs.iter().zip(&opts.strategies) {
        values.extend(strategy_values(run, &cmp));
        if strategy.is_loop() {
            let hold = Hold::of(run, f.samples_per_rev, f.duration, opts.limit_m);
            values.extend(hold.values);
            reason_codes.push(hold.reason_code);
        }
    }
    SweepRow {
        index,
        error: None,
        strategies: labels,
        values,
        reason_codes,
        wall_time: started.elapsed().as_secs_f64(),
    }
}

/// The result of a sweep: rows in input order (rows not run because of a cancel are absent:
/// `rows[k].index` tells which scenario each row is).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepResult {
    /// Column names of `values`.
    pub columns: Vec<String>,
    /// Column names of `reason_codes` ([`SweepRow::text_column_names`]).
    pub text_columns: Vec<String>,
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
    /// The hold limit is not a finite positive length.
    #[error("sweep limit_m = {value} is invalid: must be finite and > 0 m")]
    Limit {
        /// The value [m].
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
    if !(opts.limit_m.is_finite() && opts.limit_m > 0.0) {
        return Err(SweepError::Limit {
            value: opts.limit_m,
        });
    }
    let n_texts = SweepRow::text_column_names(&opts.strategies).len();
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
                        values: vec![f64::NAN; SweepRow::column_names(&opts.strategies).len()],
                        reason_codes: vec![String::new(); n_texts],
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
        columns: SweepRow::column_names(&opts.strategies),
        text_columns: SweepRow::text_column_names(&opts.strategies),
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
        assert_eq!(column_unit("maintain.tau_revs"), "revolutions");
        assert_eq!(column_unit("maintain_reflective.held_days"), "days");
        assert_eq!(column_unit("maintain.max_area_to_mass"), "m^2/kg");
        assert_eq!(column_unit("maintain_black.reason_code"), "-");
        assert_eq!(column_unit("maintain_black.et_max_deviation"), "m");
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
