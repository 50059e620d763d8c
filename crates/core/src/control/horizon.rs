//! How long any sail profile on the closed loop's columns can keep the formation within a
//! box: a linear programme over many revolutions at once (docs/method.md, sec. 8.6).
//!
//! The loop plans one revolution at a time and drives every error to zero. Whether a
//! receding-horizon plan that uses the box (banks margin while the sail can, and spends it
//! when it cannot) would hold longer is a question about every profile over every later
//! revolution together. On the linearised mean-element dynamics it is an LP:
//!
//! - **State** at each bin edge of each revolution (the deputy's mean u from its mean node),
//!   in metres: X = (r sin(i) dOmega, r di, da, r dq, r dk, s), the deviations of the
//!   differential mean elements and of the equal-time along-track separation
//!   s = r (Delta u + cos(i) Delta Omega) (mean u) from the formation's design.
//! - **Dynamics** from one bin edge to the next: the differential J2 drift of the design
//!   (sec. 8.2), its linear change with di and da (the node and along-track rates,
//!   Vallado eqs. 9-41, differentiated), the rotation of the eccentricity vector at
//!   domega/dt, the along-track drift -3/2 da per radian of u, and the bin's columns: the
//!   sail flying each candidate normal over the bin's lit part (the planner's first-order
//!   changes, on the deputy's osculating orbit) with on-time fraction x in [0, 1], the bin's
//!   fractions summing to at most 1. A change (dp, dq, dk) at u moves the mean along-track
//!   phase by -3/2 (u_end - u) dp / r to the bin's end and by -2 (dq sin u - dk cos u) at
//!   once (the mean and osculating u differ by 2 (q sin u - k cos u); sec. 8.2's kernel is
//!   the same sum, seen at the next node).
//! - **The box** at every bin edge u: the first-order relative motion of near-circular orbits
//!   in orbit-element differences (Schaub & Junkins): cross-track
//!   r (di sin u - sin(i) dOmega cos u), radial
//!   da - r (dq cos u + dk sin u), along-track s + 2 r (dq sin u - dk cos u), each within L.
//!
//! The LP minimises L over revolutions [t0, t0 + n T], with the state at t0 free (any state a
//! history before t0 could have left): the smallest box that any profile on these columns
//! can hold over that span, a lower bound for every loop that flies them, the one-revolution
//! planner included.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

use crate::control::maintain::{MaintainSettings, j2_mean_drift};
use crate::control::planner::{
    OrbitPath, REQUIRED_TOL_M, SailLimits, SunPath, candidates, columns,
};
use crate::control::policy::{ClosedLoop, ControlError, Setup};
use crate::forces::attitude::Attitude;
use crate::orbit::elements::OrbitElements;
use crate::orbit::mean::{MeanRates, osculating_to_mean};

/// The states' count: (r sin(i) dOmega, r di, da, r dq, r dk, s) [m].
const NS: usize = 6;

/// One revolution's columns and dynamics, from the deputy's mean node.
#[derive(Debug, Clone, PartialEq)]
pub struct HorizonRevolution {
    /// Time of the deputy's mean node passage [s].
    pub t: f64,
    /// The deputy's mean elements there (u = 0).
    pub deputy: OrbitElements,
    /// Angle between the Sun and the deputy's orbit normal [rad].
    pub sun_normal_angle: f64,
    /// Fraction of the revolution in shadow.
    pub shadow_fraction: f64,
    /// The Sun over the revolution, as the planner sees it.
    pub sun: SunPath,
    /// Solar radiation pressure at the satellite [N/m²].
    pub pressure: f64,
    /// The lit part of each bin (mean u [rad]; None: all in shadow).
    pub lit_parts: Vec<Option<(f64, f64)>>,
    /// The columns: the sail at full area flying one candidate normal over a bin's lit part.
    pub cols: Vec<HorizonColumn>,
    /// The smallest A/m0 [m²/kg] with which some profile on the revolution's columns cancels
    /// the design's J2 drift of (Omega, i, a, q, k) within 0.05 m on each element, the a
    /// unchanged (the requirement LP of sec. 8.4 on the loop's columns; None: no sail of
    /// any size does).
    pub required_area_to_mass: Option<f64>,
}

