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
//!
//! [`smallest_box_every_normal`] solves the same LP over every normal a flat sail can take
//! in every bin, by column generation: each bin's column is linear in the sail's
//! acceleration coefficients on the Sun-cone frame ([`HorizonRevolution::bases`]), so the
//! restricted LP's duals price every normal in closed form in the azimuth and on a fine grid
//! in the tilt with a curvature bound ([`price_normal`]), and the dual objective less the
//! largest reduced costs bounds the LP over every normal from below.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

use crate::control::maintain::{MaintainSettings, j2_mean_drift};
use crate::control::planner::{
    OrbitPath, REQUIRED_TOL_M, SailLimits, SunPath, arc_sensitivity_on, candidates, columns,
    cone_coefficients,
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
    /// Each bin's map from the acceleration coefficients a of a Sun-cone normal on
    /// (S, e1, e2) [m/s²] (`planner::cone_coefficients`: a flat sail in McInnes' optical
    /// model; a normal and its opposite are the same sail, so cos beta in [0, 1] and every
    /// azimuth cover every attitude) to the state's change over the bin's lit
    /// part [m]: change = `bases[b]` a, linear since the first-order rates are linear in the
    /// force (None: the bin is in shadow). Made from three quadratures of the planner's
    /// single-arc sensitivity on the fitted path ([`OrbitPath::with_fit`]), independently of
    /// the columns: it prices every normal (docs/method.md, sec. 8.6).
    pub bases: Vec<Option<[[f64; 3]; NS]>>,
    /// The smallest A/m0 [m²/kg] with which some profile on the revolution's columns cancels
    /// the design's J2 drift of (Omega, i, a, q, k) within 0.05 m on each element, the a
    /// unchanged (the requirement LP of sec. 8.4 on the loop's columns; None: no sail of
    /// any size does).
    pub required_area_to_mass: Option<f64>,
    /// The design's differential J2 drift of the deputy's mean (Omega, i, a, q, k) over the
    /// revolution (rad, rad, m, 1, 1).
    pub j2_revolution: [f64; 5],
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
    /// The sail (its A/m0 [m²/kg] and reflectivity).
    pub sail: SailLimits,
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
        let lit_or_bin = |b: usize| c.lit_parts[b].unwrap_or((b as f64 * du, (b + 1) as f64 * du));
        let cols = c
            .cols
            .iter()
            .map(|&(b, cand, g)| HorizonColumn {
                bin: b,
                attitude: cands[cand],
                change: state_change(&g, r, si, lit_or_bin(b), (b + 1) as f64 * du),
            })
            .collect();
        // The pricing bases: three Sun-cone normals whose coefficients on (S, e1, e2) are
        // independent (face-on, and 45 deg at azimuths 0 and pi/2), their single-arc
        // quadratures, and the triangular solve for the map a -> change.
        let fitted = orbit.with_fit();
        let bases = c
            .lit_parts
            .iter()
            .enumerate()
            .map(|(b, part)| {
                part.map(|(l1, l2)| {
                    let g = |cos_beta: f64, azimuth: f64| {
                        let att = Attitude::SunCone { cos_beta, azimuth };
                        arc_sensitivity_on(
                            body.mu,
                            &fitted,
                            &sun,
                            inp.pressure,
                            &sail,
                            &att,
                            l1,
                            l2,
                        )
                    };
                    let c45 = std::f64::consts::FRAC_1_SQRT_2;
                    let acc = |cb, az| cone_coefficients(inp.pressure, &sail, cb, az);
                    let (a0, a1, a2) = (acc(1.0, 0.0), acc(c45, 0.0), acc(c45, 0.5 * PI));
                    let mut g5 = [[0.0; 3]; 5];
                    let (g0, g1, g2) = (g(1.0, 0.0), g(c45, 0.0), g(c45, 0.5 * PI));
                    for e in 0..5 {
                        let b0 = g0[e] / a0[0];
                        let (b1, b2) = if a1[1] != 0.0 {
                            let b1 = (g1[e] - a1[0] * b0) / a1[1];
                            (b1, (g2[e] - a2[0] * b0 - a2[1] * b1) / a2[2])
                        } else {
                            (0.0, 0.0)
                        };
                        g5[e] = [b0, b1, b2];
                    }
                    let mut out = [[0.0; 3]; NS];
                    for j in 0..3 {
                        let gj = [g5[0][j], g5[1][j], g5[2][j], g5[3][j], g5[4][j]];
                        let x = state_change(&gj, r, si, (l1, l2), (b + 1) as f64 * du);
                        for (i, xi) in x.into_iter().enumerate() {
                            out[i][j] = xi;
                        }
                    }
                    out
                })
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
            bases,
            required_area_to_mass: required,
            j2_revolution: j2_rev,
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
        sail,
    })
}

