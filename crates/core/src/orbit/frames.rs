//! The geocentric-to-orbital (OSC) rotation of the paper and relative positions.
//!
//! The OSC frame of a satellite (the paper, sec. 2): X3 radial, X1 transverse (in the orbit
//! plane, at an acute angle to the velocity), X2 = X3 x X1 along the orbit normal. The matrix
//! returned by [`osc_matrix`] has X1, X2, X3 (in ECI) as its rows, so `m * w` resolves an ECI
//! vector `w` into OSC components (w1, w2, w3).

use nalgebra::{Matrix3, Vector3};

use crate::orbit::state::State;

/// The paper's geocentric-to-OSC matrix (sec. 3) for node Omega, inclination i and argument of
/// latitude u [rad]. Rows: X1 (transverse), X2 (normal), X3 (radial).
pub fn osc_matrix(raan: f64, inc: f64, u: f64) -> Matrix3<f64> {
    let (so, co) = raan.sin_cos();
    let (si, ci) = inc.sin_cos();
    let (su, cu) = u.sin_cos();
    osc_matrix_trig(so, co, si, ci, su, cu)
}

/// [`osc_matrix`] from the sines and cosines of Omega, i and u.
#[inline]
pub fn osc_matrix_trig(so: f64, co: f64, si: f64, ci: f64, su: f64, cu: f64) -> Matrix3<f64> {
    Matrix3::new(
        -co * su - so * ci * cu,
        -so * su + co * ci * cu,
        si * cu,
        so * si,
        -co * si,
        ci,
        co * cu - so * ci * su,
        so * cu + co * ci * su,
        si * su,
    )
}

/// The OSC matrix of a Cartesian ECI state: X3 = r / |r|, X2 = h / |h| with h = r x v,
/// X1 = X2 x X3. Rows as in [`osc_matrix`].
pub fn osc_matrix_of_state(state: &State) -> Matrix3<f64> {
    let r = Vector3::new(state[0], state[1], state[2]);
    let v = Vector3::new(state[3], state[4], state[5]);
    let x3 = r.normalize();
    let x2 = r.cross(&v).normalize();
    let x1 = x2.cross(&x3);
    Matrix3::from_rows(&[x1.transpose(), x2.transpose(), x3.transpose()])
}

/// The position of `deputy` relative to `chief`, resolved in the chief's OSC frame [m]:
/// (X1 along-track, X2 cross-track, X3 radial), straight-line (not curvilinear) coordinates.
pub fn relative_position(chief: &State, deputy: &State) -> Vector3<f64> {
    let d = Vector3::new(
        deputy[0] - chief[0],
        deputy[1] - chief[1],
        deputy[2] - chief[2],
    );
    osc_matrix_of_state(chief) * d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::elements::OrbitElements;
    use approx::assert_relative_eq;

    #[test]
    fn paper_matrix_matches_the_state_frame() {
        // Two independent constructions of the same frame: the paper's closed form and
        // cross products of r and v.
        for &(o, i, u) in &[(0.3, 1.1, 0.2), (-0.56, -1.22, 4.0), (2.0, 2.9, -1.0)] {
            let el = OrbitElements::new(o, i, 7.4e6, 0.0, 0.0, u).unwrap();
            let s = el.to_state(3.986e14);
            assert_relative_eq!(
                osc_matrix(o, i, u),
                osc_matrix_of_state(&s),
                epsilon = 1e-14
            );
        }
    }

    #[test]
    fn chief_at_origin_and_offsets_resolve() {
        let el = OrbitElements::circular(0.3, 1.1, 7.4e6, 0.2).unwrap();
        let c = el.to_state(3.986e14);
        assert_eq!(relative_position(&c, &c), Vector3::zeros());
        // A deputy 10 m further out is +10 m radial.
        let mut d = c;
        let m = osc_matrix_of_state(&c);
        for j in 0..3 {
            d[j] += 10.0 * m[(2, j)] + 3.0 * m[(0, j)] - 2.0 * m[(1, j)];
        }
        assert_relative_eq!(
            relative_position(&c, &d),
            Vector3::new(3.0, -2.0, 10.0),
            epsilon = 1e-8
        );
    }
}