/// One column of the horizon LP.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HorizonColumn {
    /// The bin.
    pub bin: usize,
    /// The normal.
    pub attitude: Attitude,
    /// The change of the state [m] over the bin at full area: (r sin(i) dOmega, r di, da,
    /// r dq, r dk) from the planner's first-order sensitivities, and s from them at the lit
    /// part's centre (module docs).
    pub change: [f64; NS],
}

/// The horizon LP's data: the revolutions, their common dynamics per bin, and the sail.
#[derive(Debug, Clone, PartialEq)]
pub struct Horizon {
    /// Bins per revolution.
    pub bins: usize,
    /// The revolutions, in order.
    pub revolutions: Vec<HorizonRevolution>,
    /// The state's change over one bin with no sail, for the state at its start:
    /// X_end = X + `step` X + `drift` [m].
    pub step: [[f64; NS]; NS],
    /// The design's drift over one bin [m] (the differential J2 drift, in the state's units).
    pub drift: [f64; NS],
    /// The deputy's mean orbit radius p [m].
    pub radius: f64,
    /// The deputy's nodal period [s].
    pub period: f64,
    /// The deputy's node rate [rad per rad of u] (its [`OrbitPath::raan_rate`]).
    pub raan_rate: f64,
}

/// What [`smallest_box`] found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoxBound {
    /// The smallest box half-width [m] any profile on the columns holds over the span.
    pub box_m: f64,
    /// Start of the span [s].
    pub t0: f64,
    /// End of the span [s].
    pub t1: f64,
    /// Mean fraction of the lit bins' time the optimal profile flies.
    pub duty: f64,
}

