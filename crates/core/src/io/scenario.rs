//! Scenarios as files: serde types read from TOML or JSON, in degrees and named units, turned
//! into the core's SI/radian types by [`Scenario::resolve`]. This is the only module that
//! accepts degrees.
//!
//! Unknown fields are refused with an error that names the field. See
//! `scenarios/paper-2009.toml` for a commented example; every field is listed in the types
//! below with its unit.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::control::design::longitudes_from_13a;
use crate::control::maintain::MaintainSettings;
use crate::control::planner::PlanError;
use crate::dynamics::Environment;
use crate::environment::body::{Body, OBLIQUITY_J2000, OBLIQUITY_PAPER, SOLAR_PRESSURE};
use crate::environment::limits::{LimitError, Limits};
use crate::environment::shadow::ShadowModel;
use crate::environment::shared_error::Shared;
use crate::environment::sun::{MEAN_SOLAR_RATE, SunModel, julian_date};
use crate::integrators::{IntegrationError, Method, Settings};
use crate::orbit::elements::{ElementsError, OrbitElements, wrap_pi};
use crate::simulation::formation::{Formation, FormationError, RunSpec, SailSpec, Strategy};

const D2R: f64 = PI / 180.0;

/// Largest Sun rate `sun.rate_deg_per_day` in size [deg/day]: one turn a day.
const MAX_SUN_RATE_DEG_PER_DAY: f64 = 360.0;

/// The dotted path of a scenario field, e.g. `chief.inc_deg` or `sun.epoch`: what an error
/// names, and what a front end maps to its own option (a command-line flag) when it set the
/// field itself.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct FieldPath(String);

impl FieldPath {
    /// The path as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for FieldPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<&str> for FieldPath {
    fn from(path: &str) -> Self {
        FieldPath(path.to_owned())
    }
}

impl From<String> for FieldPath {
    fn from(path: String) -> Self {
        FieldPath(path)
    }
}

impl PartialEq<&str> for FieldPath {
    fn eq(&self, other: &&str) -> bool {
        self.0 == *other
    }
}

/// What a parser said about a scenario or grid text that is not valid for its type.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SyntaxError {
    /// serde_json's error (also the one of a grid point read back from its JSON value).
    #[error(transparent)]
    Json(Shared<serde_json::Error>),
    /// The TOML parser's error, on one line: "TOML parse error at line L, column C: <message>".
    #[error("{}", toml_one_line(.0.get()))]
    Toml(Shared<toml::de::Error>),
}

impl From<serde_json::Error> for SyntaxError {
    fn from(e: serde_json::Error) -> Self {
        SyntaxError::Json(Shared::new(e))
    }
}

impl From<toml::de::Error> for SyntaxError {
    fn from(e: toml::de::Error) -> Self {
        SyntaxError::Toml(Shared::new(e))
    }
}

/// A TOML error on one line: its first line ("TOML parse error at line L, column C"), then the
/// message that follows the source snippet (whose lines start with a line number or `|`),
/// possibly on several lines ("in `field`" for nested tables).
fn toml_one_line(e: &toml::de::Error) -> String {
    let full = e.to_string();
    let head = full.lines().next().unwrap_or("TOML parse error").trim();
    let body: Vec<&str> = full
        .lines()
        .skip(1)
        .map(str::trim)
        .filter(|l| {
            !l.is_empty()
                && !l.starts_with('|')
                && !l
                    .split_once(" |")
                    .is_some_and(|(n, _)| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()))
        })
        .collect();
    format!("{head}: {}", body.join(", "))
}

/// Errors of scenario parsing and resolution. Messages name the field and the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The text is not valid TOML/JSON for a scenario or grid (unknown field, wrong type, ...).
    #[error("scenario: {}{}", context_prefix(.what), with_path(.path, .source))]
    Parse {
        /// What was read when it is not a scenario file: `grid`, `grid point 3`; empty for a
        /// scenario.
        what: String,
        /// Dotted path of the field the parser stopped at (`.` or empty for the root).
        path: String,
        /// The parser's error.
        source: SyntaxError,
    },
    /// The text is longer than [`crate::environment::limits::MAX_TEXT_BYTES`].
    #[error(
        "scenario: {what} text is {bytes} bytes, more than the {limit} bytes a scenario or grid \
         may have"
    )]
    TooLarge {
        /// What the text is (`scenario`, `grid`).
        what: String,
        /// Its length [bytes].
        bytes: usize,
        /// The limit [bytes].
        limit: usize,
    },
    /// A satellite's elements cannot be an orbit (equatorial, p <= 0, not elliptic).
    #[error("scenario field `{field}` = {value} is invalid: {source}")]
    Elements {
        /// Dotted path of the field, e.g. `chief.inc_deg`.
        field: FieldPath,
        /// The value, as text.
        value: String,
        /// What is wrong with the elements.
        source: ElementsError,
    },
    /// The planner's settings are refused for a reason other than one field's value.
    #[error("scenario field `maintain` is invalid: {0}")]
    Planner(PlanError),
    /// The integrator's settings are refused for a reason other than one field's value.
    #[error("scenario field `integrator` is invalid: {0}")]
    Integrator(IntegrationError),
    /// The resolved formation is refused (sizes beyond what a run may hold).
    #[error("scenario: {0}")]
    Formation(#[from] FormationError),
    /// A value is out of range.
    #[error("scenario field `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// Dotted path of the field, e.g. `chief.inc_deg`.
        field: FieldPath,
        /// The value, as text.
        value: String,
        /// What it must satisfy.
        requirement: String,
    },
}

