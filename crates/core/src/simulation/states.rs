//! Absolute and relative states in the field's conventions: the chief's and the deputy's
//! Cartesian states in the inertial frame, and the deputy's state relative to the chief in RTN.
//!
//! **RTN** (CCSDS's name; also RIC or RSW in Vallado, the Hill frame in Schaub & Junkins) is the
//! chief's orbital frame with R radial (r / |r|), N along the orbit normal (h / |h|, h = r x v)
//! and T = N x R transverse. It is the paper's OSC frame with its axes renamed:
//! R = X3, T = X1, N = X2 (see [`crate::orbit::frames`]).
//!
//! The relative velocity is the time derivative of the RTN relative position seen in the
//! rotating frame, the quantity the Clohessy-Wiltshire equations and Orekit's, GMAT's and
//! Basilisk's local orbital frames use (Vallado, *Fundamentals of Astrodynamics and
//! Applications*, 4th ed., sec. 6.8; Schaub & Junkins, *Analytical Mechanics of Space Systems*,
//! sec. 14.2):
//!
//! rho = C (r_d - r_c),  rho' = C (v_d - v_c) - omega x rho,  omega = (0, 0, |h| / |r|^2),
//!
//! with C the ECI-to-RTN rotation (rows R, T, N). omega is the frame's rate about N for
//! unperturbed motion; J2 also turns the frame about R by (r / |h|) a_N, a term of order
//! 1e-3 n that this convention (like the tools above) leaves out.

use nalgebra::{Matrix3, Vector3};

use crate::environment::sun::SunModel;
use crate::orbit::state::State;

/// The Julian date (TT) of the scenario's t = 0, when its Sun model is anchored to one (the
/// analytic ephemeris); the fixed and mean-motion models have no absolute epoch.
pub fn epoch_jd(sun: &SunModel) -> Option<f64> {
    match *sun {
        SunModel::Analytic { epoch_jd } => Some(epoch_jd),
        _ => None,
    }
}

/// The ECI-to-RTN rotation of a chief state: rows R (radial), T (transverse), N (normal).
pub fn rtn_matrix(chief: &State) -> Matrix3<f64> {
    let r = Vector3::new(chief[0], chief[1], chief[2]);
    let v = Vector3::new(chief[3], chief[4], chief[5]);
    let rr = r.normalize();
    let nn = r.cross(&v).normalize();
    let tt = nn.cross(&rr);
    Matrix3::from_rows(&[rr.transpose(), tt.transpose(), nn.transpose()])
}

/// The deputy's position [m] and velocity [m/s] relative to the chief in the chief's RTN
/// frame, the velocity as seen in the rotating frame (see the module documentation).
pub fn relative_rtn(chief: &State, deputy: &State) -> (Vector3<f64>, Vector3<f64>) {
    let r = Vector3::new(chief[0], chief[1], chief[2]);
    let v = Vector3::new(chief[3], chief[4], chief[5]);
    let c = rtn_matrix(chief);
    let dr = Vector3::new(
        deputy[0] - chief[0],
        deputy[1] - chief[1],
        deputy[2] - chief[2],
    );
    let dv = Vector3::new(
        deputy[3] - chief[3],
        deputy[4] - chief[4],
        deputy[5] - chief[5],
    );
    let rho = c * dr;
    let w = r.cross(&v).norm() / r.norm_squared();
    let omega = Vector3::new(0.0, 0.0, w);
    (rho, c * dv - omega.cross(&rho))
}

/// Names of the state columns the formation appends to its trajectory, in order.
pub const STATE_COLUMNS: [&str; 19] = [
    "jd_tt",
    "chief_x",
    "chief_y",
    "chief_z",
    "chief_vx",
    "chief_vy",
    "chief_vz",
    "deputy_x",
    "deputy_y",
    "deputy_z",
    "deputy_vx",
    "deputy_vy",
    "deputy_vz",
    "rel_rtn_r",
    "rel_rtn_t",
    "rel_rtn_n",
    "rel_rtn_vr",
    "rel_rtn_vt",
    "rel_rtn_vn",
];

/// Units of [`STATE_COLUMNS`] (`d`: days).
pub const STATE_COLUMN_UNITS: [&str; 19] = [
    "d", "m", "m", "m", "m/s", "m/s", "m/s", "m", "m", "m", "m/s", "m/s", "m/s", "m", "m", "m",
    "m/s", "m/s", "m/s",
];