/// The revolutions [`Horizon::revolutions`] from the deputy's mean node at `t0` [s] (the
/// node nearest after it), `n` of them, for the closed loop's sail, planner grid and start
/// (with `settings.match_along_track`, the deputy's mean a matched as the loop does).
///
/// The geometry (the node, the Sun, the shadow) follows the secular J2 rates of the mean
/// elements at t = 0 (Vallado eqs. 9-41) and the scenario's Sun model: it depends on the
/// control only through errors of some 1e-5 rad, which the box keeps small.
///
/// # Errors
/// [`ControlError::Invalid`] without the sail's A/m0; [`ControlError::Mean`] if the
/// mean-element map refuses the elements.
pub fn revolutions(
    setup: &Setup,
    settings: &MaintainSettings,
    t0: f64,
    n: usize,
) -> Result<Horizon, ControlError> {
    let Some(area_to_mass) = setup.sail.area_to_mass else {
        return Err(ControlError::Invalid {
            field: "sail.area_to_mass",
            value: f64::NAN,
            requirement: "the horizon LP needs the sail's actual A/m0 [m^2/kg]",
        });
    };
    let body = setup.env.body;
    let deputy0 = ClosedLoop::start_deputy(setup, settings)?;
    let c0 = osculating_to_mean(&body, &setup.chief)?;
    let d0 = osculating_to_mean(&body, &deputy0)?;
    let rc = MeanRates::of(&body, &c0);
    let rd = MeanRates::of(&body, &d0);
    let period = TAU / rd.arg_lat;
    let nb = settings.planner.bins;
    let dt = period / nb as f64;
    let du = TAU / nb as f64;
    let r = d0.p;
    let si = d0.inc.sin();
    // The rates' derivatives in di and da (central differences of the secular rates).
    let rates_at = |di: f64, da: f64| {
        let a = d0.a() + da;
        let e2 = d0.q * d0.q + d0.k * d0.k;
        let el = OrbitElements {
            inc: d0.inc + di,
            p: a * (1.0 - e2),
            ..d0
        };
        let m = MeanRates::of(&body, &el);
        (m.raan, m.along_track(c0.inc))
    };
    let (hi, ha) = (1e-6, 1.0);
    let (w_ip, l_ip) = rates_at(hi, 0.0);
    let (w_im, l_im) = rates_at(-hi, 0.0);
    let (w_ap, l_ap) = rates_at(0.0, ha);
    let (w_am, l_am) = rates_at(0.0, -ha);
    let (dw_di, dl_di) = ((w_ip - w_im) / (2.0 * hi), (l_ip - l_im) / (2.0 * hi));
    let (dw_da, dl_da) = ((w_ap - w_am) / (2.0 * ha), (l_ap - l_am) / (2.0 * ha));
    let mut step = [[0.0; NS]; NS];
    // r sin(i) dOmega from di (r di) and da.
    step[0][1] = si * dw_di * dt;
    step[0][2] = r * si * dw_da * dt;
    // The eccentricity vector turns at domega/dt: d(q, k) = domega (-k, q).
    step[3][4] = -rd.argp * dt;
    step[4][3] = rd.argp * dt;
    // s from di and da (with the Keplerian -3/2 da per radian of u).
    step[5][1] = dl_di * dt;
    step[5][2] = r * dl_da * dt;
    let j2 = j2_mean_drift(&body, &c0, &d0, dt);
    let drift = [
        r * si * j2[0],
        r * j2[1],
        j2[2],
        r * j2[3],
        r * j2[4],
        r * (rd.along_track(c0.inc) - rc.along_track(c0.inc)) * dt,
    ];
    let sail = SailLimits {
        area_to_mass,
        reflectivity: setup.sail.reflectivity,
    };
    let cands = candidates(&settings.planner, sail.reflectivity);
    let sun_model = setup.env.sun.prepared();
    let first = (t0 / period).ceil().max(0.0) as usize;
    let mut revs = Vec::with_capacity(n);
    for k in first..first + n {
        let t = k as f64 * period;
        let deputy = OrbitElements {
            raan: d0.raan + rd.raan * t,
            u: 0.0,
            ..d0
        };
        let chief = OrbitElements {
            raan: c0.raan + rc.raan * t,
            u: 0.0,
            ..c0
        };
        let inp = setup.design_input(t, &chief, &deputy);
        let orbit = OrbitPath {
            mean: deputy,
            raan_rate: rd.raan / rd.arg_lat,
            body: Some(&body),
            along_track_weight: 0.0,
            short_period: None,
        };
        let sun = SunPath {
            start: inp.sun_dir,
            end: sun_model.direction(t + period),
        };
        let c = columns(
            body.mu,
            body.radius,
            &orbit,
            &sun,
            inp.pressure,
            setup.env.shadow,
            &sail,
            &cands,
            nb,
        );
        let cols = c
            .cols
            .iter()
            .map(|&(b, cand, g)| {
                let (l1, l2) = c.lit_parts[b].unwrap_or((b as f64 * du, (b + 1) as f64 * du));
                let uc = 0.5 * (l1 + l2);
                let end = (b + 1) as f64 * du;
                let x = [r * si * g[0], r * g[1], g[2], r * g[3], r * g[4]];
                let s = -1.5 * (end - uc) * g[2] - 2.0 * (x[3] * uc.sin() - x[4] * uc.cos());
                HorizonColumn {
                    bin: b,
                    attitude: cands[cand],
                    change: [x[0], x[1], x[2], x[3], x[4], s],
                }
            })
            .collect();
        let j2_rev = j2_mean_drift(&body, &chief, &deputy, period);
        let required = crate::control::sizing::smallest_sail_on(
            &c.cols,
            area_to_mass,
            nb,
            &crate::control::planner::weights(&deputy),
            &j2_rev.map(|v| -v),
            REQUIRED_TOL_M,
            &mut Vec::new(),
        )
        .unwrap_or(None);
        let (so, co) = deputy.raan.sin_cos();
        let (sn, cn) = deputy.inc.sin_cos();
        let normal = Vector3::new(so * sn, -co * sn, cn);
        revs.push(HorizonRevolution {
            t,
            deputy,
            sun_normal_angle: normal.dot(&inp.sun_dir).clamp(-1.0, 1.0).acos(),
            shadow_fraction: 1.0 - c.lit_total / TAU,
            sun,
            pressure: inp.pressure,
            lit_parts: c.lit_parts.clone(),
            cols,
            required_area_to_mass: required,
        });
    }
    Ok(Horizon {
        bins: nb,
        revolutions: revs,
        step,
        drift,
        radius: r,
        period,
        raan_rate: rd.raan / rd.arg_lat,
    })
}