/// The state's change [m] from a change `g` of the deputy's mean (Omega, i, a, q, k) over a
/// bin's lit part `lit` = (l1, l2) [rad] ending at the bin edge `end` [rad]: r sin(i) dOmega,
/// r di, da, r dq, r dk, and the along-track s from them at the lit part's centre (module
/// docs), for the mean orbit radius `r` [m] and sin(i) `si`.
fn state_change(g: &[f64; 5], r: f64, si: f64, lit: (f64, f64), end: f64) -> [f64; NS] {
    let uc = 0.5 * (lit.0 + lit.1);
    let x = [r * si * g[0], r * g[1], g[2], r * g[3], r * g[4]];
    let s = -1.5 * (end - uc) * g[2] - 2.0 * (x[3] * uc.sin() - x[4] * uc.cos());
    [x[0], x[1], x[2], x[3], x[4], s]
}

impl HorizonRevolution {
    /// The state's change [m] over bin `bin` from the sail (A/m0 and reflectivity of `sail`)
    /// flying the Sun-cone normal (`cos_beta`, `azimuth` [rad]) over the bin's lit part, from
    /// [`HorizonRevolution::bases`] (None: the bin is in shadow).
    pub fn change_at(
        &self,
        bin: usize,
        sail: &SailLimits,
        cos_beta: f64,
        azimuth: f64,
    ) -> Option<[f64; NS]> {
        let basis = self.bases.get(bin)?.as_ref()?;
        let a = cone_coefficients(self.pressure, sail, cos_beta, azimuth);
        Some(std::array::from_fn(|i| {
            basis[i][0] * a[0] + basis[i][1] * a[1] + basis[i][2] * a[2]
        }))
    }
}

/// Grid intervals in the tilt beta on which [`price_normal`] searches.
const PRICE_GRID: usize = 2048;

/// What [`price_normal`] found: the best normal, its value, and a bound on every normal's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Priced {
    /// cos(beta) of the best normal found.
    pub cos_beta: f64,
    /// Its azimuth [rad].
    pub azimuth: f64,
    /// Its value d . a [units of d times m/s²].
    pub value: f64,
    /// An upper bound on d . a over every normal (the grid's best plus its curvature term).
    pub bound: f64,
}

