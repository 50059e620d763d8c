//! The sail a formation needs (beyond the paper): the smallest area-to-mass ratio A/m0 for
//! which some sail profile cancels the per-revolution differential J2 drift, for any Sun
//! geometry, and maps of it over orbit radius, inclination difference and season.
//!
//! ## The linear programme
//! The sail's per-revolution changes of the deputy's (Omega, i, a, q, k) are linear in A/m0
//! (eqs. 1, 6: every force scales with P A/m0). With the planner's columns G (one per
//! u-bin and candidate normal, [`crate::control::planner::arc_sensitivity_on`] evaluated at A/m0 =
//! 1 m²/kg) and y = (A/m0) x, where x is the fraction of the bin flown with that normal, a
//! sail of A/m0 = s can fly y iff y >= 0 and the y of each bin sum to at most s. So the
//! requirement is the linear programme
//!
//! min s  subject to  (G y)_Omega = t_Omega,  |W_e ((G y)_e - t_e)| <= tol  (e = i, a, q, k),
//! y >= 0,  sum over a bin's normals of y <= s,
//!
//! with t = -[`j2_mean_drift`] for Omega, q, k and zero for i and a (the sail cancels the
//! differential J2 drift of the mean elements and moves neither i nor a), W the planner's
//! weights (each element in metres of relative position per revolution) and tol =
//! [`RequirementSettings::tolerance`] times max_e |W_e t_e|. The node, the drift being
//! cancelled, is held exactly (a tolerance on it would only shrink the sail by that
//! fraction); the others within tol, since a black sail meets them exactly only on a set of
//! Sun directions of measure zero (see below). Solved by the dense simplex method of
//! `control/simplex.rs` (docs/method.md, sec. 8.4), exact to rounding; by Clarabel's
//! interior-point method (an LP is its QP with P = 0) if that ever stops without an answer it
//! can vouch for.
//!
//! ## What a black sail cannot do
//! A black sail's force is -P (A/m0) cos(beta) S whatever its tilt (eq. 7), so with S's
//! components A, B in the orbit plane and D along the normal ([`SunGeometry`]) every firing
//! changes, per revolution (averaged Gauss equations, [`crate::theory::averaged::sail_drift_circular_black`]),
//! dp ~ -int x (-A sin u + B cos u) du, dq ~ -int x (-A sin u cos u + B (1 + cos² u)) du,
//! dk ~ -int x (-A (1 + sin² u) + B sin u cos u) du, while dOmega ~ -D int x sin u du / sin i.
//! Moving the node needs int x sin u != 0, so dp = 0 with di ~ int x cos u = 0 needs A = 0,
//! and then dq = 0 needs B = 0 (1 + cos² u > 0): the black sail holds the formation only with
//! the Sun on the orbit normal (the paper's conditions 13a-b). Off it, this module reports the
//! A/m0 that cancels the node alone (the paper's A cos(beta)/m0 when the orbit is lit) and the
//! drift of p and e that it leaves. A reflective sail (eq. 6, eps' > 0) tilts its normal, and
//! its force gains a component along the normal that is not along S: it escapes both.

use clarabel::solver::{DefaultSettingsBuilderError, SolverError};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, TAU};

use crate::control::design::SUN_NORMAL_MIN;
use crate::control::maintain::j2_mean_drift;
use crate::control::planner::{
    PlanError, PlannerSettings, SailLimits, SunPath, candidates, weights,
};
use crate::control::sizing::{Column, Hold, LpError, min_peak};
use crate::environment::body::Body;
use crate::environment::shadow::ShadowModel;
use crate::environment::shared_error::Shared;
use crate::environment::sun::{analytic_sun, julian_date};
use crate::forces::attitude::Attitude;
use crate::orbit::elements::{ElementsError, OrbitElements};
use crate::orbit::mean::MeanRates;
use crate::theory::averaged::SunGeometry;

/// Settings of the requirement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RequirementSettings {
    /// The u-bins and candidate normals (the planner's; `usage_weight` and `max_slew` are not
    /// used).
    pub planner: PlannerSettings,
    /// The residual each element may keep, as a fraction of the largest weighted target
    /// element, in (0, 1) (0.01: the formation drifts at most 1% as fast as without the sail).
    pub tolerance: f64,
}