/// The outputs at a bin edge at mean u: (cross-track, radial, along-track) [m] as rows of
/// coefficients on the state (first-order relative motion in orbit-element differences,
/// Schaub & Junkins).
pub fn box_rows(u: f64) -> [[f64; NS]; 3] {
    let (s, c) = u.sin_cos();
    [
        [-c, s, 0.0, 0.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, -c, -s, 0.0],
        [0.0, 0.0, 0.0, 2.0 * s, -2.0 * c, 1.0],
    ]
}

/// Triplets of a sparse matrix, turned into Clarabel's compressed columns.
struct Triplets {
    rows: usize,
    entries: Vec<(usize, usize, f64)>,
}

impl Triplets {
    fn push(&mut self, row: usize, col: usize, v: f64) {
        if v != 0.0 {
            self.entries.push((row, col, v));
        }
    }

    fn csc(mut self, cols: usize) -> CscMatrix<f64> {
        self.entries.sort_by_key(|&(r, c, _)| (c, r));
        let mut colptr = vec![0usize; cols + 1];
        for &(_, c, _) in &self.entries {
            colptr[c + 1] += 1;
        }
        for c in 0..cols {
            colptr[c + 1] += colptr[c];
        }
        let rowval = self.entries.iter().map(|e| e.0).collect();
        let nzval = self.entries.iter().map(|e| e.2).collect();
        CscMatrix::new(self.rows, cols, colptr, rowval, nzval)
    }
}

/// The smallest box half-width L [m] within which some profile on `h`'s columns keeps every
/// component of the deviation at every bin edge of its revolutions, the state at the first
/// node free: min L over the state, the fractions and L (module docs). None when Clarabel
/// stops without an answer. Only the axes (cross-track, radial, along-track) set in `axes`
/// are held: with some left out, the answer says how far the others alone set the box.
pub fn smallest_box(h: &Horizon, axes: [bool; 3]) -> Option<BoxBound> {
    let nb = h.bins;
    let nr = h.revolutions.len();
    if nr == 0 {
        return None;
    }
    let edges = nr * nb + 1;
    let ncols: usize = h.revolutions.iter().map(|r| r.cols.len()).sum();
    let nx = NS * edges;
    let l_var = nx + ncols;
    let nv = l_var + 1;
    let du = TAU / nb as f64;
    let mut a = Triplets {
        rows: 0,
        entries: Vec::with_capacity(ncols * (NS + 2) + edges * 40),
    };
    let mut b = Vec::new();
    // Equalities: X_{e+1} - (I + step) X_e - sum G x = drift.
    for e in 0..edges - 1 {
        for i in 0..NS {
            let row = a.rows + i;
            a.push(row, NS * (e + 1) + i, 1.0);
            for j in 0..NS {
                let m = if i == j { 1.0 } else { 0.0 } + h.step[i][j];
                a.push(row, NS * e + j, -m);
            }
            b.push(h.drift[i]);
        }
        a.rows += NS;
    }
    let mut col = nx;
    for (k, rev) in h.revolutions.iter().enumerate() {
        for c in &rev.cols {
            let e = k * nb + c.bin;
            for (i, gi) in c.change.iter().enumerate() {
                a.push(NS * e + i, col, -gi);
            }
            col += 1;
        }
    }
    let n_eq = a.rows;
    // The box at every edge: +-(C X) - L <= 0.
    for e in 0..edges {
        let u = (e % nb) as f64 * du;
        for (row, _) in box_rows(u).iter().zip(axes).filter(|(_, on)| *on) {
            for sign in [1.0, -1.0] {
                for (j, c) in row.iter().enumerate() {
                    a.push(a.rows, NS * e + j, sign * c);
                }
                a.push(a.rows, l_var, -1.0);
                b.push(0.0);
                a.rows += 1;
            }
        }
    }
    // -x <= 0, and each bin's fractions sum to at most 1.
    for j in 0..ncols {
        a.push(a.rows, nx + j, -1.0);
        b.push(0.0);
        a.rows += 1;
    }
    let mut col = nx;
    for rev in &h.revolutions {
        let mut bin_row = vec![usize::MAX; nb];
        for c in &rev.cols {
            if bin_row[c.bin] == usize::MAX {
                bin_row[c.bin] = a.rows;
                b.push(1.0);
                a.rows += 1;
            }
            a.push(bin_row[c.bin], col, 1.0);
            col += 1;
        }
    }
    let m = a.rows;
    let a_csc = a.csc(nv);
    let p_csc = CscMatrix::new(nv, nv, vec![0; nv + 1], Vec::new(), Vec::new());
    let mut q = vec![0.0; nv];
    q[l_var] = 1.0;
    let cones = [ZeroConeT(n_eq), NonnegativeConeT(m - n_eq)];
    let mut builder = DefaultSettingsBuilder::default();
    builder.verbose(false).max_iter(400);
    let settings = builder.build().ok()?;
    let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &b, &cones, settings).ok()?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let x = &solver.solution.x;
            let lit_bins: usize = h
                .revolutions
                .iter()
                .map(|r| {
                    let mut seen = vec![false; nb];
                    r.cols.iter().for_each(|c| seen[c.bin] = true);
                    seen.iter().filter(|s| **s).count()
                })
                .sum();
            let on: f64 = x[nx..nx + ncols].iter().map(|v| v.max(0.0)).sum();
            Some(BoxBound {
                box_m: x[l_var],
                t0: h.revolutions[0].t,
                t1: h.revolutions[nr - 1].t + h.period,
                duty: on / lit_bins.max(1) as f64,
            })
        }
        _ => None,
    }
}