/// The largest d . a over every flat-sail normal, a the acceleration coefficients of
/// `planner::cone_coefficients` for `sail` at pressure `pressure` [N/m²] (the pricing of a
/// column generation: docs/method.md, sec. 8.6).
///
/// With D = |(d1, d2)| the azimuth's best is closed-form, (cos, sin) = -(d1, d2) / D (the
/// factor 2 rho k cb sb of (cos, sin) is at most 0), which leaves
/// f(beta) = P A/m0 (-d0 g1 + D g2), g1 = cb (1 - rho + 2 rho cb²), g2 = 2 rho cb² sb, over
/// beta in [0, `max_tilt`] (at most pi/2, every normal; the tilt from the Sun [rad]). It is
/// searched on a grid of [`PRICE_GRID`] intervals, the best point
/// refined by golden sections. The bound: |g1''| <= 1 + 5 rho and |g2''| <= 6 rho on
/// [0, pi/2], so |f''| <= M = P A/m0 (|d0| (1 + 5 rho) + 6 rho D); a maximum inside an
/// interval has f' = 0, so the nearest grid point, at most h/2 away, is within M h²/8 of it,
/// and a maximum at an end is a grid point: max f <= (the grid's best) + M h²/8.
pub fn price_normal(d: &[f64; 3], pressure: f64, sail: &SailLimits, max_tilt: f64) -> Priced {
    let rho = sail.reflectivity;
    let pa = pressure * sail.area_to_mass;
    let dd = d[1].hypot(d[2]);
    let f = |beta: f64| {
        let (sb, cb) = beta.sin_cos();
        pa * (-d[0] * cb * (1.0 - rho + 2.0 * rho * cb * cb) + dd * 2.0 * rho * cb * cb * sb)
    };
    let top = max_tilt.clamp(0.0, 0.5 * PI);
    let h = top / PRICE_GRID as f64;
    let (mut best, mut at) = (f64::NEG_INFINITY, 0.0);
    for j in 0..=PRICE_GRID {
        let beta = j as f64 * h;
        let v = f(beta);
        if v > best {
            (best, at) = (v, beta);
        }
    }
    let curvature = pa * (d[0].abs() * (1.0 + 5.0 * rho) + 6.0 * rho * dd);
    let bound = best + curvature * h * h / 8.0;
    // Golden sections on the grid point's two intervals.
    let (mut lo, mut hi) = ((at - h).max(0.0), (at + h).min(top));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..40 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(x1) >= f(x2) { hi = x2 } else { lo = x1 }
    }
    let mid = 0.5 * (lo + hi);
    if f(mid) > best {
        (best, at) = (f(mid), mid);
    }
    let azimuth = if dd > 0.0 { (-d[2]).atan2(-d[1]) } else { 0.0 };
    Priced {
        cos_beta: at.cos(),
        azimuth,
        value: best,
        bound: bound.max(best),
    }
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
    let cols: Vec<(usize, HorizonColumn)> = h
        .revolutions
        .iter()
        .enumerate()
        .flat_map(|(k, r)| r.cols.iter().map(move |c| (k, *c)))
        .collect();
    solve_box(h, &cols, axes).map(|s| s.bound)
}

/// The horizon LP's optimum on a set of columns, with Clarabel's duals.
struct BoxSolution {
    bound: BoxBound,
    /// The duals z of the rows (Clarabel's convention: A x + s = b, s in K, A' z + q = 0).
    z: Vec<f64>,
    /// The dual objective -b . z [m].
    dual: f64,
    /// The row of each (revolution, bin)'s fractions' sum, k nb + b (usize::MAX: no row).
    bin_row: Vec<usize>,
}

/// [`smallest_box`] on the columns `cols` (revolution index, column) of `h`'s revolutions.
fn solve_box(h: &Horizon, cols: &[(usize, HorizonColumn)], axes: [bool; 3]) -> Option<BoxSolution> {
    let nb = h.bins;
    let nr = h.revolutions.len();
    if nr == 0 {
        return None;
    }
    let edges = nr * nb + 1;
    let ncols = cols.len();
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
    for (col, (k, c)) in cols.iter().enumerate() {
        let e = k * nb + c.bin;
        for (i, gi) in c.change.iter().enumerate() {
            a.push(NS * e + i, nx + col, -gi);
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
    let mut bin_row = vec![usize::MAX; nr * nb];
    for (col, (k, c)) in cols.iter().enumerate() {
        let kb = k * nb + c.bin;
        if bin_row[kb] == usize::MAX {
            bin_row[kb] = a.rows;
            b.push(1.0);
            a.rows += 1;
        }
        a.push(bin_row[kb], nx + col, 1.0);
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
            let lit_bins = bin_row.iter().filter(|r| **r != usize::MAX).count();
            let on: f64 = x[nx..nx + ncols].iter().map(|v| v.max(0.0)).sum();
            let z = solver.solution.z.clone();
            let dual = -b.iter().zip(&z).map(|(bi, zi)| bi * zi).sum::<f64>();
            Some(BoxSolution {
                bound: BoxBound {
                    box_m: x[l_var],
                    t0: h.revolutions[0].t,
                    t1: h.revolutions[nr - 1].t + h.period,
                    duty: on / lit_bins.max(1) as f64,
                },
                z,
                dual,
                bin_row,
            })
        }
        _ => None,
    }
}

/// Settings of the column generation over every normal ([`smallest_box_every_normal`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Generation {
    /// Stop when the restricted LP's box less the bound over every normal is at most this
    /// [m].
    pub gap_m: f64,
    /// At most this many restricted LPs.
    pub max_rounds: usize,
    /// The largest tilt of the normal from the Sun [rad] priced: pi/2 for every normal, or
    /// the loop's tilt limit for every normal within it.
    pub max_tilt: f64,
}

