//! Orbital elements and Cartesian states, and the exact conversions between them.
//!
//! - [`OrbitElements`]: the paper's nonsingular elements (Omega, i, p, q = e cos omega,
//!   k = e sin omega, u), eq. (1)-(2).
//! - [`KeplerElements`]: classical (a, e, i, Omega, omega, nu).
//! - [`State`]: Cartesian position and velocity in the geocentric frame (ECI), r [m] then
//!   v [m/s].
//!
//! ## Negative inclinations
//! The paper uses negative inclinations. (Omega, i, q, k, u) and
//! (Omega + pi, -i, -q, -k, u + pi) describe the same orbit and the same point on it
//! (docs/method.md, sec. 6.4); [`OrbitElements::flipped`] maps one to the other and
//! [`OrbitElements::canonical`] picks the representative with i in (0, pi). Every conversion
//! accepts either. Note that u differs by pi between the two, so an on-arc given in one
//! representation's u moves by pi in the other's.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

use crate::orbit::frames::osc_matrix;

pub use crate::orbit::state::State;

/// Smallest |sin i| the nonsingular elements accept: eq. (1) divides by sin i.
pub const SIN_I_MIN: f64 = 1e-9;

/// What the elements cannot represent, with the offending field and value.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ElementsError {
    /// A value is NaN or infinite.
    #[error("element `{field}` = {value} must be finite")]
    NonFinite {
        /// The field's name.
        field: &'static str,
        /// The value.
        value: f64,
    },
    /// The semi-latus rectum (or semi-major axis) is not positive.
    #[error("element `{field}` = {value} m must be > 0")]
    NonPositive {
        /// `p` or `a`.
        field: &'static str,
        /// The value [m].
        value: f64,
    },
    /// The orbit is not elliptic (e >= 1) or e is negative.
    #[error(
        "eccentricity `{field}` = {value} must be in [0, 1): only elliptic orbits are supported"
    )]
    NotElliptic {
        /// `e`, or `q, k` when e = sqrt(q² + k²).
        field: &'static str,
        /// The eccentricity.
        value: f64,
    },
    /// sin i = 0: the node is undefined and eq. (1) divides by sin i.
    #[error(
        "inclination `{field}` = {value} rad makes the orbit equatorial (|sin i| < 1e-9): \
         the nonsingular elements and the Gauss equations (1) need sin i != 0"
    )]
    Equatorial {
        /// `i`.
        field: &'static str,
        /// The inclination [rad].
        value: f64,
    },
    /// A Cartesian state with zero position or zero angular momentum.
    #[error("the Cartesian state is degenerate: {what} is zero")]
    Degenerate {
        /// `position` or `angular momentum`.
        what: &'static str,
    },
}

fn finite(field: &'static str, value: f64) -> Result<(), ElementsError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ElementsError::NonFinite { field, value })
    }
}

/// Wraps an angle to [0, 2 pi).
pub fn wrap_two_pi(x: f64) -> f64 {
    let w = x.rem_euclid(TAU);
    if w >= TAU { 0.0 } else { w }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_pi(x: f64) -> f64 {
    let w = wrap_two_pi(x);
    if w > PI { w - TAU } else { w }
}

/// Whether elements use the negative-inclination representation (i wrapped to (-pi, pi] is
/// negative).
pub fn is_flipped(el: &OrbitElements) -> bool {
    wrap_pi(el.inc) < 0.0
}

/// The paper's nonsingular elements (eq. 1-2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrbitElements {
    /// Longitude of the ascending node Omega [rad].
    pub raan: f64,
    /// Inclination i [rad]; negative values are allowed (see the module docs), sin i != 0.
    pub inc: f64,
    /// Semi-latus rectum p = a (1 - e²) [m].
    pub p: f64,
    /// q = e cos(omega) [-].
    pub q: f64,
    /// k = e sin(omega) [-].
    pub k: f64,
    /// Argument of latitude u = omega + nu [rad]; any real value (it is not wrapped).
    pub u: f64,
}