impl Default for RequirementSettings {
    fn default() -> Self {
        RequirementSettings {
            planner: PlannerSettings::default(),
            tolerance: 0.01,
        }
    }
}

/// The formation and environment of one requirement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RequirementInput {
    /// The central body.
    pub body: Body,
    /// The chief's mean elements (SI, radians).
    pub chief: OrbitElements,
    /// The deputy's mean elements, in the chief's representation.
    pub deputy: OrbitElements,
    /// The Sun direction over the revolution (from u = 0 to u = 2 pi of the deputy).
    pub sun: SunPath,
    /// The deputy's node rate within the revolution [rad per rad of u] (its J2 regression,
    /// [`RequirementInput::new`]; 0 freezes the plane as the paper's design does).
    pub raan_rate: f64,
    /// Solar radiation pressure at the satellite [N/m²].
    pub pressure: f64,
    /// The sail's specular reflectivity eps' in [0, 1] (0: black, eq. 7).
    pub reflectivity: f64,
    /// Shadow model (the sail gives no force on the shadowed part of each bin).
    pub shadow: ShadowModel,
}

impl RequirementInput {
    /// An input with the deputy's node regressing at its first-order secular J2 rate
    /// ([`MeanRates`]: dOmega/dt / d(omega + M)/dt per rad of u).
    pub fn new(
        body: Body,
        chief: OrbitElements,
        deputy: OrbitElements,
        sun: SunPath,
        pressure: f64,
        reflectivity: f64,
        shadow: ShadowModel,
    ) -> Self {
        let rates = MeanRates::of(&body, &deputy);
        RequirementInput {
            body,
            chief,
            deputy,
            sun,
            raan_rate: rates.raan / rates.arg_lat,
            pressure,
            reflectivity,
            shadow,
        }
    }
}

/// Why no sail of any size holds the formation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Infeasibility {
    /// A black sail with the Sun off the deputy's orbit normal: cancelling the node moves p
    /// and e.
    BlackSailOffNormal {
        /// In-plane Sun component A along the node line [-].
        a: f64,
        /// In-plane Sun component B (at u = 90 deg) [-].
        b: f64,
        /// Normal Sun component D = S . X2 [-].
        d: f64,
        /// Angle between S and the orbit normal [rad].
        sun_normal_angle: f64,
        /// The change of p per revolution that the node-only sail leaves [m/rev].
        p_per_rev: f64,
        /// The change of the eccentricity vector per revolution it leaves [1/rev].
        e_per_rev: f64,
    },
    /// The Sun in the deputy's orbit plane: a black sail has no normal force.
    SunInOrbitPlane {
        /// D = S . X2 [-].
        d: f64,
    },
    /// No profile within the candidate normals cancels all five elements (a reflective sail
    /// with too much of the orbit in shadow, or a tilt limit too small). A whole orbit in
    /// shadow is this with `shadow_fraction` = 1, though it cannot happen to an orbit outside
    /// the body with these shadow models: the day side is always lit.
    NoProfile {
        /// Fraction of the u-bins in shadow.
        shadow_fraction: f64,
    },
}

impl Infeasibility {
    /// A numeric code for tables: 1 black sail off the normal, 2 Sun in the orbit plane,
    /// 3 no profile (0 is "feasible").
    pub fn code(&self) -> u8 {
        match self {
            Infeasibility::BlackSailOffNormal { .. } => 1,
            Infeasibility::SunInOrbitPlane { .. } => 2,
            Infeasibility::NoProfile { .. } => 3,
        }
    }
}

impl std::fmt::Display for Infeasibility {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Infeasibility::BlackSailOffNormal {
                a,
                b,
                d,
                sun_normal_angle,
                p_per_rev,
                e_per_rev,
            } => write!(
                f,
                "black sail cannot hold: the Sun is {:.3} deg off the orbit normal (A = {a:.4}, \
                 B = {b:.4}, D = {d:.4}); its force is always along -S, so cancelling the node \
                 also changes p by {p_per_rev:.3e} m and e by {e_per_rev:.3e} per revolution",
                sun_normal_angle.to_degrees()
            ),
            Infeasibility::SunInOrbitPlane { d } => write!(
                f,
                "the Sun is in the orbit plane (D = S . X2 = {d:.2e}): a black sail has no \
                 normal force and cannot move the node"
            ),
            Infeasibility::NoProfile { shadow_fraction } => write!(
                f,
                "no profile within the candidate normals cancels all five elements \
                 ({:.0}% of the orbit in shadow)",
                shadow_fraction * 100.0
            ),
        }
    }
}

