//! The paper's controller: the design report for a chief, a deputy and the Sun at the design
//! instant (sec. 4 of the paper, with the corrections of docs/method.md, sec. 6).
//!
//! The design cancels the differential J2 node drift (eq. 5) with a black sail switched on for
//! half of each orbit. It is exact when the Sun lies along the deputy's orbit normal, which is
//! what the orbit conditions (13a-b) express; otherwise in-plane drifts appear, and the report
//! predicts their sizes from the averaged theory.
//!
//! Signs are evaluated, never assumed (docs/method.md, secs. 6.3-6.4): (13a-b) are unchanged under
//! th -> th + pi and (13b) under i2 -> i2 + pi, and each flips the sign of S . X2.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::dynamics::Environment;
use crate::environment::body::{ASTRONOMICAL_UNIT, Body};
use crate::environment::shadow::{eclipse_onset_angle, orbit_shadow_free};
use crate::environment::sun::direction_from_longitude;
use crate::forces::SailSpec;
use crate::forces::attitude::{ArcSchedule, Attitude};
use crate::orbit::elements::{ElementsError, OrbitElements, wrap_pi, wrap_two_pi};
use crate::theory::averaged::{
    ElementDrift, SunGeometry, differential_j2_drift, nodal_period_circular, sail_drift,
    sail_drift_circular_black,
};

/// |sin i| below which the design is refused: eq. (1) divides by sin i, and the node is
/// ill-defined. sin(1 deg).
pub const SIN_I_DESIGN_MIN: f64 = 0.017_452_406_437_283_51;

/// |S . X2| below which the Sun is taken to lie in the orbit plane and the sail cannot move
/// the node (condition 8c).
pub const SUN_NORMAL_MIN: f64 = 1e-6;

/// Sun-normal angle [rad] beyond which the report warns that the design is only approximate
/// (0.01 deg).
pub const SUN_OFF_NORMAL_WARN: f64 = 1.745_329_251_994_33e-4;

/// What the design needs to know.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignInput {
    /// The central body.
    pub body: Body,
    /// The chief's osculating elements at the design instant.
    pub chief: OrbitElements,
    /// The deputy's osculating elements at the design instant (same representation as the
    /// chief's: both inclinations negative, or both positive).
    pub deputy: OrbitElements,
    /// Unit Sun direction S in ECI at the design instant.
    pub sun_dir: Vector3<f64>,
    /// Obliquity eps [rad], for the orbit conditions (13a-b).
    pub obliquity: f64,
    /// Solar radiation pressure P at the satellite [N/m²].
    pub pressure: f64,
    /// The sail's actual area-to-mass ratio A/m0 [m²/kg], if known.
    pub sail_area_to_mass: Option<f64>,
}

/// Severity of a [`Warning`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// The design cannot work.
    Fatal,
    /// The design works only approximately.
    Approximate,
    /// Worth knowing.
    Info,
}

/// The machine-readable code of a [`Warning`]; serialised and displayed in snake_case
/// (`sun_in_orbit_plane`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WarningCode {
    /// |sin i| below [`SIN_I_DESIGN_MIN`]: the node is ill-defined (fatal).
    NearEquatorial,
    /// |S . X2| below [`SUN_NORMAL_MIN`]: the sail cannot move the node (fatal).
    SunInOrbitPlane,
    /// The two orbits drift alike: nothing to cancel.
    NoDifferentialDrift,
    /// The actual sail is smaller than the required A cos(beta) (fatal).
    SailTooSmall,
    /// The deputy's orbit meets Earth's shadow.
    Eclipses,
    /// The Sun is off the deputy's orbit normal: the design is approximate.
    SunOffNormal,
    /// The design leaves the equal-time along-track drift (docs/method.md, sec. 6.5).
    EqualTimeAlongTrack,
    /// Infeasible for a reason no other code names.
    Infeasible,
}

impl WarningCode {
    /// The snake_case name, as serialised.
    pub fn as_str(self) -> &'static str {
        match self {
            WarningCode::NearEquatorial => "near_equatorial",
            WarningCode::SunInOrbitPlane => "sun_in_orbit_plane",
            WarningCode::NoDifferentialDrift => "no_differential_drift",
            WarningCode::SailTooSmall => "sail_too_small",
            WarningCode::Eclipses => "eclipses",
            WarningCode::SunOffNormal => "sun_off_normal",
            WarningCode::EqualTimeAlongTrack => "equal_time_along_track",
            WarningCode::Infeasible => "infeasible",
        }
    }
}