impl ScenarioError {
    /// The field the error is about, when it names one (a value out of range, or the field a
    /// parser stopped at).
    pub fn field(&self) -> Option<FieldPath> {
        match self {
            ScenarioError::Invalid { field, .. } | ScenarioError::Elements { field, .. } => {
                Some(field.clone())
            }
            ScenarioError::Parse { path, .. } if !(path.is_empty() || path == ".") => {
                Some(path.as_str().into())
            }
            _ => None,
        }
    }
}

fn context_prefix(what: &str) -> String {
    if what.is_empty() {
        String::new()
    } else {
        format!("{what}: ")
    }
}

impl From<LimitError> for ScenarioError {
    fn from(e: LimitError) -> Self {
        ScenarioError::Invalid {
            field: e.field.into(),
            value: e.value,
            requirement: e.requirement,
        }
    }
}

fn invalid(field: &str, value: impl std::fmt::Display, requirement: &str) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        value: value.to_string(),
        requirement: requirement.to_string(),
    }
}

/// A parse error of `what` (empty for a scenario) at `path`.
pub(crate) fn parse_error(
    what: &str,
    path: String,
    source: impl Into<SyntaxError>,
) -> ScenarioError {
    ScenarioError::Parse {
        what: what.to_owned(),
        path,
        source: source.into(),
    }
}

/// The central body; omitted fields take [`Body::EARTH`]'s values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct BodyFile {
    /// Gravitational parameter [m³/s²].
    pub mu: Option<f64>,
    /// Equatorial radius [m].
    pub radius: Option<f64>,
    /// J2 [-].
    pub j2: Option<f64>,
}

/// Which obliquity to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ObliquityChoice {
    /// 23° 27' (the paper).
    #[default]
    Paper,
    /// 23.4392911° (J2000).
    J2000,
}

/// The Sun model in a file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case", deny_unknown_fields)]
pub enum SunFile {
    /// Fixed ecliptic longitude (the paper). Give `longitude_deg`, or `from_13a` = 0 or 1 to take
    /// th from (13a) for the deputy's node (branch 1 is branch 0 + 180°).
    Fixed {
        /// Ecliptic longitude [deg].
        longitude_deg: Option<f64>,
        /// Branch of (13a) to take th from.
        from_13a: Option<u8>,
        /// Obliquity choice (default: the paper's).
        #[serde(default)]
        obliquity: ObliquityChoice,
        /// Obliquity [deg], overriding `obliquity`.
        obliquity_deg: Option<f64>,
    },
    /// th(t) = th0 + rate t.
    MeanMotion {
        /// th0 [deg].
        longitude0_deg: Option<f64>,
        /// Branch of (13a) to take th0 from.
        from_13a: Option<u8>,
        /// Rate [deg/day] (default: the mean solar rate, 0.98565 deg/day).
        rate_deg_per_day: Option<f64>,
        /// Obliquity choice (default: the paper's).
        #[serde(default)]
        obliquity: ObliquityChoice,
        /// Obliquity [deg], overriding `obliquity`.
        obliquity_deg: Option<f64>,
    },
    /// Montenbruck & Gill's analytic ephemeris from an epoch (Julian date, TT).
    Analytic {
        /// Epoch as "YYYY-MM-DDTHH:MM:SS": TT by default (the paper's ephemeris time), UTC
        /// with a trailing `Z` or ` UTC` (converted to TT with the leap seconds); years
        /// 1800-2200.
        epoch: Option<String>,
        /// Epoch as a Julian date (TT).
        epoch_jd: Option<f64>,
    },
}

/// The shadow model in a file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct ShadowFile {
    /// `none`, `cylindrical` or `conical`.
    #[serde(default)]
    pub model: ShadowModel,
}

/// One satellite's osculating elements at t = 0, in degrees and metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SatelliteFile {
    /// Longitude of the ascending node [deg].
    pub raan_deg: f64,
    /// Inclination [deg]; negative values as in the paper are allowed.
    pub inc_deg: f64,
    /// Semi-latus rectum p [m] (the orbit radius for a circular orbit).
    pub p_m: f64,
    /// q = e cos(omega) [-].
    #[serde(default)]
    pub q: f64,
    /// k = e sin(omega) [-].
    #[serde(default)]
    pub k: f64,
    /// Argument of latitude [deg].
    #[serde(default)]
    pub u_deg: f64,
}

/// The deputy's sail and the radiation pressure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SailFile {
    /// Specular reflectivity eps' in [0, 1] (0 = black, the paper's eq. 7).
    #[serde(default)]
    pub reflectivity: f64,
    /// The sail's actual area-to-mass ratio A/m0 [m²/kg]; omitted, the design sizes it.
    pub area_to_mass: Option<f64>,
    /// Solar radiation pressure at 1 AU [N/m²] (default 4.56e-6, the paper's).
    #[serde(default = "default_pressure")]
    pub solar_pressure: f64,
}

fn default_pressure() -> f64 {
    SOLAR_PRESSURE
}

impl Default for SailFile {
    fn default() -> Self {
        SailFile {
            reflectivity: 0.0,
            area_to_mass: None,
            solar_pressure: SOLAR_PRESSURE,
        }
    }
}

