//! Mean and osculating elements under J2, and a formation initialiser built on them.
//!
//! - [`mean_to_osculating`] and [`osculating_to_mean`]: the first-order J2 map between
//!   Brouwer-Lyddane mean elements and osculating elements (short- and long-period terms),
//!   taken in and returned as the paper's nonsingular [`OrbitElements`].
//! - [`match_along_track_rate`]: re-initialises a deputy so that its mean along-track rate
//!   relative to the chief vanishes, the remedy "a differential semi-major axis for the
//!   along-track drift" of docs/method.md, sec. 6.6.
//!
//! ## The map
//! The equations are Schaub & Junkins, *Analytical Mechanics of Space Systems* (4th ed.),
//! appendix F, "First-order mapping between mean and osculating orbital elements", eqs.
//! (F.1)-(F.22): Brouwer's first-order short- and long-period J2 terms in Lyddane's form,
//! which writes the eccentricity vector as (e + de, e dM) rotated by the mean anomaly and the
//! node vector as sin(i/2) (cos, sin) of Omega, so that small e and small i stay regular.
//! AVSLab's Basilisk implements the same equations (`clMeanOscMap` in
//! `src/architecture/utilities/orbitalMotion.c`); its unit test's values are reproduced by
//! this module's unit tests, except for one correction: (F.11) for M' + omega' + Omega', as
//! Basilisk codes it, lacks the O(e) term gamma_2' eta² e / (4 (1 + eta)) B, the sum of the
//! 1/e parts of Brouwer's short-period dl and dg (B is their common bracket). Gim & Alfriend's
//! nonsingular map ("State transition matrix of relative motion for the perturbed
//! noncircular reference orbit", *J. Guid. Control Dyn.* 26(6), 2003; e.g. the MATLAB
//! `MeanToOsculatingElements` of acrAstro/satelliteCodes) has it in its lambda terms. The
//! missing term is a first-order error of about e gamma_2 in the mean argument of latitude;
//! `tests/mean.rs` measures it: the linear-drift residual of an e = 0.036 orbit falls from
//! 1.8e-5 rad to 1.2e-6 rad with the term, and then scales as J2².
//!
//! Internally the map runs on classical elements of the canonical representation
//! (i in (0, pi)); at e = 0 the argument of perigee is taken as 0, and the result depends on
//! it only through e-weighted terms, so it is continuous there.
//!
//! Mean elements are stored in an [`OrbitElements`] like osculating ones: mean Omega, i,
//! q = e cos omega, k = e sin omega, the mean semi-latus rectum p = a (1 - e²) built from the
//! mean a and e, and u = omega + f, the **mean true** argument of latitude (f from the mean
//! anomaly with the mean e). The secular theory advances the mean argument of latitude
//! omega + M linearly; [`mean_argument_of_latitude`] converts.
//!
//! ## Validity
//! First order in J2: the neglected terms are O(J2²), gamma_2² a ~ 1.2 m in the semi-major
//! axis of a 1000 km orbit times coefficients up to about ten (the mean a of the paper's
//! chief, mapped from its integrated osculating orbit, wobbles by 12 m at twice the orbital
//! frequency), against short-period terms of several kilometres. Between two satellites
//! 0.1 deg apart in inclination most of that error is common; what differs (about 0.03 m of
//! mean a) leaves an along-track drift of a few tenths of a metre per revolution after
//! [`match_along_track_rate`], depending on the initial argument of latitude. The long-period
//! terms divide by 1 - 5 cos² i and diverge at the critical inclination (63.43 deg); they are
//! multiplied by e or e², so the map is refused when e >= |1 - 5 cos² i|
//! ([`MeanError::CriticalInclination`]). The formation tools of this crate are for
//! near-circular orbits; e >= [`E_MAX`] = 0.1 is refused ([`MeanError::Eccentric`]).
//!
//! The inverse, [`osculating_to_mean`], solves F(mean) = osc by fixed-point iteration,
//! mean <- mean + (osc - F(mean)): the Jacobian of F - I is O(J2), so each iteration gains
//! about three digits and the solution is reached to round-off in four to six iterations
//! ([`MAX_ITERATIONS`] bounds it).

use std::f64::consts::TAU;

use serde::{Deserialize, Serialize};

use crate::environment::body::Body;
use crate::orbit::elements::is_flipped;
use crate::orbit::elements::{ElementsError, OrbitElements, wrap_pi};

/// Largest eccentricity (exclusive) the map accepts: the formation tools are for
/// near-circular orbits.
pub const E_MAX: f64 = 0.1;

/// Upper bound on the fixed-point iterations of [`osculating_to_mean`]; convergence normally
/// takes four to six.
pub const MAX_ITERATIONS: usize = 50;

/// Convergence threshold of [`osculating_to_mean`]: the largest correction of an iteration,
/// with a measured relative to a and the other elements absolute ([-] and [rad]).
pub const TOLERANCE: f64 = 1e-14;