/// The last node passage [s] up to which some profile on the loop's columns keeps the
/// deviation within `box_m` [m] from a free state at `t0` [s], searched by bisection on the
/// number of revolutions up to `max_revs` (None: held over all of them; the LP's answer is
/// monotone in the span). Each step solves [`smallest_box`]; a span whose LP Clarabel
/// stops on without an answer counts as not held.
///
/// # Errors
/// As [`revolutions`].
pub fn held_until(
    setup: &Setup,
    settings: &MaintainSettings,
    t0: f64,
    max_revs: usize,
    box_m: f64,
) -> Result<Option<f64>, ControlError> {
    let all = revolutions(setup, settings, t0, max_revs)?;
    let span = |n: usize| Horizon {
        revolutions: all.revolutions[..n].to_vec(),
        ..all.clone()
    };
    let holds = |n: usize| smallest_box(&span(n), [true; 3]).is_some_and(|b| b.box_m <= box_m);
    if holds(max_revs) {
        return Ok(None);
    }
    let (mut lo, mut hi) = (0usize, max_revs);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if holds(mid) { lo = mid } else { hi = mid }
    }
    Ok(Some(all.revolutions[0].t + lo as f64 * all.period))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn the_box_rows_are_the_relative_motion_of_a_circular_orbit() {
        // At u = 0 the cross-track offset is the node's, -r sin(i) dOmega; at u = pi / 2 the
        // inclination's, r di (relative motion in orbit-element differences, Schaub & Junkins).
        let r0 = box_rows(0.0);
        assert_eq!(r0[0], [-1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let r1 = box_rows(0.5 * PI);
        assert!((r1[0][1] - 1.0).abs() < 1e-15 && r1[0][0].abs() < 1e-15);
        // Radial: r = a (1 - q cos u - k sin u); along-track: 2 (q sin u - k cos u).
        assert_eq!(r0[1], [0.0, 0.0, 1.0, -1.0, -0.0, 0.0]);
        assert!((r1[2][3] - 2.0).abs() < 1e-15);
    }
}