/// Duration, sampling and strategies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationFile {
    /// Duration in Keplerian periods of the chief's osculating a at t = 0.
    pub duration_periods: Option<f64>,
    /// Duration [days].
    pub duration_days: Option<f64>,
    /// Duration [s].
    pub duration_s: Option<f64>,
    /// Samples per revolution of the chief's u.
    #[serde(default = "default_spr")]
    pub samples_per_rev: usize,
    /// Strategies to run: `no_sail`, `kept`, `retargeted`, `maintain` (the closed loop, set up
    /// by the `[maintain]` table; it needs `sail.area_to_mass`).
    #[serde(default = "default_strategies")]
    pub strategies: Vec<String>,
    /// Whether J2 acts (default true).
    #[serde(default = "default_true")]
    pub j2: bool,
}

fn default_spr() -> usize {
    72
}
fn default_strategies() -> Vec<String> {
    vec!["no_sail".into(), "kept".into()]
}
fn default_true() -> bool {
    true
}

impl Default for SimulationFile {
    fn default() -> Self {
        SimulationFile {
            duration_periods: Some(5.0),
            duration_days: None,
            duration_s: None,
            samples_per_rev: default_spr(),
            strategies: default_strategies(),
            j2: true,
        }
    }
}

/// The closed loop's settings in a file (`[maintain]`, mapping to [`MaintainSettings`] and its
/// [`crate::control::planner::PlannerSettings`]), with degrees at the edge. Every field is optional:
/// omitted ones take [`MaintainSettings::default`]'s values. Used only when
/// `simulation.strategies` lists `maintain`.
///
/// `sails` runs the closed loop once per listed sail in the same comparison, each run
/// labelled `maintain_<sail>`:
/// - `"black"`: reflectivity 0 (eq. 7);
/// - `"reflective"`: the scenario's `sail.reflectivity` if it is > 0, else 1 (a perfect
///   mirror, eq. 6).
///
/// Both keep `sail.area_to_mass`. Omitted, the loop runs once, labelled `maintain`, with the
/// scenario's sail as it is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct MaintainFile {
    /// Equal bins of u per revolution in the planner (default 24).
    pub bins: Option<usize>,
    /// Largest tilt of the sail normal from the Sun direction [deg] (reflective sails;
    /// default 80, [`MaintainSettings::MAX_TILT`]; must be in [0, 90)).
    pub max_tilt_deg: Option<f64>,
    /// Tilt values in (0, max_tilt] besides 0 (reflective sails; default 8,
    /// [`MaintainSettings::TILTS`]).
    pub tilts: Option<usize>,
    /// Azimuths about the Sun direction per tilt (reflective sails; default 8, >= 1).
    pub azimuths: Option<usize>,
    /// Price of sail use in the planner's objective [m² per unit fraction] (default 1e-3).
    pub usage_weight: Option<f64>,
    /// Largest angle through which the sail normal may turn over one revolution, arc to arc
    /// [deg/rev] (default: unlimited; 0 flies a single normal per revolution).
    pub max_slew_deg_per_rev: Option<f64>,
    /// Time constant of the Omega, i, q, k loops [revolutions] (default 15).
    pub tau_revs: Option<f64>,
    /// Time constant of the mean-a loop [revolutions] (default 4).
    pub tau_a_revs: Option<f64>,
    /// Time constant of the along-track loop [revolutions] (default 15).
    pub tau_along_revs: Option<f64>,
    /// Gain of the disturbance observer in [0, 1] (default 0.5; 0 turns it off).
    pub observer_gain: Option<f64>,
    /// Largest angular rate of the sail normal [deg/s] (default 0: instantaneous turns at the
    /// arc edges; at most [`MAX_SLEW_RATE_DEG_S`]).
    pub max_slew_rate_deg_s: Option<f64>,
    /// Revolutions over which the planner counts a miss in a (the weight of a in its
    /// objective, [`crate::control::planner::PlannerSettings::a_weight`]; default as there).
    pub a_horizon_revs: Option<f64>,
    /// Re-initialise the deputy's mean a at t = 0 to match the along-track rates (default
    /// true).
    pub match_along_track: Option<bool>,
    /// Weight in [0, 1] of the sail's along-track displacement within the planned revolution
    /// in the planner's change of a (default 1; 0: the averaged model's change of a alone,
    /// [`MaintainSettings::along_track_weight`]).
    pub along_track_weight: Option<f64>,
    /// Sails to fly the loop with: `"black"`, `"reflective"` (each at most once).
    pub sails: Option<Vec<String>>,
}

/// Largest `maintain.max_slew_rate_deg_s` [deg/s]: a quarter turn in 9 s, faster than any
/// sail's attitude control (a larger value is almost certainly a unit slip).
pub const MAX_SLEW_RATE_DEG_S: f64 = 10.0;

/// The `[maintain]` table, with serde's "unknown field `x`" turned into the dotted
/// "unknown field `maintain.x`".
fn maintain_table<'de, D>(d: D) -> Result<MaintainFile, D::Error>
where
    D: serde::Deserializer<'de>,
{
    MaintainFile::deserialize(d).map_err(|e| {
        let msg = e.to_string();
        let msg = match msg.strip_prefix("unknown field `") {
            Some(rest) => format!("unknown field `maintain.{rest}"),
            None => format!("`maintain`: {msg}"),
        };
        serde::de::Error::custom(msg)
    })
}

