//! The Sun direction S(t) in the geocentric equatorial frame (ECI), from three models.
//!
//! S = (cos th, sin th cos eps, sin th sin eps) for an ecliptic longitude th and obliquity eps
//! (the paper, sec. 3). See [`SunModel`]; [`julian_date`] turns a calendar date into the
//! Julian date that anchors the analytic model.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use crate::environment::body::MEAN_SOLAR_RATE;

/// Julian date of the J2000 epoch, 2000-01-01 12:00 TT.
pub const JD_J2000: f64 = 2_451_545.0;

/// Errors of [`SunModel::validate`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SunError {
    /// A parameter is NaN or infinite.
    #[error("sun model field `{field}` = {value} must be finite")]
    NonFinite {
        /// The field's name.
        field: &'static str,
        /// The value given.
        value: f64,
    },
}

/// How the Sun direction evolves with time t [s since the scenario epoch].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SunModel {
    /// A fixed ecliptic longitude, as in the paper.
    Fixed {
        /// Ecliptic longitude th [rad].
        longitude: f64,
        /// Obliquity eps [rad].
        obliquity: f64,
    },
    /// th(t) = th0 + rate * t.
    MeanMotion {
        /// Ecliptic longitude th0 at t = 0 [rad].
        longitude0: f64,
        /// Rate [rad/s]; [`MEAN_SOLAR_RATE`] for the real Sun.
        rate: f64,
        /// Obliquity eps [rad].
        obliquity: f64,
    },
    /// Montenbruck & Gill's low-precision analytic ephemeris (sec. 3.3.2), referred to the
    /// mean equator and equinox of J2000 with eps = [`crate::environment::body::OBLIQUITY_J2000`]; see
    /// [`analytic_sun`] for the formulas, frame and accuracy.
    Analytic {
        /// Julian date (TT) of t = 0, e.g. from [`julian_date`].
        epoch_jd: f64,
    },
    /// A fixed direction given as a vector in ECI (normalised when used), with the obliquity
    /// that the orbit conditions (13a-b) refer to. [`SunModel::Fixed`] is this with
    /// S = (cos th, sin th cos eps, sin th sin eps); the formation simulation uses this form
    /// internally so that S is computed once.
    Direction {
        /// The direction towards the Sun (any non-zero length).
        direction: Vector3<f64>,
        /// Obliquity eps [rad].
        obliquity: f64,
    },
}

/// The unit vector towards the Sun for ecliptic longitude `th` [rad] and obliquity `eps` [rad]
/// (the paper, sec. 3).
pub fn direction_from_longitude(th: f64, eps: f64) -> Vector3<f64> {
    let (s, c) = th.sin_cos();
    let (se, ce) = eps.sin_cos();
    Vector3::new(c, s * ce, s * se)
}

impl SunModel {
    /// The paper's model: fixed longitude `th` [rad] with the paper's obliquity 23° 27'.
    pub fn paper(th: f64) -> Self {
        SunModel::Fixed {
            longitude: th,
            obliquity: crate::environment::body::OBLIQUITY_PAPER,
        }
    }

