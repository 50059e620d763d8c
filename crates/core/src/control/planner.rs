//! A sail controller for any Sun geometry (beyond the paper): for each revolution it chooses
//! the sail's profile over u so that the per-revolution change of the differential elements
//! (Omega, i, a, q, k) equals a target.
//!
//! ## Formulation
//! The orbit is cut into `bins` equal arcs of u. On each bin the sail may fly, for a fraction
//! x of the bin, one of a set of candidate normals on a cone about the Sun direction
//! ([`Attitude::SunCone`]): for a black sail only cos(beta) = 1 is useful (eq. 7: the force is
//! -P (A/m) cos(beta) S whatever the tilt direction, and a smaller cos(beta) is the same as a
//! smaller fraction), for a reflective sail (eq. 6) tilts up to `max_tilt` in `azimuths`
//! directions. The first-order averaged theory (eq. 1 with gamma = 1, by quadrature along
//! the deputy's osculating orbit, [`OrbitPath`]) gives each (bin, normal) pair's change of
//! the elements per unit fraction: the columns of a sensitivity matrix G. Each bin's columns
//! cover only its lit part (the cylindrical shadow arc, its edges refined on the orbit). The
//! planner solves the quadratic program
//!
//! min 1/2 |W (G x - target)|² + rho sum(x)  subject to  x >= 0,  sum over a bin's normals <= 1,
//!
//! with Clarabel, W converting each element to metres of relative position (Omega: r sin i,
//! i: r, a: 3 pi, the along-track metres per revolution per metre of a; q, k: 2 r) and rho a
//! small price on sail use. The residual W (G x - target) is what the sail cannot cancel.
//! Fractions at their bounds are then fixed and the rest re-solved (a polish), and the
//! profile's exact change, computed on its arcs rather than as fractions of bins, corrects
//! the target twice. With a slew limit the normals are restricted to a shrinking cone about
//! the Sun direction until the profile turns the normal by no more than the limit.
//!
//! The identity behind the black sail's limits, to first order for a circular orbit:
//! dp = (2 p / D) (B di - A sin(i) dOmega) for any on-profile (A = S.P, B = S.Q along the
//! radial directions at u = 0 and pi/2, D = S.X2; a test checks it on arbitrary arcs).
//!
//! ## What a black sail cannot do
//! From the averaged Gauss equations, for a black sail with the Sun at angle from the orbit
//! normal (in-plane components A, B of S, see [`SunGeometry`]): every firing changes p in
//! proportion to the in-plane components, dp ~ -(2 C p³/mu) int x (-A sin u + B cos u) du, and
//! pumps e (dq ~ -B int x (1 + cos² u) du, dk ~ A int x (1 + sin² u) du). With the Sun on the
//! normal (A = B = 0) the node moves alone, as the paper designs; off the normal, the node
//! cannot be moved without moving p, q or k. [`Plan::limits`] says so with the numbers.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSettingsBuilderError, DefaultSolver, IPSolver, NonnegativeConeT,
    SolverError, SolverStatus, SupportedConeT, ZeroConeT,
};
use nalgebra::{Matrix3, SMatrix, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

use crate::environment::shadow::ShadowModel;
use crate::environment::shared_error::Shared;
use crate::forces::attitude::{Arc, ArcSchedule, Attitude, ScheduleError, sun_cone_frame};
use crate::forces::sail_acceleration;
use crate::orbit::elements::OrbitElements;
use crate::orbit::frames::osc_matrix_trig;
use crate::orbit::mean::ShortPeriodFit;
use crate::theory::averaged::{
    SunGeometry, along_track_kernel_trig, gauss_legendre, gauss_rates_first_order_trig,
};

/// The Sun direction over the planned revolution: from `start` at u = 0 to `end` at u = 2 pi,
/// interpolated linearly and normalised (the Sun moves about 0.07 deg per revolution, which
/// changes its in-plane components within a revolution as much as the node's regression).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunPath {
    /// Unit direction at the start of the revolution.
    pub start: Vector3<f64>,
    /// Unit direction at its end.
    pub end: Vector3<f64>,
}

impl SunPath {
    /// A Sun that does not move.
    pub fn fixed(s: Vector3<f64>) -> Self {
        SunPath { start: s, end: s }
    }

    /// The unit direction at u [rad] in [0, 2 pi].
    pub fn at(&self, u: f64) -> Vector3<f64> {
        let f = u / TAU;
        (self.start * (1.0 - f) + self.end * f).normalize()
    }
}

/// How a plan's QP ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanStatus {
    /// Solved.
    Solved,
    /// Solved to reduced accuracy.
    AlmostSolved,
    /// No usable sail (no area, or the whole orbit in shadow): nothing to solve.
    NoUsableSail,
    /// The QP solver failed twice: the sail stays off this revolution.
    QpFailed,
}

impl std::fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PlanStatus::Solved => "solved",
            PlanStatus::AlmostSolved => "solved to reduced accuracy",
            PlanStatus::NoUsableSail => "no usable sail (no area, or the whole orbit in shadow)",
            PlanStatus::QpFailed => "the QP solver failed: the sail stays off this revolution",
        })
    }
}

/// A controlled differential element, in [`CHANNELS`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Channel {
    /// The node Omega [rad].
    Raan,
    /// The inclination i [rad].
    Inc,
    /// The semi-major axis a [m].
    A,
    /// q = e cos(omega).
    Q,
    /// k = e sin(omega).
    K,
}

impl Channel {
    /// The channels in order.
    pub const ALL: [Channel; 5] = [
        Channel::Raan,
        Channel::Inc,
        Channel::A,
        Channel::Q,
        Channel::K,
    ];
}

impl std::fmt::Display for Channel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(CHANNELS[*self as usize])
    }
}

/// The smallest miss of a plan reported as a [`PlanLimit::Shortfall`] [m per revolution of
/// weighted residual]: the loop's excursions of tens of metres grew from revolutions that
/// missed by 0.5-1.5 m, and a 0.2 m miss in a alone takes a day (15 revolutions) to drift
/// 3 m along-track.
pub const SHORTFALL_M: f64 = 0.2;

/// What kept a plan from its target ([`PlanLimit::Shortfall`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ShortfallCause {
    /// The sail is too small: every lit bin in use, or no other limit at work.
    SailTooSmall,
    /// Every lit bin is in use and part of the orbit is in shadow.
    Shadow,
    /// Most of the on-time flies at the largest tilt (`max_tilt`): the cone of normals is too
    /// narrow.
    TiltLimit,
    /// A black sail with the Sun off the orbit normal: its force is always along -S.
    BlackSailCoupling,
    /// The attitude's turns: the per-revolution slew budget (`max_slew`) narrowed the
    /// normals, or, at a finite slew rate, the turns at the rate limit leave no profile that
    /// meets the target (docs/method.md, sec. 8.5).
    SlewLimit,
    /// A sail of this size meets the target on the bins' linear model (the requirement LP on
    /// the plan's own columns says so), but the profile's exact arcs miss it: the bins are
    /// too coarse for the change asked.
    Bins,
    /// Not known: the requirement LP on the plan's columns, which tells a sail too small
    /// from the geometry's limits, stopped without an answer on both of its solvers.
    Unsized,
}

impl std::fmt::Display for ShortfallCause {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ShortfallCause::SailTooSmall => "the sail is too small",
            ShortfallCause::Shadow => "shadow (every lit bin in use, part of the orbit dark)",
            ShortfallCause::TiltLimit => "the tilt limit (most on-time at the largest tilt)",
            ShortfallCause::BlackSailCoupling => {
                "black-sail coupling (the force is along -S, the Sun off the normal)"
            }
            ShortfallCause::SlewLimit => {
                "the slew limit (the turns the attitude may make leave no profile that meets the target)"
            }
            ShortfallCause::Bins => {
                "the bins (the sail suffices on the bins' linear model, the exact arcs miss)"
            }
            ShortfallCause::Unsized => {
                "not known (the sizing LP stopped without an answer on both of its solvers)"
            }
        })
    }
}

/// Why a plan's residual is what it is: each limit has a snake_case `code` and its numbers;
/// its [`Display`](std::fmt::Display) is the explanation in words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "code", rename_all = "snake_case")]
pub enum PlanLimit {
    /// The sail is on almost all the revolution: it is too small for the target.
    SailTooSmall {
        /// Fraction of the revolution on.
        duty: f64,
        /// The sail's A/m0 [m²/kg].
        area_to_mass: f64,
    },
    /// A black sail with the Sun off the orbit normal: moving the node also moves p and e.
    BlackSailOffNormal {
        /// Angle of S from the normal [rad].
        sun_normal_angle: f64,
        /// S . X2.
        d: f64,
        /// In-plane component A of S.
        a: f64,
        /// In-plane component B of S.
        b: f64,
    },
    /// The Sun in the orbit plane: no normal force.
    SunInOrbitPlane,
    /// Part of the revolution is in shadow.
    Shadow {
        /// Shadowed fraction of the revolution.
        fraction: f64,
        /// Angle of S from the normal [rad].
        sun_normal_angle: f64,
    },
    /// One element misses its target.
    Missed {
        /// The element.
        channel: Channel,
        /// What it wanted per revolution.
        target: f64,
        /// What it achieves.
        achieved: f64,
        /// The miss in metres (weights W).
        residual_m: f64,
    },
    /// The plan misses its target by more than [`SHORTFALL_M`] metres per revolution (the
    /// weighted residual's norm: for a, the along-track drift the miss adds in one
    /// revolution), for the reason `cause`.
    Shortfall {
        /// The miss [m per revolution].
        miss_m: f64,
        /// Why the sail could not do more.
        cause: ShortfallCause,
        /// Fraction of the revolution the sail is on.
        duty: f64,
        /// Fraction of the revolution lit.
        lit_fraction: f64,
        /// Fraction of the on-time flown at the largest tilt.
        at_max_tilt: f64,
        /// The smallest A/m0 [m²/kg] that meets the target on the plan's columns (None: no
        /// sail of any size does, the cone of normals and the lit arcs cannot).
        required_area_to_mass: Option<f64>,
    },
    /// The QP failed and the sail stays off.
    QpFailed {
        /// The solver's last status.
        solver: String,
    },
}

impl std::fmt::Display for PlanLimit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanLimit::SailTooSmall { duty, area_to_mass } => write!(
                f,
                "the sail is on {:.0}% of the revolution: A/m0 = {:.3} m^2/kg is too small for the target",
                duty * 100.0,
                area_to_mass
            ),
            PlanLimit::BlackSailOffNormal {
                sun_normal_angle,
                d,
                a,
                b,
            } => write!(
                f,
                "black sail with the Sun {:.2} deg off the orbit normal: its force is always -S, so \
                 moving the node (S . X2 = {:.3}) also moves p and pumps e through the in-plane \
                 components A = {:.3}, B = {:.3} of S (averaged Gauss equations)",
                sun_normal_angle.to_degrees(),
                d,
                a,
                b
            ),
            PlanLimit::SunInOrbitPlane => f.write_str(
                "the Sun is in the orbit plane: no normal force, the node and i cannot be moved",
            ),
            PlanLimit::Shadow {
                fraction,
                sun_normal_angle,
            } => write!(
                f,
                "{:.0}% of the revolution is in shadow (the Sun {:.1} deg from the orbit normal), \
                 where the sail gives no force",
                100.0 * fraction,
                sun_normal_angle.to_degrees()
            ),
            PlanLimit::Missed {
                channel,
                target,
                achieved,
                residual_m,
            } => write!(
                f,
                "{} misses its target by {:.3e} ({:.3} m): wanted {:.3e}, achieved {:.3e}",
                channel,
                achieved - target,
                residual_m,
                target,
                achieved
            ),
            PlanLimit::Shortfall {
                miss_m,
                cause,
                duty,
                lit_fraction,
                at_max_tilt,
                required_area_to_mass,
            } => write!(
                f,
                "the plan misses by {miss_m:.2} m per revolution: {cause} (on {:.0}% of the \
                 revolution, {:.0}% lit, {:.0}% of the on-time at the largest tilt; {})",
                100.0 * duty,
                100.0 * lit_fraction,
                100.0 * at_max_tilt,
                match required_area_to_mass {
                    Some(s) => format!("the target needs A/m0 >= {s:.2} m^2/kg"),
                    None => "no sail of any size meets the target with these normals".into(),
                }
            ),
            PlanLimit::QpFailed { solver } => write!(
                f,
                "the QP solver failed ({solver}): the sail stays off this revolution"
            ),
        }
    }
}