impl MaintainFile {
    /// The settings in SI units and radians, each value checked.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field (`maintain.<name>`) and the value.
    pub fn settings(&self) -> Result<MaintainSettings, ScenarioError> {
        let mut m = MaintainSettings::default();
        let p = &mut m.planner;
        p.bins = self.bins.unwrap_or(p.bins);
        if let Some(t) = self.max_tilt_deg {
            p.max_tilt = finite("maintain.max_tilt_deg", t)? * D2R;
        }
        p.tilts = self.tilts.unwrap_or(p.tilts);
        p.azimuths = self.azimuths.unwrap_or(p.azimuths);
        p.usage_weight = self.usage_weight.unwrap_or(p.usage_weight);
        p.a_weight = self.a_horizon_revs.unwrap_or(p.a_weight);
        if let Some(r) = self.max_slew_deg_per_rev {
            p.max_slew = Some(finite("maintain.max_slew_deg_per_rev", r)? * D2R);
        }
        // The planner's own rules, reported with the file's names and units.
        p.validate().map_err(|e| match e {
            PlanError::Invalid {
                field: "max_tilt",
                value,
                requirement: _,
            } => invalid(
                "maintain.max_tilt_deg",
                self.max_tilt_deg.unwrap_or(value.to_degrees()),
                "must be in [0, 90) deg",
            ),
            PlanError::Invalid {
                field: "a_weight",
                value,
                requirement,
            } => invalid("maintain.a_horizon_revs", value, requirement),
            PlanError::Invalid {
                field: "max_slew",
                value,
                requirement: _,
            } => invalid(
                "maintain.max_slew_deg_per_rev",
                self.max_slew_deg_per_rev.unwrap_or(value.to_degrees()),
                "must be finite and >= 0 deg/rev (omit it for no limit)",
            ),
            PlanError::Invalid {
                field,
                value,
                requirement,
            } => invalid(&format!("maintain.{field}"), value, requirement),
            other => ScenarioError::Planner(other),
        })?;
        for (field, value, slot) in [
            ("maintain.tau_revs", self.tau_revs, &mut m.tau_revs),
            ("maintain.tau_a_revs", self.tau_a_revs, &mut m.tau_a_revs),
            (
                "maintain.tau_along_revs",
                self.tau_along_revs,
                &mut m.tau_along_revs,
            ),
        ] {
            if let Some(v) = value {
                if !(v.is_finite() && v > 0.0) {
                    return Err(invalid(field, v, "must be finite and > 0 revolutions"));
                }
                *slot = v;
            }
        }
        if let Some(b) = self.match_along_track {
            m.match_along_track = b;
        }
        if let Some(w) = self.along_track_weight {
            if !(0.0..=1.0).contains(&w) {
                return Err(invalid(
                    "maintain.along_track_weight",
                    w,
                    "must be in [0, 1]",
                ));
            }
            m.along_track_weight = w;
        }
        if let Some(g) = self.observer_gain {
            if !(0.0..=1.0).contains(&g) {
                return Err(invalid("maintain.observer_gain", g, "must be in [0, 1]"));
            }
            m.observer_gain = g;
        }
        if let Some(r) = self.max_slew_rate_deg_s {
            if !(r.is_finite() && (0.0..=MAX_SLEW_RATE_DEG_S).contains(&r)) {
                return Err(invalid(
                    "maintain.max_slew_rate_deg_s",
                    r,
                    "must be finite and in [0, 10] deg/s (0: instantaneous turns)",
                ));
            }
            m.max_slew_rate = r * D2R;
        }
        Ok(m)
    }

    /// The sails to fly the loop with, as (label suffix, reflectivity), from the scenario's
    /// sail reflectivity `scenario_reflectivity`; empty when `sails` is omitted.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] for an unknown, repeated or empty list.
    pub fn sail_variants(
        &self,
        scenario_reflectivity: f64,
    ) -> Result<Vec<(&'static str, f64)>, ScenarioError> {
        let Some(names) = &self.sails else {
            return Ok(Vec::new());
        };
        if names.is_empty() {
            return Err(invalid(
                "maintain.sails",
                "[]",
                "must list at least one of \"black\", \"reflective\" (or be omitted)",
            ));
        }
        let mut out = Vec::with_capacity(names.len());
        for (k, name) in names.iter().enumerate() {
            if names[..k].contains(name) {
                return Err(invalid(
                    "maintain.sails",
                    format!("{name:?}"),
                    "each sail may appear once",
                ));
            }
            out.push(match name.as_str() {
                "black" => ("black", 0.0),
                "reflective" => (
                    "reflective",
                    if scenario_reflectivity > 0.0 {
                        scenario_reflectivity
                    } else {
                        1.0
                    },
                ),
                other => {
                    return Err(invalid(
                        "maintain.sails",
                        format!("{other:?}"),
                        "each must be \"black\" or \"reflective\"",
                    ));
                }
            });
        }
        Ok(out)
    }
}

/// A scenario file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// A name for reports.
    #[serde(default)]
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The central body.
    #[serde(default)]
    pub body: BodyFile,
    /// The Sun.
    pub sun: SunFile,
    /// The shadow model.
    #[serde(default)]
    pub shadow: ShadowFile,
    /// The chief.
    pub chief: SatelliteFile,
    /// The deputy.
    pub deputy: SatelliteFile,
    /// The deputy's sail.
    #[serde(default)]
    pub sail: SailFile,
    /// Duration, sampling, strategies.
    #[serde(default)]
    pub simulation: SimulationFile,
    /// Integrator settings.
    #[serde(default)]
    pub integrator: Settings,
    /// The closed loop (`maintain` strategy).
    #[serde(default, deserialize_with = "maintain_table")]
    pub maintain: MaintainFile,
    /// Bounds on the work and memory this scenario may ask for ([`Limits`]; omitted fields
    /// take the defaults listed in [`crate::environment::limits`]).
    #[serde(default, skip_serializing_if = "is_default_limits")]
    pub limits: Limits,
}