impl std::fmt::Display for WarningCode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A warning of the design report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Warning {
    /// A stable machine-readable code.
    pub code: WarningCode,
    /// How bad it is.
    pub severity: Severity,
    /// What is wrong, with the numbers, and what to change.
    pub message: String,
}

/// The orbit conditions (13a-b) and how far the deputy's plane is from meeting them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct OrbitConditions {
    /// Sun ecliptic longitude th at the design instant [rad].
    pub sun_longitude: f64,
    /// Omega2 from (13a) for this th, both branches (Omega, Omega + pi) [rad], in [0, 2 pi).
    pub raan_13a: [f64; 2],
    /// i2 from (13b) for each Omega2 of `raan_13a`, principal branch in (-pi/2, pi/2) [rad];
    /// i2 + pi satisfies (13b) too.
    pub inc_13b: [f64; 2],
    /// The Sun longitudes [rad] at which (13a) holds for the deputy's Omega2 (th, th + pi).
    pub longitudes_13a: [f64; 2],
    /// The residual of (13b) at those longitudes: tan i2 minus the right-hand side (infinite
    /// when cos i2 = 0).
    pub residual_13b: [f64; 2],
    /// The Sun longitudes [rad] at which the Sun comes closest to the deputy's orbit normal
    /// (or its opposite), and that smallest Sun-normal angle [rad] (0 only if (13a-b) can hold).
    pub closest_longitudes: [f64; 2],
    /// Smallest possible angle between S(th) and the deputy's normal line over th [rad].
    pub closest_angle: f64,
    /// Angle between S and the deputy's orbit normal X2 now [rad] (0 or pi when (13a-b) hold).
    pub sun_normal_angle: f64,
    /// S . X2 = D.
    pub s_dot_x2: f64,
    /// Amplitude of S . X1(u) = -A sin u + B cos u and of S . X3(u) = A cos u + B sin u:
    /// sqrt(A² + B²) = sin(angle to the normal).
    pub in_plane_amplitude: f64,
    /// A = s1 cos Omega + s2 sin Omega (zero under (13a), i.e. (9)).
    pub a: f64,
    /// B = -s1 sin Omega cos i + s2 cos Omega cos i + s3 sin i (zero under (13b)).
    pub b: f64,
}

/// The design report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignReport {
    /// Whether the design can work (no fatal warning).
    pub feasible: bool,
    /// The orbit conditions.
    pub conditions: OrbitConditions,
    /// The paper's sign-rule expression: sin i2 / D * 2 pi delta (cos i2 / p2² - cos i1 / p1²)
    /// [m³/s²]; negative puts the sail on u in [0, pi].
    pub sign_test: f64,
    /// The on-arc [u1, u2] in the deputy's u, in its representation [rad].
    pub on_arc: [f64; 2],
    /// Required effective area-to-mass ratio A cos(beta) / m0 [m²/kg].
    pub required_area_to_mass: f64,
    /// Acceleration of the sail when on, P A cos(beta) / m0 [m/s²].
    pub sail_acceleration: f64,
    /// The sail's actual A/m0 [m²/kg], if given.
    pub sail_area_to_mass: Option<f64>,
    /// Whether the actual sail suffices (A/m0 >= required), if given.
    pub sail_suffices: Option<bool>,
    /// The cos(beta) that realises the design with the actual sail, if it suffices.
    pub cos_beta: Option<f64>,
    /// Whether the deputy's orbit is free of Earth's cylindrical shadow now.
    pub shadow_free: bool,
    /// The largest Sun-normal angle without eclipses, acos(R_e / r) [rad].
    pub eclipse_onset_angle: f64,
    /// Averaged differential drift per revolution without the sail (deputy minus chief, eq. 4).
    pub drift_no_sail: ElementDrift,
    /// Averaged drift per revolution of the sail alone on the deputy.
    pub drift_sail: ElementDrift,
    /// Averaged differential drift per revolution with the sail (J2 + sail).
    pub drift_with_sail: ElementDrift,
    /// Predicted along-track drift per revolution at equal time [m/rev], first order,
    /// assuming both orbits circular and at their nodes at the design instant
    /// ([`crate::theory::averaged::nodal_period_circular`]): -r (2 pi / T) dT_N + r cos(i1) dOmega_J.
    /// A sail force along the orbit normal does not change it (it moves u and Omega by
    /// opposite amounts); only the equal-u view loses its node term.
    pub along_track_equal_time_per_rev: f64,
    /// Predicted along-track drift per revolution at equal u without the sail,
    /// r cos(i1) dOmega_J [m/rev].
    pub along_track_equal_u_no_sail_per_rev: f64,
    /// The same with the sail, r cos(i1) (dOmega_J + dOmega_s) [m/rev].
    pub along_track_equal_u_with_sail_per_rev: f64,
    /// Warnings, fatal ones first.
    pub warnings: Vec<Warning>,
}