/// Serialises limits as objects with their `code`, their numbers and their `message`, so that
/// readers of the JSON need not format the explanation again.
pub fn serialize_limits<S: serde::Serializer>(
    limits: &[PlanLimit],
    s: S,
) -> Result<S::Ok, S::Error> {
    #[derive(Serialize)]
    struct WithMessage<'a> {
        #[serde(flatten)]
        limit: &'a PlanLimit,
        message: String,
    }
    s.collect_seq(limits.iter().map(|limit| WithMessage {
        limit,
        message: limit.to_string(),
    }))
}

/// Names of the controlled differential elements, in order.
pub const CHANNELS: [&str; 5] = ["raan", "inc", "a", "q", "k"];

/// Planner settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSettings {
    /// Number of equal bins of u per revolution.
    pub bins: usize,
    /// Largest tilt beta of the normal from the Sun direction [rad] (reflective sails).
    pub max_tilt: f64,
    /// Number of tilt values in (0, max_tilt] besides beta = 0 (reflective sails).
    pub tilts: usize,
    /// Number of azimuths about S for each tilt (reflective sails).
    pub azimuths: usize,
    /// Price of sail use in the objective, in metres² per unit fraction (small).
    pub usage_weight: f64,
    /// Largest angle [rad] through which the sail normal may turn over one revolution, summed
    /// from arc to arc in order of u and back to the first arc (None: unlimited). When the
    /// best profile turns more, the plan is re-solved with the normals restricted to a cone
    /// about its dominant normal, halved until the profile fits (a single normal turns 0).
    pub max_slew: Option<f64>,
    /// Factor on the weight of the change of a in the objective (1: a metre of a counts as
    /// the 3 pi m of along-track drift it causes in one revolution). A miss in a is
    /// integrated twice, into a and then into the along-track position, while a miss in
    /// Omega, i, q or k only once: counting it over the `a_weight` revolutions the loop takes
    /// to make it up makes the plan give up those elements first when the sail cannot do
    /// everything.
    pub a_weight: f64,
}

impl PlannerSettings {
    /// Most tilt values [`PlannerSettings::tilts`] (the LP's size is bounded as well, by
    /// [`crate::environment::limits::Limits::check_planner`]).
    pub const MAX_TILTS: usize = 90;
    /// Most azimuths [`PlannerSettings::azimuths`].
    pub const MAX_AZIMUTHS: usize = 360;

    /// Checks the settings: the one place the planner's limits are enforced (the scenario's
    /// `[maintain]` table and the requirement LP apply these rules).
    ///
    /// # Errors
    /// [`PlanError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |field, value, requirement| {
            Err(PlanError::Invalid {
                field,
                value,
                requirement,
            })
        };
        if !(4..=720).contains(&self.bins) {
            return bad("bins", self.bins as f64, "must be in [4, 720]");
        }
        if !(self.max_tilt.is_finite() && (0.0..PI / 2.0).contains(&self.max_tilt)) {
            return bad("max_tilt", self.max_tilt, "must be in [0, pi/2) rad");
        }
        if !(self.a_weight.is_finite() && self.a_weight >= 1.0 && self.a_weight <= 1e4) {
            return bad("a_weight", self.a_weight, "must be in [1, 1e4]");
        }
        if self.tilts > Self::MAX_TILTS {
            return bad("tilts", self.tilts as f64, "must be in [0, 90]");
        }
        if !(1..=Self::MAX_AZIMUTHS).contains(&self.azimuths) {
            return bad("azimuths", self.azimuths as f64, "must be in [1, 360]");
        }
        if !(self.usage_weight.is_finite() && self.usage_weight >= 0.0) {
            return bad(
                "usage_weight",
                self.usage_weight,
                "must be finite and >= 0 m^2",
            );
        }
        if let Some(r) = self.max_slew
            && !(r.is_finite() && r >= 0.0)
        {
            return bad("max_slew", r, "must be finite and >= 0 rad/rev");
        }
        Ok(())
    }
}

impl SailLimits {
    /// Checks the sail: a finite A/m0 >= 0 and a reflectivity in [0, 1].
    ///
    /// # Errors
    /// [`PlanError::Invalid`] naming the field.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(self.area_to_mass.is_finite() && self.area_to_mass >= 0.0) {
            return Err(PlanError::Invalid {
                field: "area_to_mass",
                value: self.area_to_mass,
                requirement: "must be finite and >= 0 m^2/kg",
            });
        }
        if !(0.0..=1.0).contains(&self.reflectivity) {
            return Err(PlanError::Invalid {
                field: "reflectivity",
                value: self.reflectivity,
                requirement: "must be in [0, 1]",
            });
        }
        Ok(())
    }
}

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            bins: 24,
            max_tilt: 60f64.to_radians(),
            tilts: 3,
            azimuths: 8,
            usage_weight: 1e-3,
            max_slew: None,
            a_weight: 1.0,
        }
    }
}

/// The sail.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SailLimits {
    /// Area-to-mass ratio A/m0 [m²/kg] (the full sail).
    pub area_to_mass: f64,
    /// Specular reflectivity eps' in [0, 1].
    pub reflectivity: f64,
}

/// One revolution's plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The profile, as arcs in the deputy's u (one revolution, repeated).
    pub schedule: ArcSchedule,
    /// The requested per-revolution change of (Omega [rad], i [rad], a [m], q, k).
    pub target: [f64; 5],
    /// What the profile achieves, by the averaged theory.
    pub achieved: [f64; 5],
    /// achieved - target, in metres of relative position (weights W).
    pub residual_m: [f64; 5],
    /// Fraction of the revolution with the sail on.
    pub duty: f64,
    /// Mean effective area-to-mass ratio over the revolution, sum of x (A/m) cos(beta) / bins
    /// [m²/kg].
    pub mean_effective_area_to_mass: f64,
    /// Fraction of the revolution in shadow (cylindrical model on the mean orbit).
    pub shadow_fraction: f64,
    /// Angle through which the normal turns over the revolution, arc to arc [rad].
    pub slew: f64,
    /// Why the residual is what it is, when it is not negligible.
    #[serde(serialize_with = "serialize_limits")]
    pub limits: Vec<PlanLimit>,
    /// How the QP ended.
    pub status: PlanStatus,
    /// The smallest A/m0 [m²/kg] with which some profile on this plan's columns meets its
    /// target within [`REQUIRED_TOL_M`] on every element (the requirement LP on the loop's
    /// own columns): the sail this revolution needs. None when no sail of any size does
    /// (the cone of normals and the lit arcs cannot produce the change asked).
    pub required_area_to_mass: Option<f64>,
}

/// The tolerance [m per revolution, per element, weighted] of
/// [`Plan::required_area_to_mass`]: a profile within it on all five elements misses by at
/// most sqrt(5) times it, 0.11 m, under [`SHORTFALL_M`].
pub const REQUIRED_TOL_M: f64 = 0.05;

/// How one QP solve ended: the status, and the solver's own status text.
#[derive(Debug, Clone, PartialEq)]
struct QpEnd {
    status: PlanStatus,
    solver: String,
}

/// Errors of [`plan`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A setting is out of range.
    #[error("planner setting `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// Clarabel refused the QP's settings.
    #[error("the sail planner's QP settings are refused: {0}")]
    QpSettings(Shared<DefaultSettingsBuilderError>),
    /// Clarabel refused the QP's data.
    #[error("the sail planner's QP could not be set up: {0}")]
    Setup(Shared<SolverError>),
    /// The planned arcs do not form a profile.
    #[error("the sail planner's profile: {0}")]
    Profile(#[from] ScheduleError),
}

pub(crate) fn candidates(settings: &PlannerSettings, reflectivity: f64) -> Vec<Attitude> {
    let mut out = vec![Attitude::SunCone {
        cos_beta: 1.0,
        azimuth: 0.0,
    }];
    if reflectivity > 0.0 {
        for t in 1..=settings.tilts {
            let beta = settings.max_tilt * t as f64 / settings.tilts as f64;
            for a in 0..settings.azimuths {
                out.push(Attitude::SunCone {
                    cos_beta: beta.cos(),
                    azimuth: TAU * a as f64 / settings.azimuths as f64,
                });
            }
        }
    }
    out
}

/// Element weights W [m per unit of each element].
pub(crate) fn weights(el: &OrbitElements) -> [f64; 5] {
    let r = el.p;
    [
        r * el.inc.sin().abs().max(0.1),
        r,
        3.0 * PI,
        2.0 * r,
        2.0 * r,
    ]
}

/// The deputy's orbit over a planned revolution, as the planner sees it: mean elements whose
/// node regresses at `raan_rate` [rad per rad of u] (the J2 secular rate), optionally turned
/// into osculating elements point by point with the first-order J2 map.
///
/// The osculating view matters for the along-track channel: with the Sun near the orbit
/// normal the sail's force lies along the normal, and its in-plane part comes from the
/// J2 short-period wobble of the osculating plane (about J2 (R/p)² sin i cos i ~ 3e-4 rad,
/// at 2u). Over a half-orbit arc that wobble changes a by some 0.02 m per revolution on the
/// paper's orbit, which a frozen mean plane does not see and the along-track loop then has to
/// chase (docs/method.md, sec. 8.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrbitPath<'a> {
    /// Mean elements at the start of the revolution (u = 0 at the mean node).
    pub mean: OrbitElements,
    /// Node rate [rad per rad of u].
    pub raan_rate: f64,
    /// The body for the mean-to-osculating map; None keeps the frozen mean orbit.
    pub body: Option<&'a crate::environment::body::Body>,
    /// Weight w of the sail's along-track displacement within the planned revolution in the
    /// change of a the planner sees: its a row is da - w D / (3 pi), D the displacement by
    /// the next node ([`crate::theory::averaged::along_track_kernel`]), so that w = 1 counts
    /// D as one revolution of the drift a change of a gives. 0: the averaged model's da.
    pub along_track_weight: f64,
    /// The mean-to-osculating map along this orbit as a trigonometric polynomial in u
    /// ([`ShortPeriodFit`], made by [`OrbitPath::with_fit`]), which [`OrbitPath::at`] then
    /// evaluates instead of the map; None: the map at each point.
    pub short_period: Option<ShortPeriodFit>,
}