fn is_default_limits(l: &Limits) -> bool {
    *l == Limits::default()
}

/// The paper's case, `scenarios/paper-2009.toml`, embedded.
pub const PAPER_2009_TOML: &str = include_str!("../../../../scenarios/paper-2009.toml");

/// A resolved scenario: SI units and radians.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Resolved {
    /// The scenario's name.
    pub name: String,
    /// The formation.
    pub formation: Formation,
    /// The strategies to run, one per name of `simulation.strategies`.
    pub strategies: Vec<Strategy>,
    /// The runs of the comparison, in order: the strategies, with `maintain` expanded into one
    /// run per sail of `maintain.sails` (labelled `maintain_black`, `maintain_reflective`).
    pub runs: Vec<RunSpec>,
    /// Keplerian period of the chief's osculating orbit at t = 0 [s] ([`Body::period`] of its
    /// a), the unit of `simulation.duration_periods`.
    pub period: f64,
}

/// Years an epoch may lie in: the analytic ephemeris of Montenbruck & Gill (sec. 3.3.2) is
/// a fit to a few centuries about J2000.
pub const EPOCH_YEARS: std::ops::RangeInclusive<i32> = 1800..=2200;

/// Julian dates (TT) of the first and last instants of [`EPOCH_YEARS`].
const EPOCH_JD: (f64, f64) = (2_378_496.5, 2_524_958.5);

/// An epoch "YYYY-MM-DD[THH:MM[:SS[.fff]]]" with an optional time scale: no suffix or ` TT`
/// is Terrestrial Time (the default, as the paper's ephemeris needs), a trailing `Z` or
/// ` UTC` is UTC, converted to TT with the leap seconds (hifitime). The calendar is checked
/// (no February 31), the year must be in [`EPOCH_YEARS`]. Returns the Julian date (TT).
fn parse_epoch(s: &str) -> Result<f64, ScenarioError> {
    use hifitime::{Epoch, TimeScale};
    let bad = |why: &str| {
        invalid(
            "sun.epoch",
            format!("{s:?}"),
            &format!(
                "{why}: give \"YYYY-MM-DDTHH:MM:SS\" (TT), with a trailing Z or \" UTC\" for \
                 UTC, years {}-{}",
                EPOCH_YEARS.start(),
                EPOCH_YEARS.end()
            ),
        )
    };
    let text = s.trim();
    let (text, scale) = if let Some(t) = text.strip_suffix('Z') {
        (t, TimeScale::UTC)
    } else if let Some(t) = text.strip_suffix(" UTC") {
        (t.trim_end(), TimeScale::UTC)
    } else if let Some(t) = text.strip_suffix(" TT") {
        (t.trim_end(), TimeScale::TT)
    } else {
        (text, TimeScale::TT)
    };
    let (date, time) = text.split_once(['T', ' ']).unwrap_or((text, "00:00:00"));
    let d: Vec<&str> = date.split('-').collect();
    let tm: Vec<&str> = time.split(':').collect();
    if d.len() != 3 || tm.is_empty() || tm.len() > 3 {
        return Err(bad("not a date"));
    }
    let num = |x: &str| x.parse::<u32>().map_err(|_| bad("not a date"));
    let year: i32 = d[0].parse().map_err(|_| bad("not a date"))?;
    if !EPOCH_YEARS.contains(&year) {
        return Err(bad("year out of range"));
    }
    let (month, day, hour) = (num(d[1])?, num(d[2])?, num(tm[0])?);
    let minute = tm.get(1).map_or(Ok(0), |x| num(x))?;
    let second: f64 = tm
        .get(2)
        .map_or(Ok(0.0), |x| x.parse())
        .map_err(|_| bad("not a date"))?;
    if !(second.is_finite() && (0.0..61.0).contains(&second)) || month > 12 || day > 31 {
        return Err(bad("not a calendar date"));
    }
    let whole = second.floor();
    let nanos = ((second - whole) * 1e9).round().min(999_999_999.0) as u32;
    let small = |v: u32| u8::try_from(v).map_err(|_| bad("not a calendar date"));
    let epoch = Epoch::maybe_from_gregorian(
        year,
        small(month)?,
        small(day)?,
        small(hour)?,
        small(minute)?,
        whole as u8,
        nanos,
        scale,
    )
    .map_err(|_| bad("not a calendar date"))?;
    Ok(match scale {
        // The Julian date of the calendar fields as they are (the validated numbers).
        TimeScale::TT => julian_date(year, month, day, hour, minute, second),
        _ => epoch.to_jde_tt_days(),
    })
}

/// Refuses a text longer than [`crate::environment::limits::MAX_TEXT_BYTES`] before parsing it.
fn check_size(what: &str, text: &str) -> Result<(), ScenarioError> {
    let limit = crate::environment::limits::MAX_TEXT_BYTES;
    if text.len() > limit {
        return Err(ScenarioError::TooLarge {
            what: what.to_owned(),
            bytes: text.len(),
            limit,
        });
    }
    Ok(())
}

/// A parse error's message with the field path in front (`field `chief.inc_deg`: ...`),
/// unless the path is the root or the message already names it.
fn with_path(path: &str, msg: impl std::fmt::Display) -> String {
    let msg = msg.to_string();
    if path.is_empty() || path == "." || msg.contains(&format!("`{path}`")) {
        msg
    } else {
        format!("field `{path}`: {msg}")
    }
}