impl OrbitElements {
    /// The elements of a Gauss-form state `y` = (Omega, i, p, q, k, sixth) at the argument of
    /// latitude `u` [rad]; the sixth component (t in the form in u, u in the form in t) is
    /// not read. Not validated: the integrators' states are elements by construction.
    #[inline]
    pub fn from_gauss(y: &State, u: f64) -> Self {
        OrbitElements {
            raan: y[0],
            inc: y[1],
            p: y[2],
            q: y[3],
            k: y[4],
            u,
        }
    }

    /// The Gauss-form state (Omega, i, p, q, k, `sixth`) of these elements: `sixth` is t [s]
    /// for the form in u, u [rad] for the form in t.
    #[inline]
    pub fn to_gauss(&self, sixth: f64) -> State {
        State::new(self.raan, self.inc, self.p, self.q, self.k, sixth)
    }

    /// Checked constructor.
    ///
    /// # Errors
    /// [`ElementsError`] naming the field: non-finite values, p <= 0, e = sqrt(q² + k²) >= 1,
    /// or |sin i| < [`SIN_I_MIN`].
    pub fn new(raan: f64, inc: f64, p: f64, q: f64, k: f64, u: f64) -> Result<Self, ElementsError> {
        let el = OrbitElements {
            raan,
            inc,
            p,
            q,
            k,
            u,
        };
        el.validate()?;
        Ok(el)
    }

    /// A circular orbit of radius `radius` [m].
    ///
    /// # Errors
    /// As [`OrbitElements::new`].
    pub fn circular(raan: f64, inc: f64, radius: f64, u: f64) -> Result<Self, ElementsError> {
        Self::new(raan, inc, radius, 0.0, 0.0, u)
    }

    /// Checks the elements (see [`OrbitElements::new`]).
    ///
    /// # Errors
    /// [`ElementsError`] naming the first offending field.
    pub fn validate(&self) -> Result<(), ElementsError> {
        finite("raan", self.raan)?;
        finite("i", self.inc)?;
        finite("p", self.p)?;
        finite("q", self.q)?;
        finite("k", self.k)?;
        finite("u", self.u)?;
        if self.p <= 0.0 {
            return Err(ElementsError::NonPositive {
                field: "p",
                value: self.p,
            });
        }
        let e = self.e();
        if e >= 1.0 {
            return Err(ElementsError::NotElliptic {
                field: "q, k",
                value: e,
            });
        }
        if self.inc.sin().abs() < SIN_I_MIN {
            return Err(ElementsError::Equatorial {
                field: "i",
                value: self.inc,
            });
        }
        Ok(())
    }

    /// Eccentricity e = sqrt(q² + k²).
    pub fn e(&self) -> f64 {
        self.q.hypot(self.k)
    }

    /// Argument of perigee omega = atan2(k, q) [rad] (0 for a circular orbit).
    pub fn argp(&self) -> f64 {
        if self.q == 0.0 && self.k == 0.0 {
            0.0
        } else {
            self.k.atan2(self.q)
        }
    }

    /// Semi-major axis a = p / (1 - e²) [m].
    pub fn a(&self) -> f64 {
        self.p / (1.0 - self.q * self.q - self.k * self.k)
    }

    /// Orbit radius r = p / (1 + q cos u + k sin u) [m] (eq. 2).
    pub fn radius(&self) -> f64 {
        let (s, c) = self.u.sin_cos();
        self.p / (1.0 + self.q * c + self.k * s)
    }

    /// The same orbit and point in the other representation:
    /// (Omega + pi, -i, -q, -k, u + pi) (docs/method.md, sec. 6.4). Omega is wrapped to [0, 2 pi);
    /// u is shifted, not wrapped.
    pub fn flipped(&self) -> Self {
        OrbitElements {
            raan: wrap_two_pi(self.raan + PI),
            inc: -self.inc,
            p: self.p,
            q: -self.q,
            k: -self.k,
            u: self.u + PI,
        }
    }

    /// The representative with i in (0, pi) and Omega in [0, 2 pi); u is wrapped to [0, 2 pi).
    pub fn canonical(&self) -> Self {
        let mut el = *self;
        el.inc = wrap_pi(el.inc);
        if el.inc < 0.0 {
            el = el.flipped();
        }
        el.raan = wrap_two_pi(el.raan);
        el.u = wrap_two_pi(el.u);
        el
    }

