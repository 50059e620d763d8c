//! The central body (mu, equatorial radius, J2) and the physical constants of the paper.

use serde::{Deserialize, Serialize};

/// Solar radiation pressure at 1 AU, P ≈ 4.56e-6 N/m² (the paper, after eq. 6; Montenbruck &
/// Gill, *Satellite Orbits*, eq. 3.69).
pub const SOLAR_PRESSURE: f64 = 4.56e-6;

/// Obliquity of the ecliptic used by the paper: 23° 27' = 23.45°, in radians.
pub const OBLIQUITY_PAPER: f64 = (23.0 + 27.0 / 60.0) * std::f64::consts::PI / 180.0;

/// Obliquity of the ecliptic at J2000, 84381.448" = 23.4392911°, in radians (IAU 1976;
/// Montenbruck & Gill, sec. 3.3.2).
pub const OBLIQUITY_J2000: f64 = 84381.448 / 3600.0 * std::f64::consts::PI / 180.0;

/// Mean motion of the Sun: 360 deg per mean tropical year of 365.24219 days (J2000), in rad/s
/// (about 0.9856 deg/day). The one rate of the mean Sun: the default rate of
/// [`crate::environment::sun::SunModel::MeanMotion`] (in ecliptic longitude) and the node rate
/// of a Sun-synchronous orbit ([`Body::sun_synchronous_inclination`]).
pub const MEAN_SOLAR_RATE: f64 = 2.0 * std::f64::consts::PI / (365.242_19 * 86_400.0);

/// The astronomical unit [m] (IAU 2012 Resolution B2).
pub const ASTRONOMICAL_UNIT: f64 = 1.495_978_707e11;

/// Radius of the Sun [m] (IAU 2015 nominal solar radius), used by the conical shadow model.
pub const SUN_RADIUS: f64 = 6.957e8;

/// Errors of [`Body::new`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum BodyError {
    /// A parameter is NaN, infinite, or out of its physical range.
    #[error("body field `{field}` = {value} is invalid: it must be finite and {requirement}")]
    Invalid {
        /// Name of the offending field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
}

/// A central body: gravitational parameter, equatorial radius and the J2 zonal coefficient.
///
/// The default, [`Body::EARTH`], uses
/// - mu = 3.986004418e14 m³/s² (WGS-84 / IERS 2010, includes the atmosphere),
/// - R_e = 6378137.0 m (WGS-84 semi-major axis),
/// - J2 = 1.08262668e-3 (EGM-96 normalised C20 = -4.84165371736e-4 times -sqrt(5); Vallado,
///   *Fundamentals of Astrodynamics*, table D-1).
///
/// The paper does not print its constants; any body can be set with [`Body::new`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Body {
    /// Gravitational parameter mu [m³/s²].
    pub mu: f64,
    /// Equatorial radius R_e [m].
    pub radius: f64,
    /// Second zonal harmonic J2 [-] (positive for an oblate body).
    pub j2: f64,
}

impl Default for Body {
    fn default() -> Self {
        Self::EARTH
    }
}

impl Body {
    /// Earth with WGS-84 mu and radius and the EGM-96 J2 (see the type's docs).
    pub const EARTH: Body = Body {
        mu: 3.986_004_418e14,
        radius: 6_378_137.0,
        j2: 1.082_626_68e-3,
    };

    /// Earth with the defining WGS-84 constants: mu = 3.986004418e14 m³/s², R_e = 6378137 m,
    /// J2 = 1.082629821313e-3 (from WGS-84's normalised C20 = -4.84166774985e-4, NIMA TR8350.2).
    pub const EARTH_WGS84: Body = Body {
        mu: 3.986_004_418e14,
        radius: 6_378_137.0,
        j2: 1.082_629_821_313e-3,
    };

    /// A body with the given constants, checked: `mu > 0`, `radius > 0`, `j2` finite.
    ///
    /// # Errors
    /// [`BodyError::Invalid`] naming the field and value.
    pub fn new(mu: f64, radius: f64, j2: f64) -> Result<Self, BodyError> {
        let body = Body { mu, radius, j2 };
        body.validate()?;
        Ok(body)
    }