/// Parses JSON text of any serde type (a scenario, a grid) with the field path in the error
/// and the size limit of [`crate::environment::limits::MAX_TEXT_BYTES`]; `what` names it in
/// messages (empty for a scenario).
///
/// # Errors
/// [`ScenarioError::Parse`] naming `what`, the field path and the JSON error.
pub fn parse_json<T: serde::de::DeserializeOwned>(
    what: &str,
    text: &str,
) -> Result<T, ScenarioError> {
    check_size(if what.is_empty() { "scenario" } else { what }, text)?;
    let mut de = serde_json::Deserializer::from_str(text);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        parse_error(what, path, e.into_inner())
    })?;
    de.end().map_err(|e| parse_error(what, String::new(), e))?;
    Ok(value)
}

fn finite(field: &str, v: f64) -> Result<f64, ScenarioError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, v, "must be finite"))
    }
}

impl Scenario {
    /// Parses TOML text.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] with the TOML error (it names unknown fields and the line).
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        check_size("scenario", text)?;
        let path_err = |e: serde_path_to_error::Error<toml::de::Error>| {
            let path = e.path().to_string();
            (path, e.into_inner())
        };
        toml::Deserializer::parse(text)
            .map_err(|e| (String::from("."), e))
            .and_then(|de| serde_path_to_error::deserialize(de).map_err(path_err))
            .map_err(|(path, e)| parse_error("", path, e))
    }

    /// Parses JSON text.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] with the JSON error.
    pub fn from_json_str(text: &str) -> Result<Self, ScenarioError> {
        parse_json("", text)
    }

    /// The paper's case (the embedded `scenarios/paper-2009.toml`).
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_2009_TOML).expect("the embedded paper scenario parses")
    }

    /// Serialises to JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a scenario serialises")
    }

    fn elements(&self, which: &str, s: &SatelliteFile) -> Result<OrbitElements, ScenarioError> {
        let f = |name: &str, v: f64| finite(&format!("{which}.{name}"), v);
        let el = OrbitElements {
            raan: f("raan_deg", s.raan_deg)? * D2R,
            inc: f("inc_deg", s.inc_deg)? * D2R,
            p: f("p_m", s.p_m)?,
            q: f("q", s.q)?,
            k: f("k", s.k)?,
            u: f("u_deg", s.u_deg)? * D2R,
        };
        el.validate().map_err(|source| {
            let (field, value) = match source {
                ElementsError::Equatorial { .. } => ("inc_deg", s.inc_deg.to_string()),
                ElementsError::NonPositive { .. } => ("p_m", s.p_m.to_string()),
                ElementsError::NotElliptic { value, .. } => ("q, k", format!("e = {value}")),
                _ => ("elements", String::new()),
            };
            ScenarioError::Elements {
                field: format!("{which}.{field}").into(),
                value,
                source,
            }
        })?;
        Ok(el)
    }

    /// The central body, omitted constants taken from [`Body::EARTH`].
    fn body(&self) -> Result<Body, ScenarioError> {
        let b = &self.body;
        let body = Body {
            mu: b.mu.unwrap_or(Body::EARTH.mu),
            radius: b.radius.unwrap_or(Body::EARTH.radius),
            j2: b.j2.unwrap_or(Body::EARTH.j2),
        };
        body.validate().map_err(|e| match e {
            crate::environment::body::BodyError::Invalid {
                field,
                value,
                requirement,
            } => invalid(&format!("body.{field}"), value, requirement),
        })?;
        Ok(body)
    }

    /// The chief's and the deputy's elements, each a bound orbit above the body's surface,
    /// both inclinations of one sign.
    fn orbits(&self, body: &Body) -> Result<(OrbitElements, OrbitElements), ScenarioError> {
        let chief = self.elements("chief", &self.chief)?;
        let deputy = self.elements("deputy", &self.deputy)?;
        for (which, s, el) in [
            ("chief", &self.chief, &chief),
            ("deputy", &self.deputy, &deputy),
        ] {
            crate::environment::limits::check_orbit(el.p, el.e(), body.radius)
                .map_err(|why| invalid(&format!("{which}.p_m"), s.p_m, &why))?;
        }
        if (wrap_pi(chief.inc) < 0.0) != (wrap_pi(deputy.inc) < 0.0) {
            return Err(invalid(
                "deputy.inc_deg",
                self.deputy.inc_deg,
                &format!(
                    "must have the sign of chief.inc_deg = {} (both orbits in the same \
                     representation: negate the inclination and add 180 deg to raan_deg, \
                     as the paper does)",
                    self.chief.inc_deg
                ),
            ));
        }
        Ok((chief, deputy))
    }

    /// Checks the integrator's settings, naming the field.
    fn check_integrator(&self) -> Result<(), ScenarioError> {
        self.integrator.validate().map_err(|e| match e {
            IntegrationError::InvalidSettings { field, value } => invalid(
                &format!("integrator.{field}"),
                value,
                match field {
                    "rtol" => "must be finite and >= 2.2e-15 (10 x the unit round-off)",
                    "atol" => "must be finite and > 0",
                    "max_steps" => "must be >= 1",
                    _ => "steps must be finite and >= 0",
                },
            ),
            other => ScenarioError::Integrator(other),
        })?;
        if self.integrator.method == Method::Rk4 && self.integrator.h_init <= 0.0 {
            return Err(invalid(
                "integrator.h_init",
                self.integrator.h_init,
                "RK4 needs a fixed step h_init > 0 [rad]",
            ));
        }
        Ok(())
    }

    /// Resolves to SI/radian core types, checking every value.
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] naming the field.
    pub fn resolve(&self) -> Result<Resolved, ScenarioError> {
        let body = self.body()?;
        self.limits.validate()?;
        let (chief, deputy) = self.orbits(&body)?;
        let sun = self.sun.resolve(deputy.raan)?;
        let s = &self.sail;
        s.validate()?;
        let sim = &self.simulation;
        let period = body.period(chief.a());
        let duration = sim.duration(period)?;
        if !(4..=100_000).contains(&sim.samples_per_rev) {
            return Err(invalid(
                "simulation.samples_per_rev",
                sim.samples_per_rev,
                "must be in [4, 100000]",
            ));
        }
        let strategies = sim.strategies(&self.maintain)?;
        self.check_integrator()?;
        // Before anything is sized from them: the work and memory the scenario asks for
        // (each maintain sail is a run of its own).
        let n_runs = sim.strategies.len() + self.maintain.sails.as_ref().map_or(0, Vec::len);
        self.limits
            .check_run(&crate::environment::limits::RunSize {
                duration_field: duration.field,
                duration_value: duration.value,
                duration: duration.seconds,
                period,
                samples_per_rev: sim.samples_per_rev,
                runs: n_runs,
                max_steps: self.integrator.max_steps,
                h_max: self.integrator.h_max,
            })?;
        let formation = Formation {
            env: Environment {
                body,
                sun,
                shadow: self.shadow.model,
                solar_pressure: s.solar_pressure,
            },
            chief,
            deputy,
            sail: SailSpec {
                reflectivity: s.reflectivity,
                area_to_mass: s.area_to_mass,
            },
            j2: sim.j2,
            duration: duration.seconds,
            samples_per_rev: sim.samples_per_rev,
            integrator: self.integrator,
        };
        formation.validate()?;
        // Checked even when the loop does not run, so that a typo does not wait for the day
        // the strategy is switched on.
        let settings = self.maintain.settings()?;
        self.limits.check_planner(
            "maintain.bins",
            settings.planner.bins,
            settings.planner.tilts,
            settings.planner.azimuths,
        )?;
        let runs = self.runs(&strategies, &formation.sail, &settings)?;
        Ok(Resolved {
            name: self.name.clone(),
            formation,
            strategies,
            runs,
            period,
        })
    }

    /// The runs of the comparison: one per strategy, with `maintain` expanded into one run
    /// per sail of `maintain.sails`.
    fn runs(
        &self,
        strategies: &[Strategy],
        sail: &SailSpec,
        settings: &MaintainSettings,
    ) -> Result<Vec<RunSpec>, ScenarioError> {
        let variants = self.maintain.sail_variants(sail.reflectivity)?;
        let mut runs = Vec::with_capacity(strategies.len() + variants.len());
        for strategy in strategies {
            if let Strategy::Maintain(_) = strategy {
                if sail.area_to_mass.is_none() {
                    return Err(invalid(
                        "sail.area_to_mass",
                        "missing",
                        "the maintain strategy needs the sail's actual A/m0 [m^2/kg]",
                    ));
                }
                if variants.is_empty() {
                    runs.push(RunSpec {
                        label: "maintain".into(),
                        strategy: Strategy::Maintain(*settings),
                        sail: *sail,
                    });
                }
                for (name, reflectivity) in &variants {
                    runs.push(RunSpec {
                        label: format!("maintain_{name}"),
                        strategy: Strategy::Maintain(*settings),
                        sail: SailSpec {
                            reflectivity: *reflectivity,
                            ..*sail
                        },
                    });
                }
            } else {
                runs.push(RunSpec {
                    label: strategy.label().into(),
                    strategy: strategy.clone(),
                    sail: *sail,
                });
            }
        }
        Ok(runs)
    }
}