impl OrbitPath<'_> {
    /// A frozen orbit whose node moves at `raan_rate` [rad per rad of u].
    pub fn frozen(el: &OrbitElements, raan_rate: f64) -> Self {
        OrbitPath {
            mean: *el,
            raan_rate,
            body: None,
            along_track_weight: 0.0,
            short_period: None,
        }
    }

    /// The same path with its mean-to-osculating map fitted along the revolution
    /// ([`ShortPeriodFit::new`]: 17 evaluations of the map, and two checks, instead of one
    /// per point; within [`crate::orbit::mean::FIT_TOLERANCE`] of the map). Unchanged
    /// without a body, with a fit already, or where the fit is refused.
    #[must_use]
    pub fn with_fit(self) -> Self {
        match (self.body, self.short_period) {
            (Some(b), None) => OrbitPath {
                short_period: ShortPeriodFit::new(b, &self.mean, self.raan_rate),
                ..self
            },
            _ => self,
        }
    }

    /// The elements at mean argument of latitude `u` [rad]: osculating ones (with their own,
    /// osculating u) when a body is given, else the mean ones.
    pub fn at(&self, u: f64) -> OrbitElements {
        match (self.body, &self.short_period) {
            (Some(_), Some(fit)) => fit.osculating(&self.mean, self.raan_rate, u),
            (Some(b), None) => {
                let m = OrbitElements {
                    raan: self.mean.raan + self.raan_rate * u,
                    u,
                    ..self.mean
                };
                crate::orbit::mean::mean_to_osculating(b, &m).unwrap_or(m)
            }
            (None, _) => OrbitElements {
                raan: self.mean.raan + self.raan_rate * u,
                u,
                ..self.mean
            },
        }
    }
}

/// One Gauss-Legendre node of an arc, with everything there that does not depend on the
/// attitude (made once per node, not once per candidate normal): the Sun direction at the
/// mean u (which stands for the time), the Sun-cone frame about it ([`sun_cone_frame`]), the
/// orbital frame (for attitudes other than Sun-cone ones), and the node's row of the
/// quadrature as a matrix: the first-order rates d(Omega, i, a, q, k)/du are linear in the
/// sail's acceleration (Gauss's equations), so `d` = half-width x weight x (the rates of
/// d(Omega, i, p, q, k)/du per unit force in the orbital frame, with a from p, q, k and the
/// along-track term folded in, as [`nodes_sensitivity`] uses them) x the rotation into the
/// orbital frame, and the node's share of a column is `d` times the inertial acceleration.
struct Node {
    m: Matrix3<f64>,
    s: Vector3<f64>,
    cone: (Vector3<f64>, Vector3<f64>),
    d: SMatrix<f64, 5, 3>,
}

type ArcNodes = [Node; 8];

/// The 8-point Gauss-Legendre nodes of [u1, u2], the rule `(x, w)` (`gauss_legendre::<8>()`)
/// made once by the caller (its Newton iterations cost about as much as a node).
fn arc_nodes(
    (x, w): &([f64; 8], [f64; 8]),
    mu: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    u1: f64,
    u2: f64,
) -> ArcNodes {
    let h = u2 - u1;
    std::array::from_fn(|j| {
        let u = u1 + 0.5 * h * (x[j] + 1.0);
        node_at(mu, orbit, sun, u, 0.5 * h * w[j])
    })
}

/// The [`Node`] at mean u `u` [rad] with quadrature weight `hw` [rad].
fn node_at(mu: f64, orbit: &OrbitPath, sun: &SunPath, u: f64, hw: f64) -> Node {
    let el = orbit.at(u);
    let s = sun.at(u);
    let su_cu = el.u.sin_cos();
    let si_ci = el.inc.sin_cos();
    let (so, co) = el.raan.sin_cos();
    let m = osc_matrix_trig(so, co, si_ci.0, si_ci.1, su_cu.0, su_cu.1);
    // a from p, q, k point by point: da = (dp + 2 a (q dq + k dk)) / (1 - e²).
    let e2 = el.q * el.q + el.k * el.k;
    let a = el.p / (1.0 - e2);
    let mut rows = SMatrix::<f64, 5, 3>::zeros();
    for c in 0..3 {
        let mut f = Vector3::zeros();
        f[c] = 1.0;
        let r = gauss_rates_first_order_trig(mu, &el, su_cu, si_ci, &f);
        let mut da = (r[2] + 2.0 * a * (el.q * r[3] + el.k * r[4])) / (1.0 - e2);
        if orbit.along_track_weight != 0.0 {
            da -= orbit.along_track_weight * along_track_kernel_trig(el.p, el.u, su_cu, &r)
                / (3.0 * PI);
        }
        for (e, v) in [r[0], r[1], da, r[3], r[4]].into_iter().enumerate() {
            rows[(e, c)] = hw * v;
        }
    }
    Node {
        m,
        s,
        cone: sun_cone_frame(&s),
        d: rows * m,
    }
}

/// Chebyshev points per bin of the exact arcs' interpolants ([`BinRates`]).
const ARC_CHEB: usize = 12;

/// The rates of one bin's lit part [lo, hi] (mean u [rad]) at [`ARC_CHEB`] Chebyshev points
/// of the first kind, everything there but the attitude ([`Node`] with weight 1), for the
/// exact change of the correction passes' arcs. The rates along the bin are smooth (the
/// orbit's harmonics of u, the fitted short-period map's up to degree 8, and the Sun's slow
/// motion), so their interpolating polynomial of degree 11 integrates any sub-arc of the bin
/// to round-off (the remainder of the k-th harmonic over a bin of width w is about
/// (k w / 2)^12 / (2^11 12!), 1e-12 for k = 8 at 24 bins), where a new 8-point Gauss-Legendre
/// quadrature per arc and pass re-evaluated the orbit, the Sun and the frames each time:
/// the passes move an arc's edges, not its normal or its bin (Trefethen, *Approximation
/// Theory and Approximation Practice*, ch. 8 and 19).
struct BinRates {
    lo: f64,
    hi: f64,
    /// The Chebyshev points x_i in [-1, 1].
    x: [f64; ARC_CHEB],
    nodes: Vec<Node>,
}

impl BinRates {
    fn new(mu: f64, orbit: &OrbitPath, sun: &SunPath, lo: f64, hi: f64) -> Self {
        let x: [f64; ARC_CHEB] =
            std::array::from_fn(|i| (PI * (i as f64 + 0.5) / ARC_CHEB as f64).cos());
        let nodes = x
            .iter()
            .map(|xi| node_at(mu, orbit, sun, 0.5 * (lo + hi) + 0.5 * (hi - lo) * xi, 1.0))
            .collect();
        BinRates { lo, hi, x, nodes }
    }

    /// The weights of the interpolant's integral over [u1, u2] (within [lo, hi]) on the
    /// nodes: with x = (2u - lo - hi) / (hi - lo), the interpolant is sum_k c_k T_k(x) with
    /// c_k = (2 / N) sum_i f_i T_k(x_i) (c_0 halved), and T_k integrates to
    /// (T_{k+1} / (k + 1) - T_{k-1} / (k - 1)) / 2 (k >= 2), x²/2 (k = 1), x (k = 0).
    fn weights(&self, u1: f64, u2: f64) -> [f64; ARC_CHEB] {
        let half = 0.5 * (self.hi - self.lo);
        let mid = 0.5 * (self.hi + self.lo);
        let ends = [(u1 - mid) / half, (u2 - mid) / half];
        // T_0 .. T_N at both ends.
        let mut t = [[0.0; ARC_CHEB + 1]; 2];
        for (te, &x) in t.iter_mut().zip(&ends) {
            te[0] = 1.0;
            te[1] = x;
            for k in 1..ARC_CHEB {
                te[k + 1] = 2.0 * x * te[k] - te[k - 1];
            }
        }
        let antider = |te: &[f64; ARC_CHEB + 1], x: f64, k: usize| -> f64 {
            match k {
                0 => x,
                1 => 0.5 * x * x,
                _ => 0.5 * (te[k + 1] / (k + 1) as f64 - te[k - 1] / (k - 1) as f64),
            }
        };
        let int: [f64; ARC_CHEB] =
            std::array::from_fn(|k| antider(&t[1], ends[1], k) - antider(&t[0], ends[0], k));
        std::array::from_fn(|i| {
            // T_k(x_i) by the recurrence.
            let xi = self.x[i];
            let (mut t0, mut t1) = (1.0, xi);
            let mut w = int[0] + 2.0 * xi * int[1];
            for ik in &int[2..] {
                let t2 = 2.0 * xi * t1 - t0;
                w += 2.0 * t2 * ik;
                (t0, t1) = (t1, t2);
            }
            w * half / ARC_CHEB as f64
        })
    }

    /// The change of (Omega, i, a, q, k) from `sail` flying `attitude` over [u1, u2].
    fn arc(
        &self,
        pressure: f64,
        sail: &SailLimits,
        attitude: &Attitude,
        u1: f64,
        u2: f64,
    ) -> [f64; 5] {
        let att = NodeAttitude::of(attitude);
        let w = self.weights(u1, u2);
        let mut acc = nalgebra::Vector5::zeros();
        for (node, wi) in self.nodes.iter().zip(w) {
            let n = att.normal(node);
            let f = sail_acceleration(pressure, sail.area_to_mass, sail.reflectivity, &node.s, &n);
            acc += node.d * f * wi;
        }
        acc.into()
    }
}

/// The exact change of `arc` from the bins' interpolants (`rates`, made on first use) when
/// it lies within lit parts of bins (`lit_parts`, of width `du` in u), one piece per bin;
/// None when it does not.
#[expect(
    clippy::too_many_arguments,
    reason = "the orbit, the Sun, the sail, the bins and their interpolants"
)]
fn arc_from_bins(
    mu: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    sail: &SailLimits,
    lit_parts: &[Option<(f64, f64)>],
    rates: &mut [Option<BinRates>],
    arc: &Arc,
) -> Option<[f64; 5]> {
    let nb = lit_parts.len();
    let du = TAU / nb as f64;
    let sail = SailLimits {
        area_to_mass: arc.area_to_mass,
        ..*sail
    };
    let mut out = [0.0; 5];
    let mut cursor = arc.u_start;
    let mut b = ((arc.u_start / du).floor().max(0.0) as usize).min(nb - 1);
    while cursor < arc.u_end - 1e-12 {
        let (lo, hi) = lit_parts.get(b).copied().flatten()?;
        if cursor < lo - 1e-12 || cursor > hi + 1e-12 {
            return None;
        }
        let end = arc.u_end.min(hi);
        if end > cursor {
            let r = rates[b].get_or_insert_with(|| BinRates::new(mu, orbit, sun, lo, hi));
            let g = r.arc(pressure, &sail, &arc.attitude, cursor.max(lo), end);
            for e in 0..5 {
                out[e] += g[e];
            }
        }
        cursor = end;
        b += 1;
        if b >= nb && cursor < arc.u_end - 1e-12 {
            return None;
        }
    }
    Some(out)
}

/// An attitude's normal at a node, with a [`Attitude::SunCone`]'s sin(beta) and (sin, cos)
/// of its azimuth made once for all nodes (the same numbers as [`Attitude::normal`], bit for
/// bit).
#[derive(Clone, Copy)]
enum NodeAttitude<'a> {
    Cone { cb: f64, sb: f64, sp: f64, cp: f64 },
    Other(&'a Attitude),
}

impl<'a> NodeAttitude<'a> {
    fn of(attitude: &'a Attitude) -> Self {
        match *attitude {
            Attitude::SunCone { cos_beta, azimuth } => {
                let (sp, cp) = azimuth.sin_cos();
                NodeAttitude::Cone {
                    cb: cos_beta,
                    sb: (1.0 - cos_beta * cos_beta).max(0.0).sqrt(),
                    sp,
                    cp,
                }
            }
            _ => NodeAttitude::Other(attitude),
        }
    }

    fn normal(&self, node: &Node) -> Vector3<f64> {
        self.normal_at(&node.s, node.cone, &node.m)
    }