    /// Cartesian state in ECI for gravitational parameter `mu` [m³/s²].
    ///
    /// r = r (X3), v = sqrt(mu/p) [(q sin u - k cos u) X3 + (1 + q cos u + k sin u) X1], with
    /// X1, X3 the rows of the paper's OSC matrix (sec. 3) and r from eq. (2).
    pub fn to_state(&self, mu: f64) -> State {
        let m = osc_matrix(self.raan, self.inc, self.u);
        let (s, c) = self.u.sin_cos();
        let w = 1.0 + self.q * c + self.k * s;
        let r = self.p / w;
        let x1 = m.row(0).transpose();
        let x3 = m.row(2).transpose();
        let pos = x3 * r;
        let vel = (x3 * (self.q * s - self.k * c) + x1 * w) * (mu / self.p).sqrt();
        State::new(pos.x, pos.y, pos.z, vel.x, vel.y, vel.z)
    }

    /// Elements of a Cartesian ECI state for `mu` [m³/s²], in the canonical representation
    /// (i in (0, pi), Omega and u in [0, 2 pi)).
    ///
    /// # Errors
    /// [`ElementsError`] for non-finite input, zero position or angular momentum, e >= 1, or an
    /// equatorial orbit.
    pub fn from_state(state: &State, mu: f64) -> Result<Self, ElementsError> {
        for (idx, name) in ["x", "y", "z", "vx", "vy", "vz"].iter().enumerate() {
            finite(name, state[idx])?;
        }
        let r = Vector3::new(state[0], state[1], state[2]);
        let v = Vector3::new(state[3], state[4], state[5]);
        let rn = r.norm();
        if rn == 0.0 {
            return Err(ElementsError::Degenerate { what: "position" });
        }
        let h = r.cross(&v);
        let hn = h.norm();
        if hn == 0.0 {
            return Err(ElementsError::Degenerate {
                what: "angular momentum",
            });
        }
        let hh = h / hn;
        // X2 = (sin O sin i, -cos O sin i, cos i).
        let sin_i = hh.x.hypot(hh.y);
        let inc = sin_i.atan2(hh.z);
        if sin_i < SIN_I_MIN {
            return Err(ElementsError::Equatorial {
                field: "i",
                value: inc,
            });
        }
        let raan = wrap_two_pi(hh.x.atan2(-hh.y));
        let node = Vector3::new(raan.cos(), raan.sin(), 0.0);
        let m = hh.cross(&node);
        let p = hn * hn / mu;
        let e_vec = v.cross(&h) / mu - r / rn;
        let q = e_vec.dot(&node);
        let k = e_vec.dot(&m);
        let u = wrap_two_pi(r.dot(&m).atan2(r.dot(&node)));
        let el = OrbitElements {
            raan,
            inc,
            p,
            q,
            k,
            u,
        };
        el.validate()?;
        Ok(el)
    }

    /// Classical elements of the same orbit, taken in the canonical representation.
    pub fn to_kepler(&self) -> KeplerElements {
        let c = self.canonical();
        let e = c.e();
        let argp = wrap_two_pi(c.argp());
        KeplerElements {
            a: c.a(),
            e,
            inc: c.inc,
            raan: c.raan,
            argp,
            true_anomaly: wrap_two_pi(c.u - argp),
        }
    }

    /// Nonsingular elements of classical ones: p = a (1 - e²), q = e cos omega,
    /// k = e sin omega, u = omega + nu.
    ///
    /// # Errors
    /// As [`KeplerElements::validate`].
    pub fn from_kepler(kep: &KeplerElements) -> Result<Self, ElementsError> {
        kep.validate()?;
        let (s, c) = kep.argp.sin_cos();
        Self::new(
            kep.raan,
            kep.inc,
            kep.a * (1.0 - kep.e * kep.e),
            kep.e * c,
            kep.e * s,
            kep.argp + kep.true_anomaly,
        )
    }
}