/// An obliquity: `deg` if given, else the one `choice` names.
fn obliquity(choice: ObliquityChoice, deg: Option<f64>) -> Result<f64, ScenarioError> {
    match deg {
        Some(d) => Ok(finite("sun.obliquity_deg", d)? * D2R),
        None => Ok(match choice {
            ObliquityChoice::Paper => OBLIQUITY_PAPER,
            ObliquityChoice::J2000 => OBLIQUITY_J2000,
        }),
    }
}

/// A Sun longitude [rad]: `deg` (the field `field`), or branch `branch` of (13a) for the
/// deputy's node `deputy_raan` [rad] and the obliquity `eps` [rad]; exactly one of the two.
fn longitude(
    field: &str,
    deg: Option<f64>,
    branch: Option<u8>,
    deputy_raan: f64,
    eps: f64,
) -> Result<f64, ScenarioError> {
    match (deg, branch) {
        (Some(d), None) => Ok(finite(field, d)? * D2R),
        (None, Some(k)) if k <= 1 => Ok(longitudes_from_13a(deputy_raan, eps)[k as usize]),
        (None, Some(k)) => Err(invalid("sun.from_13a", k, "must be 0 or 1")),
        _ => Err(invalid(
            field,
            "missing",
            "give exactly one of it and `sun.from_13a`",
        )),
    }
}