/// Why the map or the initialiser refused its input.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum MeanError {
    /// The elements are not representable (non-finite, e >= 1, equatorial, ...).
    #[error(transparent)]
    Elements(#[from] ElementsError),
    /// The eccentricity is outside the near-circular range of this module.
    #[error(
        "eccentricity {e} is too large for the near-circular mean-osculating map: \
         it must be < {max}"
    )]
    Eccentric {
        /// The eccentricity [-].
        e: f64,
        /// [`E_MAX`].
        max: f64,
    },
    /// The inclination is too close to the critical inclination for the eccentricity: the
    /// long-period terms, proportional to e / (1 - 5 cos² i), would not be small.
    #[error(
        "inclination {inc} rad is too close to the critical inclination 63.43 deg for \
         e = {e}: the first-order long-period terms need e < |1 - 5 cos² i| = {margin}"
    )]
    CriticalInclination {
        /// The inclination [rad].
        inc: f64,
        /// The eccentricity [-].
        e: f64,
        /// |1 - 5 cos² i| [-].
        margin: f64,
    },
    /// The fixed-point iteration of [`osculating_to_mean`] or the semi-major-axis solve of
    /// [`match_along_track_rate`] did not converge.
    #[error(
        "the {what} did not converge in {iterations} iterations (last correction \
         {correction}); the elements are probably outside the map's validity"
    )]
    NotConverged {
        /// Which iteration.
        what: &'static str,
        /// Iterations made.
        iterations: usize,
        /// The last correction (normalised as in [`TOLERANCE`]).
        correction: f64,
    },
}

/// Classical elements of the canonical representation, for the map's internals.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Classical {
    a: f64,
    e: f64,
    inc: f64,
    raan: f64,
    argp: f64,
    /// True anomaly f [rad].
    f: f64,
}

/// Mean anomaly of true anomaly `f` for eccentricity `e` < 1 (same branch of 2 pi as f,
/// within pi).
fn true_to_mean(f: f64, e: f64) -> f64 {
    let (s, c) = (0.5 * f).sin_cos();
    let ecc = 2.0 * ((1.0 - e).sqrt() * s).atan2((1.0 + e).sqrt() * c);
    let m = ecc - e * ecc.sin();
    f + wrap_pi(m - f)
}

/// True anomaly of mean anomaly `m` for eccentricity `e` < 1 (Newton on Kepler's equation,
/// at most 30 iterations; quadratic convergence from E = M + e sin M).
fn mean_to_true(m: f64, e: f64) -> f64 {
    let mut ecc = m + e * m.sin();
    for _ in 0..30 {
        let d = (ecc - e * ecc.sin() - m) / (1.0 - e * ecc.cos());
        ecc -= d;
        if d.abs() < 1e-16 {
            break;
        }
    }
    let (s, c) = (0.5 * ecc).sin_cos();
    let f = 2.0 * ((1.0 + e).sqrt() * s).atan2((1.0 - e).sqrt() * c);
    m + wrap_pi(f - m)
}

fn classical_of(el: &OrbitElements) -> Classical {
    let argp = el.argp();
    Classical {
        a: el.a(),
        e: el.e(),
        inc: el.inc,
        raan: el.raan,
        argp,
        f: el.u - argp,
    }
}

fn nonsingular_of(c: &Classical) -> OrbitElements {
    let (s, co) = c.argp.sin_cos();
    OrbitElements {
        raan: c.raan,
        inc: c.inc,
        p: c.a * (1.0 - c.e * c.e),
        q: c.e * co,
        k: c.e * s,
        u: c.argp + c.f,
    }
}