    /// Checks that every parameter is finite.
    ///
    /// The fields are checked in declaration order and the first offending one is reported
    /// under its serde name: `longitude`, `obliquity` ([`SunModel::Fixed`]); `longitude0`,
    /// `rate`, `obliquity` ([`SunModel::MeanMotion`]); `epoch_jd` ([`SunModel::Analytic`]).
    ///
    /// # Errors
    /// [`SunError::NonFinite`] naming the field.
    pub fn validate(&self) -> Result<(), SunError> {
        let finite = |field: &'static str, value: f64| {
            if value.is_finite() {
                Ok(())
            } else {
                Err(SunError::NonFinite { field, value })
            }
        };
        match *self {
            SunModel::Fixed {
                longitude,
                obliquity,
            } => {
                finite("longitude", longitude)?;
                finite("obliquity", obliquity)
            }
            SunModel::MeanMotion {
                longitude0,
                rate,
                obliquity,
            } => {
                finite("longitude0", longitude0)?;
                finite("rate", rate)?;
                finite("obliquity", obliquity)
            }
            SunModel::Analytic { epoch_jd } => finite("epoch_jd", epoch_jd),
            SunModel::Direction {
                direction,
                obliquity,
            } => {
                let n = direction.norm();
                if !(n.is_finite() && n > 0.0) {
                    return Err(SunError::NonFinite {
                        field: "direction",
                        value: n,
                    });
                }
                finite("obliquity", obliquity)
            }
        }
    }

    /// Ecliptic longitude th(t) [rad] at t [s].
    ///
    /// - [`SunModel::Fixed`]: the given `longitude`, unchanged (not reduced to [0, 2π)).
    /// - [`SunModel::MeanMotion`]: `longitude0 + rate * t`, unreduced.
    /// - [`SunModel::Analytic`]: the geometric ecliptic longitude λ of Montenbruck & Gill's
    ///   series (see [`analytic_sun`]), referred to the mean ecliptic and equinox of J2000,
    ///   reduced to [0, 2π).
    pub fn longitude(&self, t: f64) -> f64 {
        match *self {
            SunModel::Fixed { longitude, .. } => longitude,
            SunModel::MeanMotion {
                longitude0, rate, ..
            } => longitude0 + rate * t,
            SunModel::Analytic { epoch_jd } => analytic_sun(epoch_jd, t).0,
            SunModel::Direction {
                direction,
                obliquity,
            } => {
                let s = direction.normalize();
                let y_ecl = s.y * obliquity.cos() + s.z * obliquity.sin();
                y_ecl.atan2(s.x).rem_euclid(std::f64::consts::TAU)
            }
        }
    }

    /// Obliquity [rad] the model uses: the `obliquity` field for [`SunModel::Fixed`] and
    /// [`SunModel::MeanMotion`], [`crate::environment::body::OBLIQUITY_J2000`] for [`SunModel::Analytic`].
    pub fn obliquity(&self) -> f64 {
        match *self {
            SunModel::Fixed { obliquity, .. }
            | SunModel::MeanMotion { obliquity, .. }
            | SunModel::Direction { obliquity, .. } => obliquity,
            SunModel::Analytic { .. } => crate::environment::body::OBLIQUITY_J2000,
        }
    }

    /// Unit vector towards the Sun in ECI at t [s]:
    /// [`direction_from_longitude`]`(self.longitude(t), self.obliquity())` (the analytic
    /// series has zero ecliptic latitude, so this is also `position(t)` normalised).
    pub fn direction(&self, t: f64) -> Vector3<f64> {
        match *self {
            SunModel::Direction { direction, .. } => direction.normalize(),
            _ => direction_from_longitude(self.longitude(t), self.obliquity()),
        }
    }

    /// The same model with a fixed longitude turned into [`SunModel::Direction`], so that S
    /// is computed once instead of at every evaluation (the same values).
    pub fn prepared(&self) -> SunModel {
        match *self {
            SunModel::Fixed {
                longitude,
                obliquity,
            } => SunModel::Direction {
                direction: direction_from_longitude(longitude, obliquity),
                obliquity,
            },
            other => other,
        }
    }

    /// The Sun's position [m] when the model does not depend on t (a fixed longitude or a
    /// fixed direction): [`SunModel::position`] at any t, computed once (the same bits).
    pub fn constant_position(&self) -> Option<Vector3<f64>> {
        match self {
            SunModel::Fixed { .. } | SunModel::Direction { .. } => Some(self.position(0.0)),
            SunModel::MeanMotion { .. } | SunModel::Analytic { .. } => None,
        }
    }

    /// Geocentric position of the Sun in ECI [m] at t [s]: the analytic model's distance, and
    /// one astronomical unit for the others.
    pub fn position(&self, t: f64) -> Vector3<f64> {
        match *self {
            SunModel::Analytic { epoch_jd } => analytic_position(epoch_jd, t),
            _ => crate::environment::body::ASTRONOMICAL_UNIT * self.direction(t),
        }
    }
}

/// Number of Chebyshev nodes of a [`SunWindow`] (a polynomial of degree 5).
pub const SUN_WINDOW_NODES: usize = 6;

/// The Sun's position over a window of time [t0, t1] [s] from its Chebyshev interpolant at
/// [`SUN_WINDOW_NODES`] points (Press et al., *Numerical Recipes*, 3rd ed., sec. 5.8:
/// `chebft` and Clenshaw's recurrence `chebev`), for a right-hand side evaluated thousands of
/// times within one revolution: a few multiply-adds in place of the series' sines and
/// cosines. Outside the window, and for a Sun that does not move, it gives
/// [`SunModel::position`] itself.
///
/// **Error.** For n = 6 Chebyshev nodes of the first kind the interpolation error of a
/// component f is at most max |f^(6)| (L/2)^6 / (2^5 6!) over a window of length L (the
/// interpolation remainder with the node polynomial's bound 2^(1-n) (L/2)^n). Every
/// component of the Sun's position is r(t) times a sine or cosine of angles that turn at
/// most at about 2.1e-7 rad/s (the longitude λ; r varies by 1.7 % at the same rate), so
/// |f^(6)| <= 1.1 r (2.1e-7 /s)^6, and for a window of two revolutions of a low orbit
/// (L = 1.3e4 s) the bound is 1.1 (1.4e-3)^6 / 23040 = 3e-22 relative, 5e-11 m of the Sun's
/// 1.5e11 m. What is left is round-off: Clenshaw's sums, about 1e-16 relative, and above all
/// the model's own, which the smooth interpolant does not follow (the analytic series' mean
/// anomaly in degrees, about 1e4 in 2027, has an ulp of 3e-14 rad; tested against the model
/// to 1e-13 on a two-revolution window). The Sun's direction then differs by some 4e-14 rad,
/// which moves a 7 m^2/kg sail's acceleration (3e-5 m/s^2) by about 1e-18 m/s^2, far below
/// what a relative tolerance of 1e-10 resolves in the Gauss equations.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunWindow {
    model: SunModel,
    t0: f64,
    t1: f64,
    /// Chebyshev coefficients of the position [m] (None: the model itself everywhere).
    coeffs: Option<[Vector3<f64>; SUN_WINDOW_NODES]>,
}