    /// Checks the constants (see [`Body::new`]).
    ///
    /// # Errors
    /// [`BodyError::Invalid`] naming the field and value.
    pub fn validate(&self) -> Result<(), BodyError> {
        let positive = |field, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(BodyError::Invalid {
                    field,
                    value,
                    requirement: "> 0",
                })
            }
        };
        positive("mu", self.mu)?;
        positive("radius", self.radius)?;
        if !self.j2.is_finite() {
            return Err(BodyError::Invalid {
                field: "j2",
                value: self.j2,
                requirement: "finite",
            });
        }
        Ok(())
    }

    /// The paper's delta = (3/2) J2 mu R_e² [m⁵/s²] (after eq. 3).
    pub fn delta(&self) -> f64 {
        1.5 * self.j2 * self.mu * self.radius * self.radius
    }

    /// Keplerian period of a circular orbit of radius `a` [m], in seconds.
    pub fn period(&self, a: f64) -> f64 {
        2.0 * std::f64::consts::PI * (a * a * a / self.mu).sqrt()
    }

    /// The inclination [rad] of a Sun-synchronous orbit with mean semi-major axis `a` [m] and
    /// mean eccentricity `e`: the first-order secular J2 node rate
    /// dOmega/dt = -(3/2) n J2 (R/p)² cos(i) (Vallado, eq. 9-41) set equal to
    /// [`MEAN_SOLAR_RATE`]. Retrograde, so above 90 deg.
    ///
    /// # Errors
    /// [`BodyError::Invalid`] naming `a` or `e` when they are out of range, or `a` when no
    /// inclination is fast enough (|cos i| would exceed 1: above about 12,350 km for Earth).
    pub fn sun_synchronous_inclination(&self, a: f64, e: f64) -> Result<f64, BodyError> {
        if !(a.is_finite() && a > self.radius) {
            return Err(BodyError::Invalid {
                field: "a",
                value: a,
                requirement: "above the body's radius [m]",
            });
        }
        if !(e.is_finite() && (0.0..1.0).contains(&e)) {
            return Err(BodyError::Invalid {
                field: "e",
                value: e,
                requirement: "in [0, 1)",
            });
        }
        if self.j2 <= 0.0 {
            return Err(BodyError::Invalid {
                field: "j2",
                value: self.j2,
                requirement: "> 0 for a Sun-synchronous orbit",
            });
        }
        let p = a * (1.0 - e * e);
        let n = (self.mu / (a * a * a)).sqrt();
        let cos_i = -MEAN_SOLAR_RATE / (1.5 * n * self.j2 * (self.radius / p).powi(2));
        if cos_i < -1.0 {
            return Err(BodyError::Invalid {
                field: "a",
                value: a,
                requirement: "low enough for J2 to turn the node with the Sun (|cos i| <= 1)",
            });
        }
        Ok(cos_i.acos())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn obliquities_are_the_stated_angles() {
        // 23 deg 27' and 23 deg 26' 21.448" written out independently.
        assert!((OBLIQUITY_PAPER.to_degrees() - 23.45).abs() < 1e-12);
        let j2000 = 23.0 + 26.0 / 60.0 + 21.448 / 3600.0;
        assert!((OBLIQUITY_J2000.to_degrees() - j2000).abs() < 1e-12);
    }

    #[test]
    fn bad_constants_name_the_field() {
        let err = Body::new(f64::NAN, 1.0, 0.0).unwrap_err();
        assert!(err.to_string().contains("`mu`"), "{err}");
        let err = Body::new(1.0, -5.0, 0.0).unwrap_err();
        assert!(err.to_string().contains("`radius` = -5"), "{err}");
        let err = Body::new(1.0, 1.0, f64::INFINITY).unwrap_err();
        assert!(err.to_string().contains("`j2` = inf"), "{err}");
        assert!(Body::new(3.986e14, 6.378e6, 1.08e-3).is_ok());
    }

    #[test]
    fn sun_synchronous_inclinations_match_published_values() {
        // The commonly tabulated values, 98.2 deg at 700 km altitude and 98.6 deg at 800 km
        // (circular), to the second decimal as the closed form gives them when evaluated by
        // hand: cos i = -(2 pi / 365.24219 d) / ((3/2) n J2 (R/a)²).
        let b = Body::EARTH;
        let i700 = b
            .sun_synchronous_inclination(b.radius + 700e3, 0.0)
            .unwrap()
            .to_degrees();
        assert!((i700 - 98.19).abs() < 0.02, "{i700}");
        let i800 = b
            .sun_synchronous_inclination(b.radius + 800e3, 0.0)
            .unwrap()
            .to_degrees();
        assert!((i800 - 98.60).abs() < 0.02, "{i800}");
        // The rate it gives is the Sun's.
        let a = 7.0e6;
        let i = b.sun_synchronous_inclination(a, 0.0).unwrap();
        let n = (b.mu / a.powi(3)).sqrt();
        let rate = -1.5 * n * b.j2 * (b.radius / a).powi(2) * i.cos();
        let sun = 2.0 * std::f64::consts::PI / (365.242_19 * 86_400.0);
        assert!((rate / sun - 1.0).abs() < 1e-12);
        let err = b.sun_synchronous_inclination(2.0e7, 0.0).unwrap_err();
        assert!(err.to_string().contains("`a`"), "{err}");
        assert!(b.sun_synchronous_inclination(f64::NAN, 0.0).is_err());
        assert!(b.sun_synchronous_inclination(7e6, 1.5).is_err());
    }

    #[test]
    fn wgs84_j2_matches_its_normalised_c20() {
        // J2 = -sqrt(5) * C20_bar (unnormalisation of degree 2, order 0).
        let c20 = -4.841_667_749_85e-4_f64;
        assert!((Body::EARTH_WGS84.j2 + 5f64.sqrt() * c20).abs() < 1e-15);
    }
}