/// The first-order map from mean to osculating classical elements, Schaub & Junkins
/// eqs. (F.1)-(F.22), for `j2` and equatorial radius `re` [m]. `sgn` = +1 maps mean to
/// osculating; the equations are first order, so -1 is their approximate inverse (kept for
/// the unit test against Basilisk; the public inverse iterates instead).
fn brouwer_lyddane(j2: f64, re: f64, m: &Classical, sgn: f64) -> Classical {
    let Classical {
        a,
        e,
        inc,
        raan,
        argp: w,
        f,
    } = *m;
    let ci = inc.cos();
    let c2 = ci * ci;
    let s2 = 1.0 - c2;
    let si = inc.sin();
    let e2 = e * e;
    let eta2 = 1.0 - e2;
    let eta = eta2.sqrt();
    let eta3 = eta2 * eta;
    let eta6 = eta3 * eta3;
    // (F.1)-(F.3): gamma_2 = (J2 / 2)(Re / a)², gamma_2' = gamma_2 / eta⁴.
    let g2 = sgn * 0.5 * j2 * (re / a).powi(2);
    let g2p = g2 / (eta2 * eta2);
    // (F.6): a / r.
    let (sf, cf) = f.sin_cos();
    let ar = (1.0 + e * cf) / eta2;
    let ar3 = ar * ar * ar;
    // Critical-inclination factor 1 / (1 - 5 cos² i) of the long-period terms.
    let t = 1.0 / (1.0 - 5.0 * c2);
    let mean_anom = true_to_mean(f, e);
    // The equation of the centre f - M, kept within (-pi, pi] (it is O(e)).
    let centre = wrap_pi(f - mean_anom);
    let (s2w, c2w) = (2.0 * w).sin_cos();
    let (s2wf1, c2wf1) = (2.0 * w + f).sin_cos();
    let (s2wf2, c2wf2) = (2.0 * w + 2.0 * f).sin_cos();
    let (s2wf3, c2wf3) = (2.0 * w + 3.0 * f).sin_cos();
    let long1 = 1.0 - 11.0 * c2 - 40.0 * c2 * c2 * t;
    let long_node = 11.0 + 80.0 * c2 * t + 200.0 * c2 * c2 * t * t;

    // (F.7) semi-major axis.
    let a_p = a + a * g2 * ((3.0 * c2 - 1.0) * (ar3 - 1.0 / eta3) + 3.0 * s2 * ar3 * c2wf2);
    // (F.8)-(F.9) eccentricity.
    let de1 = g2p / 8.0 * e * eta2 * long1 * c2w;
    let cubic = 3.0 * cf + 3.0 * e * cf * cf + e2 * cf * cf * cf;
    let de = de1
        + 0.5
            * eta2
            * (g2
                * ((3.0 * c2 - 1.0) / eta6 * (e * eta + e / (1.0 + eta) + cubic)
                    + 3.0 * s2 / eta6 * (e + cubic) * c2wf2)
                - g2p * s2 * (3.0 * c2wf1 + c2wf3));
    // (F.10) inclination.
    let di = -e * de1 / (eta2 * inc.tan())
        + g2p / 2.0 * ci * si * (3.0 * c2wf2 + 3.0 * e * c2wf1 + e * c2wf3);
    // (F.13) node; its second part also enters (F.11).
    let node_sp =
        -g2p / 2.0 * ci * (6.0 * (centre + e * sf) - 3.0 * s2wf2 - 3.0 * e * s2wf1 - e * s2wf3);
    let node_lp = -g2p / 8.0 * e2 * ci * long_node * s2w;
    let d_raan = node_lp + node_sp;
    // Brouwer's short-period bracket of dl and dg (the factor of 1/e in both).
    let are2 = (ar * eta).powi(2);
    let bracket = 2.0 * (3.0 * c2 - 1.0) * (are2 + ar + 1.0) * sf
        + 3.0 * s2 * ((-are2 - ar + 1.0) * s2wf1 + (are2 + ar + 1.0 / 3.0) * s2wf3);
    // (F.12) e dM.
    let e_dm = g2p / 8.0 * e * eta3 * long1 * s2w - g2p / 4.0 * eta3 * bracket;
    // (F.11) M' + omega' + Omega', with the O(e) term it lacks (see `lyddane_centre_term`).
    let lpop = mean_anom + w + raan + g2p / 8.0 * eta3 * long1 * s2w
        - g2p / 16.0
            * (2.0 + e2
                - 11.0 * (2.0 + 3.0 * e2) * c2
                - 40.0 * (2.0 + 5.0 * e2) * c2 * c2 * t
                - 400.0 * e2 * c2 * c2 * c2 * t * t)
            * s2w
        + g2p / 4.0
            * (-6.0 * (1.0 - 5.0 * c2) * (centre + e * sf)
                + (3.0 - 5.0 * c2) * (3.0 * s2wf2 + 3.0 * e * s2wf1 + e * s2wf3))
        + d_raan
        + lyddane_centre_term(g2p, e, eta, bracket);
    // (F.14)-(F.17) eccentricity vector rotated by the mean anomaly.
    let (sm, cm) = mean_anom.sin_cos();
    let d1 = (e + de) * sm + e_dm * cm;
    let d2 = (e + de) * cm - e_dm * sm;
    let m_p = d1.atan2(d2);
    let e_p = d1.hypot(d2);
    // (F.18)-(F.21) node vector sin(i/2) (sin Omega, cos Omega).
    let (sh, ch) = (0.5 * inc).sin_cos();
    let (so, co) = raan.sin_cos();
    let d3 = (sh + ch * di / 2.0) * so + sh * d_raan * co;
    let d4 = (sh + ch * di / 2.0) * co - sh * d_raan * so;
    let raan_p = d3.atan2(d4);
    let inc_p = 2.0 * d3.hypot(d4).min(1.0).asin();
    // (F.22) argument of perigee.
    let argp_p = lpop - m_p - raan_p;
    Classical {
        a: a_p,
        e: e_p,
        inc: inc_p,
        raan: raan_p,
        argp: argp_p,
        f: mean_to_true(m_p, e_p),
    }
}

/// The O(e) term of M' + omega' + Omega' that (F.11), as implemented in Basilisk, lacks:
/// Brouwer's short-period dl and dg carry the same bracket B with factors
/// -gamma_2' eta³ / (4 e) and +gamma_2' eta² / (4 e), so their sum is
/// gamma_2' eta² (1 - eta) / (4 e) B = gamma_2' eta² e / (4 (1 + eta)) B (Gim & Alfriend's
/// lambda_sp1 and lambda_sp2 hold it too). Without it the mean argument of latitude carries a
/// once-per-revolution error of about e gamma_2 (1.8e-5 rad at e = 0.036, 690 km), found by
/// the linear-drift test in `tests/mean.rs`; with it the residual is O(J2²).
fn lyddane_centre_term(g2p: f64, e: f64, eta: f64, bracket: f64) -> f64 {
    g2p / 4.0 * eta * eta * e / (1.0 + eta) * bracket
}