impl SunWindow {
    /// The interpolant of `model`'s position over [t0, t1] [s] (the model itself for a Sun
    /// that does not move, or for an empty or non-finite window).
    pub fn new(model: &SunModel, t0: f64, t1: f64) -> Self {
        let moving = matches!(
            model,
            SunModel::Analytic { .. } | SunModel::MeanMotion { .. }
        );
        let mut w = SunWindow {
            model: *model,
            t0,
            t1,
            coeffs: None,
        };
        if !(moving && t0.is_finite() && t1.is_finite() && t1 > t0) {
            return w;
        }
        let n = SUN_WINDOW_NODES;
        let (mid, half) = (0.5 * (t1 + t0), 0.5 * (t1 - t0));
        let pi_n = std::f64::consts::PI / n as f64;
        let mut f = [Vector3::zeros(); SUN_WINDOW_NODES];
        for (j, fj) in f.iter_mut().enumerate() {
            let x = (pi_n * (j as f64 + 0.5)).cos();
            *fj = model.position(mid + half * x);
        }
        let mut c = [Vector3::zeros(); SUN_WINDOW_NODES];
        for (k, ck) in c.iter_mut().enumerate() {
            let mut sum = Vector3::zeros();
            for (j, fj) in f.iter().enumerate() {
                sum += fj * (pi_n * k as f64 * (j as f64 + 0.5)).cos();
            }
            *ck = sum * (2.0 / n as f64);
        }
        w.coeffs = Some(c);
        w
    }

    /// The window [t0, t1] [s].
    pub fn window(&self) -> (f64, f64) {
        (self.t0, self.t1)
    }

    /// Whether the interpolant is used inside the window (a moving Sun).
    pub fn interpolated(&self) -> bool {
        self.coeffs.is_some()
    }

    /// The Sun's position [m, ECI] at t [s]: the interpolant inside the window, the model
    /// outside it.
    #[inline]
    pub fn position(&self, t: f64) -> Vector3<f64> {
        match &self.coeffs {
            Some(c) if t >= self.t0 && t <= self.t1 => {
                // Clenshaw's recurrence for sum c_k T_k(x) - c_0 / 2.
                let x = (2.0 * t - (self.t0 + self.t1)) / (self.t1 - self.t0);
                let x2 = 2.0 * x;
                let (mut d, mut dd) = (Vector3::zeros(), Vector3::zeros());
                for ck in c[1..].iter().rev() {
                    let sv = d;
                    d = d * x2 - dd + ck;
                    dd = sv;
                }
                d * x - dd + c[0] * 0.5
            }
            _ => self.model.position(t),
        }
    }
}

/// sin and cos of [`crate::environment::body::OBLIQUITY_J2000`], computed once.
static OBLIQUITY_J2000_SIN_COS: std::sync::LazyLock<(f64, f64)> =
    std::sync::LazyLock::new(|| crate::environment::body::OBLIQUITY_J2000.sin_cos());

/// The Sun's position [m, EME2000] of [`analytic_sun`] at `t` seconds after `epoch_jd` (TT):
/// r (cos λ, sin λ cos ε, sin λ sin ε), the same series evaluated with two sine-cosine pairs
/// instead of six sines and cosines. sin 2M and cos 2M come from the double-angle identities
/// (2 sin M cos M, (cos M - sin M)(cos M + sin M)), sin and cos of ε are computed once, and λ is
/// not reduced to [0, 2π) first. Each of these changes the result by a few ulps of the terms
/// concerned, so the position agrees with `r * direction_from_longitude(λ, ε)` from
/// [`analytic_sun`] to about 1e-15 relative (tested to 1e-14), some 1e-4 m of the Sun's
/// 1.5e11 m: eleven orders of magnitude below the series' own error (0.01 deg) and far
/// below any integrator tolerance it enters.
pub fn analytic_position(epoch_jd: f64, t: f64) -> Vector3<f64> {
    let days = (epoch_jd - JD_J2000) + t / 86_400.0;
    let cy = days / 36_525.0;
    let m = (357.525_6 + 35_999.049 * cy).rem_euclid(360.0).to_radians();
    let (sm, cm) = m.sin_cos();
    let s2m = 2.0 * sm * cm;
    let c2m = (cm - sm) * (cm + sm);
    let arcsec = std::f64::consts::PI / (180.0 * 3600.0);
    let lambda = 282.940_0_f64.to_radians() + m + (6892.0 * sm + 72.0 * s2m) * arcsec;
    let r = (149.619 - 2.499 * cm - 0.021 * c2m) * 1e9;
    let (sl, cl) = lambda.sin_cos();
    let (se, ce) = *OBLIQUITY_J2000_SIN_COS;
    Vector3::new(r * cl, r * (sl * ce), r * (sl * se))
}