/// Errors of [`design`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// Bad elements.
    #[error(transparent)]
    Elements(#[from] ElementsError),
    /// The two satellites use different representations of their inclinations.
    #[error(
        "chief i = {chief_inc} rad and deputy i = {deputy_inc} rad use different \
         representations (one negative, one positive): give both in the same one, so that \
         equal u means the same place on the orbit"
    )]
    MixedRepresentation {
        /// Chief inclination [rad].
        chief_inc: f64,
        /// Deputy inclination [rad].
        deputy_inc: f64,
    },
    /// A non-finite or out-of-range input.
    #[error("design input `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
}

/// Omega2 from (13a): tan Omega2 = -cot(th) / cos(eps), both branches, in [0, 2 pi).
pub fn raan_from_13a(th: f64, eps: f64) -> [f64; 2] {
    // tan O = -cos th / (sin th cos eps)  =>  O = atan2(-cos th, sin th cos eps) (+ pi).
    let o = (-th.cos()).atan2(th.sin() * eps.cos());
    [wrap_two_pi(o), wrap_two_pi(o + PI)]
}

/// i2 from (13b): tan i2 = -(cot² th + cos² eps) / (cos eps sin eps) cos Omega2, principal
/// branch in (-pi/2, pi/2); i2 + pi is the other branch.
pub fn inc_from_13b(th: f64, eps: f64, raan: f64) -> f64 {
    let cot = th.cos() / th.sin();
    (-(cot * cot + eps.cos().powi(2)) / (eps.cos() * eps.sin()) * raan.cos()).atan()
}

/// The Sun longitudes at which (13a) holds for a plane with node `raan`: cot th =
/// -tan(Omega) cos(eps), two values th, th + pi in [0, 2 pi).
pub fn longitudes_from_13a(raan: f64, eps: f64) -> [f64; 2] {
    // cos th cos O + sin th cos eps sin O = 0  =>  th = atan2(cos O, -cos eps sin O).
    let th = raan.cos().atan2(-eps.cos() * raan.sin());
    [wrap_two_pi(th), wrap_two_pi(th + PI)]
}

/// Orbit conditions for the deputy plane (`raan`, `inc`) and the Sun direction `s` with
/// ecliptic longitude `th` and obliquity `eps`.
pub fn orbit_conditions(
    raan: f64,
    inc: f64,
    th: f64,
    eps: f64,
    s: &Vector3<f64>,
) -> OrbitConditions {
    let g = SunGeometry::new(s, raan, inc);
    let raan_13a = raan_from_13a(th, eps);
    let inc_13b = [
        inc_from_13b(th, eps, raan_13a[0]),
        inc_from_13b(th, eps, raan_13a[1]),
    ];
    let longitudes_13a = longitudes_from_13a(raan, eps);
    let residual_13b = longitudes_13a.map(|t| inc.tan() - inc_from_13b(t, eps, raan).tan());
    // S(th) . n = n1 cos th + (n2 cos eps + n3 sin eps) sin th is extreme at th*.
    let n = Vector3::new(raan.sin() * inc.sin(), -raan.cos() * inc.sin(), inc.cos());
    let m = n.y * eps.cos() + n.z * eps.sin();
    let th_star = m.atan2(n.x);
    let closest = n.x.hypot(m).clamp(0.0, 1.0);
    OrbitConditions {
        sun_longitude: wrap_two_pi(th),
        raan_13a,
        inc_13b,
        longitudes_13a,
        residual_13b,
        closest_longitudes: [wrap_two_pi(th_star), wrap_two_pi(th_star + PI)],
        closest_angle: closest.acos(),
        sun_normal_angle: g.normal_angle(),
        s_dot_x2: g.d,
        in_plane_amplitude: g.a.hypot(g.b),
        a: g.a,
        b: g.b,
    }
}