impl Default for Generation {
    fn default() -> Self {
        Generation {
            gap_m: 1e-3,
            max_rounds: 60,
            max_tilt: 0.5 * PI,
        }
    }
}

/// What [`smallest_box_every_normal`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct EveryNormal {
    /// The restricted LP's optimum: a profile on the generated columns holds this box.
    pub upper: BoxBound,
    /// The smallest box [m] any profile over every normal can hold over the span is at least
    /// this (the Lagrangian bound of the last round's duals, priced over every normal).
    pub lower_m: f64,
    /// Per round: (restricted box [m], bound over every normal [m], columns added).
    pub rounds: Vec<(f64, f64, usize)>,
    /// The columns at the end (revolution index, column).
    pub cols: Vec<(usize, HorizonColumn)>,
}

/// The smallest box over every flat-sail normal in every bin, first order as
/// [`smallest_box`], by column generation (docs/method.md, sec. 8.6): from `seed`'s columns
/// (revolution index into `h`, column; plus each lit bin's face-on normal) the restricted LP
/// is solved, and for every lit bin of every revolution its duals price the column of
/// every normal ([`price_normal`] on the bin's [`HorizonRevolution::bases`]): a normal
/// whose column has a positive reduced cost joins, and the LP is solved again. Raising each
/// bin's dual by its largest reduced cost (bounded over every normal) makes the duals
/// feasible for the LP over every normal, so the dual objective less those raises is a lower
/// bound on that LP (weak duality; Chvatal, *Linear Programming*, ch. 13, and Boyd &
/// Vandenberghe, ch. 5), valid to the solver's tolerance. It stops when that bound is within
/// `generation.gap_m` of the restricted box, when no column joins, or after `generation.max_rounds`.
/// None when Clarabel stops without an answer.
pub fn smallest_box_every_normal(
    h: &Horizon,
    axes: [bool; 3],
    seed: &[(usize, HorizonColumn)],
    generation: &Generation,
) -> Option<EveryNormal> {
    let nb = h.bins;
    let sail = &h.sail;
    let mut cols: Vec<(usize, HorizonColumn)> = seed
        .iter()
        .filter(|(k, _)| *k < h.revolutions.len())
        .copied()
        .collect();
    let mut have = vec![false; h.revolutions.len() * nb];
    cols.iter().for_each(|(k, c)| have[k * nb + c.bin] = true);
    for (k, rev) in h.revolutions.iter().enumerate() {
        for b in 0..nb {
            if have[k * nb + b] {
                continue;
            }
            if let Some(change) = rev.change_at(b, sail, 1.0, 0.0) {
                cols.push((
                    k,
                    HorizonColumn {
                        bin: b,
                        attitude: Attitude::SunCone {
                            cos_beta: 1.0,
                            azimuth: 0.0,
                        },
                        change,
                    },
                ));
            }
        }
    }
    let mut rounds = Vec::new();
    loop {
        let sol = solve_box(h, &cols, axes)?;
        let mut raise = 0.0;
        let mut added = Vec::new();
        for (k, rev) in h.revolutions.iter().enumerate() {
            for b in 0..nb {
                let Some(basis) = rev.bases[b].as_ref() else {
                    continue;
                };
                let e = k * nb + b;
                let y = &sol.z[NS * e..NS * e + NS];
                let w = match sol.bin_row[e] {
                    usize::MAX => 0.0,
                    r => sol.z[r],
                };
                let d: [f64; 3] =
                    std::array::from_fn(|j| (0..NS).map(|i| basis[i][j] * y[i]).sum());
                let p = price_normal(&d, rev.pressure, sail, generation.max_tilt);
                raise += (p.bound - w).max(0.0);
                if p.value - w > 1e-9 * (w.abs() + 1e-6) {
                    let change = rev.change_at(b, sail, p.cos_beta, p.azimuth)?;
                    added.push((
                        k,
                        HorizonColumn {
                            bin: b,
                            attitude: Attitude::SunCone {
                                cos_beta: p.cos_beta,
                                azimuth: p.azimuth,
                            },
                            change,
                        },
                    ));
                }
            }
        }
        let lower = sol.dual - raise;
        rounds.push((sol.bound.box_m, lower, added.len()));
        if sol.bound.box_m - lower <= generation.gap_m
            || added.is_empty()
            || rounds.len() >= generation.max_rounds
        {
            return Some(EveryNormal {
                upper: sol.bound,
                lower_m: lower,
                rounds,
                cols,
            });
        }
        cols.extend(added);
    }
}