/// Montenbruck & Gill's low-precision solar coordinates (*Satellite Orbits*, 2000,
/// sec. 3.3.2): the Sun's geometric ecliptic longitude λ [rad, in [0, 2π)] and geocentric
/// distance r [m] at `t` seconds after the Julian date `epoch_jd`.
///
/// With T = (JD_TT − 2451545.0)/36525 Julian centuries of TT since J2000 and
/// JD_TT = `epoch_jd` + t/86400:
///
/// - M = 357.5256° + 35999.049° T (mean anomaly),
/// - λ = Ω + ω + M + 6892" sin M + 72" sin 2M, with Ω + ω = 282.9400°,
/// - r = (149.619 − 2.499 cos M − 0.021 cos 2M) · 10⁶ km,
/// - β = 0 (ecliptic latitude).
///
/// **Time scale.** `epoch_jd` is read as a Julian date in TT (TDB is the same to < 2 ms).
/// Feeding a UTC Julian date instead shifts the Sun by (TT − UTC) ≈ 69 s (2017–) of motion,
/// about 0.0008°, far below the accuracy of the series.
///
/// **Frame.** λ is referred to the mean ecliptic and equinox of J2000, and rotating it by
/// ε = [`crate::environment::body::OBLIQUITY_J2000`] about the x axis gives the mean equator and equinox of J2000
/// (EME2000), which is how [`SunModel::Analytic`] uses it. Three checks support this reading:
/// Montenbruck & Gill's accompanying software (`SAT_Force.cpp`, function `Sun`, the same
/// series) documents its output as "with respect to the mean equator and equinox of J2000
/// (EME2000, ICRF)"; the rate of λ, 35999.049°/cy, is close to the Sun's sidereal rate
/// (≈ 35999.37°/cy) rather than the tropical one (≈ 36000.77°/cy), so referring λ to the
/// equinox of date needs + 1.3972° T of general precession; and against Meeus's Example 25.a
/// the J2000 reading agrees to 0.023° while reading λ as of-date would be 0.124° off.
///
/// **Accuracy.** A low-precision series meant for perturbation models. Ω + ω is held fixed,
/// so the 0.32°/cy motion of the perihelion in the J2000 frame is ignored and the longitude
/// error grows by about 0.3° per century away from 2000: against Meeus, *Astronomical
/// Algorithms* (2nd ed.), Example 25.a (1992 Oct 13.0 TD), λ is 0.023° (1.4') off and r is
/// 4e-6 AU off; in 2000 the equinoxes and solstices come out within 0.01° (see the tests).
pub fn analytic_sun(epoch_jd: f64, t: f64) -> (f64, f64) {
    // Days since J2000 first, to keep the resolution of a large Julian date.
    let days = (epoch_jd - JD_J2000) + t / 86_400.0;
    let cy = days / 36_525.0;
    let m_deg = (357.525_6 + 35_999.049 * cy).rem_euclid(360.0);
    let m = m_deg.to_radians();
    let arcsec = std::f64::consts::PI / (180.0 * 3600.0);
    let lambda =
        (282.940_0_f64.to_radians() + m + (6892.0 * m.sin() + 72.0 * (2.0 * m).sin()) * arcsec)
            .rem_euclid(2.0 * std::f64::consts::PI);
    let r = (149.619 - 2.499 * m.cos() - 0.021 * (2.0 * m).cos()) * 1e9;
    (lambda, r)
}