/// Classical Keplerian elements.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KeplerElements {
    /// Semi-major axis a [m].
    pub a: f64,
    /// Eccentricity e in [0, 1).
    pub e: f64,
    /// Inclination i [rad]; sin i != 0.
    pub inc: f64,
    /// Longitude of the ascending node Omega [rad].
    pub raan: f64,
    /// Argument of perigee omega [rad].
    pub argp: f64,
    /// True anomaly nu [rad].
    pub true_anomaly: f64,
}

impl KeplerElements {
    /// Checks the elements: all finite, a > 0, 0 <= e < 1, |sin i| >= [`SIN_I_MIN`].
    ///
    /// # Errors
    /// [`ElementsError`] naming the field.
    pub fn validate(&self) -> Result<(), ElementsError> {
        finite("a", self.a)?;
        finite("e", self.e)?;
        finite("i", self.inc)?;
        finite("raan", self.raan)?;
        finite("argp", self.argp)?;
        finite("true_anomaly", self.true_anomaly)?;
        if self.a <= 0.0 {
            return Err(ElementsError::NonPositive {
                field: "a",
                value: self.a,
            });
        }
        if !(0.0..1.0).contains(&self.e) {
            return Err(ElementsError::NotElliptic {
                field: "e",
                value: self.e,
            });
        }
        if self.inc.sin().abs() < SIN_I_MIN {
            return Err(ElementsError::Equatorial {
                field: "i",
                value: self.inc,
            });
        }
        Ok(())
    }

    /// Cartesian state in ECI for `mu` [m³/s²].
    ///
    /// # Errors
    /// As [`KeplerElements::validate`].
    pub fn to_state(&self, mu: f64) -> Result<State, ElementsError> {
        Ok(OrbitElements::from_kepler(self)?.to_state(mu))
    }