/// The sun ecliptic longitude [rad] of a unit direction `s` for obliquity `eps` (inverse of
/// [`direction_from_longitude`] for directions in the ecliptic).
pub fn longitude_of_direction(s: &Vector3<f64>, eps: f64) -> f64 {
    let y_ecl = s.y * eps.cos() + s.z * eps.sin();
    wrap_two_pi(y_ecl.atan2(s.x))
}

/// Runs the paper's design (sec. 4) and returns the report.
///
/// # Errors
/// [`DesignError`] for invalid elements, mixed representations or non-finite inputs. An
/// infeasible design is not an error: the report says so in `feasible` and `warnings`.
pub fn design(input: &DesignInput) -> Result<DesignReport, DesignError> {
    let s_norm = validate(input)?;
    let s = input.sun_dir / s_norm;
    let body = &input.body;
    let (c, d) = (&input.chief, &input.deputy);
    let eps = input.obliquity;
    let th = longitude_of_direction(&s, eps);
    let conditions = orbit_conditions(d.raan, d.inc, th, eps, &s);
    let mut warnings = Vec::new();

    // Differential J2 drift (eq. 5) and the sign rule (after 13c).
    let drift_no_sail = differential_j2_drift(body, c, d);
    let k_j = 2.0 * PI * body.delta() * (d.inc.cos() / (d.p * d.p) - c.inc.cos() / (c.p * c.p));
    let dd = conditions.s_dot_x2;
    let sin_i2 = d.inc.sin();
    let sign_test = sin_i2 / dd * k_j;
    let on_arc = if sign_test < 0.0 {
        [0.0, PI]
    } else {
        [PI, 2.0 * PI]
    };
    // A cos(beta) = -(m0/P) sin i2 / (p2² (cos u1 - cos u2) D) * 2 pi delta (...)  (after 13c)
    let cos_diff = on_arc[0].cos() - on_arc[1].cos();
    let required = -(sin_i2 / (d.p * d.p * cos_diff * dd)) * k_j / input.pressure;

    geometry_warnings(c, d, dd, k_j, &mut warnings);
    let (sail_suffices, cos_beta) = sail_fit(input.sail_area_to_mass, required, &mut warnings);
    let r = d.p;
    let onset = eclipse_onset_angle(r, body.radius);
    let normal = Vector3::new(d.raan.sin() * sin_i2, -d.raan.cos() * sin_i2, d.inc.cos());
    let shadow_free = orbit_shadow_free(&s, &normal, r, body.radius);
    if !shadow_free {
        warnings.push(Warning {
            code: WarningCode::Eclipses,
            severity: Severity::Approximate,
            message: format!(
                "the Sun is {:.3} deg from the orbit normal, beyond acos(Re/r) = {:.3} deg: the \
                 deputy passes through Earth's shadow, where the sail gives no force",
                conditions
                    .sun_normal_angle
                    .to_degrees()
                    .min(180.0 - conditions.sun_normal_angle.to_degrees()),
                onset.to_degrees()
            ),
        });
    }

    let feasible = !warnings.iter().any(|w| w.severity == Severity::Fatal);
    let area = if required.is_finite() {
        required.max(0.0)
    } else {
        f64::NAN
    };
    let drift_sail = half_orbit_drift(body.mu, d, &s, input.pressure, on_arc, area);
    let drift_with_sail = drift_no_sail + drift_sail;
    let off = conditions.in_plane_amplitude.asin();
    if feasible && off > SUN_OFF_NORMAL_WARN {
        warnings.push(Warning {
            code: WarningCode::SunOffNormal,
            severity: Severity::Approximate,
            message: format!(
                "the Sun is {:.4} deg off the deputy's orbit normal: the sail also changes the \
                 in-plane elements, by dp = {:.4e} m, di = {:.4e} rad, dq = {:.4e}, dk = {:.4e} \
                 per revolution (averaged theory)",
                off.to_degrees(),
                drift_sail.p,
                drift_sail.inc,
                drift_sail.q,
                drift_sail.k
            ),
        });
    }
    let along_track_equal_time_per_rev = equal_time_along_track(body, c, d, drift_no_sail.raan);
    warnings.push(Warning {
        code: WarningCode::EqualTimeAlongTrack,
        severity: Severity::Info,
        message: format!(
            "the design cancels the node drift, so the equal-u view (the paper's) loses its \
             along-track drift, but at equal time the deputy still drifts {along_track_equal_time_per_rev:+.3} m \
             per revolution along-track (differential J2 rate of u, which conditions (8)-(13) \
             do not target)"
        ),
    });
    let along_node = c.p * c.inc.cos();
    warnings.sort_by_key(|w| match w.severity {
        Severity::Fatal => 0,
        Severity::Approximate => 1,
        Severity::Info => 2,
    });
    Ok(DesignReport {
        feasible,
        conditions,
        sign_test,
        on_arc,
        required_area_to_mass: area,
        sail_acceleration: area * input.pressure,
        sail_area_to_mass: input.sail_area_to_mass,
        sail_suffices,
        cos_beta,
        shadow_free,
        eclipse_onset_angle: onset,
        drift_no_sail,
        drift_sail,
        drift_with_sail,
        along_track_equal_time_per_rev,
        along_track_equal_u_no_sail_per_rev: along_node * drift_no_sail.raan,
        along_track_equal_u_with_sail_per_rev: along_node * drift_with_sail.raan,
        warnings,
    })
}