    /// The normal for Sun direction `s`, its Sun-cone frame `cone` and the orbital frame
    /// `m`.
    fn normal_at(
        &self,
        s: &Vector3<f64>,
        cone: (Vector3<f64>, Vector3<f64>),
        m: &Matrix3<f64>,
    ) -> Vector3<f64> {
        match *self {
            NodeAttitude::Cone { cb, sb, sp, cp } => {
                let (e1, e2) = cone;
                s * cb + (e1 * cp + e2 * sp) * sb
            }
            NodeAttitude::Other(a) => a.normal(s, m),
        }
    }
}

/// The quadrature over an arc's `nodes` of the sail's first-order rates
/// d(Omega, i, a, q, k)/du flying `attitude` (a from p, q, k point by point, less the
/// along-track term of [`OrbitPath::along_track_weight`]; see [`Node`]).
fn nodes_sensitivity(
    nodes: &ArcNodes,
    pressure: f64,
    sail: &SailLimits,
    attitude: &Attitude,
) -> [f64; 5] {
    let att = NodeAttitude::of(attitude);
    let mut acc = nalgebra::Vector5::zeros();
    for node in nodes {
        let n = att.normal(node);
        let f = sail_acceleration(pressure, sail.area_to_mass, sail.reflectivity, &node.s, &n);
        acc += node.d * f;
    }
    acc.into()
}

/// The quadratures over an arc's `nodes` of `d` times the Sun direction and times the two
/// axes of the Sun-cone frame, (S, E1, E2): with them a [`Attitude::SunCone`] column is a
/// combination of three vectors ([`cone_coefficients`]) instead of a sum over the nodes.
fn cone_basis(nodes: &ArcNodes) -> [nalgebra::Vector5<f64>; 3] {
    let mut out = [nalgebra::Vector5::zeros(); 3];
    for node in nodes {
        let (e1, e2) = node.cone;
        out[0] += node.d * node.s;
        out[1] += node.d * e1;
        out[2] += node.d * e2;
    }
    out
}

/// The coefficients (on S, e1, e2) of the acceleration of `sail` flying the Sun-cone
/// attitude (cos beta, azimuth) at pressure `pressure` [N/m²]: the normal is
/// n = cb S + sb (cp e1 + sp e2) with n.S = cb >= 0, and [`sail_acceleration`] is
/// k (1 - rho) S + 2 rho k cb n with k = -P cb A/m0, so a = (k (1 - rho) + 2 rho k cb²,
/// 2 rho k cb sb cp, 2 rho k cb sb sp) [m/s²]. The frame (S, e1, e2) is the same at every node
/// ([`sun_cone_frame`]), and the rates are linear in the acceleration, so the column is
/// a . (S, E1, E2) of [`cone_basis`]: the same as [`nodes_sensitivity`] to round-off.
pub(crate) fn cone_coefficients(
    pressure: f64,
    sail: &SailLimits,
    cos_beta: f64,
    azimuth: f64,
) -> [f64; 3] {
    if sail.area_to_mass == 0.0 {
        return [0.0; 3];
    }
    let cb = cos_beta;
    let sb = (1.0 - cb * cb).max(0.0).sqrt();
    let (sp, cp) = azimuth.sin_cos();
    let k = -pressure * cb * sail.area_to_mass;
    let kn = k * 2.0 * sail.reflectivity * cb;
    [
        k * (1.0 - sail.reflectivity) + kn * cb,
        kn * sb * cp,
        kn * sb * sp,
    ]
}

/// The averaged per-revolution change of (Omega, i, a, q, k) from a sail flying `attitude` at
/// full area over [u1, u2] (mean argument of latitude from the node [rad]) along `orbit`,
/// with Sun direction `sun` (first order: eq. 1 with gamma = 1 at the orbit's elements; a
/// from p, q, k by da = (dp + 2 a (q dq + k dk)) / (1 - e²), point by point).
#[expect(
    clippy::too_many_arguments,
    reason = "the physics of one arc: orbit, Sun, pressure, sail, attitude and the arc's two ends"
)]
pub fn arc_sensitivity_on(
    mu: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    sail: &SailLimits,
    attitude: &Attitude,
    u1: f64,
    u2: f64,
) -> [f64; 5] {
    // One attitude: the rates of its own acceleration at each node (the 5x3 matrices of
    // [`arc_nodes`] pay off only over many candidate normals).
    let (x, w) = gauss_legendre::<8>();
    let h = u2 - u1;
    let mut acc = [0.0; 5];
    let att = NodeAttitude::of(attitude);
    for (xj, wj) in x.iter().zip(w) {
        let u = u1 + 0.5 * h * (xj + 1.0);
        let el = orbit.at(u);
        let s = sun.at(u);
        let su_cu = el.u.sin_cos();
        let si_ci = el.inc.sin_cos();
        let (so, co) = el.raan.sin_cos();
        let m = osc_matrix_trig(so, co, si_ci.0, si_ci.1, su_cu.0, su_cu.1);
        let cone = match att {
            NodeAttitude::Cone { .. } => sun_cone_frame(&s),
            NodeAttitude::Other(_) => (Vector3::zeros(), Vector3::zeros()),
        };
        let n = att.normal_at(&s, cone, &m);
        let f = m * sail_acceleration(pressure, sail.area_to_mass, sail.reflectivity, &s, &n);
        let r = gauss_rates_first_order_trig(mu, &el, su_cu, si_ci, &f);
        // a from p, q, k point by point: da = (dp + 2 a (q dq + k dk)) / (1 - e²).
        let e2 = el.q * el.q + el.k * el.k;
        let a = el.p / (1.0 - e2);
        let mut da = (r[2] + 2.0 * a * (el.q * r[3] + el.k * r[4])) / (1.0 - e2);
        if orbit.along_track_weight != 0.0 {
            da -= orbit.along_track_weight * along_track_kernel_trig(el.p, el.u, su_cu, &r)
                / (3.0 * PI);
        }
        for (c, v) in [r[0], r[1], da, r[3], r[4]].into_iter().enumerate() {
            acc[c] += 0.5 * h * wj * v;
        }
    }
    acc
}

/// Plans one revolution for the deputy with elements `el` (its own u representation; the node
/// moving at `raan_rate` [rad per rad of u]),
/// Sun direction along `sun`, pressure `pressure` [N/m²] and shadow model `shadow` (with body
/// radius `body_radius` [m]), so that the sail changes (Omega, i, a, q, k) by `target` over
/// the revolution.
///
/// # Errors
/// [`PlanError`] for bad settings or a solver failure.
#[expect(
    clippy::too_many_arguments,
    reason = "the frozen-plane form of plan_on, kept for its callers; plan_on's inputs plus the node rate"
)]
pub fn plan(
    mu: f64,
    body_radius: f64,
    el: &OrbitElements,
    raan_rate: f64,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &SailLimits,
    target: &[f64; 5],
    settings: &PlannerSettings,
) -> Result<Plan, PlanError> {
    plan_on(
        mu,
        body_radius,
        &OrbitPath::frozen(el, raan_rate),
        sun,
        pressure,
        shadow,
        sail,
        target,
        settings,
    )
}

/// [`plan`] along `orbit` (the closed loop passes the osculating path of the deputy's mean
/// elements, see [`OrbitPath`]).
///
/// # Errors
/// [`PlanError`] for bad settings or a solver failure.
#[expect(
    clippy::too_many_arguments,
    reason = "the planner's inputs are independent physical quantities (orbit, Sun, pressure, shadow, sail, target, settings)"
)]
pub fn plan_on(
    mu: f64,
    body_radius: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &SailLimits,
    target: &[f64; 5],
    settings: &PlannerSettings,
) -> Result<Plan, PlanError> {
    plan_on_warm(
        mu,
        body_radius,
        orbit,
        sun,
        pressure,
        shadow,
        sail,
        target,
        settings,
        &mut PlanWarm::default(),
    )
}

/// What one revolution's plan leaves to start the next one's solvers from: the dual
/// multipliers of its first QP solve, and the columns and basis of its sizing LP's optimum. Only
/// starting points: the QP is strictly convex and its solver stops at the same test of the
/// gradient from any start (falling back to a cold start when the warm one fails), and the
/// sizing LP's optimum is certified on every column whatever set it starts from. The closed
/// loop keeps one across its revolutions (the problem changes little from one revolution to
/// the next).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlanWarm {
    /// The multipliers [m] of the last plan's first QP solve.
    pub(crate) dual: Option<[f64; 5]>,
    /// The last sizing LP's optimum: the (bin, candidate) pairs it flies and its basis.
    pub(crate) sizing: crate::control::sizing::SizingWarm,
}

/// [`plan_on`], its solvers started from `warm` (the last revolution's, updated here).
///
/// # Errors
/// As [`plan_on`].
#[expect(
    clippy::too_many_arguments,
    reason = "plan_on's inputs and the warm start"
)]
pub fn plan_on_warm(
    mu: f64,
    body_radius: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &SailLimits,
    target: &[f64; 5],
    settings: &PlannerSettings,
    warm: &mut PlanWarm,
) -> Result<Plan, PlanError> {
    let el = &orbit.mean;
    validate_inputs(settings, sail, target)?;
    let cands = candidates(settings, sail.reflectivity);
    let nb = settings.bins;
    let wts = weights(el);
    // The QP's weights: the change of a counted `a_weight` times (see the field).
    let mut qp_wts = wts;
    qp_wts[2] *= settings.a_weight;
    let Columns {
        cols,
        lit_parts,
        lit_total,
    } = columns(
        mu,
        body_radius,
        orbit,
        sun,
        pressure,
        shadow,
        sail,
        &cands,
        nb,
    );
    // Fractions, then the schedule; with a slew limit, re-solved on a shrinking cone of
    // candidate normals about the plan's dominant one until the normal's travel over the
    // revolution fits.
    let s0 = sun.at(0.0);
    let ident = nalgebra::Matrix3::identity();
    let normal_of = |c: usize| cands[c].normal(&s0, &ident);
    let mut allowed: Option<(Vector3<f64>, f64)> = None;
    let (_x, status, arcs, duty, eff, slew, achieved) = loop {
        let (active, used_cols) = in_cone(&cols, &normal_of, allowed);
        // A fraction x of a bin flies a centred sub-arc, whose effect is x times the whole
        // bin's only to second order in the bin width (relative error about
        // (1 - x²) w² / 24, 0.3% at 24 bins): a few partly used mirror bins at 15 m²/kg leave
        // some 0.1-0.3 m of a per revolution unplanned once the Sun is off the normal. So
        // the profile's exact change is computed on its arcs and the target corrected for
        // the difference, twice (a fixed point; it converges because the error varies
        // slowly with the fractions).
        let (x, status, arcs, duty, eff, exact) = Corrected {
            mu,
            orbit,
            sun,
            pressure,
            sail,
            settings,
            cands: &cands,
            cols: &cols,
            lit_parts: &lit_parts,
            wts: &qp_wts,
        }
        .solve(&active, &used_cols, target, &mut warm.dual)?;
        let slew = slew_travel(&arcs, &s0);
        let fits = settings.max_slew.is_none_or(|m| slew <= m + 1e-12);
        if fits || allowed.is_some_and(|(_, h)| h < 1e-4) {
            break (x, status, arcs, duty, eff, slew, exact);
        }
        // The cone of allowed normals is centred on the Sun direction (the untilted normal,
        // candidate 0) and shrinks by a fifth from the widest tilt the plan used: the
        // profiles tilt their normal to both sides to steer a, q and k, and a cone about S
        // keeps both sides while it bounds the turns (a cone about the most used, tilted
        // normal left pushes of one sign only, and a changed by decimetres per revolution).
        allowed = Some(shrunk_cone(&cols, &x, cands.len(), &normal_of, allowed));
    };
    let schedule = ArcSchedule::new(arcs)?;
    let residual_m: [f64; 5] = std::array::from_fn(|e| wts[e] * (achieved[e] - target[e]));
    let mut limits = explain(
        el,
        &sun.at(0.0),
        sail,
        target,
        &achieved,
        &residual_m,
        &wts,
        duty,
        1.0 - lit_total / TAU,
    );
    let miss_m = residual_m.iter().map(|r| r * r).sum::<f64>().sqrt();
    // The sail this revolution needs (the requirement LP on the plan's own columns, started
    // from the last revolution's optimum), which also names a shortfall's cause; None as
    // well when both of its solvers fail, which the cause then says.
    let sizing = crate::control::sizing::smallest_sail_warm(
        &cols,
        sail.area_to_mass,
        nb,
        &wts,
        target,
        REQUIRED_TOL_M,
        &mut warm.sizing,
    );
    let sizing_failed = sizing.is_err();
    let required = sizing.unwrap_or(None);
    if miss_m > SHORTFALL_M {
        let g = SunGeometry::new(&sun.at(0.0), el.raan, el.inc);
        let miss = Shortfall {
            miss_m,
            duty,
            lit: lit_total / TAU,
            slew_limited: allowed.is_some(),
            required,
            sizing_failed,
        };
        limits.push(miss.limit(&schedule, &g, sail, settings));
    }
    if status.status == PlanStatus::QpFailed {
        limits.push(PlanLimit::QpFailed {
            solver: status.solver,
        });
    }
    Ok(Plan {
        schedule,
        target: *target,
        achieved,
        residual_m,
        duty,
        mean_effective_area_to_mass: eff,
        slew,
        shadow_fraction: 1.0 - lit_total / TAU,
        limits,
        status: status.status,
        required_area_to_mass: required,
    })
}