/// The map on canonical elements (i in (0, pi)); angles of the result are on any branch.
fn forward_canonical(body: &Body, c: &OrbitElements) -> OrbitElements {
    nonsingular_of(&brouwer_lyddane(
        body.j2,
        body.radius,
        &classical_of(c),
        1.0,
    ))
}

/// Checks the validity conditions of the module docs for eccentricity `e` and inclination
/// `inc` [rad].
fn check_validity(e: f64, inc: f64) -> Result<(), MeanError> {
    if e >= E_MAX {
        return Err(MeanError::Eccentric { e, max: E_MAX });
    }
    let margin = (1.0 - 5.0 * inc.cos().powi(2)).abs();
    if e >= margin {
        return Err(MeanError::CriticalInclination { inc, e, margin });
    }
    Ok(())
}

/// Elements `out` of the canonical representation, returned in the representation of
/// `reference` (whose canonical form is `reference_c`), with Omega, i and u on the branch of
/// `reference`'s (they differ from it by less than pi).
fn restore(
    reference: &OrbitElements,
    reference_c: &OrbitElements,
    out: &OrbitElements,
) -> OrbitElements {
    let s = if is_flipped(reference) { -1.0 } else { 1.0 };
    OrbitElements {
        raan: reference.raan + wrap_pi(out.raan - reference_c.raan),
        inc: reference.inc + s * (out.inc - reference_c.inc),
        p: out.p,
        q: s * out.q,
        k: s * out.k,
        u: reference.u + wrap_pi(out.u - reference_c.u),
    }
}

/// Osculating elements of the Brouwer-Lyddane mean elements `mean`, to first order in J2
/// (Schaub & Junkins, appendix F, eqs. F.1-F.22; see the module docs).
///
/// Units as [`OrbitElements`] (m, rad). The result is in `mean`'s representation (negative
/// inclinations stay negative) with Omega and u on the branch of `mean`'s.
///
/// # Errors
/// [`MeanError`] for elements that [`OrbitElements::validate`] refuses, e >= [`E_MAX`], or an
/// inclination too close to the critical one.
///
/// # Example
/// ```
/// use sailform_core::{Body, OrbitElements};
/// use sailform_core::mean::{mean_to_osculating, osculating_to_mean};
/// let mean = OrbitElements::new(0.3, 1.2, 7.4e6, 1e-4, -2e-4, 0.5).unwrap();
/// let osc = mean_to_osculating(&Body::EARTH, &mean).unwrap();
/// // Short-period J2 terms move a by kilometres at 1000 km altitude...
/// assert!((osc.a() - mean.a()).abs() > 1e3);
/// // ...and the inverse recovers the mean elements to round-off.
/// let back = osculating_to_mean(&Body::EARTH, &osc).unwrap();
/// assert!((back.p - mean.p).abs() < 1e-6 && (back.u - mean.u).abs() < 1e-12);
/// ```
pub fn mean_to_osculating(body: &Body, mean: &OrbitElements) -> Result<OrbitElements, MeanError> {
    mean.validate()?;
    let c = mean.canonical();
    check_validity(c.e(), c.inc)?;
    let out = forward_canonical(body, &c);
    let el = restore(mean, &c, &out);
    el.validate()?;
    Ok(el)
}

/// Brouwer-Lyddane mean elements of the osculating elements `osc`: the solution of
/// [`mean_to_osculating`]`(mean) = osc` by fixed-point iteration (at most
/// [`MAX_ITERATIONS`], to [`TOLERANCE`]; see the module docs).
///
/// Units as [`OrbitElements`] (m, rad); the result is in `osc`'s representation with Omega
/// and u on the branch of `osc`'s.
///
/// # Errors
/// As [`mean_to_osculating`], for the osculating and for the mean elements, and
/// [`MeanError::NotConverged`] if the iteration does not converge.
pub fn osculating_to_mean(body: &Body, osc: &OrbitElements) -> Result<OrbitElements, MeanError> {
    osc.validate()?;
    let x = osc.canonical();
    check_validity(x.e(), x.inc)?;
    let xa = x.a();
    let mut m = x;
    let mut correction = f64::INFINITY;
    for _ in 0..MAX_ITERATIONS {
        let y = forward_canonical(body, &m);
        let da = xa - y.a();
        let d = [
            x.q - y.q,
            x.k - y.k,
            x.inc - y.inc,
            wrap_pi(x.raan - y.raan),
            wrap_pi(x.u - y.u),
        ];
        let ma = m.a() + da;
        m.q += d[0];
        m.k += d[1];
        m.inc += d[2];
        m.raan += d[3];
        m.u += d[4];
        m.p = ma * (1.0 - m.q * m.q - m.k * m.k);
        correction = d.iter().fold((da / xa).abs(), |acc, v| acc.max(v.abs()));
        if !correction.is_finite() {
            break;
        }
        if correction <= TOLERANCE {
            m.validate()?;
            check_validity(m.e(), m.inc)?;
            return Ok(restore(osc, &x, &m));
        }
    }
    Err(MeanError::NotConverged {
        what: "osculating-to-mean iteration",
        iterations: MAX_ITERATIONS,
        correction,
    })
}