/// A black sail sized to cancel the node drift alone (with di = 0), and what it leaves.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NodeOnly {
    /// Its A/m0 [m²/kg] (the paper's A cos(beta)/m0 when the orbit is lit; NaN if the node
    /// cannot be moved).
    pub area_to_mass: f64,
    /// The change of p per revolution it leaves [m/rev].
    pub p_per_rev: f64,
    /// The change of a per revolution [m/rev].
    pub a_per_rev: f64,
    /// The change of q per revolution [1/rev].
    pub q_per_rev: f64,
    /// The change of k per revolution [1/rev].
    pub k_per_rev: f64,
    /// |(dq, dk)|: the growth of e per revolution of a circular orbit [1/rev].
    pub e_per_rev: f64,
}

/// The requirement for one formation, Sun and sail type.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Requirement {
    /// The smallest A/m0 [m²/kg] that cancels the drift (NaN when infeasible).
    pub area_to_mass: f64,
    /// Why it is infeasible (None when feasible).
    pub infeasible: Option<Infeasibility>,
    /// Angle between S and the deputy's orbit normal at u = 0 [rad], in [0, pi].
    pub sun_normal_angle: f64,
    /// The Sun's components in the deputy's orbit at u = 0.
    pub sun: SunGeometry,
    /// Fraction of the u-bins in shadow.
    pub shadow_fraction: f64,
    /// The per-revolution change asked of the sail (Omega [rad], i [rad], a [m], q, k).
    pub target: [f64; 5],
    /// What the minimal profile leaves, achieved - target, in metres per revolution (weights
    /// W; zero when infeasible).
    pub residual_m: [f64; 5],
    /// Fraction of the revolution the minimal sail is on (NaN when infeasible).
    pub duty: f64,
    /// For a black sail: the node-only sizing and its leakage (None for reflective sails).
    pub node_only: Option<NodeOnly>,
}

impl Requirement {
    /// Whether some sail holds the formation.
    pub fn feasible(&self) -> bool {
        self.infeasible.is_none()
    }
}

/// Errors of the requirement and its maps.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RequirementError {
    /// An input is out of range.
    #[error("requirement input `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// Bad elements.
    #[error("requirement {which} elements: {source}")]
    Elements {
        /// `chief` or `deputy`.
        which: &'static str,
        /// The elements' error.
        source: ElementsError,
    },
    /// The planner's settings are refused for a reason other than a field's value.
    #[error(transparent)]
    Planner(PlanError),
    /// Clarabel refused the LP's settings.
    #[error("the requirement LP's settings are refused: {0}")]
    LpSettings(Shared<DefaultSettingsBuilderError>),
    /// Clarabel refused the LP's data.
    #[error("the requirement LP could not be set up: {0}")]
    Setup(Shared<SolverError>),
    /// The LP solver stopped without a solution or a certificate of infeasibility.
    #[error(
        "the requirement LP stopped with status {status}: loosen `tolerance` or use fewer bins"
    )]
    Solver {
        /// Clarabel's status.
        status: String,
    },
}

impl From<LpError> for RequirementError {
    fn from(e: LpError) -> Self {
        match e {
            LpError::Settings(e) => RequirementError::LpSettings(e),
            LpError::Setup(e) => RequirementError::Setup(e),
            LpError::Solver { status } => RequirementError::Solver { status },
        }
    }
}

pub(crate) fn invalid(
    field: &'static str,
    value: f64,
    requirement: &'static str,
) -> RequirementError {
    RequirementError::Invalid {
        field,
        value,
        requirement,
    }
}