    /// Classical elements of a Cartesian ECI state.
    ///
    /// # Errors
    /// As [`OrbitElements::from_state`].
    pub fn from_state(state: &State, mu: f64) -> Result<Self, ElementsError> {
        Ok(OrbitElements::from_state(state, mu)?.to_kepler())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const MU: f64 = 3.986_004_418e14;

    #[test]
    fn circular_state_has_circular_speed() {
        // Two-body circular speed sqrt(mu / r).
        let el = OrbitElements::circular(0.3, 1.2, 7.4e6, 0.7).unwrap();
        let s = el.to_state(MU);
        let r = Vector3::new(s[0], s[1], s[2]);
        let v = Vector3::new(s[3], s[4], s[5]);
        assert_relative_eq!(r.norm(), 7.4e6, max_relative = 1e-15);
        assert_relative_eq!(v.norm(), (MU / 7.4e6).sqrt(), max_relative = 1e-15);
        assert!(r.dot(&v).abs() < 1e-6 * r.norm() * v.norm());
    }

    #[test]
    fn ascending_node_is_on_the_node_line() {
        // At u = 0 the satellite is at the node: r = r (cos O, sin O, 0), climbing (vz > 0 for
        // 0 < i < pi).
        let el = OrbitElements::circular(0.5, 1.0, 7e6, 0.0).unwrap();
        let s = el.to_state(MU);
        assert_relative_eq!(s[0], 7e6 * 0.5f64.cos(), epsilon = 1e-8);
        assert_relative_eq!(s[1], 7e6 * 0.5f64.sin(), epsilon = 1e-8);
        assert!(s[2].abs() < 1e-8);
        assert!(s[5] > 0.0);
    }

    #[test]
    fn negative_inclination_is_the_flipped_orbit() {
        // The paper's deputy: Omega = -32.2 deg, i = -69.8 deg is Omega = 147.8 deg,
        // i = 69.8 deg with u shifted by pi (docs/method.md, sec. 6.4).
        let paper = OrbitElements::new(
            (-32.2f64).to_radians(),
            (-69.8f64).to_radians(),
            7.4e6,
            1e-4,
            -2e-4,
            0.4,
        )
        .unwrap();
        let c = paper.canonical();
        assert_relative_eq!(c.raan.to_degrees(), 147.8, epsilon = 1e-12);
        assert_relative_eq!(c.inc.to_degrees(), 69.8, epsilon = 1e-12);
        assert_relative_eq!(c.u, 0.4 + PI, epsilon = 1e-15);
        assert_relative_eq!(c.q, -1e-4, epsilon = 1e-19);
        let a = paper.to_state(MU);
        let b = c.to_state(MU);
        assert_relative_eq!(a, b, epsilon = 1e-7, max_relative = 1e-14);
        let back = OrbitElements::from_state(&a, MU).unwrap();
        assert_relative_eq!(back.inc, c.inc, epsilon = 1e-13);
        assert_relative_eq!(back.raan, c.raan, epsilon = 1e-13);
        assert_relative_eq!(back.q, c.q, epsilon = 1e-12);
        assert_relative_eq!(back.k, c.k, epsilon = 1e-12);
    }

    #[test]
    fn kepler_round_trip() {
        let kep = KeplerElements {
            a: 8.0e6,
            e: 0.05,
            inc: 0.9,
            raan: 4.0,
            argp: 1.1,
            true_anomaly: 2.5,
        };
        let el = OrbitElements::from_kepler(&kep).unwrap();
        let back = el.to_kepler();
        assert_relative_eq!(back.a, kep.a, max_relative = 1e-15);
        assert_relative_eq!(back.e, kep.e, max_relative = 1e-14);
        assert_relative_eq!(back.inc, kep.inc, epsilon = 1e-15);
        assert_relative_eq!(back.raan, kep.raan, epsilon = 1e-15);
        assert_relative_eq!(back.argp, kep.argp, epsilon = 1e-14);
        assert_relative_eq!(back.true_anomaly, kep.true_anomaly, epsilon = 1e-14);
        let from_cart = KeplerElements::from_state(&kep.to_state(MU).unwrap(), MU).unwrap();
        assert_relative_eq!(from_cart.a, kep.a, max_relative = 1e-12);
        assert_relative_eq!(from_cart.true_anomaly, kep.true_anomaly, epsilon = 1e-11);
    }

    #[test]
    fn bad_elements_name_field_and_value() {
        let msg = |r: Result<OrbitElements, ElementsError>| r.unwrap_err().to_string();
        assert!(msg(OrbitElements::new(0.0, 1.0, f64::NAN, 0.0, 0.0, 0.0)).contains("`p` = NaN"));
        assert!(
            msg(OrbitElements::new(f64::INFINITY, 1.0, 7e6, 0.0, 0.0, 0.0))
                .contains("`raan` = inf")
        );
        assert!(msg(OrbitElements::new(0.0, 1.0, -7e6, 0.0, 0.0, 0.0)).contains("`p` = -7000000"));
        assert!(msg(OrbitElements::new(0.0, 1.0, 7e6, 0.8, 0.6, 0.0)).contains("= 1"));
        assert!(msg(OrbitElements::new(0.0, 0.0, 7e6, 0.0, 0.0, 0.0)).contains("`i` = 0"));
        assert!(msg(OrbitElements::new(0.0, PI, 7e6, 0.0, 0.0, 0.0)).contains("equatorial"));
        let kep = KeplerElements {
            a: 7e6,
            e: 1.2,
            inc: 1.0,
            raan: 0.0,
            argp: 0.0,
            true_anomaly: 0.0,
        };
        assert!(
            kep.validate()
                .unwrap_err()
                .to_string()
                .contains("`e` = 1.2")
        );
        let kep = KeplerElements { e: -0.1, ..kep };
        assert!(
            kep.validate()
                .unwrap_err()
                .to_string()
                .contains("`e` = -0.1")
        );
        let kep = KeplerElements {
            a: 0.0,
            e: 0.1,
            ..kep
        };
        assert!(kep.validate().unwrap_err().to_string().contains("`a` = 0"));
        let s = State::new(7e6, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(
            OrbitElements::from_state(&s, MU)
                .unwrap_err()
                .to_string()
                .contains("angular momentum")
        );
        let s = State::new(7e6, 0.0, 0.0, 0.0, 6e3, 9e3);
        assert!(matches!(
            OrbitElements::from_state(&s, MU),
            Err(ElementsError::NotElliptic { .. })
        ));
        let s = State::new(7e6, 0.0, 0.0, 0.0, 7.5e3, 0.0);
        assert!(matches!(
            OrbitElements::from_state(&s, MU),
            Err(ElementsError::Equatorial { .. })
        ));
    }
}