/// The planner's settings, the sail's limits and a finite target.
fn validate_inputs(
    settings: &PlannerSettings,
    sail: &SailLimits,
    target: &[f64; 5],
) -> Result<(), PlanError> {
    settings.validate()?;
    sail.validate()?;
    if target.iter().any(|t| !t.is_finite()) {
        return Err(PlanError::Invalid {
            field: "target",
            value: f64::NAN,
            requirement: "must be finite",
        });
    }
    Ok(())
}

/// A plan that misses its target by more than [`SHORTFALL_M`], before its cause is named.
struct Shortfall {
    /// The weighted miss [m].
    miss_m: f64,
    /// Fraction of the revolution the sail is on.
    duty: f64,
    /// Fraction of the revolution in sunlight.
    lit: f64,
    /// The slew limit shrank the cone of normals.
    slew_limited: bool,
    /// The smallest A/m0 meeting the target on the plan's columns ([`Plan::required_area_to_mass`]).
    required: Option<f64>,
    /// The sizing LP's solvers both failed (`required` is then None but says nothing).
    sizing_failed: bool,
}

impl Shortfall {
    /// The reported limit, with the most likely cause: a black sail whose Sun is off the
    /// orbit normal, the slew limit, shadow (on whenever lit, with part of the orbit dark), a
    /// sail too small (on whenever lit), or the tilt limit (a quarter of the on-time or more
    /// at the largest tilt); a sail too small otherwise.
    fn limit(
        &self,
        schedule: &ArcSchedule,
        g: &SunGeometry,
        sail: &SailLimits,
        settings: &PlannerSettings,
    ) -> PlanLimit {
        let (duty, lit) = (self.duty, self.lit);
        let cos_max = settings.max_tilt.cos();
        let on: f64 = schedule.arcs().iter().map(|a| a.u_end - a.u_start).sum();
        let at_tilt: f64 = schedule
            .arcs()
            .iter()
            .filter(|a| match a.attitude {
                Attitude::SunCone { cos_beta, .. } => cos_beta <= cos_max + 1e-9,
                _ => false,
            })
            .map(|a| a.u_end - a.u_start)
            .sum();
        // The requirement LP on the plan's own columns decides whether size is the reason:
        // "the sail is too small" only when a larger sail would meet the target.
        let geometry = || {
            if sail.reflectivity > 0.0 && settings.max_tilt > 0.0 && at_tilt > 0.25 * on {
                ShortfallCause::TiltLimit
            } else if lit < 0.99 {
                ShortfallCause::Shadow
            } else {
                ShortfallCause::TiltLimit
            }
        };
        let cause = if sail.reflectivity == 0.0 && g.a.hypot(g.b) > 1e-3 {
            ShortfallCause::BlackSailCoupling
        } else if self.slew_limited {
            ShortfallCause::SlewLimit
        } else if self.sizing_failed {
            ShortfallCause::Unsized
        } else {
            match self.required {
                Some(s) if s > sail.area_to_mass * (1.0 + 1e-9) => ShortfallCause::SailTooSmall,
                Some(_) => ShortfallCause::Bins,
                None => geometry(),
            }
        };
        PlanLimit::Shortfall {
            miss_m: self.miss_m,
            cause,
            duty,
            lit_fraction: lit,
            // (+ 0.0: an empty sum is -0.0, printed "-0%".)
            at_max_tilt: if on > 0.0 { at_tilt / on + 0.0 } else { 0.0 },
            required_area_to_mass: self.required,
        }
    }
}

/// One column of the QP: (bin, candidate normal, the per-revolution change of the five
/// elements at A/m0 = 1 m²/kg of the whole bin).
type Column = (usize, usize, [f64; 5]);

/// What [`run_qp`] returns: the fractions, the status and the solver's status text when it
/// solved, else that text.
type QpOutcome = Result<(Vec<f64>, PlanStatus, String), String>;

/// The columns whose normal lies in the cone `allowed` (centre, half-angle [rad]; all when
/// None), as a mask over `cols` and as a list.
fn in_cone<'c>(
    cols: &'c [(usize, usize, [f64; 5])],
    normal_of: &dyn Fn(usize) -> Vector3<f64>,
    allowed: Option<(Vector3<f64>, f64)>,
) -> (Vec<bool>, std::borrow::Cow<'c, [Column]>) {
    let Some((centre, half)) = allowed else {
        // Every column: no copy of them.
        return (vec![true; cols.len()], std::borrow::Cow::Borrowed(cols));
    };
    let active: Vec<bool> = cols
        .iter()
        .map(|(_, c, _)| normal_of(*c).dot(&centre).clamp(-1.0, 1.0).acos() <= half + 1e-12)
        .collect();
    let used_cols = cols
        .iter()
        .zip(&active)
        .filter(|(_, a)| **a)
        .map(|(c, _)| *c)
        .collect();
    (active, std::borrow::Cow::Owned(used_cols))
}

/// The next cone of allowed normals when a plan with fractions `x` turns too far: centred on
/// the Sun direction (candidate 0), its half-angle a fifth less than the widest tilt used
/// (or than the last cone's), and 0 once under 1e-4 rad.
fn shrunk_cone(
    cols: &[(usize, usize, [f64; 5])],
    x: &[f64],
    n_cands: usize,
    normal_of: &dyn Fn(usize) -> Vector3<f64>,
    allowed: Option<(Vector3<f64>, f64)>,
) -> (Vector3<f64>, f64) {
    let mut per_cand = vec![0.0; n_cands];
    for ((_, c, _), xi) in cols.iter().zip(x) {
        per_cand[*c] += xi;
    }
    let centre = normal_of(0);
    let widest = (0..n_cands)
        .filter(|c| per_cand[*c] > 0.0)
        .map(|c| normal_of(c).dot(&centre).clamp(-1.0, 1.0).acos())
        .fold(0.0, f64::max);
    let half = 0.8 * allowed.map_or(widest, |(_, h)| h.min(widest));
    (centre, if half < 1e-4 { 0.0 } else { half })
}

/// A plan's problem with its columns, for [`Corrected::solve`].
struct Corrected<'a> {
    mu: f64,
    orbit: &'a OrbitPath<'a>,
    sun: &'a SunPath,
    pressure: f64,
    sail: &'a SailLimits,
    settings: &'a PlannerSettings,
    cands: &'a [Attitude],
    cols: &'a [(usize, usize, [f64; 5])],
    lit_parts: &'a [Option<(f64, f64)>],
    wts: &'a [f64; 5],
}

/// The fractions of every column, the QP's end, the arcs, the duty, the mean effective A/m0
/// and the profile's exact change per revolution.
type Solved = (Vec<f64>, QpEnd, Vec<Arc>, f64, f64, [f64; 5]);