/// The design's fatal and informative warnings from the geometry alone: near-equatorial
/// orbits, the Sun in the orbit plane (S . X2 = `dd`), no differential drift (`k_j` = 0).
fn geometry_warnings(
    c: &OrbitElements,
    d: &OrbitElements,
    dd: f64,
    k_j: f64,
    warnings: &mut Vec<Warning>,
) {
    let sin_i2 = d.inc.sin();
    if sin_i2.abs() < SIN_I_DESIGN_MIN || c.inc.sin().abs() < SIN_I_DESIGN_MIN {
        warnings.push(Warning {
            code: WarningCode::NearEquatorial,
            severity: Severity::Fatal,
            message: format!(
                "inclination too close to 0 or 180 deg (chief {:.4} deg, deputy {:.4} deg): \
                 the node is ill-defined and eq. (1) divides by sin i; use |sin i| >= sin(1 deg)",
                c.inc.to_degrees(),
                d.inc.to_degrees()
            ),
        });
    }
    if dd.abs() < SUN_NORMAL_MIN {
        warnings.push(Warning {
            code: WarningCode::SunInOrbitPlane,
            severity: Severity::Fatal,
            message: format!(
                "S . X2 = {dd:.3e}: the Sun lies in the deputy's orbit plane, so the sail has no \
                 normal force and cannot move the node (condition 8c)"
            ),
        });
    }
    if k_j == 0.0 {
        warnings.push(Warning {
            code: WarningCode::NoDifferentialDrift,
            severity: Severity::Info,
            message: "the differential J2 node drift is zero: no sail is needed".into(),
        });
    }
}

/// The averaged drift per revolution of a black sail of effective A/m0 `area` [m²/kg] on the
/// half-orbit `on_arc` of deputy `d` (closed form for a circular orbit, quadrature else), for
/// the unit Sun direction `s` and pressure `pressure` [N/m²]; zero when `area` is not finite.
fn half_orbit_drift(
    mu: f64,
    d: &OrbitElements,
    s: &Vector3<f64>,
    pressure: f64,
    on_arc: [f64; 2],
    area: f64,
) -> ElementDrift {
    let arcs = [(on_arc[0], on_arc[1], area)];
    if area.is_finite() {
        if d.e() == 0.0 {
            sail_drift_circular_black(mu, d, s, pressure, &arcs)
        } else {
            let schedule =
                ArcSchedule::half_orbit(on_arc[0], area).expect("a valid half-orbit arc");
            sail_drift(mu, d, s, pressure, 0.0, &schedule)
        }
    } else {
        ElementDrift::default()
    }
}

/// Checks the design input; returns |S| (the Sun direction's length before normalising).
fn validate(input: &DesignInput) -> Result<f64, DesignError> {
    input.chief.validate()?;
    input.deputy.validate()?;
    let flipped_c = wrap_pi(input.chief.inc) < 0.0;
    let flipped_d = wrap_pi(input.deputy.inc) < 0.0;
    if flipped_c != flipped_d {
        return Err(DesignError::MixedRepresentation {
            chief_inc: input.chief.inc,
            deputy_inc: input.deputy.inc,
        });
    }
    let s_norm = input.sun_dir.norm();
    if !(s_norm.is_finite() && s_norm > 0.0) {
        return Err(DesignError::Invalid {
            field: "sun_dir",
            value: s_norm,
            requirement: "must be a finite non-zero vector",
        });
    }
    for (field, value) in [("obliquity", input.obliquity), ("pressure", input.pressure)] {
        if !value.is_finite() {
            return Err(DesignError::Invalid {
                field,
                value,
                requirement: "must be finite",
            });
        }
    }
    if input.pressure <= 0.0 {
        return Err(DesignError::Invalid {
            field: "pressure",
            value: input.pressure,
            requirement: "must be > 0 N/m^2",
        });
    }
    if let Some(am) = input.sail_area_to_mass
        && !(am.is_finite() && am >= 0.0)
    {
        return Err(DesignError::Invalid {
            field: "sail_area_to_mass",
            value: am,
            requirement: "must be finite and >= 0 m^2/kg",
        });
    }
    Ok(s_norm)
}