/// The mean argument of latitude omega + M [rad] of mean elements `mean`, whose `u` is the
/// mean true argument of latitude omega + f (module docs). This is the angle the secular
/// theory advances linearly, at d(omega)/dt + dM/dt of [`j2_secular_rates`]. It is on the
/// branch of `mean.u` (they differ by the equation of the centre, O(e)).
pub fn mean_argument_of_latitude(mean: &OrbitElements) -> f64 {
    let w = mean.argp();
    let f = mean.u - w;
    mean.u + (true_to_mean(f, mean.e()) - f)
}

/// Harmonics of the argument of latitude kept by [`ShortPeriodFit`].
pub const FIT_HARMONICS: usize = 8;

/// Samples of the map along the orbit that [`ShortPeriodFit::new`] takes (2 K + 1 for K
/// harmonics: the interpolating trigonometric polynomial is then unique).
const FIT_SAMPLES: usize = 2 * FIT_HARMONICS + 1;

/// The largest interpolation error [`ShortPeriodFit::new`] accepts at its checks, per element
/// (Omega, i, p, q, k, u): 1e-12 rad and 1e-12 in the angles and q, k, and 1e-5 m in p
/// (1.4e-12 of p at 7400 km).
pub const FIT_TOLERANCE: [f64; 6] = [1e-12, 1e-12, 1e-5, 1e-12, 1e-12, 1e-12];

/// The first-order mean-to-osculating map ([`mean_to_osculating`]) along one revolution of a
/// mean orbit whose only moving elements are the argument of latitude u and the node
/// (Omega = Omega_0 + rate u), as trigonometric polynomials in u.
///
/// Along such an orbit the map's offsets osc - mean of (Omega, i, p, q, k, u) depend on u
/// alone (the short-period terms of Brouwer's theory depend on a, e, i, omega and f = u -
/// omega, not on Omega; the long-period ones are constant here) and are periodic in u with
/// period 2 pi. They are smooth: harmonic m of u carries a factor of about e^|m - 2| (the
/// terms in f, 2 omega + 2 f and their products with powers of e cos f; Schaub & Junkins,
/// appendix F), so the trigonometric polynomial of degree [`FIT_HARMONICS`] interpolating
/// them at [`FIT_SAMPLES`] equally spaced u (the discrete Fourier transform of the samples;
/// e.g. Press et al., *Numerical Recipes*, sec. 12.1) reproduces them to the round-off of the
/// map for the near-circular orbits of the formation tools. The fit checks itself against the
/// map at two points halfway between its samples (where interpolation errors peak) and is
/// refused ([`ShortPeriodFit::new`] gives None) if any element is off by more than
/// [`FIT_TOLERANCE`]; the closed loop's planner, which evaluates the map some
/// hundreds of times per revolution, then maps each point itself.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortPeriodFit {
    /// Per element (Omega, i, p, q, k, u): the mean offset, then (cos, sin) coefficients of
    /// harmonics 1..=K.
    coef: [[f64; FIT_SAMPLES]; 6],
}

impl ShortPeriodFit {
    /// The fit of the map along the mean orbit `mean` (its u ignored) with node rate
    /// `raan_rate` [rad per rad of u], for `body`; None if the map fails at a sample or the
    /// fit misses its checks by more than [`FIT_TOLERANCE`].
    pub fn new(body: &Body, mean: &OrbitElements, raan_rate: f64) -> Option<Self> {
        let offsets = |u: f64| -> Option<[f64; 6]> {
            let m = OrbitElements {
                raan: mean.raan + raan_rate * u,
                u,
                ..*mean
            };
            let o = mean_to_osculating(body, &m).ok()?;
            Some([
                o.raan - m.raan,
                o.inc - m.inc,
                o.p - m.p,
                o.q - m.q,
                o.k - m.k,
                o.u - m.u,
            ])
        };
        let mut coef = [[0.0; FIT_SAMPLES]; 6];
        let n = FIT_SAMPLES as f64;
        // The sine and cosine of each of the N equal steps, once.
        let steps: [(f64, f64); FIT_SAMPLES] =
            std::array::from_fn(|i| (TAU * i as f64 / n).sin_cos());
        for j in 0..FIT_SAMPLES {
            let u = TAU * j as f64 / n;
            let g = offsets(u)?;
            for (c, gi) in coef.iter_mut().zip(g) {
                c[0] += gi / n;
                for m in 1..=FIT_HARMONICS {
                    // The angle m u reduced exactly: (m j mod N) of the N equal steps.
                    let (s, co) = steps[(m * j) % FIT_SAMPLES];
                    c[2 * m - 1] += 2.0 * gi * co / n;
                    c[2 * m] += 2.0 * gi * s / n;
                }
            }
        }
        let fit = ShortPeriodFit { coef };
        for j in [0.5, FIT_SAMPLES as f64 / 2.0 + 1.0] {
            let u = TAU * j / n;
            let exact = offsets(u)?;
            let got = fit.offsets(u);
            if (0..6).any(|e| (exact[e] - got[e]).abs() > FIT_TOLERANCE[e]) {
                return None;
            }
        }
        Some(fit)
    }

