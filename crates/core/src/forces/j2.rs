//! The J2 zonal harmonic: the paper's OSC form (eq. 3) and the ECI gradient.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::{Context, OscGeometry, Perturbation};
use crate::environment::body::Body;

/// J2 acceleration of a [`Body`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct J2 {
    /// The body whose J2, mu and radius are used.
    pub body: Body,
}

/// The paper's eq. (3): (F1, F2, F3) = (delta / r⁴) (-sin 2u sin² i, -sin u sin 2i,
/// 3 sin² u sin² i - 1) [m/s²] with delta = (3/2) J2 mu R_e², for radius r [m], inclination
/// i and argument of latitude u [rad].
pub fn j2_acceleration_osc(body: &Body, r: f64, inc: f64, u: f64) -> Vector3<f64> {
    let (si, ci) = inc.sin_cos();
    let (su, cu) = u.sin_cos();
    j2_acceleration_osc_trig(body, r, si, ci, su, cu)
}

/// Eq. (3) from sin i, cos i, sin u, cos u.
#[inline]
pub fn j2_acceleration_osc_trig(
    body: &Body,
    r: f64,
    si: f64,
    ci: f64,
    su: f64,
    cu: f64,
) -> Vector3<f64> {
    let r2 = r * r;
    let d = body.delta() / (r2 * r2);
    Vector3::new(
        -d * 2.0 * su * cu * si * si,
        -d * su * 2.0 * si * ci,
        d * (3.0 * su * su * si * si - 1.0),
    )
}

/// The J2 acceleration in ECI [m/s²] at position `r` [m], the gradient of the J2 potential
/// (Montenbruck & Gill eq. 3.30 for n = 2, m = 0; Vallado eq. 8-28):
/// a = -(delta / r⁵) (x (1 - 5 z²/r²), y (1 - 5 z²/r²), z (3 - 5 z²/r²)).
pub fn j2_acceleration_eci(body: &Body, r: &Vector3<f64>) -> Vector3<f64> {
    let r2 = r.norm_squared();
    let rn = r2.sqrt();
    let f = -body.delta() / (r2 * r2 * rn);
    let z2 = 5.0 * r.z * r.z / r2;
    Vector3::new(
        f * r.x * (1.0 - z2),
        f * r.y * (1.0 - z2),
        f * r.z * (3.0 - z2),
    )
}

/// The J2 part of the specific potential energy [J/kg = m²/s²] at position `r` [m]:
/// U = (mu J2 R_e² / (2 r³)) (3 z²/r² - 1), so that E = v²/2 - mu/r + U is conserved under
/// point mass + J2, and the J2 acceleration is -grad U.
pub fn j2_potential(body: &Body, r: &Vector3<f64>) -> f64 {
    let r2 = r.norm_squared();
    let rn = r2.sqrt();
    body.mu * body.j2 * body.radius * body.radius / (2.0 * r2 * rn) * (3.0 * r.z * r.z / r2 - 1.0)
}

impl Perturbation for J2 {
    fn acceleration(&self, ctx: &Context) -> Vector3<f64> {
        j2_acceleration_eci(&self.body, &ctx.r)
    }

    fn acceleration_osc(&self, _ctx: &Context, geo: &OscGeometry) -> Vector3<f64> {
        j2_acceleration_osc(&self.body, geo.r, geo.inc, geo.u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::elements::OrbitElements;
    use crate::orbit::frames::osc_matrix;
    use approx::assert_relative_eq;

    #[test]
    fn gradient_is_minus_grad_potential() {
        // Central differences of the potential, an independent route to the acceleration.
        let body = Body::EARTH;
        let r = Vector3::new(4.1e6, -3.3e6, 5.2e6);
        let h = 1.0;
        let mut g = Vector3::zeros();
        for j in 0..3 {
            let mut a = r;
            let mut b = r;
            a[j] += h;
            b[j] -= h;
            g[j] = -(j2_potential(&body, &a) - j2_potential(&body, &b)) / (2.0 * h);
        }
        assert_relative_eq!(j2_acceleration_eci(&body, &r), g, max_relative = 1e-7);
    }

    #[test]
    fn eq3_equals_rotated_gradient_at_some_points() {
        let body = Body::EARTH;
        for &(o, i, u, p) in &[
            (0.1, 1.2, 0.3, 7.4e6),
            (-0.56, -1.218, 2.0, 7.0e6),
            (3.0, 2.5, 5.5, 4e7),
        ] {
            let el = OrbitElements::circular(o, i, p, u).unwrap();
            let s = el.to_state(body.mu);
            let r = Vector3::new(s[0], s[1], s[2]);
            let rotated = osc_matrix(o, i, u) * j2_acceleration_eci(&body, &r);
            let eq3 = j2_acceleration_osc(&body, p, i, u);
            assert_relative_eq!(
                rotated,
                eq3,
                max_relative = 1e-12,
                epsilon = 1e-12 * eq3.norm()
            );
        }
    }

    #[test]
    fn equator_and_pole_limits() {
        // At the equator J2 adds an inward pull delta/r⁴; over the pole an outward 2 delta/r⁴.
        let body = Body::EARTH;
        let r: f64 = 7e6;
        let d = body.delta() / r.powi(4);
        let eq = j2_acceleration_eci(&body, &Vector3::new(r, 0.0, 0.0));
        assert_relative_eq!(eq, Vector3::new(-d, 0.0, 0.0), max_relative = 1e-14);
        let pole = j2_acceleration_eci(&body, &Vector3::new(0.0, 0.0, r));
        assert_relative_eq!(pole, Vector3::new(0.0, 0.0, 2.0 * d), max_relative = 1e-14);
    }
}