impl Corrected<'_> {
    /// Solves on the `active` columns (`used_cols`) for `target`, correcting the target for
    /// the profile's exact change on its arcs.
    ///
    /// A fraction x of a bin flies a centred sub-arc, whose effect is x times the whole
    /// bin's only to second order in the bin width (relative error about
    /// (1 - x²) w² / 24, 0.3% at 24 bins): a few partly used mirror bins at 15 m²/kg leave
    /// some 0.1-0.3 m of a per revolution unplanned once the Sun is off the normal. So
    /// the profile's exact change is computed on its arcs and the target corrected for
    /// the difference, twice (a fixed point; it converges because the error varies
    /// slowly with the fractions).
    ///
    /// `first` starts the first solve (on every active column) and receives its multipliers.
    fn solve(
        &self,
        active: &[bool],
        used_cols: &[(usize, usize, [f64; 5])],
        target: &[f64; 5],
        first: &mut Option<[f64; 5]>,
    ) -> Result<Solved, PlanError> {
        let Corrected {
            mu,
            orbit,
            sun,
            pressure,
            sail,
            settings,
            cands,
            cols,
            lit_parts,
            wts,
        } = *self;
        let nb = settings.bins;
        let mut goal = *target;
        let mut pass = 0;
        // The best pass: its miss, its fractions on the columns it solved on, whether those
        // were the first pass's flown columns (else all active ones), and the rest.
        type Best = (f64, Vec<f64>, bool, QpEnd, Vec<Arc>, f64, f64, [f64; 5]);
        let mut best: Option<Best> = None;
        // The columns flown by the first pass (from the second pass on, the passes solve on
        // them alone; see below).
        let mut flown: Option<Vec<bool>> = None;
        // The dual multipliers [m] of the last solve: each pass starts from the last one's,
        // the first from `first`.
        let mut warm: Option<[f64; 5]> = *first;
        let mut cur_cols = std::borrow::Cow::Borrowed(used_cols);
        // The exact change of every arc integrated so far, and the bins' interpolants.
        let mut done: Vec<(Arc, [f64; 5])> = Vec::new();
        let mut rates: Vec<Option<BinRates>> = (0..nb).map(|_| None).collect();
        // The fraction of the exact error each correction takes (halved when a pass does
        // not shrink it; see below) and the last pass's largest weighted error [m].
        let mut step = 1.0;
        let mut last_off = f64::INFINITY;
        // Fractions on the solved columns `xu`, spread over every column by `mask`.
        let spread = |mask: &[bool], xu: &[f64]| -> Vec<f64> {
            let mut it = xu.iter();
            mask.iter()
                .map(|a| {
                    if *a {
                        *it.next().expect("one per active")
                    } else {
                        0.0
                    }
                })
                .collect()
        };
        loop {
            let (xu, status) = solve_polished(
                &cur_cols,
                nb,
                wts,
                &goal,
                settings,
                sail.area_to_mass,
                &mut warm,
            )?;
            if pass == 0 {
                *first = warm;
            }
            // The arcs from the solved columns alone: the columns left out have no fraction,
            // and build_arcs reads the flown columns in their order, so the arcs are those of
            // the fractions over every column.
            let (arcs, duty, eff) = build_arcs(&cur_cols, &xu, lit_parts, cands, sail);
            let mut exact = [0.0; 5];
            for a in &arcs {
                // An arc the passes fly unchanged (a full bin's, between shadow edges or bin
                // edges) is integrated once: the same arc, the same numbers.
                let g = match done.iter().find(|(b, _)| b == a) {
                    Some((_, g)) => *g,
                    None => {
                        let g =
                            arc_from_bins(mu, orbit, sun, pressure, sail, lit_parts, &mut rates, a)
                                .unwrap_or_else(|| {
                                    arc_sensitivity_on(
                                        mu,
                                        orbit,
                                        sun,
                                        pressure,
                                        &SailLimits {
                                            area_to_mass: a.area_to_mass,
                                            ..*sail
                                        },
                                        &a.attitude,
                                        a.u_start,
                                        a.u_end,
                                    )
                                });
                        done.push((*a, g));
                        g
                    }
                };
                for e in 0..5 {
                    exact[e] += g[e];
                }
            }
            pass += 1;
            // The pass whose exact change is nearest the target is kept: where the optimum is
            // not unique, a corrected target can land on a different profile, whose own
            // correction the last pass has not seen. Converged when the exact change is
            // within 0.1 mm (weighted) of the target on every element, or after eight passes.
            let off = (0..5)
                .map(|e| (wts[e] * (exact[e] - target[e])).abs())
                .fold(0.0, f64::max);
            let miss: f64 = (0..5)
                .map(|e| (wts[e] * (exact[e] - target[e])).powi(2))
                .sum();
            let failed = status.status == PlanStatus::QpFailed;
            let any_used = xu.iter().any(|v| *v > 0.0);
            let finish = pass == 8 || off < 1e-4 || failed;
            if best.as_ref().is_none_or(|b| miss < b.0) {
                let on_flown = flown.is_some();
                best = Some((miss, xu, on_flown, status, arcs, duty, eff, exact));
            }
            if finish {
                let (_, xb, on_flown, status, arcs, duty, eff, exact) = best.expect("set above");
                let mask = match (&flown, on_flown) {
                    (Some(f), true) => f.as_slice(),
                    _ => active,
                };
                return Ok((spread(mask, &xb), status, arcs, duty, eff, exact));
            }
            // A full correction converges when the exact change moves by less than twice the
            // goal's move. Where a new arc ordering makes it move more (measured up to 2.02
            // times, in the a row near the edge of a bin), full corrections flip between two
            // profiles that miss on either side by metres. A pass from the third on that does
            // not shrink the error below 0.7 of the last halves the step.
            if pass >= 3 && off > 0.7 * last_off {
                step *= 0.5;
            }
            last_off = off;
            for e in 0..5 {
                goal[e] += step * (target[e] - exact[e]);
            }
            if pass == 1 {
                // The corrections re-solve on the columns the first pass flies: a fraction
                // split between two normals in a bin flies them one after the other, not
                // each centred, so the bins' linear model is off at first order in the bin
                // width there, and the correction is only valid for that profile. Free to
                // use other columns, a corrected target lands on another profile, whose own
                // error the correction has not seen (measured: plans off by 0.5 m of a).
                if any_used {
                    // The first pass is the best so far: its fractions are this pass's.
                    let xb = &best.as_ref().expect("set above").1;
                    let used: Vec<bool> = spread(active, xb).iter().map(|v| *v > 0.0).collect();
                    cur_cols = std::borrow::Cow::Owned(
                        cols.iter()
                            .zip(&used)
                            .filter(|(_, m)| **m)
                            .map(|(c, _)| *c)
                            .collect(),
                    );
                    flown = Some(used);
                }
            }
        }
    }
}

/// The planner's columns: for each bin of u its lit part (None: all in shadow) and, for each
/// candidate normal, the change of (Omega, i, a, q, k) from the sail flying it over that part.
pub(crate) struct Columns {
    /// (bin, candidate, sensitivity) with a non-zero sensitivity.
    pub cols: Vec<(usize, usize, [f64; 5])>,
    /// The lit part of each bin (mean u [rad]).
    pub lit_parts: Vec<Option<(f64, f64)>>,
    /// Total lit length [rad].
    pub lit_total: f64,
}

/// The sensitivities of `nb` equal bins of u along `orbit` for the candidate normals
/// `cands`, on the lit part of each bin (shadow edges from the circular-orbit estimate of
/// [`lit_part`], refined on the orbit by [`refine_shadow_edge`]).
#[expect(
    clippy::too_many_arguments,
    reason = "the columns depend on the orbit, the Sun, the pressure, the shadow model, the sail, the candidates and the bins"
)]
pub(crate) fn columns(
    mu: f64,
    body_radius: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &SailLimits,
    cands: &[Attitude],
    nb: usize,
) -> Columns {
    let el = &orbit.mean;
    let du = TAU / nb as f64;
    let mut cols: Vec<(usize, usize, [f64; 5])> = Vec::with_capacity(nb * cands.len());
    let mut lit_parts: Vec<Option<(f64, f64)>> = Vec::with_capacity(nb);
    let mut lit_total = 0.0;
    let rule = gauss_legendre::<8>();
    // The Sun-cone candidates' coefficients on (S, e1, e2), once for all bins.
    let cone: Vec<Option<[f64; 3]>> = cands
        .iter()
        .map(|att| match *att {
            Attitude::SunCone { cos_beta, azimuth } => {
                Some(cone_coefficients(pressure, sail, cos_beta, azimuth))
            }
            _ => None,
        })
        .collect();
    for b in 0..nb {
        let (u1, u2) = (b as f64 * du, (b + 1) as f64 * du);
        let part = match shadow {
            ShadowModel::None => Some((u1, u2)),
            _ => {
                let s_mid = sun.at(0.5 * (u1 + u2));
                lit_part(el, &s_mid, body_radius, u1, u2).map(|(l1, l2)| {
                    // Shadow edges inside the bin, refined on the orbit the sail flies.
                    let edge = |u: f64| {
                        if u > u1 && u < u2 {
                            refine_shadow_edge(mu, orbit, &s_mid, body_radius, u).clamp(u1, u2)
                        } else {
                            u
                        }
                    };
                    (edge(l1), edge(l2))
                })
            }
        };
        lit_parts.push(part);
        let Some((l1, l2)) = part else {
            continue;
        };
        lit_total += l2 - l1;
        let nodes = arc_nodes(&rule, mu, orbit, sun, l1, l2);
        let basis = cone_basis(&nodes);
        for (c, (att, coef)) in cands.iter().zip(&cone).enumerate() {
            let g = match coef {
                Some(a) => (basis[0] * a[0] + basis[1] * a[1] + basis[2] * a[2]).into(),
                None => nodes_sensitivity(&nodes, pressure, sail, att),
            };
            if g.iter().any(|x| x.abs() > 0.0) {
                cols.push((b, c, g));
            }
        }
    }
    Columns {
        cols,
        lit_parts,
        lit_total,
    }
}

/// The lit part [l1, l2] of the bin [u1, u2] of mean argument of latitude [rad], or None if
/// the whole bin is in shadow, for the circular orbit of radius p of `el` and Sun direction
/// `sun` in the cylindrical shadow of a body of radius `body_radius` [m] (also used for the
/// conical model: its penumbra lasts some ten seconds at these heights, a fraction 2e-3 of
/// the revolution). With P and Q the radial directions at u = 0 and u = pi/2, the orbit is in
/// shadow where p (S.P cos u + S.Q sin u) < -sqrt(p² - R²) (behind the body, within R of the
/// shadow axis): an arc centred on u = atan2(S.Q, S.P) + pi of half-width
/// acos(sqrt(1 - (R/p)²) / |(S.P, S.Q)|). A shadow arc strictly inside the bin leaves two lit
/// pieces; the larger is kept.
fn lit_part(
    el: &OrbitElements,
    sun: &Vector3<f64>,
    body_radius: f64,
    u1: f64,
    u2: f64,
) -> Option<(f64, f64)> {
    let (so, co) = el.raan.sin_cos();
    let (si, ci) = el.inc.sin_cos();
    let sp = sun.dot(&Vector3::new(co, so, 0.0));
    let sq = sun.dot(&Vector3::new(-so * ci, co * ci, si));
    let c = sp.hypot(sq);
    let depth = (1.0 - (body_radius / el.p).powi(2)).max(0.0).sqrt();
    if c <= depth {
        return Some((u1, u2));
    }
    let half = (depth / c).acos();
    let centre = sq.atan2(sp) + PI;
    // The shadow arc [lo, lo + 2 half] with lo in [u1 - 2 pi, u1), and its next turn: the
    // only two that can meet the bin.
    let lo = u1 + (centre - half - u1).rem_euclid(TAU) - TAU;
    let mut pieces = [(u1, u2); 3];
    let mut cursor = u1;
    let mut k = 0;
    for start in [lo, lo + TAU] {
        let (s0, s1) = (start.max(u1), (start + 2.0 * half).min(u2));
        if s1 > s0 {
            pieces[k] = (cursor, s0);
            k += 1;
            cursor = s1;
        }
    }
    pieces[k] = (cursor, u2);
    // The longest lit piece; a sliver under 1e-6 of the bin carries no usable force.
    let (l1, l2) = pieces[..=k]
        .iter()
        .copied()
        .max_by(|x, y| (x.1 - x.0).total_cmp(&(y.1 - y.0)))
        .expect("at least one piece");
    (l2 - l1 > 1e-6 * (u2 - u1)).then_some((l1, l2))
}