    /// The offsets osc - mean of (Omega, i, p, q, k, u) at mean argument of latitude `u`
    /// [rad] (any branch) [rad, rad, m, -, -, rad].
    #[inline]
    pub fn offsets(&self, u: f64) -> [f64; 6] {
        let (s1, c1) = u.sin_cos();
        let mut out: [f64; 6] = std::array::from_fn(|e| self.coef[e][0]);
        let (mut s, mut c) = (s1, c1);
        for m in 1..=FIT_HARMONICS {
            for (o, k) in out.iter_mut().zip(&self.coef) {
                *o += k[2 * m - 1] * c + k[2 * m] * s;
            }
            // cos and sin of (m + 1) u by the angle-addition recurrence.
            (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
        }
        out
    }

    /// The osculating elements at mean argument of latitude `u` [rad] of the mean orbit
    /// `mean` with node rate `raan_rate` the fit was made for: [`mean_to_osculating`] of the
    /// mean elements there, to within [`FIT_TOLERANCE`].
    #[inline]
    pub fn osculating(&self, mean: &OrbitElements, raan_rate: f64, u: f64) -> OrbitElements {
        let d = self.offsets(u);
        OrbitElements {
            raan: mean.raan + raan_rate * u + d[0],
            inc: mean.inc + d[1],
            p: mean.p + d[2],
            q: mean.q + d[3],
            k: mean.k + d[4],
            u: u + d[5],
        }
    }
}

/// First-order secular J2 rates of mean elements (Brouwer/Kozai; Vallado eqs. 9-41): for
/// mean semi-major axis `a` [m], eccentricity `e` and inclination `inc` [rad], returns
/// (dOmega/dt, domega/dt, dM/dt) [rad/s], dM/dt including the mean motion n.
pub fn j2_secular_rates(body: &Body, a: f64, e: f64, inc: f64) -> (f64, f64, f64) {
    let n = (body.mu / (a * a * a)).sqrt();
    let p = a * (1.0 - e * e);
    let f = 1.5 * body.j2 * (body.radius / p).powi(2) * n;
    let c = inc.cos();
    let eta = (1.0 - e * e).sqrt();
    (
        -f * c,
        0.5 * f * (5.0 * c * c - 1.0),
        n + 0.5 * f * eta * (3.0 * c * c - 1.0),
    )
}

/// Secular J2 rates of mean elements (first order; [`j2_secular_rates`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MeanRates {
    /// dOmega/dt [rad/s].
    pub raan: f64,
    /// d(omega)/dt [rad/s].
    pub argp: f64,
    /// dM/dt, including the mean motion [rad/s].
    pub mean_anomaly: f64,
    /// d(omega + M)/dt, the mean argument of latitude's rate [rad/s].
    pub arg_lat: f64,
}

impl MeanRates {
    /// The rates of mean elements `mean` (any representation: the rates are the same in
    /// both).
    pub fn of(body: &Body, mean: &OrbitElements) -> Self {
        let (raan, argp, mean_anomaly) = j2_secular_rates(body, mean.a(), mean.e(), mean.inc);
        MeanRates {
            raan,
            argp,
            mean_anomaly,
            arg_lat: argp + mean_anomaly,
        }
    }

    /// The along-track rate seen from a satellite of inclination `inc` [rad]:
    /// d(omega + M)/dt + cos(inc) dOmega/dt [rad/s]. For two near-by near-circular orbits the
    /// equal-time along-track separation at the chief's node is r (Delta u + cos i Delta
    /// Omega) to first order, so the difference of this rate between them, times r, is the
    /// along-track drift [m/s].
    pub fn along_track(&self, inc: f64) -> f64 {
        self.arg_lat + inc.cos() * self.raan
    }
}

/// What [`match_along_track_rate`] does with the deputy's mean eccentricity vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EccentricityTarget {
    /// Set the deputy's mean (q, k) to the chief's: the relative orbit then has no in-plane
    /// ellipse from differing mean eccentricities, and the e-vectors stay together (their
    /// apsidal rates differ only through the small inclination difference).
    #[default]
    MatchChief,
    /// Keep the deputy's own mean (q, k).
    KeepDeputy,
}

/// The result of [`match_along_track_rate`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AlongTrackFix {
    /// The deputy's new osculating elements at the same epoch, in the input deputy's
    /// representation: fly these.
    pub deputy: OrbitElements,
    /// The chief's mean elements (from its osculating ones, unchanged).
    pub chief_mean: OrbitElements,
    /// The deputy's mean elements before the fix.
    pub deputy_mean_before: OrbitElements,
    /// The deputy's new mean elements: mean Omega, i and u kept, mean a solved for, and the
    /// e-vector as asked.
    pub deputy_mean: OrbitElements,
    /// Mean semi-major-axis offset, deputy minus chief [m].
    pub mean_a_offset: f64,
    /// Osculating semi-latus-rectum offset that realises it, new deputy minus chief [m].
    pub osc_p_offset: f64,
    /// Change of the deputy's osculating p made by the fix [m].
    pub osc_p_change: f64,
    /// The chief's mean nodal period 2 pi / (d(omega)/dt + dM/dt) [s], the "revolution".
    pub nodal_period: f64,
    /// Predicted equal-time along-track drift before the fix, deputy relative to chief, from
    /// the mean rates: a_chief (Delta rate) T_nodal [m/rev] (positive: the deputy moves
    /// ahead).
    pub drift_per_rev_before: f64,
    /// The sensitivity of the drift to the deputy's mean a: d(drift per rev)/d(a_deputy)
    /// [m/rev per m]. About -3 pi: a_chief (dn/da) T = -(3/2)(n/a) a (2 pi/n). Its inverse
    /// is the navigation requirement: 1/|sensitivity| metres of mean-a knowledge per m/rev.
    pub sensitivity: f64,
}