/// Fills the state columns of one sample: `out` is [`STATE_COLUMNS`] wide. `epoch_jd` is the
/// Julian date (TT) of t = 0, if the scenario has one (else `jd_tt` is NaN); `t` [s].
pub fn write_states(out: &mut [f64], epoch_jd: Option<f64>, t: f64, chief: &State, deputy: &State) {
    out[0] = epoch_jd.map_or(f64::NAN, |jd| jd + t / 86_400.0);
    out[1..7].copy_from_slice(chief.as_slice());
    out[7..13].copy_from_slice(deputy.as_slice());
    let (rho, rho_dot) = relative_rtn(chief, deputy);
    out[13..16].copy_from_slice(rho.as_slice());
    out[16..19].copy_from_slice(rho_dot.as_slice());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::orbit::elements::OrbitElements;
    use crate::orbit::frames::osc_matrix_of_state;
    use approx::assert_relative_eq;

    const MU: f64 = 3.986_004_418e14;

    #[test]
    fn rtn_is_the_papers_frame_with_renamed_axes() {
        // R = X3, T = X1, N = X2, from the closed-form matrix of the paper.
        let el = OrbitElements::new(-0.56, -1.22, 7.4e6, 0.01, -0.02, 0.7).unwrap();
        let s = el.to_state(MU);
        let osc = osc_matrix_of_state(&s);
        let rtn = rtn_matrix(&s);
        for j in 0..3 {
            assert_relative_eq!(rtn[(0, j)], osc[(2, j)], epsilon = 1e-15);
            assert_relative_eq!(rtn[(1, j)], osc[(0, j)], epsilon = 1e-15);
            assert_relative_eq!(rtn[(2, j)], osc[(1, j)], epsilon = 1e-15);
        }
    }

    #[test]
    fn relative_velocity_is_the_derivative_in_the_rotating_frame() {
        // Two circular Kepler orbits move in closed form (u = u0 + n t); the RTN velocity must
        // equal a central difference of the RTN position (step 0.1 s, error ~ 1e-9 m/s).
        let (p1, p2) = (7.4e6, 7.4e6 + 350.0);
        let n1 = (MU / (p1 * p1 * p1)).sqrt();
        let n2 = (MU / (p2 * p2 * p2)).sqrt();
        let chief = |t: f64| {
            OrbitElements::circular(0.3, 1.1, p1, 0.2 + n1 * t)
                .unwrap()
                .to_state(MU)
        };
        let deputy = |t: f64| {
            OrbitElements::circular(0.3005, 1.1003, p2, 0.2001 + n2 * t)
                .unwrap()
                .to_state(MU)
        };
        for &t in &[0.0, 700.0, 2500.0] {
            let h = 0.1;
            let (rho_plus, _) = relative_rtn(&chief(t + h), &deputy(t + h));
            let (rho_minus, _) = relative_rtn(&chief(t - h), &deputy(t - h));
            let (rho, rho_dot) = relative_rtn(&chief(t), &deputy(t));
            let fd = (rho_plus - rho_minus) / (2.0 * h);
            assert!(rho.norm() > 500.0);
            assert_relative_eq!(rho_dot, fd, epsilon = 1e-6);
        }
    }

    #[test]
    fn formation_columns_end_with_the_state_columns() {
        use crate::simulation::formation::{COLUMN_UNITS, COLUMNS, col};
        assert_eq!(&COLUMNS[col::STATES..], &STATE_COLUMNS[..]);
        assert_eq!(&COLUMN_UNITS[col::STATES..], &STATE_COLUMN_UNITS[..]);
        assert_eq!(COLUMNS[col::JD_TT], "jd_tt");
        assert_eq!(COLUMNS[col::CHIEF_STATE], "chief_x");
        assert_eq!(COLUMNS[col::DEPUTY_STATE], "deputy_x");
        assert_eq!(COLUMNS[col::REL_RTN], "rel_rtn_r");
    }

    #[test]
    fn states_row_carries_the_epoch_and_both_states() {
        let c = OrbitElements::circular(0.3, 1.1, 7.4e6, 0.2)
            .unwrap()
            .to_state(MU);
        let mut d = c;
        d[0] += 10.0;
        let mut row = [0.0; 19];
        write_states(&mut row, Some(2_451_545.0), 43_200.0, &c, &d);
        assert_eq!(row[0], 2_451_545.5);
        assert_eq!(&row[1..7], c.as_slice());
        assert_eq!(&row[7..13], d.as_slice());
        write_states(&mut row, None, 0.0, &c, &c);
        assert!(row[0].is_nan());
        assert_eq!(&row[13..19], &[0.0; 6]);
    }
}
