//! The sail one revolution's plan needs: the requirement LP (see
//! [`crate::control::requirement`]) on the closed loop's own columns and target, for the
//! planner's shortfall causes and the sail each plan reports. Its own module, below the
//! planner and the requirement, so that neither imports the other.

use crate::control::simplex::{Outcome, Row, solve};

/// The smallest A/m0 [m²/kg] with which some profile on the planner's columns `cols` (bin,
/// candidate, change per revolution at the sail's A/m0 `area_to_mass` [m²/kg]) meets
/// `target` within `tol_m` metres on every element (weights `wts`):
///
/// min s  subject to  |W_e ((G y)_e - t_e)| <= tol_m (every e),  y >= 0,
/// sum over a bin's normals of y <= s,
///
/// with G the columns at A/m0 = 1 m²/kg (every force scales with A/m0, eqs. 6-7), solved by
/// the dense simplex method. None when no profile of any size does (the cone of normals and
/// the lit arcs cannot produce that change), or when the simplex stops without an answer.
pub(crate) fn smallest_sail_on(
    cols: &[(usize, usize, [f64; 5])],
    area_to_mass: f64,
    bins: usize,
    wts: &[f64; 5],
    target: &[f64; 5],
    tol_m: f64,
) -> Option<f64> {
    if area_to_mass.is_nan() || area_to_mass <= 0.0 || cols.is_empty() {
        return None;
    }
    let n = cols.len();
    let nv = n + 1;
    let mut bin_row = vec![usize::MAX; bins];
    let mut nbr = 0;
    for (b, _, _) in cols {
        if bin_row[*b] == usize::MAX {
            bin_row[*b] = nbr;
            nbr += 1;
        }
    }
    // Rows: two per element (upper and lower bound), then the bin sums - s <= 0; variables
    // y, then s.
    let mut a = Vec::with_capacity((10 + nbr) * nv);
    let mut kind = Vec::with_capacity(10 + nbr);
    let mut rhs = Vec::with_capacity(10 + nbr);
    for e in 0..5 {
        let coeffs = cols.iter().map(|(_, _, g)| wts[e] * g[e] / area_to_mass);
        let wt = wts[e] * target[e];
        a.extend(coeffs.clone().chain([0.0]));
        a.extend(coeffs.map(|v| -v).chain([0.0]));
        kind.extend([Row::Le, Row::Le]);
        rhs.extend([wt + tol_m, -wt + tol_m]);
    }
    let first_bin = a.len();
    a.resize(first_bin + nbr * nv, 0.0);
    for (j, (b, _, _)) in cols.iter().enumerate() {
        a[first_bin + bin_row[*b] * nv + j] = 1.0;
    }
    for r in 0..nbr {
        a[first_bin + r * nv + n] = -1.0;
    }
    kind.resize(kind.len() + nbr, Row::Le);
    rhs.resize(rhs.len() + nbr, 0.0);
    let mut c = vec![0.0; nv];
    c[n] = 1.0;
    match solve(&c, &a, &kind, &rhs) {
        Outcome::Optimal(x) => x.last().map(|s| s.max(0.0)),
        Outcome::Infeasible | Outcome::Failed => None,
    }
}