/// Re-initialises `deputy` (osculating) so that its mean along-track rate relative to
/// `chief` (osculating) vanishes to first order in J2:
/// d(u_d - u_c)/dt + cos(i_c) d(Omega_d - Omega_c)/dt = 0 with the secular rates of
/// [`MeanRates`] of the mean elements, u the mean argument of latitude.
///
/// Both satellites go through the same map ([`osculating_to_mean`]); the deputy keeps its mean
/// Omega, i and u (so the mean relative geometry at the epoch is kept), takes the e-vector
/// `eccentricity` asks for, and gets the mean a that zeroes the rate difference (Newton on
/// the rate, whose terms scale as a^(-3/2) and a^(-7/2)). The new osculating deputy is the
/// map of those mean elements. Setting the osculating p difference to the mean-a difference
/// instead would leave the differential short-period terms of a (metres) as a drift of
/// about 3 pi m/rev per metre (docs/method.md, sec. 8.1).
///
/// Units: SI and radians. The satellites may be in either representation.
///
/// # Errors
/// [`MeanError`] from the map, or [`MeanError::NotConverged`] if the a solve fails.
pub fn match_along_track_rate(
    body: &Body,
    chief: &OrbitElements,
    deputy: &OrbitElements,
    eccentricity: EccentricityTarget,
) -> Result<AlongTrackFix, MeanError> {
    let chief_mean = osculating_to_mean(body, chief)?;
    let deputy_mean_before = osculating_to_mean(body, deputy)?;
    let cc = chief_mean.canonical();
    let dc = deputy_mean_before.canonical();
    let mut dn = dc;
    if eccentricity == EccentricityTarget::MatchChief {
        dn.q = cc.q;
        dn.k = cc.k;
    }
    let rc = MeanRates::of(body, &cc);
    let target = rc.along_track(cc.inc);
    let nodal_period = TAU / rc.arg_lat;
    let per_rev = cc.a() * nodal_period;
    let one_minus_e2 = 1.0 - dn.q * dn.q - dn.k * dn.k;
    let residual = |a: f64| -> (f64, f64) {
        let el = OrbitElements {
            p: a * one_minus_e2,
            ..dn
        };
        let r = MeanRates::of(body, &el);
        let g = r.along_track(cc.inc) - target;
        // n ~ a^(-3/2); the J2 terms ~ a^(-7/2).
        let n = (body.mu / (a * a * a)).sqrt();
        let dg = -1.5 * n / a - 3.5 * (r.along_track(cc.inc) - n) / a;
        (g, dg)
    };
    let drift_per_rev_before = {
        let r = MeanRates::of(body, &dc);
        (r.along_track(cc.inc) - target) * per_rev
    };
    let mut a = dn.a();
    let mut converged = false;
    let mut step = f64::INFINITY;
    for _ in 0..MAX_ITERATIONS {
        let (g, dg) = residual(a);
        step = g / dg;
        a -= step;
        if !a.is_finite() {
            break;
        }
        if step.abs() <= 1e-13 * a {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(MeanError::NotConverged {
            what: "mean semi-major-axis solve",
            iterations: MAX_ITERATIONS,
            correction: step / a,
        });
    }
    dn.p = a * one_minus_e2;
    let sensitivity = residual(a).1 * per_rev;
    let deputy_mean = restore(&deputy_mean_before, &dc, &dn);
    let new_deputy = mean_to_osculating(body, &deputy_mean)?;
    Ok(AlongTrackFix {
        deputy: new_deputy,
        chief_mean,
        deputy_mean_before,
        deputy_mean,
        mean_a_offset: a - cc.a(),
        osc_p_offset: new_deputy.p - chief.p,
        osc_p_change: new_deputy.p - deputy.p,
        nodal_period,
        drift_per_rev_before,
        sensitivity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn classical_map_reproduces_basilisk_unit_test() {
        // Basilisk, src/architecture/utilities/tests/test_orbitalMotion.cpp,
        // `classicElementsToMeanElements` (J2 = 1e-3, Re = 300, a = 1000, e = 0.2, ...):
        // reference values of the same equations (F.1)-(F.22).
        let m = Classical {
            a: 1000.0,
            e: 0.2,
            inc: 0.2,
            raan: 0.15,
            argp: 0.5,
            f: 0.2,
        };
        let o = brouwer_lyddane(1e-3, 300.0, &m, 1.0);
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs().max(1.0);
        assert!(close(o.a, 1_000.075_464_420_159_5), "a = {}", o.a);
        assert!(close(o.e, 0.200_177_868_529_086_3), "e = {}", o.e);
        assert!(close(o.inc, 0.200_003_339_607_389_5), "i = {}", o.inc);
        assert!(close(o.raan, 0.150_072_564_993_036_9), "Omega = {}", o.raan);
        assert!(close(o.f, 0.199_823_157_262_619_6), "f = {}", o.f);
        // omega' differs from Basilisk's by the term its (F.11) lacks, written out here:
        // gamma_2' eta² e / (4 (1 + eta)) B with Brouwer's bracket B.
        let (e, ci, w, f) = (0.2f64, 0.2f64.cos(), 0.5f64, 0.2f64);
        let eta2 = 1.0 - e * e;
        let eta = eta2.sqrt();
        let g2p = 0.5e-3 * (300.0f64 / 1000.0).powi(2) / (eta2 * eta2);
        let ar = (1.0 + e * f.cos()) / eta2;
        let x = ar * ar * eta2;
        let b = 2.0 * (3.0 * ci * ci - 1.0) * (x + ar + 1.0) * f.sin()
            + 3.0
                * (1.0 - ci * ci)
                * ((-x - ar + 1.0) * (2.0 * w + f).sin()
                    + (x + ar + 1.0 / 3.0) * (2.0 * w + 3.0 * f).sin());
        let term = g2p / 4.0 * eta2 * e / (1.0 + eta) * b;
        assert!(term.abs() > 1e-6);
        assert!(
            close(o.argp, 0.500_118_573_157_293_4 + term),
            "omega = {}, Basilisk + term = {}",
            o.argp,
            0.500_118_573_157_293_4 + term
        );
    }

    #[test]
    fn kepler_helpers_invert_each_other() {
        for &e in &[0.0, 1e-6, 0.05, 0.099] {
            for j in -20..=20 {
                let f = 0.37 * j as f64;
                let m = true_to_mean(f, e);
                assert!((m - f).abs() < PI);
                assert!((mean_to_true(m, e) - f).abs() < 1e-14 * f.abs().max(1.0));
            }
        }
    }

    #[test]
    fn the_short_period_fit_matches_the_map_along_the_orbit() {
        // Reference: the map itself (mean_to_osculating) at 2,000 points of each orbit, none
        // of them a sample of the fit; bound: FIT_TOLERANCE per element. Orbits: the
        // dawn-dusk SSO and the paper's orbit (7400 km), a low-inclination one, and
        // eccentric ones up to e = 0.02 at 700 km.
        let body = Body::EARTH;
        let rate = -2e-4;
        for (inc, p, e, w) in [
            (1.738, 7.4e6, 0.0, 0.0),
            (1.738, 7.4e6, 1.1e-3, 1.6),
            (1.218, 7.4e6, 2e-4, -0.7),
            (0.17, 7.0e6, 5e-3, 2.5),
            (0.9, 7.07e6, 0.02, 0.4),
        ] {
            let mean =
                OrbitElements::new(0.3, inc, p, e * f64::cos(w), e * f64::sin(w), 0.0).unwrap();
            let fit = ShortPeriodFit::new(&body, &mean, rate).expect("fit within tolerance");
            for j in 0..2000 {
                let u = -1.0 + 9.0 * (j as f64 + 0.37) / 2000.0;
                let m = OrbitElements {
                    raan: mean.raan + rate * u,
                    u,
                    ..mean
                };
                let x = mean_to_osculating(&body, &m).unwrap();
                let y = fit.osculating(&mean, rate, u);
                let d = [
                    x.raan - y.raan,
                    x.inc - y.inc,
                    x.p - y.p,
                    x.q - y.q,
                    x.k - y.k,
                    x.u - y.u,
                ];
                for (el, (dv, tol)) in d.iter().zip(FIT_TOLERANCE).enumerate() {
                    assert!(
                        dv.abs() <= tol,
                        "e {e}, i {inc}, u {u}: element {el} off by {dv} (tolerance {tol})"
                    );
                }
            }
        }
    }

    #[test]
    fn no_j2_means_identity() {
        let body = Body {
            j2: 0.0,
            ..Body::EARTH
        };
        let el = OrbitElements::new(1.0, 0.9, 7.0e6, 0.01, -0.02, 2.0).unwrap();
        let o = mean_to_osculating(&body, &el).unwrap();
        assert!((o.p - el.p).abs() < 1e-8);
        for (x, y) in [
            (o.q, el.q),
            (o.k, el.k),
            (o.inc, el.inc),
            (o.raan, el.raan),
            (o.u, el.u),
        ] {
            assert!((x - y).abs() < 1e-14, "{x} vs {y}");
        }
    }

    #[test]
    fn continuous_at_zero_eccentricity() {
        // With e -> 0 the argument of perigee is undefined; the map's output must not depend
        // on it.
        let body = Body::EARTH;
        let base = mean_to_osculating(
            &body,
            &OrbitElements::new(0.4, 1.3, 7.2e6, 0.0, 0.0, 1.0).unwrap(),
        )
        .unwrap();
        for j in 0..8 {
            let w = j as f64 * 0.8;
            let e = 1e-12;
            let el = OrbitElements::new(0.4, 1.3, 7.2e6, e * w.cos(), e * w.sin(), 1.0).unwrap();
            let o = mean_to_osculating(&body, &el).unwrap();
            assert!((o.p - base.p).abs() < 1e-4, "{} {}", o.p, base.p);
            for (x, y) in [
                (o.q, base.q),
                (o.k, base.k),
                (o.inc, base.inc),
                (o.raan, base.raan),
                (o.u, base.u),
            ] {
                assert!((x - y).abs() < 1e-11, "{x} vs {y}");
            }
        }
    }
}