impl SunFile {
    /// The Sun model, a longitude from (13a) taken for the deputy's node `deputy_raan` [rad].
    fn resolve(&self, deputy_raan: f64) -> Result<SunModel, ScenarioError> {
        Ok(match self {
            SunFile::Fixed {
                longitude_deg,
                from_13a,
                obliquity: choice,
                obliquity_deg,
            } => {
                let eps = obliquity(*choice, *obliquity_deg)?;
                SunModel::Fixed {
                    longitude: longitude(
                        "sun.longitude_deg",
                        *longitude_deg,
                        *from_13a,
                        deputy_raan,
                        eps,
                    )?,
                    obliquity: eps,
                }
            }
            SunFile::MeanMotion {
                longitude0_deg,
                from_13a,
                rate_deg_per_day,
                obliquity: choice,
                obliquity_deg,
            } => {
                let eps = obliquity(*choice, *obliquity_deg)?;
                let rate = match rate_deg_per_day {
                    Some(r) if r.abs() > MAX_SUN_RATE_DEG_PER_DAY => {
                        return Err(invalid(
                            "sun.rate_deg_per_day",
                            r,
                            "must be at most 360 deg/day in size (the mean rate is 0.98565)",
                        ));
                    }
                    Some(r) => finite("sun.rate_deg_per_day", *r)? * D2R / 86_400.0,
                    None => MEAN_SOLAR_RATE,
                };
                SunModel::MeanMotion {
                    longitude0: longitude(
                        "sun.longitude0_deg",
                        *longitude0_deg,
                        *from_13a,
                        deputy_raan,
                        eps,
                    )?,
                    rate,
                    obliquity: eps,
                }
            }
            SunFile::Analytic { epoch, epoch_jd } => SunModel::Analytic {
                epoch_jd: analytic_epoch(epoch.as_deref(), *epoch_jd)?,
            },
        })
    }
}

/// The Julian date (TT) of an analytic Sun's epoch: exactly one of `epoch` (text) and
/// `epoch_jd`.
fn analytic_epoch(epoch: Option<&str>, epoch_jd: Option<f64>) -> Result<f64, ScenarioError> {
    match (epoch, epoch_jd) {
        (Some(s), None) => parse_epoch(s),
        (None, Some(jd)) => {
            let jd = finite("sun.epoch_jd", jd)?;
            if !(EPOCH_JD.0..=EPOCH_JD.1).contains(&jd) {
                return Err(invalid(
                    "sun.epoch_jd",
                    jd,
                    "must be a Julian date (TT) of the years 1800-2200, in \
                     [2378496.5, 2524958.5]",
                ));
            }
            Ok(jd)
        }
        _ => Err(invalid(
            "sun.epoch",
            "missing",
            "give exactly one of `epoch` and `epoch_jd`",
        )),
    }
}

impl SailFile {
    /// Checks the reflectivity, the A/m0 and the pressure.
    fn validate(&self) -> Result<(), ScenarioError> {
        if !(self.reflectivity.is_finite() && (0.0..=1.0).contains(&self.reflectivity)) {
            return Err(invalid(
                "sail.reflectivity",
                self.reflectivity,
                "must be in [0, 1]",
            ));
        }
        if let Some(am) = self.area_to_mass
            && !(am.is_finite() && am >= 0.0)
        {
            return Err(invalid(
                "sail.area_to_mass",
                am,
                "must be finite and >= 0 m^2/kg",
            ));
        }
        if !(self.solar_pressure.is_finite() && self.solar_pressure > 0.0) {
            return Err(invalid(
                "sail.solar_pressure",
                self.solar_pressure,
                "must be finite and > 0 N/m^2",
            ));
        }
        Ok(())
    }
}

/// A run's duration and the field that set it.
struct Duration {
    /// The field (`simulation.duration_periods`, `_days` or `_s`).
    field: &'static str,
    /// Its value, in its unit.
    value: f64,
    /// The duration [s].
    seconds: f64,
}

impl SimulationFile {
    /// The duration, from at most one of the three fields (default 5 periods of `period` [s]).
    fn duration(&self, period: f64) -> Result<Duration, ScenarioError> {
        let d = |field, value, seconds| Duration {
            field,
            value,
            seconds,
        };
        let out = match (self.duration_periods, self.duration_days, self.duration_s) {
            (Some(n), None, None) => {
                let field = "simulation.duration_periods";
                d(field, n, finite(field, n)? * period)
            }
            (None, Some(days), None) => {
                let field = "simulation.duration_days";
                d(field, days, finite(field, days)? * 86_400.0)
            }
            (None, None, Some(s)) => {
                let field = "simulation.duration_s";
                d(field, s, finite(field, s)?)
            }
            (None, None, None) => d("simulation.duration_periods", 5.0, 5.0 * period),
            _ => {
                return Err(invalid(
                    "simulation.duration_*",
                    "several",
                    "give only one of duration_periods, duration_days, duration_s",
                ));
            }
        };
        if out.seconds <= 0.0 {
            return Err(invalid(out.field, out.value, "must be > 0"));
        }
        Ok(out)
    }

    /// The strategies named in `strategies`, each at most once; `maintain` takes the
    /// settings of `maintain`.
    fn strategies(&self, maintain: &MaintainFile) -> Result<Vec<Strategy>, ScenarioError> {
        let mut strategies = Vec::with_capacity(self.strategies.len());
        for (k, name) in self.strategies.iter().enumerate() {
            if self.strategies[..k].contains(name) {
                return Err(invalid(
                    "simulation.strategies",
                    format!("{name:?}"),
                    "each strategy may appear once",
                ));
            }
            strategies.push(match name.as_str() {
                "no_sail" => Strategy::NoSail,
                "kept" => Strategy::Kept,
                "retargeted" => Strategy::Retargeted,
                "maintain" => Strategy::Maintain(maintain.settings()?),
                other => {
                    return Err(invalid(
                        "simulation.strategies",
                        format!("{other:?}"),
                        "each must be one of \"no_sail\", \"kept\", \"retargeted\", \"maintain\"",
                    ));
                }
            });
        }
        Ok(strategies)
    }
}