/// Julian date of a Gregorian calendar date and time of day (Meeus, *Astronomical Algorithms*,
/// 2nd ed., ch. 7, eq. 7.1, with the Gregorian correction B = 2 − A + ⌊A/4⌋, A = ⌊Y/100⌋).
///
/// The result is in whatever time scale the input is: a UTC date gives a UTC Julian date,
/// a TT date a TT Julian date. [`SunModel::Analytic`] wants TT; add TT − UTC
/// (32.184 s + the leap seconds, 69.184 s since 2017) to a UTC time before converting, or
/// ignore it at the ≈ 0.001° level.
///
/// The calendar is the proleptic Gregorian one for every year (Meeus switches to the Julian
/// calendar before 1582 October 15; this function does not), and astronomical year numbering
/// is used (year 0 = 1 BC). `month` outside 1..=12 rolls over into neighbouring years (13 is
/// January of the next year, 0 is December of the previous one); day, hour, minute and
/// second are simply added, so out-of-range values roll over too (`day` 0 is the last day of
/// the previous month, `second` 60 counts a leap second as the next minute). The integer
/// parts are true floors, so negative years work too (JD 0 is −4713 November 24, 12:00 in
/// the proleptic Gregorian calendar).
///
/// Examples from Meeus ch. 7: 1957 Oct 4.81 → 2436116.31, 2000 Jan 1.5 → 2451545.0,
/// 1987 June 19.5 → 2446966.0.
pub fn julian_date(year: i32, month: u32, day: u32, hour: u32, minute: u32, second: f64) -> f64 {
    // Normalise the month to 1..=12, carrying whole years.
    let m0 = i64::from(month) - 1;
    let mut y = i64::from(year) + m0.div_euclid(12);
    let mut m = m0.rem_euclid(12) + 1;
    if m <= 2 {
        y -= 1;
        m += 12;
    }
    let a = y.div_euclid(100);
    let b = 2 - a + a.div_euclid(4);
    // floor(365.25 (Y + 4716)) and floor(30.6001 (M + 1)) in exact integer arithmetic.
    let days_years = (1461 * (y + 4716)).div_euclid(4);
    let days_months = (306_001 * (m + 1)).div_euclid(10_000);
    let whole = days_years + days_months + i64::from(day) + b;
    let frac = (f64::from(hour) * 3600.0 + f64::from(minute) * 60.0 + second) / 86_400.0;
    // Whole days and the 1524.5 offset are exact in f64 (they are far below 2^53).
    (whole as f64 - 1524.5) + frac
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::body::{OBLIQUITY_J2000, OBLIQUITY_PAPER};
    use std::f64::consts::{FRAC_PI_2, PI};

    /// TT − UTC in 2000: 32.184 s + 32 leap seconds (IERS Bulletin C: TAI − UTC = 32 s from
    /// 1999 Jan 1 to 2006 Jan 1).
    const TT_MINUS_UTC_2000: f64 = 64.184;

    /// Signed difference a − b of two angles [rad], wrapped to (−π, π].
    fn angle_diff(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(2.0 * PI);
        if d > PI { d - 2.0 * PI } else { d }
    }

    fn analytic_at_utc(y: i32, mo: u32, d: u32, h: u32, mi: u32) -> SunModel {
        SunModel::Analytic {
            epoch_jd: julian_date(y, mo, d, h, mi, 0.0) + TT_MINUS_UTC_2000 / 86_400.0,
        }
    }

    #[test]
    fn the_analytic_position_matches_the_series_term_by_term() {
        // The reference is the series as written (analytic_sun: six sines and cosines, λ
        // reduced to [0, 2π)) turned into a position by direction_from_longitude. The fast
        // form differs by round-off only (double-angle identities, the unreduced λ), a few
        // ulps: 1e-14 relative is a bound with a margin of ten.
        for epoch in [JD_J2000, 2_461_485.0, 2_470_000.5] {
            for k in 0..4000 {
                let t = f64::from(k) * 9_131.7;
                let (lambda, r) = analytic_sun(epoch, t);
                let reference =
                    r * direction_from_longitude(lambda, crate::environment::body::OBLIQUITY_J2000);
                let fast = analytic_position(epoch, t);
                let rel = (fast - reference).norm() / reference.norm();
                assert!(rel < 1e-14, "epoch {epoch}, t {t}: {rel:e}");
                assert_eq!(SunModel::Analytic { epoch_jd: epoch }.position(t), fast);
            }
        }
    }

    #[test]
    fn the_sun_window_matches_the_model_to_round_off() {
        // The reference is the model itself (SunModel::position). Inside a window of two
        // revolutions of a low orbit the interpolant's bound is 3e-22 relative (see
        // SunWindow), so what is measured is the model's own round-off, which the smooth
        // interpolant does not follow: in 2027 the series' mean anomaly is about 1e4 deg,
        // whose ulp is 1.8e-12 deg (3e-14 rad), and the days since J2000 carry as much.
        // 1e-13 relative bounds it with a margin. Outside the window, and for a Sun that
        // does not move, the model is returned bit for bit.
        let models = [
            SunModel::Analytic {
                epoch_jd: 2_461_485.0,
            },
            SunModel::Analytic { epoch_jd: JD_J2000 },
            SunModel::MeanMotion {
                longitude0: 1.0,
                rate: MEAN_SOLAR_RATE,
                obliquity: crate::environment::body::OBLIQUITY_PAPER,
            },
        ];
        let mut worst: f64 = 0.0;
        for model in models {
            for start in [0.0, 1.7e6, 2.9e7] {
                let (t0, t1) = (start, start + 12_700.0);
                let w = SunWindow::new(&model, t0, t1);
                assert!(w.interpolated());
                for k in 0..=997 {
                    let t = t0 + (t1 - t0) * f64::from(k) / 997.0;
                    let exact = model.position(t);
                    let rel = (w.position(t) - exact).norm() / exact.norm();
                    worst = worst.max(rel);
                    assert!(rel < 1e-13, "{model:?} t {t}: {rel:e}");
                }
                for t in [t0 - 1.0, t1 + 1e-3, t1 + 5e4] {
                    assert_eq!(w.position(t), model.position(t));
                }
            }
        }
        // Not vacuous: round-off is seen, but nothing like the interpolation of a window
        // too long for six nodes (a year, where it fails by far).
        assert!(worst > 0.0);
        let year = SunWindow::new(&models[0], 0.0, 3.15e7);
        let t = 1.0e7;
        let exact = models[0].position(t);
        assert!((year.position(t) - exact).norm() / exact.norm() > 1e-6);
        // A fixed Sun, or an empty window: the model everywhere.
        let fixed = SunModel::paper(1.0).prepared();
        let w = SunWindow::new(&fixed, 0.0, 1e4);
        assert!(!w.interpolated());
        assert_eq!(w.position(5e3), fixed.position(5e3));
        assert!(!SunWindow::new(&models[0], 1.0, 1.0).interpolated());
    }

    #[test]
    fn julian_date_matches_meeus_examples() {
        // Meeus, Astronomical Algorithms, 2nd ed., Example 7.a: 1957 Oct 4.81 = 19:26:24.
        assert!((julian_date(1957, 10, 4, 19, 26, 24.0) - 2_436_116.31).abs() < 1e-9);
        // Meeus ch. 7, the table of Julian Days following Example 7.b.
        let table = [
            ((2000, 1, 1, 12), 2_451_545.0),
            ((1999, 1, 1, 0), 2_451_179.5),
            ((1987, 1, 27, 0), 2_446_822.5),
            ((1987, 6, 19, 12), 2_446_966.0),
            ((1988, 1, 27, 0), 2_447_187.5),
            ((1988, 6, 19, 12), 2_447_332.0),
            ((1900, 1, 1, 0), 2_415_020.5),
            ((1600, 1, 1, 0), 2_305_447.5),
            ((1600, 12, 31, 0), 2_305_812.5),
        ];
        for ((y, m, d, h), jd) in table {
            let got = julian_date(y, m, d, h, 0, 0.0);
            assert_eq!(got, jd, "{y}-{m}-{d} {h}h");
        }
        assert_eq!(julian_date(2000, 1, 1, 12, 0, 0.0), JD_J2000);
    }

    #[test]
    fn julian_date_rolls_over_out_of_range_fields() {
        // Month 13 = January of the next year; month 0 = December of the previous one.
        assert_eq!(
            julian_date(1999, 13, 1, 0, 0, 0.0),
            julian_date(2000, 1, 1, 0, 0, 0.0)
        );
        assert_eq!(
            julian_date(2000, 0, 31, 0, 0, 0.0),
            julian_date(1999, 12, 31, 0, 0, 0.0)
        );
        // Day 0 of March 2000 is Feb 29 (2000 is a Gregorian leap year).
        assert_eq!(
            julian_date(2000, 3, 0, 0, 0, 0.0),
            julian_date(2000, 2, 29, 0, 0, 0.0)
        );
        // JD 0 = -4713 Nov 24 12:00 (proleptic Gregorian); -4800 is a leap year, -4900 not.
        assert_eq!(julian_date(-4713, 11, 24, 12, 0, 0.0), 0.0);
        let year_length = |y| julian_date(y, 3, 1, 0, 0, 0.0) - julian_date(y - 1, 3, 1, 0, 0, 0.0);
        assert_eq!(year_length(-4800), 366.0);
        assert_eq!(year_length(-4900), 365.0);
        assert_eq!(year_length(2000), 366.0);
        assert_eq!(year_length(1900), 365.0);
        // Hours add linearly.
        assert_eq!(julian_date(2000, 1, 1, 36, 0, 0.0), JD_J2000 + 1.0);
    }

    #[test]
    fn directions_are_unit_vectors() {
        let models = [
            SunModel::paper(1.234),
            SunModel::MeanMotion {
                longitude0: -2.0,
                rate: MEAN_SOLAR_RATE,
                obliquity: OBLIQUITY_J2000,
            },
            SunModel::Analytic { epoch_jd: JD_J2000 },
        ];
        for model in models {
            model.validate().unwrap();
            for k in 0..50 {
                let t = f64::from(k) * 7.3e5;
                let s = model.direction(t);
                assert!((s.norm() - 1.0).abs() < 1e-14, "{model:?} t={t}");
                let p = model.position(t);
                assert!((p.normalize() - s).norm() < 1e-14);
            }
        }
    }

    #[test]
    fn fixed_model_matches_the_papers_formula_at_cardinal_longitudes() {
        // The paper, sec. 3: S = (cos th, sin th cos eps, sin th sin eps).
        let eps = OBLIQUITY_PAPER;
        let s0 = SunModel::paper(0.0).direction(123.0);
        assert!((s0 - Vector3::x()).norm() < 1e-15);
        let s90 = SunModel::paper(FRAC_PI_2).direction(0.0);
        assert!((s90 - Vector3::new(0.0, eps.cos(), eps.sin())).norm() < 1e-15);
        let fixed = SunModel::Fixed {
            longitude: 0.3,
            obliquity: 0.1,
        };
        assert_eq!(fixed.longitude(1e9), 0.3);
        assert_eq!(fixed.obliquity(), 0.1);
        let p = fixed.position(0.0);
        assert!((p.norm() - crate::environment::body::ASTRONOMICAL_UNIT).abs() < 1e-3);
    }

    #[test]
    fn mean_motion_advances_about_0_9856_deg_per_day() {
        // 360° per mean tropical year (365.24219 days at J2000) = 0.985647°/day.
        let model = SunModel::MeanMotion {
            longitude0: 0.5,
            rate: MEAN_SOLAR_RATE,
            obliquity: OBLIQUITY_J2000,
        };
        let per_day = (model.longitude(86_400.0) - model.longitude(0.0)).to_degrees();
        assert!((per_day - 0.985_647).abs() < 1e-6, "{per_day}");
        assert_eq!(model.longitude(0.0), 0.5);
        assert_eq!(model.obliquity(), OBLIQUITY_J2000);
        // One tropical year brings the Sun back.
        let year = 365.242_19 * 86_400.0;
        assert!((model.direction(year) - model.direction(0.0)).norm() < 1e-12);
        // The analytic Sun moves at ~0.9856°/day on average over a year too.
        let analytic = SunModel::Analytic { epoch_jd: JD_J2000 };
        let mut total = 0.0;
        for k in 0..365 {
            let t = f64::from(k) * 86_400.0;
            total += angle_diff(analytic.longitude(t + 86_400.0), analytic.longitude(t));
        }
        let mean = total.to_degrees() / 365.0;
        assert!((mean - 0.9856).abs() < 5e-4, "{mean}");
    }

    #[test]
    fn analytic_matches_meeus_example_25a() {
        // Meeus, Astronomical Algorithms, 2nd ed., Example 25.a: 1992 Oct 13.0 TD
        // (JD 2448908.5, T = -0.072183436): geometric true longitude 199.90988° referred to
        // the mean equinox of date, R = 0.99766 AU. Referred to the J2000 equinox by removing
        // the general precession in longitude, 1.3972° T.
        let jd = 2_448_908.5;
        assert_eq!(julian_date(1992, 10, 13, 0, 0, 0.0), jd);
        let t_cy = (jd - JD_J2000) / 36_525.0;
        assert!((t_cy + 0.072_183_436).abs() < 1e-9);
        let lon_j2000 = (199.909_88 - 1.3972 * t_cy).to_radians();
        let model = SunModel::Analytic { epoch_jd: jd };
        let dlon = angle_diff(model.longitude(0.0), lon_j2000).to_degrees();
        let r_au = model.position(0.0).norm() / crate::environment::body::ASTRONOMICAL_UNIT;
        // Measured: dlon = +0.0227° (M&G keep Omega+omega fixed; the J2000 perihelion
        // moves 0.32°/cy, times T = -0.072 gives 0.023°), dR = +4.3e-6 AU.
        assert!(dlon.abs() < 0.03, "dlon = {dlon}°");
        assert!((r_au - 0.997_66).abs() < 1e-4, "R = {r_au} AU");
        // The same instant reached from another epoch through t.
        let other = SunModel::Analytic {
            epoch_jd: jd - 10.0,
        };
        assert!((other.position(10.0 * 86_400.0) - model.position(0.0)).norm() < 1e-3 * r_au);
    }

    #[test]
    fn analytic_longitude_at_the_2000_equinoxes_and_solstices() {
        // Times in UT from the US Naval Observatory, "Earth's Seasons: Equinoxes, Solstices,
        // Perihelion, and Aphelion, 2000-2025": March equinox 2000-03-20 07:35, June solstice
        // 06-21 01:48, September equinox 09-22 17:27, December solstice 12-21 13:37.
        // The apparent longitude is then 0°, 90°, 180°, 270°; geometric and J2000 longitudes
        // differ from it by < 0.01° (aberration 20.5", nutation, 0.003° precession).
        // Measured: +0.0082°, +0.0044°, +0.0029°, -0.0026°.
        let cases = [
            ((2000, 3, 20, 7, 35), 0.0),
            ((2000, 6, 21, 1, 48), 90.0),
            ((2000, 9, 22, 17, 27), 180.0),
            ((2000, 12, 21, 13, 37), 270.0),
        ];
        for ((y, mo, d, h, mi), expected) in cases {
            let model = analytic_at_utc(y, mo, d, h, mi);
            let lon = model.longitude(0.0);
            let diff = angle_diff(lon, f64::to_radians(expected)).to_degrees();
            assert!(diff.abs() < 0.05, "{y}-{mo}-{d}: {diff}°");
        }
        let march = analytic_at_utc(2000, 3, 20, 7, 35);
        if let SunModel::Analytic { epoch_jd } = march {
            assert!((epoch_jd - 2_451_623.816).abs() < 1e-3);
        }
    }

    #[test]
    fn analytic_declination_at_the_solstices_is_plus_minus_obliquity() {
        // Same USNO solstice times as above; declination asin(S_z) = ±eps at a solstice.
        for ((y, mo, d, h, mi), sign) in
            [((2000, 6, 21, 1, 48), 1.0), ((2000, 12, 21, 13, 37), -1.0)]
        {
            let model = analytic_at_utc(y, mo, d, h, mi);
            let dec = model.direction(0.0).z.asin();
            assert!(
                (dec - sign * OBLIQUITY_J2000).abs() < 1e-5,
                "dec = {}°",
                dec.to_degrees()
            );
            // And the Sun is in the (y, z) plane of ECI (right ascension ±90°).
            assert!(model.direction(0.0).x.abs() < 1e-3);
        }
        // At the March equinox it is on the equator.
        let dec = analytic_at_utc(2000, 3, 20, 7, 35).direction(0.0).z.asin();
        assert!(dec.to_degrees().abs() < 0.05);
    }

    #[test]
    fn analytic_distance_extremes_in_2000() {
        // USNO, "Earth's Seasons ... 2000-2025": perihelion 2000-01-03 05 h UT, aphelion
        // 2000-07-04 00 h UT. The Earth-Sun distance then is ≈ 0.9833 AU (147.1e6 km) and
        // ≈ 1.0167 AU (152.1e6 km), i.e. 1 ∓ e with e = 0.0167 (Meeus eq. 25.4 at T = 0:
        // e = 0.016708634). Sampled hourly.
        let model = analytic_at_utc(2000, 1, 1, 0, 0);
        let (mut min, mut max) = ((f64::MAX, 0.0), (0.0_f64, 0.0));
        for h in 0..(366 * 24) {
            let t = f64::from(h) * 3600.0;
            let r = model.position(t).norm() / crate::environment::body::ASTRONOMICAL_UNIT;
            if r < min.0 {
                min = (r, t);
            }
            if r > max.0 {
                max = (r, t);
            }
        }
        // Measured: 0.983293 AU and 1.016706 AU.
        assert!((min.0 - 0.9833).abs() < 2e-4, "{min:?}");
        assert!((max.0 - 1.0167).abs() < 2e-4, "{max:?}");
        // Dates within 3 days (the Moon moves the Earth's perihelion by up to ~1 day).
        let perihelion = (2.0 * 24.0 + 5.0) * 3600.0;
        let aphelion =
            (julian_date(2000, 7, 4, 0, 0, 0.0) - julian_date(2000, 1, 1, 0, 0, 0.0)) * 86_400.0;
        assert!(
            (min.1 - perihelion).abs() < 3.0 * 86_400.0,
            "{}",
            min.1 / 86_400.0
        );
        assert!(
            (max.1 - aphelion).abs() < 3.0 * 86_400.0,
            "{}",
            max.1 / 86_400.0
        );
    }

    #[test]
    fn validate_names_the_non_finite_field() {
        let bad = [
            (
                SunModel::Fixed {
                    longitude: f64::NAN,
                    obliquity: 0.4,
                },
                "longitude",
            ),
            (
                SunModel::Fixed {
                    longitude: 0.0,
                    obliquity: f64::INFINITY,
                },
                "obliquity",
            ),
            (
                SunModel::MeanMotion {
                    longitude0: f64::NEG_INFINITY,
                    rate: 0.0,
                    obliquity: 0.4,
                },
                "longitude0",
            ),
            (
                SunModel::MeanMotion {
                    longitude0: 0.0,
                    rate: f64::NAN,
                    obliquity: 0.4,
                },
                "rate",
            ),
            (
                SunModel::MeanMotion {
                    longitude0: 0.0,
                    rate: 0.0,
                    obliquity: f64::NAN,
                },
                "obliquity",
            ),
            (SunModel::Analytic { epoch_jd: f64::NAN }, "epoch_jd"),
        ];
        for (model, field) in bad {
            match model.validate() {
                Err(SunError::NonFinite { field: f, .. }) => assert_eq!(f, field),
                Ok(()) => panic!("{model:?} accepted"),
            }
            let msg = model.validate().unwrap_err().to_string();
            assert!(msg.contains(&format!("`{field}`")), "{msg}");
        }
        assert!(SunModel::paper(0.0).validate().is_ok());
    }

    #[test]
    fn serde_round_trip_uses_the_field_names() {
        let model = SunModel::Analytic {
            epoch_jd: 2_451_545.0,
        };
        let json = serde_json::to_string(&model).unwrap();
        assert_eq!(json, r#"{"kind":"analytic","epoch_jd":2451545.0}"#);
        let back: SunModel = serde_json::from_str(&json).unwrap();
        assert_eq!(back, model);
    }
}