fn validate(
    inp: &RequirementInput,
    settings: &RequirementSettings,
) -> Result<(), RequirementError> {
    inp.chief
        .validate()
        .map_err(|source| RequirementError::Elements {
            which: "chief",
            source,
        })?;
    inp.deputy
        .validate()
        .map_err(|source| RequirementError::Elements {
            which: "deputy",
            source,
        })?;
    inp.body.validate().map_err(|e| match e {
        crate::environment::body::BodyError::Invalid { field, value, .. } => {
            invalid(field, value, "must be a finite, positive body constant")
        }
    })?;
    if !(inp.pressure.is_finite() && inp.pressure > 0.0) {
        return Err(invalid(
            "pressure",
            inp.pressure,
            "must be finite and > 0 N/m^2",
        ));
    }
    if !(0.0..=1.0).contains(&inp.reflectivity) {
        return Err(invalid(
            "reflectivity",
            inp.reflectivity,
            "must be in [0, 1]",
        ));
    }
    if !inp.raan_rate.is_finite() {
        return Err(invalid(
            "raan_rate",
            inp.raan_rate,
            "must be finite [rad/rad]",
        ));
    }
    for (field, s) in [("sun.start", inp.sun.start), ("sun.end", inp.sun.end)] {
        let n = s.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(invalid(field, n, "must be a finite non-zero direction"));
        }
    }
    let t = settings.tolerance;
    if !(t.is_finite() && t > 0.0 && t < 1.0) {
        return Err(invalid("tolerance", t, "must be in (0, 1)"));
    }
    let p = &settings.planner;
    p.validate().map_err(|e| match e {
        PlanError::Invalid {
            field,
            value,
            requirement,
        } => invalid(field, value, requirement),
        other => RequirementError::Planner(other),
    })?;
    if crate::environment::limits::Limits::default()
        .check_planner("bins", p.bins, p.tilts, p.azimuths)
        .is_err()
    {
        return Err(invalid(
            "bins",
            p.bins as f64,
            "bins x (1 + tilts x azimuths) LP columns must be at most limits.max_planner_columns \
             = 20000",
        ));
    }
    Ok(())
}

/// The columns of the lit bins, and the number of bins in shadow.
fn columns(inp: &RequirementInput, settings: &PlannerSettings) -> (Vec<Column>, f64) {
    // The planner's own columns at unit A/m0, on the frozen mean orbit with the node
    // regressing (the requirement is a property of the mean geometry).
    let cands: Vec<Attitude> = candidates(settings, inp.reflectivity);
    let unit = SailLimits {
        area_to_mass: 1.0,
        reflectivity: inp.reflectivity,
    };
    let c = crate::control::planner::columns(
        inp.body.mu,
        inp.body.radius,
        &crate::control::planner::OrbitPath::frozen(&inp.deputy, inp.raan_rate),
        &inp.sun,
        inp.pressure,
        inp.shadow,
        &unit,
        &cands,
        settings.bins,
    );
    (
        c.cols.into_iter().map(|(b, _, g)| (b, g)).collect(),
        1.0 - c.lit_total / TAU,
    )
}

fn achieved(cols: &[Column], y: &[f64]) -> [f64; 5] {
    let mut out = [0.0; 5];
    for ((_, g), yj) in cols.iter().zip(y) {
        for e in 0..5 {
            out[e] += yj * g[e];
        }
    }
    out
}