/// The mean argument of latitude [rad] near `u0` where the orbit along `orbit` crosses the
/// edge of the cylindrical shadow of a body of radius `body_radius` [m] for Sun direction
/// `sun`: the root of |r|² - (r.S)² - R² (the distance from the shadow axis equal to R),
/// by the secant method from the circular-orbit estimate `u0` of [`lit_part`]. The
/// osculating orbit differs from the mean circle by J2's short-period terms (some 1e-3 rad
/// in u, 3e-4 rad in the plane, kilometres in r), which move the edge by about 1e-3 rad:
/// at 15 m²/kg a mirror bin changes a by some 140 m per radian of arc, so an edge 1e-3 rad
/// off is 0.1 m of a per revolution that the plan does not know about.
fn refine_shadow_edge(
    mu: f64,
    orbit: &OrbitPath,
    sun: &Vector3<f64>,
    body_radius: f64,
    u0: f64,
) -> f64 {
    let f = |u: f64| {
        let st = orbit.at(u).to_state(mu);
        let r = Vector3::new(st[0], st[1], st[2]);
        let rs = r.dot(sun);
        r.norm_squared() - rs * rs - body_radius * body_radius
    };
    let (mut a, mut b) = (u0, u0 + 1e-4);
    let (mut fa, mut fb) = (f(a), f(b));
    for _ in 0..8 {
        if fb == fa {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        (a, fa) = (b, fb);
        b = c;
        fb = f(b);
        if (b - a).abs() < 1e-12 {
            break;
        }
    }
    // A secant that wandered (no edge nearby) keeps the estimate.
    if b.is_finite() && (b - u0).abs() < 0.05 {
        b
    } else {
        u0
    }
}

/// [`solve_fractions`], then a polish: interior-point solutions sit a hair inside their
/// bounds (fractions of 0.9998 where the answer is 1, slivers of 1e-6), which would leave
/// gaps and stray arcs in the profile. Fractions within 1e-3 of 0 or 1 are fixed there and
/// the rest re-solved with the fixed ones' effect moved into the target, so the profile is
/// clean and the plan still meets the target as well as the free fractions can. (Snapping
/// without the re-solve left up to 1e-3 of a bin's effect unplanned each revolution: at
/// 60 m²/kg a full mirror bin moves a by some 150 m, so 0.15 m, more than the along-track
/// loop absorbs.)
fn solve_polished(
    cols: &[(usize, usize, [f64; 5])],
    nb: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    settings: &PlannerSettings,
    area_to_mass: f64,
    warm: &mut Option<[f64; 5]>,
) -> Result<(Vec<f64>, QpEnd), PlanError> {
    let ones = vec![1.0; nb];
    let (mut x, status) =
        solve_fractions(cols, nb, &ones, wts, target, settings, area_to_mass, warm)?;
    if status.status == PlanStatus::QpFailed {
        return Ok((x, status));
    }
    let near_bound = |v: f64| (v > 0.0 && v < 1e-3) || (v > 1.0 - 1e-3 && v < 1.0);
    if !x.iter().any(|v| near_bound(*v)) {
        // A clean solution (the dual solver's exact zeros and full bins): nothing to polish.
        return Ok((x, status));
    }
    let fixed: Vec<Option<f64>> = x
        .iter()
        .map(|&v| {
            if v < 1e-3 {
                Some(0.0)
            } else if v > 1.0 - 1e-3 {
                Some(1.0)
            } else {
                None
            }
        })
        .collect();
    let mut rest = *target;
    let mut capacity = ones;
    let mut free = Vec::new();
    for ((col, f), xi) in cols.iter().zip(&fixed).zip(x.iter_mut()) {
        match f {
            Some(v) => {
                *xi = *v;
                for (r, g) in rest.iter_mut().zip(col.2) {
                    *r -= v * g;
                }
                capacity[col.0] -= v;
            }
            None => free.push(*col),
        }
    }
    if free.is_empty() {
        return Ok((x, status));
    }
    for c in &mut capacity {
        *c = c.max(0.0);
    }
    let (xf, st) = solve_fractions(
        &free,
        nb,
        &capacity,
        wts,
        &rest,
        settings,
        area_to_mass,
        warm,
    )?;
    if st.status == PlanStatus::QpFailed {
        // Keep the first solution, snapped.
        return Ok((x, status));
    }
    let mut it = xf.into_iter();
    for (f, xi) in fixed.iter().zip(x.iter_mut()) {
        if f.is_none() {
            let v = it.next().expect("one per free fraction");
            *xi = if v < 1e-6 {
                0.0
            } else if v > 1.0 - 1e-6 {
                1.0
            } else {
                v
            };
        }
    }
    Ok((x, st))
}

/// Solves the weighted least-squares QP over the columns `cols` (bin, candidate, sensitivity)
/// and returns the fractions and the solver status.
#[expect(
    clippy::too_many_arguments,
    reason = "the QP's data, its settings and the warm start"
)]
fn solve_fractions(
    cols: &[(usize, usize, [f64; 5])],
    nb: usize,
    capacity: &[f64],
    wts: &[f64; 5],
    target: &[f64; 5],
    settings: &PlannerSettings,
    area_to_mass: f64,
    warm: &mut Option<[f64; 5]>,
) -> Result<(Vec<f64>, QpEnd), PlanError> {
    let n = cols.len();
    let mut x = Vec::new();
    let mut status = QpEnd {
        status: PlanStatus::NoUsableSail,
        solver: String::new(),
    };
    if n > 0 && area_to_mass > 0.0 {
        // Weighted least squares in its sparse form: variables (x, z) with z = W (G x - t),
        // objective 1/2 |z|² + rho sum(x); P = diag(0, I5) has rank 5, whatever the number of
        // (bin, normal) columns.
        // Conditioning: rows in units of the largest column entry (so that the matrix is of
        // order 1), and each target clamped to twice what all bins together could reach in
        // that element (a loop far from its design can ask for 1e5 times more than the sail
        // gives; such targets made the interior-point solver report a feasible problem
        // infeasible). The price of use scales with the square of the row scale.
        // Each bin's largest |w g| per element in one pass over the columns, then their sum
        // in bin order; the largest of all is the largest of the bins' (max is exact, so in
        // any order).
        let mut bin_max = vec![[0.0f64; 5]; nb];
        for (b, _, g) in cols {
            let m = &mut bin_max[*b];
            for e in 0..5 {
                m[e] = m[e].max((wts[e] * g[e]).abs());
            }
        }
        let mut reach = [0.0f64; 5];
        let mut scale = 0.0f64;
        for m in &bin_max {
            for e in 0..5 {
                reach[e] += m[e];
                scale = scale.max(m[e]);
            }
        }
        let scale = scale.max(1e-300);
        let w: [f64; 5] = std::array::from_fn(|e| wts[e] / scale);
        let b_scaled: [f64; 5] = std::array::from_fn(|e| {
            (wts[e] * target[e]).clamp(-2.0 * reach[e], 2.0 * reach[e]) / scale
        });
        if let Some(xs) = solve_in_dual(cols, nb, capacity, &w, &b_scaled, settings, scale, warm) {
            return Ok((
                xs,
                QpEnd {
                    status: PlanStatus::Solved,
                    solver: "dual Newton".into(),
                },
            ));
        }
        let nv = n + 5;
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(5);
        let mut nzval = Vec::with_capacity(5);
        for e in 0..5 {
            rowval.push(n + e);
            nzval.push(1.0);
            colptr.push(rowval.len());
        }
        let p_csc = CscMatrix::new(nv, nv, colptr, rowval, nzval);
        let mut q_vec = vec![settings.usage_weight / (scale * scale); n];
        q_vec.extend([0.0; 5]);
        // Rows: 5 equalities W G x - z = W t; n rows -x <= 0; nb rows of per-bin sums <= 1.
        let m = 5 + n + nb;
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for (j, (b, _, g)) in cols.iter().enumerate() {
            for e in 0..5 {
                let v = w[e] * g[e];
                if v != 0.0 {
                    rowval.push(e);
                    nzval.push(v);
                }
            }
            rowval.push(5 + j);
            nzval.push(-1.0);
            rowval.push(5 + n + b);
            nzval.push(1.0);
            colptr.push(rowval.len());
        }
        for e in 0..5 {
            rowval.push(e);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
        let a_csc = CscMatrix::new(m, nv, colptr, rowval, nzval);
        let mut bvec: Vec<f64> = (0..5)
            .map(|e| (wts[e] * target[e]).clamp(-2.0 * reach[e], 2.0 * reach[e]) / scale)
            .collect();
        bvec.extend(std::iter::repeat_n(0.0, n));
        bvec.extend_from_slice(capacity);
        let cones = [ZeroConeT(5), NonnegativeConeT(n + nb)];
        match run_qp(&p_csc, &q_vec, &a_csc, &bvec, &cones, n)? {
            Ok((xs, solved, text)) => {
                x = xs;
                status = QpEnd {
                    status: solved,
                    solver: text,
                };
            }
            Err(text) => {
                status = QpEnd {
                    status: PlanStatus::QpFailed,
                    solver: text,
                };
            }
        }
    }
    // No fractions (no sail, no columns, or both solvers failed): all zero.
    x.resize(n, 0.0);
    Ok((x, status))
}

/// The fractions' QP solved in its dual ([`crate::control::fractions`]), on columns scaled by
/// `w` with scaled target `b`; None when the columns are not grouped by bin or Newton's
/// method does not converge (the caller falls back to Clarabel).
#[expect(
    clippy::too_many_arguments,
    reason = "the QP's data, its settings and the warm start"
)]
fn solve_in_dual(
    cols: &[(usize, usize, [f64; 5])],
    nb: usize,
    capacity: &[f64],
    w: &[f64; 5],
    b: &[f64; 5],
    settings: &PlannerSettings,
    scale: f64,
    warm: &mut Option<[f64; 5]>,
) -> Option<Vec<f64>> {
    let a: Vec<[f64; 5]> = cols
        .iter()
        .map(|(_, _, g)| std::array::from_fn(|e| w[e] * g[e]))
        .collect();
    let mut bins: Vec<(usize, usize, f64)> = Vec::with_capacity(nb);
    for (j, (bin, _, _)) in cols.iter().enumerate() {
        match bins.last_mut() {
            Some(last) if cols[last.0].0 == *bin => last.1 = j + 1,
            Some(_) if cols[j - 1].0 > *bin => return None,
            _ => bins.push((j, j + 1, capacity[*bin])),
        }
    }
    let problem = crate::control::fractions::Problem {
        a: &a,
        bins: &bins,
        b: *b,
        c: settings.usage_weight / (scale * scale),
    };
    let start = warm.map(|l| l.map(|v| v / scale));
    let (x, lambda) = crate::control::fractions::solve(&problem, start)?;
    *warm = Some(lambda.map(|v| v * scale));
    Some(x)
}

/// Solves the fractions' QP with Clarabel: `Ok(Ok((x, status, text)))` with the first `n`
/// variables clamped to [0, 1], or `Ok(Err(text))` when both attempts fail (`text` is the
/// solver's last status).
///
/// Interior-point solvers can stall on this badly scaled problem (targets of 1e-9 rad next
/// to metres of a); a second attempt without presolve, with more iterations and stronger
/// regularisation, rescues those revolutions. If both fail, the sail stays off for the
/// revolution and the status says why (the loop's feedback takes over at the next node).
fn run_qp(
    p_csc: &CscMatrix<f64>,
    q_vec: &[f64],
    a_csc: &CscMatrix<f64>,
    bvec: &[f64],
    cones: &[SupportedConeT<f64>],
    n: usize,
) -> Result<QpOutcome, PlanError> {
    let mut last = String::new();
    for attempt in 0..2 {
        let mut builder = DefaultSettingsBuilder::default();
        // Tight tolerances, so that fractions at their bounds come out within 1e-6 of
        // them and the snap below finds them.
        builder
            .verbose(false)
            .max_iter(200)
            .tol_gap_abs(1e-12)
            .tol_gap_rel(1e-12)
            .tol_feas(1e-12);
        if attempt == 1 {
            builder
                .max_iter(1000)
                .presolve_enable(false)
                .static_regularization_constant(1e-6);
        }
        let qp_settings = builder
            .build()
            .map_err(|e| PlanError::QpSettings(Shared::new(e)))?;
        let mut solver = DefaultSolver::new(p_csc, q_vec, a_csc, bvec, cones, qp_settings)
            .map_err(|e| PlanError::Setup(Shared::new(e)))?;
        solver.solve();
        last = format!("{:?}", solver.solution.status);
        if matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            let solved = if solver.solution.status == SolverStatus::Solved {
                PlanStatus::Solved
            } else {
                PlanStatus::AlmostSolved
            };
            // The polish in [`solve_polished`] finds the fractions at their bounds.
            let x = solver.solution.x[..n]
                .iter()
                .map(|v| v.clamp(0.0, 1.0))
                .collect();
            return Ok(Ok((x, solved, last)));
        }
    }
    Ok(Err(last))
}