/// [`required_every_normal`] stops when its bound is within this fraction of its optimum.
const REQUIRED_GAP: f64 = 1e-6;

/// The smallest A/m0 [m²/kg] with which some profile over every flat-sail normal cancels the
/// design's J2 drift over revolution `k` of `h` within [`REQUIRED_TOL_M`] on each weighted
/// element: [`HorizonRevolution::required_area_to_mass`]'s LP (docs/method.md, sec. 8.4),
/// min s subject to |W_e ((G y)_e - t_e)| <= tol, y >= 0, each bin's sum of y at most s,
/// with G the columns at A/m0 = 1 m²/kg, here solved by Clarabel and column generation from
/// the revolution's own columns, priced over every normal as in
/// [`smallest_box_every_normal`]. With each bin's dual raised by its largest reduced cost
/// delta_b, the duals divided by 1 + sum delta_b are feasible for the LP over every normal
/// (the bins' rows have no right-hand side, and s's row then still holds), so the dual
/// objective over 1 + sum delta_b bounds it from below. It stops when the bound is within
/// [`REQUIRED_GAP`] of the optimum, when no column joins, or after `generation.max_rounds`.
/// Returns (the restricted optimum, that bound, rounds) [m²/kg]; None when the revolution's own columns cannot meet the target or Clarabel
/// stops without an answer.
pub fn required_every_normal(
    h: &Horizon,
    k: usize,
    generation: &Generation,
) -> Option<(f64, f64, usize)> {
    let rev = h.revolutions.get(k)?;
    let nb = h.bins;
    let r = h.radius;
    let si = rev.deputy.inc.sin();
    let unit = SailLimits {
        area_to_mass: 1.0,
        ..h.sail
    };
    // Element changes (Omega, i, a, q, k) from the state's (module docs).
    let elements = |x: &[f64; NS]| [x[0] / (r * si), x[1] / r, x[2], x[3] / r, x[4] / r];
    let wts = crate::control::planner::weights(&rev.deputy);
    let target = rev.j2_revolution.map(|v| -v);
    let tol = REQUIRED_TOL_M;
    let mut cols: Vec<(usize, [f64; 5])> = rev
        .cols
        .iter()
        .map(|c| {
            let g = elements(&c.change);
            (c.bin, g.map(|v| v / h.sail.area_to_mass))
        })
        .collect();
    if cols.is_empty() {
        return None;
    }
    let mut rounds = 0;
    loop {
        rounds += 1;
        let n = cols.len();
        let s_var = n;
        let nv = n + 1;
        let mut a = Triplets {
            rows: 0,
            entries: Vec::with_capacity(n * 8),
        };
        let mut b = Vec::new();
        for e in 0..5 {
            for sign in [1.0, -1.0] {
                for (j, (_, g)) in cols.iter().enumerate() {
                    a.push(a.rows, j, sign * wts[e] * g[e]);
                }
                b.push(tol + sign * wts[e] * target[e]);
                a.rows += 1;
            }
        }
        for j in 0..n {
            a.push(a.rows, j, -1.0);
            b.push(0.0);
            a.rows += 1;
        }
        let mut bin_row = vec![usize::MAX; nb];
        for (j, (bin, _)) in cols.iter().enumerate() {
            if bin_row[*bin] == usize::MAX {
                bin_row[*bin] = a.rows;
                a.push(a.rows, s_var, -1.0);
                b.push(0.0);
                a.rows += 1;
            }
            a.push(bin_row[*bin], j, 1.0);
        }
        a.push(a.rows, s_var, -1.0);
        b.push(0.0);
        a.rows += 1;
        let m = a.rows;
        let a_csc = a.csc(nv);
        let p_csc = CscMatrix::new(nv, nv, vec![0; nv + 1], Vec::new(), Vec::new());
        let mut q = vec![0.0; nv];
        q[s_var] = 1.0;
        let cones = [NonnegativeConeT(m)];
        let mut builder = DefaultSettingsBuilder::default();
        builder
            .verbose(false)
            .max_iter(400)
            .tol_gap_abs(1e-11)
            .tol_gap_rel(1e-11)
            .tol_feas(1e-11);
        let settings = builder.build().ok()?;
        let mut solver = DefaultSolver::new(&p_csc, &q, &a_csc, &b, &cones, settings).ok()?;
        solver.solve();
        if !matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ) {
            return None;
        }
        let z = &solver.solution.z;
        let upper = solver.solution.x[s_var];
        let dual = -b.iter().zip(z).map(|(bi, zi)| bi * zi).sum::<f64>();
        let mu: [f64; 5] = std::array::from_fn(|e| (z[2 * e] - z[2 * e + 1]) * wts[e]);
        let mut raise = 0.0;
        let mut added = Vec::new();
        for (bin, basis) in rev.bases.iter().enumerate() {
            let Some(basis) = basis.as_ref() else {
                continue;
            };
            let w = match bin_row[bin] {
                usize::MAX => 0.0,
                row => z[row],
            };
            // d = -G5' mu, G5 the element rows of the basis.
            let d: [f64; 3] = std::array::from_fn(|j| {
                let col = std::array::from_fn(|i| basis[i][j]);
                let g = elements(&col);
                -(0..5).map(|e| mu[e] * g[e]).sum::<f64>()
            });
            let p = price_normal(&d, rev.pressure, &unit, generation.max_tilt);
            raise += (p.bound - w).max(0.0);
            if p.value - w > 1e-9 * (w.abs() + 1e-6) {
                let change = rev.change_at(bin, &unit, p.cos_beta, p.azimuth)?;
                added.push((bin, elements(&change)));
            }
        }
        let lower = dual.max(0.0) / (1.0 + raise);
        if upper - lower <= REQUIRED_GAP * upper.abs()
            || added.is_empty()
            || rounds >= generation.max_rounds
        {
            return Some((upper, lower, rounds));
        }
        cols.extend(added);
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
    Ok(bisect(max_revs, holds).map(|n| all.revolutions[0].t + n as f64 * all.period))
}