/// The smallest A/m0 [m²/kg] for which some profile (fractions of u-bins flown with the
/// candidate normals of `settings.planner`) cancels the per-revolution differential J2 drift
/// of the mean elements: target -[`j2_mean_drift`] for Omega, q, k over one Keplerian period
/// of the chief, zero for i and a, each within `settings.tolerance` of the largest weighted
/// target (see the module docs for the LP and why a black sail fails off the normal).
///
/// # Errors
/// [`RequirementError`] for out-of-range inputs (naming the field and value) or a solver that
/// stops without an answer. Infeasibility is not an error: see [`Requirement::infeasible`].
///
/// # Example
/// At the paper's design instant the black sail's node-only size is the paper's
/// A cos(beta)/m0 (9.303 m²/kg, design.rs's closed form); holding p as well while the node
/// regresses within the revolution costs a few % more:
/// ```
/// use sailform_core::io::maps::requirement_for_scenario;
/// use sailform_core::scenario::Scenario;
/// let r = requirement_for_scenario(&Scenario::paper(), 0.0, &Default::default()).unwrap();
/// let node_only = r.node_only.unwrap().area_to_mass;
/// assert!((node_only - 9.303).abs() < 0.01, "{node_only}");
/// assert!(r.area_to_mass > node_only && r.area_to_mass < 1.06 * node_only);
/// ```
pub fn requirement(
    inp: &RequirementInput,
    settings: &RequirementSettings,
) -> Result<Requirement, RequirementError> {
    validate(inp, settings)?;
    let body = &inp.body;
    let period = body.period(inp.chief.a());
    let j2 = j2_mean_drift(body, &inp.chief, &inp.deputy, period);
    let target = [-j2[0], 0.0, 0.0, -j2[3], -j2[4]];
    let wts = weights(&inp.deputy);
    let sun = SunGeometry::new(&inp.sun.start.normalize(), inp.deputy.raan, inp.deputy.inc);
    let nb = settings.planner.bins;
    let (cols, shadow_fraction) = columns(inp, &settings.planner);
    let scale = (0..5)
        .map(|e| (wts[e] * target[e]).abs())
        .fold(0.0, f64::max);
    let black = inp.reflectivity == 0.0;
    let mut out = Requirement {
        area_to_mass: f64::NAN,
        infeasible: None,
        sun_normal_angle: sun.normal_angle(),
        sun,
        shadow_fraction,
        target,
        residual_m: [0.0; 5],
        duty: f64::NAN,
        node_only: None,
    };
    if scale == 0.0 {
        // No differential drift: no sail needed.
        out.area_to_mass = 0.0;
        out.duty = 0.0;
        return Ok(out);
    }
    if cols.is_empty() {
        out.infeasible = Some(Infeasibility::NoProfile { shadow_fraction });
        return Ok(out);
    }
    let tol_m = settings.tolerance * scale;
    if black {
        // The node alone (and di = 0 within the tolerance of the node's target).
        let node_tol = settings.tolerance * (wts[0] * target[0]).abs();
        let hold = [
            Hold::Exact,
            Hold::Within,
            Hold::Free,
            Hold::Free,
            Hold::Free,
        ];
        out.node_only = Some(match min_peak(&cols, nb, &wts, &target, &hold, node_tol)? {
            Some((s, y)) => {
                let g = achieved(&cols, &y);
                let el = &inp.deputy;
                let e2 = el.q * el.q + el.k * el.k;
                let dp = g[2] * (1.0 - e2) - 2.0 * el.a() * (el.q * g[3] + el.k * g[4]);
                NodeOnly {
                    area_to_mass: s,
                    p_per_rev: dp,
                    a_per_rev: g[2],
                    q_per_rev: g[3],
                    k_per_rev: g[4],
                    e_per_rev: g[3].hypot(g[4]),
                }
            }
            None => NodeOnly {
                area_to_mass: f64::NAN,
                p_per_rev: f64::NAN,
                a_per_rev: f64::NAN,
                q_per_rev: f64::NAN,
                k_per_rev: f64::NAN,
                e_per_rev: f64::NAN,
            },
        });
    }
    // The node exactly (the drift being cancelled: a tolerance on it would only shrink the
    // sail by that fraction), the other elements within the tolerance.
    let hold = [
        Hold::Exact,
        Hold::Within,
        Hold::Within,
        Hold::Within,
        Hold::Within,
    ];
    match min_peak(&cols, nb, &wts, &target, &hold, tol_m)? {
        Some((s, y)) => {
            let g = achieved(&cols, &y);
            for e in 0..5 {
                out.residual_m[e] = wts[e] * (g[e] - target[e]);
            }
            out.area_to_mass = s;
            out.duty = if s > 0.0 {
                y.iter().sum::<f64>() / (s * nb as f64)
            } else {
                0.0
            };
        }
        None => {
            out.infeasible = Some(if black && sun.d.abs() < SUN_NORMAL_MIN {
                Infeasibility::SunInOrbitPlane { d: sun.d }
            } else if black {
                let n = out.node_only.expect("set above for black sails");
                Infeasibility::BlackSailOffNormal {
                    a: sun.a,
                    b: sun.b,
                    d: sun.d,
                    sun_normal_angle: sun.normal_angle(),
                    p_per_rev: n.p_per_rev,
                    e_per_rev: n.e_per_rev,
                }
            } else {
                Infeasibility::NoProfile { shadow_fraction }
            });
        }
    }
    Ok(out)
}

/// The unit Sun direction at angle `angle` [rad] from the orbit normal X2 of the plane
/// (`raan`, `inc`) [rad], tilted towards the in-plane direction at argument of latitude
/// `azimuth` [rad] from the node: S = cos(angle) X2 + sin(angle) X3(azimuth), so that
/// (A, B, D) = (sin(angle) cos(azimuth), sin(angle) sin(azimuth), cos(angle)) in
/// [`SunGeometry`]'s terms.
pub fn sun_at_normal_angle(raan: f64, inc: f64, angle: f64, azimuth: f64) -> Vector3<f64> {
    let m = crate::orbit::frames::osc_matrix(raan, inc, azimuth);
    let x2 = m.row(1).transpose();
    let x3 = m.row(2).transpose();
    x2 * angle.cos() + x3 * angle.sin()
}