/// The profile of fractions `x` over the columns `cols`: arcs centred in each bin's lit
/// part, with the duty (fraction of the revolution on) and the mean effective area-to-mass
/// ratio sum of (A/m) cos(beta) x width / 2 pi [m²/kg].
fn build_arcs(
    cols: &[(usize, usize, [f64; 5])],
    x: &[f64],
    lit_parts: &[Option<(f64, f64)>],
    cands: &[Attitude],
    sail: &SailLimits,
) -> (Vec<Arc>, f64, f64) {
    let mut arcs = Vec::new();
    let mut duty = 0.0;
    let mut eff = 0.0;
    // One pass over the columns: each bin's used fraction (summed in column order) and the
    // columns flown, in bin order (a stable sort keeps their column order within a bin).
    let mut used = vec![0.0; lit_parts.len()];
    let mut on: Vec<usize> = Vec::new();
    for (j, ((bb, _, _), xi)) in cols.iter().zip(x).enumerate() {
        used[*bb] += xi;
        if *xi != 0.0 {
            on.push(j);
        }
    }
    on.sort_by_key(|j| cols[*j].0);
    for (b, part) in lit_parts.iter().enumerate() {
        let Some((u1, u2)) = *part else { continue };
        let du = u2 - u1;
        // The bin's sub-arcs are centred in its lit part: the sensitivity of a fraction x of
        // it is x times the whole part's, which a centred sub-arc matches to second order in
        // the width (one at the start would be off at first order).
        let mut cursor = u1 + 0.5 * (1.0 - used[b].min(1.0)) * du;
        for (c, xi) in on
            .iter()
            .filter(|j| cols[**j].0 == b)
            .map(|j| (&cols[*j].1, &x[*j]))
        {
            let len = xi * du;
            let att = cands[*c];
            if let Attitude::SunCone { cos_beta, .. } = att {
                eff += xi * du / TAU * sail.area_to_mass * cos_beta;
            }
            duty += xi * du / TAU;
            arcs.push(Arc {
                u_start: cursor,
                u_end: (cursor + len).min(u1 + du),
                area_to_mass: sail.area_to_mass,
                attitude: att,
            });
            cursor += len;
        }
    }
    (merge_arcs(arcs), duty, eff)
}

/// Total angle [rad] through which the sail normal turns over one revolution, from arc to
/// arc in order of u and back to the first (the profile repeats), for Sun direction `s`.
fn slew_travel(arcs: &[Arc], s: &Vector3<f64>) -> f64 {
    let ident = nalgebra::Matrix3::identity();
    let normals: Vec<Vector3<f64>> = arcs.iter().map(|a| a.attitude.normal(s, &ident)).collect();
    if normals.len() < 2 {
        return 0.0;
    }
    (0..normals.len())
        .map(|k| {
            let (a, b) = (normals[k], normals[(k + 1) % normals.len()]);
            a.dot(&b).clamp(-1.0, 1.0).acos()
        })
        .sum()
}

/// Joins consecutive arcs with the same attitude.
fn merge_arcs(arcs: Vec<Arc>) -> Vec<Arc> {
    let mut out: Vec<Arc> = Vec::with_capacity(arcs.len());
    for a in arcs {
        if let Some(last) = out.last_mut()
            && last.attitude == a.attitude
            && (a.u_start - last.u_end).abs() < 1e-12
            && last.area_to_mass == a.area_to_mass
        {
            last.u_end = a.u_end;
            continue;
        }
        out.push(a);
    }
    out
}

#[expect(
    clippy::too_many_arguments,
    reason = "the explanation reads every number of the plan"
)]
fn explain(
    el: &OrbitElements,
    sun_dir: &Vector3<f64>,
    sail: &SailLimits,
    target: &[f64; 5],
    achieved: &[f64; 5],
    residual_m: &[f64; 5],
    wts: &[f64; 5],
    duty: f64,
    shadow_fraction: f64,
) -> Vec<PlanLimit> {
    let mut out = Vec::new();
    let total_target: f64 = (0..5)
        .map(|e| (wts[e] * target[e]).powi(2))
        .sum::<f64>()
        .sqrt();
    let total_res: f64 = residual_m.iter().map(|r| r * r).sum::<f64>().sqrt();
    if total_res <= 0.05 * total_target.max(1e-3) {
        return out;
    }
    let g = SunGeometry::new(sun_dir, el.raan, el.inc);
    if duty > 0.95 {
        out.push(PlanLimit::SailTooSmall {
            duty,
            area_to_mass: sail.area_to_mass,
        });
    }
    if sail.reflectivity == 0.0 && g.a.hypot(g.b) > 1e-3 {
        out.push(PlanLimit::BlackSailOffNormal {
            sun_normal_angle: g.a.hypot(g.b).clamp(-1.0, 1.0).asin(),
            d: g.d,
            a: g.a,
            b: g.b,
        });
    }
    if g.d.abs() < 1e-3 {
        out.push(PlanLimit::SunInOrbitPlane);
    }
    if shadow_fraction > 0.0 {
        let normal = Vector3::new(
            el.raan.sin() * el.inc.sin(),
            -el.raan.cos() * el.inc.sin(),
            el.inc.cos(),
        );
        out.push(PlanLimit::Shadow {
            fraction: shadow_fraction,
            sun_normal_angle: normal.dot(sun_dir).clamp(-1.0, 1.0).acos(),
        });
    }
    for (e, channel) in Channel::ALL.into_iter().enumerate() {
        if residual_m[e].abs() > 0.2 * total_res {
            out.push(PlanLimit::Missed {
                channel,
                target: target[e],
                achieved: achieved[e],
                residual_m: residual_m[e],
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::body::Body;

    /// The two column tests' orbit and Sun: a 7400 km dawn-dusk orbit's mean elements, its
    /// path with the short-period fit, and a Sun moving slightly across it over the arc.
    fn dawn_dusk_arc(body: &Body) -> (OrbitElements, OrbitPath<'_>, SunPath) {
        let mean = OrbitElements::new(1.56, 1.738, 7.4e6, 1e-4, -3e-4, 0.0).unwrap();
        let orbit = OrbitPath {
            mean,
            raan_rate: 1.1e-4,
            body: Some(body),
            along_track_weight: 1.0,
            short_period: None,
        }
        .with_fit();
        let sun = SunPath {
            start: Vector3::new(0.05, -0.92, 0.39).normalize(),
            end: Vector3::new(0.06, -0.921, 0.385).normalize(),
        };
        (mean, orbit, sun)
    }

    /// The Sun-cone columns from the three quadratures of [`cone_basis`] against the direct
    /// sum over the nodes of each normal's acceleration ([`nodes_sensitivity`], which
    /// evaluates [`sail_acceleration`] at every node): the same quantity by two routes, so
    /// equal to round-off (1e-12 of the column's largest weighted entry), for every
    /// candidate of the default grid, a mirror and a partly reflecting sail, on a lit arc
    /// of the dawn-dusk orbit with the Sun moving across it; and the exact arcs' route
    /// ([`arc_sensitivity_on`], one acceleration per node) against the same sum.
    #[test]
    fn cone_columns_match_the_sum_over_the_nodes() {
        let body = Body::EARTH;
        let (mean, orbit, sun) = dawn_dusk_arc(&body);
        let wts = weights(&mean);
        for reflectivity in [1.0, 0.6] {
            let sail = SailLimits {
                area_to_mass: 7.0,
                reflectivity,
            };
            let nodes = arc_nodes(&gauss_legendre::<8>(), body.mu, &orbit, &sun, 0.3, 0.55);
            let basis = cone_basis(&nodes);
            for att in candidates(&PlannerSettings::default(), reflectivity) {
                let Attitude::SunCone { cos_beta, azimuth } = att else {
                    panic!("Sun-cone candidates only");
                };
                let a = cone_coefficients(4.56e-6, &sail, cos_beta, azimuth);
                let got: [f64; 5] = (basis[0] * a[0] + basis[1] * a[1] + basis[2] * a[2]).into();
                let want = nodes_sensitivity(&nodes, 4.56e-6, &sail, &att);
                // The single-attitude route of the exact arcs, too.
                let arc =
                    arc_sensitivity_on(body.mu, &orbit, &sun, 4.56e-6, &sail, &att, 0.3, 0.55);
                let size = (0..5).map(|e| (wts[e] * want[e]).abs()).fold(0.0, f64::max);
                assert!(size > 0.0);
                for e in 0..5 {
                    let d = (wts[e] * (arc[e] - want[e])).abs();
                    assert!(
                        d <= 1e-12 * size,
                        "{att:?}, element {e}: {arc:?} vs {want:?}"
                    );
                    let d = (wts[e] * (got[e] - want[e])).abs();
                    assert!(
                        d <= 1e-12 * size,
                        "{att:?}, element {e}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }

    /// The exact arcs from the bins' interpolants ([`BinRates`], [`arc_from_bins`]) against
    /// an 8-point Gauss-Legendre quadrature on each arc itself ([`arc_sensitivity_on`], the
    /// same rates integrated independently): sub-arcs of one lit bin at both ends and
    /// inside it, and an arc over two bins, for every default candidate of a mirror, a
    /// partly reflecting and a black sail on the dawn-dusk orbit with the Sun moving; equal to 1e-11 of
    /// the arc's largest weighted entry.
    #[test]
    fn bin_interpolants_integrate_the_arcs() {
        let body = Body::EARTH;
        let (mean, orbit, sun) = dawn_dusk_arc(&body);
        let wts = weights(&mean);
        let nb = 24;
        let du = TAU / nb as f64;
        // Bins 3 and 4 lit whole, bin 7 lit in part.
        let mut lit: Vec<Option<(f64, f64)>> = vec![None; nb];
        lit[3] = Some((3.0 * du, 4.0 * du));
        lit[4] = Some((4.0 * du, 5.0 * du));
        lit[7] = Some((7.0 * du + 0.031, 8.0 * du - 0.007));
        let (l1, l2) = lit[7].unwrap();
        let arcs = [
            (3.0 * du, 3.0 * du + 0.4 * du),
            (3.0 * du + 0.05, 3.0 * du + 0.11),
            (3.5 * du, 4.0 * du),
            (3.2 * du, 4.7 * du),
            (l1, l1 + 0.6 * (l2 - l1)),
            (l1 + 0.01, l2),
        ];
        let mut rates: Vec<Option<BinRates>> = (0..nb).map(|_| None).collect();
        for reflectivity in [1.0, 0.6, 0.0] {
            let sail = SailLimits {
                area_to_mass: 7.0,
                reflectivity,
            };
            for att in candidates(&PlannerSettings::default(), reflectivity) {
                for &(u1, u2) in &arcs {
                    let arc = Arc {
                        u_start: u1,
                        u_end: u2,
                        area_to_mass: 6.5,
                        attitude: att,
                    };
                    let got = arc_from_bins(
                        body.mu, &orbit, &sun, 4.56e-6, &sail, &lit, &mut rates, &arc,
                    )
                    .expect("within lit bins");
                    let want = arc_sensitivity_on(
                        body.mu,
                        &orbit,
                        &sun,
                        4.56e-6,
                        &SailLimits {
                            area_to_mass: 6.5,
                            ..sail
                        },
                        &att,
                        u1,
                        u2,
                    );
                    let size = (0..5).map(|e| (wts[e] * want[e]).abs()).fold(0.0, f64::max);
                    assert!(size > 0.0);
                    for e in 0..5 {
                        let d = (wts[e] * (got[e] - want[e])).abs();
                        assert!(
                            d <= 1e-11 * size,
                            "{att:?} on [{u1}, {u2}], element {e}: {got:?} vs {want:?}"
                        );
                    }
                }
                // An arc that leaves the lit bins is not theirs.
                let outside = Arc {
                    u_start: 4.5 * du,
                    u_end: 5.5 * du,
                    area_to_mass: 6.5,
                    attitude: att,
                };
                assert!(
                    arc_from_bins(
                        body.mu, &orbit, &sun, 4.56e-6, &sail, &lit, &mut rates, &outside
                    )
                    .is_none()
                );
            }
        }
    }
}