/// The largest n in [0, max_revs) with `holds(n)`, by bisection for a monotone `holds`
/// (None when `holds(max_revs)`).
fn bisect(max_revs: usize, mut holds: impl FnMut(usize) -> bool) -> Option<usize> {
    if holds(max_revs) {
        return None;
    }
    let (mut lo, mut hi) = (0usize, max_revs);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if holds(mid) { lo = mid } else { hi = mid }
    }
    Some(lo)
}

/// [`held_until`] over every flat-sail normal: the last node passage [s] up to which some
/// profile over every normal may keep the deviation within `box_m` [m], from a free state at
/// `t0` [s]. A span counts as held when the bound of [`smallest_box_every_normal`] is at most
/// `box_m`, so no profile holds past the day returned (to first order and the solver's
/// tolerance). The columns generated for one span seed the next one's LP. Also returns the
/// largest gap (restricted box less bound [m]) and the most rounds any span took.
///
/// # Errors
/// As [`revolutions`].
pub fn held_until_every_normal(
    setup: &Setup,
    settings: &MaintainSettings,
    t0: f64,
    max_revs: usize,
    box_m: f64,
    generation: &Generation,
) -> Result<(Option<f64>, f64, usize), ControlError> {
    let all = revolutions(setup, settings, t0, max_revs)?;
    let mut pool: Vec<(usize, HorizonColumn)> = Vec::new();
    let (mut gap, mut most) = (0.0f64, 0usize);
    let holds = |n: usize| {
        let span = Horizon {
            revolutions: all.revolutions[..n].to_vec(),
            ..all.clone()
        };
        let Some(r) = smallest_box_every_normal(&span, [true; 3], &pool, generation) else {
            return false;
        };
        gap = gap.max(r.upper.box_m - r.lower_m);
        most = most.max(r.rounds.len());
        let keep: Vec<(usize, HorizonColumn)> =
            pool.iter().filter(|(k, _)| *k >= n).copied().collect();
        pool = r.cols;
        pool.extend(keep);
        r.lower_m <= box_m
    };
    let held = bisect(max_revs, holds);
    Ok((
        held.map(|n| all.revolutions[0].t + n as f64 * all.period),
        gap,
        most,
    ))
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

    #[test]
    fn pricing_finds_the_best_normal_of_a_search_over_the_whole_sphere() {
        // Independent: a brute-force search over a grid of normals on the whole sphere (tilt
        // beta to pi, azimuth over a turn, so also normals facing away from the Sun), each
        // acceleration from the flat-sail force itself (sail_acceleration in the Sun-cone
        // frame), not from the closed-form azimuth of price_normal. Its best must not exceed
        // the pricing's bound, and the pricing's normal must reach it to the grid's
        // resolution.
        use crate::forces::sail_acceleration;
        let mut rnd = crate::control::test_uniform(7);
        let (pressure, s) = (4.56e-6, Vector3::new(0.0, 0.0, 1.0));
        for rho in [0.0, 0.5, 0.9, 1.0] {
            let sail = SailLimits {
                area_to_mass: 30.0,
                reflectivity: rho,
            };
            for _ in 0..6 {
                let d = [rnd(), rnd(), rnd()];
                let p = price_normal(&d, pressure, &sail, 0.5 * PI);
                let (nt, na) = (360, 360);
                let mut brute = f64::NEG_INFINITY;
                for i in 0..=nt {
                    let beta = PI * i as f64 / nt as f64;
                    for j in 0..na {
                        let az = TAU * j as f64 / na as f64;
                        // The Sun-cone frame about S = z is (x, y) here.
                        let n =
                            Vector3::new(beta.sin() * az.cos(), beta.sin() * az.sin(), beta.cos());
                        let f = sail_acceleration(pressure, 30.0, rho, &s, &n);
                        brute = brute.max(d[0] * f.z + d[1] * f.x + d[2] * f.y);
                    }
                }
                let scale = pressure * 30.0 * (d[0].abs() + d[1].abs() + d[2].abs());
                assert!(brute <= p.bound + 1e-12 * scale, "{brute} > {:?}", p);
                assert!(p.value >= brute - 2e-4 * scale, "{:?} < {brute}", p);
                // The normal found has the value found.
                let a = cone_coefficients(pressure, &sail, p.cos_beta, p.azimuth);
                let v = d[0] * a[0] + d[1] * a[1] + d[2] * a[2];
                assert!((v - p.value).abs() <= 1e-12 * scale, "{v} vs {:?}", p);
                // And the bound is tight: within the curvature term of the value.
                assert!(p.bound - p.value <= 1e-6 * scale, "{:?}", p);
            }
        }
    }
}