/// Ecliptic longitude [rad] and Julian date (TT) of the analytic Sun (Montenbruck & Gill,
/// [`analytic_sun`]) at day of year `day` of `year` (day 1.0 is January 1, 00:00 TT).
pub fn sun_on_day(year: i32, day: f64) -> (f64, f64) {
    let jd = julian_date(year, 1, 1, 0, 0, 0.0) + (day - 1.0);
    (analytic_sun(jd, 0.0).0, jd)
}

/// A dawn-dusk Sun-synchronous formation for the Sun direction `sun_dir` (ECI): the chief on
/// a circular mean orbit of radius `radius` [m] at the Sun-synchronous inclination
/// ([`Body::sun_synchronous_inclination`]) with its ascending node at the Sun's right
/// ascension + 90 deg (local time of the ascending node 18:00), the deputy with the same
/// node and radius at inclination + `dinc` [rad]. Both at u = 0.
///
/// # Errors
/// [`RequirementError::Invalid`] naming `radius` when no Sun-synchronous orbit exists there,
/// or `dinc` when it is not finite.
pub fn dawn_dusk_formation(
    body: &Body,
    radius: f64,
    dinc: f64,
    sun_dir: &Vector3<f64>,
) -> Result<(OrbitElements, OrbitElements), RequirementError> {
    if !dinc.is_finite() {
        return Err(invalid("dinc", dinc, "must be finite [rad]"));
    }
    let inc = body.sun_synchronous_inclination(radius, 0.0).map_err(|_| {
        invalid(
            "radius",
            radius,
            "must be above the body and low enough for a Sun-synchronous orbit [m]",
        )
    })?;
    let raan = (sun_dir.y.atan2(sun_dir.x) + FRAC_PI_2).rem_euclid(TAU);
    let el = |i| {
        OrbitElements::circular(raan, i, radius, 0.0).map_err(|source| RequirementError::Elements {
            which: "deputy",
            source,
        })
    };
    Ok((el(inc)?, el(inc + dinc)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::design::{DesignInput, design, inc_from_13b, raan_from_13a};
    use crate::control::sizing::min_peak_clarabel;
    use crate::environment::body::{OBLIQUITY_J2000, OBLIQUITY_PAPER, SOLAR_PRESSURE};
    use crate::environment::sun::direction_from_longitude;
    use std::f64::consts::PI;

    const DEG: f64 = PI / 180.0;

    /// A deputy plane meeting (13a-b) exactly for th = 60 deg, the chief 0.1 deg below it.
    fn on_normal_pair(dinc: f64) -> (OrbitElements, OrbitElements, Vector3<f64>) {
        let th = 60.0 * DEG;
        let raan = raan_from_13a(th, OBLIQUITY_PAPER)[0];
        let inc = inc_from_13b(th, OBLIQUITY_PAPER, raan);
        let deputy = OrbitElements::circular(raan, inc, 7.4e6, 0.0).unwrap();
        let chief = OrbitElements::circular(raan, inc - dinc, 7.4e6, 0.0).unwrap();
        (chief, deputy, direction_from_longitude(th, OBLIQUITY_PAPER))
    }

    fn input(
        chief: OrbitElements,
        deputy: OrbitElements,
        s: Vector3<f64>,
        refl: f64,
    ) -> RequirementInput {
        RequirementInput {
            raan_rate: 0.0,
            ..RequirementInput::new(
                Body::EARTH,
                chief,
                deputy,
                SunPath::fixed(s),
                SOLAR_PRESSURE,
                refl,
                ShadowModel::None,
            )
        }
    }

    #[test]
    fn sun_on_the_normal_frozen_plane_is_the_papers_closed_form() {
        // With S exactly along X2 and the plane frozen (the paper's assumptions), the LP's
        // optimum is the paper's half-orbit: A cos(beta)/m0 from design.rs's closed form
        // (after 13c), to the LP's interior-point accuracy.
        let (c, d, s) = on_normal_pair(0.1 * DEG);
        let rep = design(&DesignInput {
            body: Body::EARTH,
            chief: c,
            deputy: d,
            sun_dir: s,
            obliquity: OBLIQUITY_PAPER,
            pressure: SOLAR_PRESSURE,
            sail_area_to_mass: None,
        })
        .unwrap();
        let r = requirement(&input(c, d, s, 0.0), &Default::default()).unwrap();
        assert!(r.feasible(), "{:?}", r.infeasible);
        assert!(
            (r.area_to_mass / rep.required_area_to_mass - 1.0).abs() < 1e-3,
            "{} vs {}",
            r.area_to_mass,
            rep.required_area_to_mass
        );
        let n = r.node_only.unwrap();
        assert!((n.area_to_mass / rep.required_area_to_mass - 1.0).abs() < 1e-3);
        assert!((r.duty - 0.5).abs() < 0.02, "{}", r.duty);
    }

    #[test]
    fn black_fails_off_the_normal_with_its_leakage() {
        // 10 deg off the normal towards the node line (A = sin 10 deg, B = 0): by the
        // averaged equations dp = -(2 C p³/mu) int x (-A sin u) is about
        // 2 (A/D) p sin(i) dOmega on the half orbit.
        let (c, d, _) = on_normal_pair(0.1 * DEG);
        let s = sun_at_normal_angle(d.raan, d.inc, 10.0 * DEG, 0.0);
        let g = SunGeometry::new(&s, d.raan, d.inc);
        assert!((g.a - (10.0 * DEG).sin()).abs() < 1e-12 && g.b.abs() < 1e-12);
        let r = requirement(&input(c, d, s, 0.0), &Default::default()).unwrap();
        let Some(Infeasibility::BlackSailOffNormal { p_per_rev, .. }) = r.infeasible else {
            panic!("{:?}", r.infeasible);
        };
        let n = r.node_only.unwrap();
        let d_omega = r.target[0];
        let expect = 2.0 * g.a / g.d * d.p * d.inc.sin() * d_omega;
        assert!(
            (p_per_rev.abs() / expect.abs() - 1.0).abs() < 0.02,
            "{p_per_rev} vs {expect}"
        );
        // The node-only size is the on-normal one divided by D (the normal force is D C).
        let r0 = requirement(&input(c, d, d_normal(&d), 0.0), &Default::default()).unwrap();
        assert!((n.area_to_mass * g.d / r0.area_to_mass - 1.0).abs() < 2e-3);
        // A mirror holds it.
        let m = requirement(&input(c, d, s, 1.0), &Default::default()).unwrap();
        assert!(m.feasible(), "{:?}", m.infeasible);
        assert!(m.area_to_mass.is_finite() && m.area_to_mass > 0.0);
    }

    fn d_normal(d: &OrbitElements) -> Vector3<f64> {
        sun_at_normal_angle(d.raan, d.inc, 0.0, 0.0)
    }

    /// The LPs `requirement` solves for `inp`: its columns, weights and target, and the
    /// holds (the node alone for black sails, all five elements), each with its tolerance [m].
    type Lps = (Vec<Column>, [f64; 5], [f64; 5], Vec<([Hold; 5], f64)>);

    fn lps(inp: &RequirementInput) -> Lps {
        let period = inp.body.period(inp.chief.a());
        let j2 = j2_mean_drift(&inp.body, &inp.chief, &inp.deputy, period);
        let target = [-j2[0], 0.0, 0.0, -j2[3], -j2[4]];
        let wts = weights(&inp.deputy);
        let settings = RequirementSettings::default();
        let scale = (0..5)
            .map(|e| (wts[e] * target[e]).abs())
            .fold(0.0, f64::max);
        let (cols, _) = columns(inp, &settings.planner);
        let (f, x, w) = (Hold::Free, Hold::Exact, Hold::Within);
        let mut out = vec![([x, w, w, w, w], settings.tolerance * scale)];
        if inp.reflectivity == 0.0 {
            out.push((
                [x, w, f, f, f],
                settings.tolerance * (wts[0] * target[0]).abs(),
            ));
        }
        (cols, wts, target, out)
    }

    #[test]
    fn the_simplex_agrees_with_clarabel_on_map_cells() {
        // An independent solver of the same LP: Clarabel's interior-point method with its gap
        // and feasibility tolerances tightened to 1e-11, on cells of the dawn-dusk
        // Sun-synchronous map (seasons, radii, inclination differences, black and reflective
        // sails, cylindrical shadow) and of the paper orbit's Sun-angle curve.
        let body = Body::EARTH;
        let mut inputs = Vec::new();
        for day in [79.615, 172.35, 355.868] {
            for radius in [7.0e6, 7.45e6, 8.0e6] {
                for dinc in [0.005 * DEG, 0.04 * DEG, 0.2 * DEG] {
                    let (th, jd) = sun_on_day(2026, day);
                    let s0 = direction_from_longitude(th, OBLIQUITY_J2000);
                    let s1 = direction_from_longitude(
                        analytic_sun(jd, body.period(radius)).0,
                        OBLIQUITY_J2000,
                    );
                    let (c, d) = dawn_dusk_formation(&body, radius, dinc, &s0).unwrap();
                    for refl in [0.0, 0.9] {
                        inputs.push(RequirementInput::new(
                            body,
                            c,
                            d,
                            SunPath { start: s0, end: s1 },
                            SOLAR_PRESSURE,
                            refl,
                            ShadowModel::Cylindrical,
                        ));
                    }
                }
            }
        }
        let (c, d, _) = on_normal_pair(0.1 * DEG);
        for angle in [0.0, 0.5, 10.0, 30.0, 45.0, 60.0] {
            for azimuth in [0.0, 90.0] {
                let s = sun_at_normal_angle(d.raan, d.inc, angle * DEG, azimuth * DEG);
                for refl in [0.0, 0.9, 1.0] {
                    inputs.push(input(c, d, s, refl));
                }
            }
        }
        let nb = RequirementSettings::default().planner.bins;
        let (mut feasible, mut infeasible) = (0, 0);
        for inp in &inputs {
            let (cols, wts, target, holds) = lps(inp);
            for (hold, tol) in holds {
                let fast = min_peak(&cols, nb, &wts, &target, &hold, tol).unwrap();
                let slow =
                    min_peak_clarabel(&cols, nb, &wts, &target, &hold, tol, Some(1e-11)).unwrap();
                match (fast, slow) {
                    (Some((s, y)), Some((s_ref, _))) => {
                        feasible += 1;
                        assert!((s / s_ref - 1.0).abs() < 1e-8, "{s} vs {s_ref} at {inp:?}");
                        // The simplex's y flies the target within the tolerance, each bin at
                        // most s.
                        let g = achieved(&cols, &y);
                        for e in 0..5 {
                            let miss = (wts[e] * (g[e] - target[e])).abs();
                            let allowed = match hold[e] {
                                Hold::Free => f64::INFINITY,
                                Hold::Exact => 1e-9 * tol,
                                Hold::Within => tol * (1.0 + 1e-9),
                            };
                            assert!(miss <= allowed, "element {e}: {miss} > {allowed}");
                        }
                        let mut per_bin = vec![0.0; nb];
                        for ((b, _), yj) in cols.iter().zip(&y) {
                            per_bin[*b] += yj;
                        }
                        assert!(per_bin.iter().all(|&v| v <= s * (1.0 + 1e-12)));
                    }
                    (None, None) => infeasible += 1,
                    (fast, slow) => panic!("{fast:?} vs {slow:?} at {inp:?}"),
                }
            }
        }
        // Both kinds of answer were met.
        assert!(feasible > 40 && infeasible > 10, "{feasible} {infeasible}");
    }

    #[test]
    fn bad_inputs_name_the_field() {
        let (c, d, s) = on_normal_pair(0.1 * DEG);
        let mut inp = input(c, d, s, 0.0);
        inp.reflectivity = 1.5;
        let e = requirement(&inp, &Default::default()).unwrap_err();
        assert!(e.to_string().contains("`reflectivity` = 1.5"), "{e}");
        let settings = RequirementSettings {
            tolerance: 0.0,
            ..Default::default()
        };
        let e = requirement(&input(c, d, s, 0.0), &settings).unwrap_err();
        assert!(e.to_string().contains("`tolerance` = 0"), "{e}");
        let e = dawn_dusk_formation(&Body::EARTH, 2.0e7, 0.0, &s).unwrap_err();
        assert!(e.to_string().contains("`radius` = 20000000"), "{e}");
    }
}