/// Whether the actual sail `sail_area_to_mass` [m²/kg] (if given) suffices for the required
/// A cos(beta)/m0 `required` [m²/kg], and the cos(beta) that realises the design with it; a
/// fatal warning if it is too small.
fn sail_fit(
    sail_area_to_mass: Option<f64>,
    required: f64,
    warnings: &mut Vec<Warning>,
) -> (Option<bool>, Option<f64>) {
    let mut sail_suffices = None;
    let mut cos_beta = None;
    if let Some(am) = sail_area_to_mass {
        let ok = required.is_finite() && am >= required;
        sail_suffices = Some(ok);
        if ok {
            cos_beta = Some(if am > 0.0 { required / am } else { 1.0 });
        } else {
            warnings.push(Warning {
                code: WarningCode::SailTooSmall,
                severity: Severity::Fatal,
                message: format!(
                    "the design needs A cos(beta)/m0 = {required:.4} m^2/kg but the sail has \
                     A/m0 = {am:.4} m^2/kg"
                ),
            });
        }
    }
    (sail_suffices, cos_beta)
}

/// The predicted equal-time along-track drift per revolution [m/rev] of deputy `d` against
/// chief `c`, both taken circular at their nodes, with the differential node drift
/// `d_raan_j2` [rad/rev]: -r (2 pi / T) dT_N + r cos(i1) dOmega_J (docs/method.md, sec. 6.5).
fn equal_time_along_track(
    body: &Body,
    c: &OrbitElements,
    d: &OrbitElements,
    d_raan_j2: f64,
) -> f64 {
    let t_c = nodal_period_circular(body, c.p, c.inc);
    let d_tn = nodal_period_circular(body, d.p, d.inc) - t_c;
    let along_node = c.p * c.inc.cos();
    -c.p * 2.0 * PI / t_c * d_tn + along_node * d_raan_j2
}

impl DesignInput {
    /// The input at time `t` [s] for the given osculating elements in the environment `env`
    /// with the sail `sail`: the Sun's direction then, and the pressure scaled by
    /// (1 AU / d)² with the Sun's distance d.
    pub fn at(
        env: &Environment,
        sail: &SailSpec,
        t: f64,
        chief: &OrbitElements,
        deputy: &OrbitElements,
    ) -> DesignInput {
        let sun = env.sun.position(t);
        let d = sun.norm();
        let au_d = ASTRONOMICAL_UNIT / d;
        DesignInput {
            body: env.body,
            chief: *chief,
            deputy: *deputy,
            sun_dir: sun / d,
            obliquity: env.sun.obliquity(),
            pressure: env.solar_pressure * au_d * au_d,
            sail_area_to_mass: sail.area_to_mass,
        }
    }
}

impl DesignReport {
    /// The control law that realises the design: the sail on over `on_arc` with effective
    /// area-to-mass ratio `required_area_to_mass`. With an actual sail of A/m0 given, the sail
    /// flies that area tilted to the design's cos(beta). `None` if infeasible.
    pub fn schedule(&self) -> Option<ArcSchedule> {
        if !self.feasible || !self.required_area_to_mass.is_finite() {
            return None;
        }
        let (area, cos_beta) = match (self.sail_area_to_mass, self.cos_beta) {
            (Some(am), Some(cb)) if am > 0.0 => (am, cb),
            _ => (self.required_area_to_mass, 1.0),
        };
        ArcSchedule::new(vec![crate::forces::attitude::Arc {
            u_start: self.on_arc[0],
            u_end: self.on_arc[1],
            area_to_mass: area,
            attitude: Attitude::SunTilt { cos_beta },
        }])
        .ok()
    }
}

/// The paper's Sun direction for longitude `th` and obliquity `eps` (re-exported for the
/// design's users).
pub fn sun_direction(th: f64, eps: f64) -> Vector3<f64> {
    direction_from_longitude(th, eps)
}
