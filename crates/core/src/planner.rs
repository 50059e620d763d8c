//! A sail controller for any Sun geometry (beyond the paper): for each revolution it chooses
//! the sail's profile over u so that the per-revolution change of the differential elements
//! (Omega, i, a, q, k) equals a target.
//!
//! ## Formulation
//! The orbit is cut into `bins` equal arcs of u. On each bin the sail may fly, for a fraction
//! x of the bin, one of a set of candidate normals on a cone about the Sun direction
//! ([`Attitude::SunCone`]): for a black sail only cos(beta) = 1 is useful (eq. 7: the force is
//! -P (A/m) cos(beta) S whatever the tilt direction, and a smaller cos(beta) is the same as a
//! smaller fraction), for a reflective sail (eq. 6) tilts up to `max_tilt` in `azimuths`
//! directions. The first-order averaged theory (eq. 1 with frozen elements, gamma = 1, by
//! quadrature) gives each (bin, normal) pair's change of the elements per unit fraction: the
//! columns of a sensitivity matrix G. Bins in Earth's shadow (cylindrical model at the bin's
//! middle) have no columns. The planner solves the quadratic program
//!
//! min 1/2 |W (G x - target)|² + rho sum(x)  subject to  x >= 0,  sum over a bin's normals <= 1,
//!
//! with Clarabel, W converting each element to metres of relative position (Omega: r sin i,
//! i: r, a: 3 pi, the along-track metres per revolution per metre of a; q, k: 2 r) and rho a
//! small price on sail use. The residual W (G x - target) is what the sail cannot cancel.
//!
//! ## What a black sail cannot do
//! From the averaged Gauss equations, for a black sail with the Sun at angle from the orbit
//! normal (in-plane components A, B of S, see [`SunGeometry`]): every firing changes p in
//! proportion to the in-plane components, dp ~ -(2 C p³/mu) int x (-A sin u + B cos u) du, and
//! pumps e (dq ~ -B int x (1 + cos² u) du, dk ~ A int x (1 + sin² u) du). With the Sun on the
//! normal (A = B = 0) the node moves alone, as the paper designs; off the normal, the node
//! cannot be moved without moving p, q or k. [`Plan::limits`] says so with the numbers.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, ZeroConeT,
};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

use crate::averaged::{SunGeometry, gauss_legendre, gauss_rates_first_order};
use crate::control::{Arc, ArcSchedule, Attitude};
use crate::elements::OrbitElements;
use crate::frames::osc_matrix;
use crate::perturbations::sail_acceleration;
use crate::shadow::ShadowModel;

/// The Sun direction over the planned revolution: from `start` at u = 0 to `end` at u = 2 pi,
/// interpolated linearly and normalised (the Sun moves about 0.07 deg per revolution, which
/// changes its in-plane components within a revolution as much as the node's regression).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SunPath {
    /// Unit direction at the start of the revolution.
    pub start: Vector3<f64>,
    /// Unit direction at its end.
    pub end: Vector3<f64>,
}

impl SunPath {
    /// A Sun that does not move.
    pub fn fixed(s: Vector3<f64>) -> Self {
        SunPath { start: s, end: s }
    }

    /// The unit direction at u [rad] in [0, 2 pi].
    pub fn at(&self, u: f64) -> Vector3<f64> {
        let f = u / TAU;
        (self.start * (1.0 - f) + self.end * f).normalize()
    }
}

/// Names of the controlled differential elements, in order.
pub const CHANNELS: [&str; 5] = ["raan", "inc", "a", "q", "k"];

/// Planner settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSettings {
    /// Number of equal bins of u per revolution.
    pub bins: usize,
    /// Largest tilt beta of the normal from the Sun direction [rad] (reflective sails).
    pub max_tilt: f64,
    /// Number of tilt values in (0, max_tilt] besides beta = 0 (reflective sails).
    pub tilts: usize,
    /// Number of azimuths about S for each tilt (reflective sails).
    pub azimuths: usize,
    /// Price of sail use in the objective, in metres² per unit fraction (small).
    pub usage_weight: f64,
    /// Largest change of the sail normal's direction from one revolution to the next [rad per
    /// revolution], compared arc by arc in the Sun frame (None: unlimited).
    pub max_slew: Option<f64>,
}

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            bins: 24,
            max_tilt: 60f64.to_radians(),
            tilts: 3,
            azimuths: 8,
            usage_weight: 1e-3,
            max_slew: None,
        }
    }
}

/// The sail.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SailLimits {
    /// Area-to-mass ratio A/m0 [m²/kg] (the full sail).
    pub area_to_mass: f64,
    /// Specular reflectivity eps' in [0, 1].
    pub reflectivity: f64,
}

/// One revolution's plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// The profile, as arcs in the deputy's u (one revolution, repeated).
    pub schedule: ArcSchedule,
    /// The requested per-revolution change of (Omega [rad], i [rad], a [m], q, k).
    pub target: [f64; 5],
    /// What the profile achieves, by the averaged theory.
    pub achieved: [f64; 5],
    /// achieved - target, in metres of relative position (weights W).
    pub residual_m: [f64; 5],
    /// Fraction of the revolution with the sail on.
    pub duty: f64,
    /// Mean effective area-to-mass ratio over the revolution, sum of x (A/m) cos(beta) / bins
    /// [m²/kg].
    pub mean_effective_area_to_mass: f64,
    /// Fraction of bins in shadow.
    pub shadow_fraction: f64,
    /// Why the residual is what it is, in words, when it is not negligible.
    pub limits: Vec<String>,
    /// Solver status.
    pub status: String,
}

/// Errors of [`plan`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A setting is out of range.
    #[error("planner setting `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// The QP solver failed.
    #[error("the sail planner's QP failed: {0}")]
    Solver(String),
}

pub(crate) fn candidates(settings: &PlannerSettings, reflectivity: f64) -> Vec<Attitude> {
    let mut out = vec![Attitude::SunCone {
        cos_beta: 1.0,
        azimuth: 0.0,
    }];
    if reflectivity > 0.0 {
        for t in 1..=settings.tilts {
            let beta = settings.max_tilt * t as f64 / settings.tilts as f64;
            for a in 0..settings.azimuths {
                out.push(Attitude::SunCone {
                    cos_beta: beta.cos(),
                    azimuth: TAU * a as f64 / settings.azimuths as f64,
                });
            }
        }
    }
    out
}

/// Element weights W [m per unit of each element].
pub(crate) fn weights(el: &OrbitElements) -> [f64; 5] {
    let r = el.p;
    [
        r * el.inc.sin().abs().max(0.1),
        r,
        3.0 * PI,
        2.0 * r,
        2.0 * r,
    ]
}

/// The averaged per-revolution change of (Omega, i, a, q, k) from a sail flying `attitude` at
/// full area over [u1, u2] (u from the node), for elements `el` frozen but for the node,
/// which moves at `raan_rate` [rad per rad of u] (the J2 regression), and Sun direction
/// `sun` (first order; eq. 1 with gamma = 1; a from p, q, k by
/// da = (dp + 2 a (q dq + k dk)) / (1 - e²)).
pub fn arc_sensitivity(
    mu: f64,
    el: &OrbitElements,
    raan_rate: f64,
    sun: &SunPath,
    pressure: f64,
    sail: &SailLimits,
    attitude: &Attitude,
    u1: f64,
    u2: f64,
) -> [f64; 5] {
    let (x, w) = gauss_legendre::<8>();
    let h = u2 - u1;
    let mut acc = [0.0; 5];
    for (xi, wi) in x.iter().zip(w.iter()) {
        let u = u1 + 0.5 * h * (xi + 1.0);
        // The node regresses under J2 while the sail acts: with the Sun near the normal the
        // in-plane components of S that this creates within a revolution are as large as the
        // ones the frozen geometry has (the kept design's secular p decay comes from it).
        let el_u = OrbitElements {
            raan: el.raan + raan_rate * u,
            ..*el
        };
        let m = osc_matrix(el_u.raan, el.inc, u);
        let s = sun.at(u);
        let n = attitude.normal(&s, &m);
        let f = m * sail_acceleration(pressure, sail.area_to_mass, sail.reflectivity, &s, &n);
        let r = gauss_rates_first_order(mu, &el_u, u, &f);
        for c in 0..5 {
            acc[c] += 0.5 * h * wi * r[c];
        }
    }
    let e2 = el.q * el.q + el.k * el.k;
    let a = el.p / (1.0 - e2);
    let da = (acc[2] + 2.0 * a * (el.q * acc[3] + el.k * acc[4])) / (1.0 - e2);
    [acc[0], acc[1], da, acc[3], acc[4]]
}

/// Plans one revolution for the deputy with elements `el` (its own u representation; the node
/// moving at `raan_rate` [rad per rad of u]),
/// Sun direction along `sun`, pressure `pressure` [N/m²] and shadow model `shadow` (with body
/// radius `body_radius` [m]), so that the sail changes (Omega, i, a, q, k) by `target` over
/// the revolution.
///
/// # Errors
/// [`PlanError`] for bad settings or a solver failure.
pub fn plan(
    mu: f64,
    body_radius: f64,
    el: &OrbitElements,
    raan_rate: f64,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &SailLimits,
    target: &[f64; 5],
    settings: &PlannerSettings,
) -> Result<Plan, PlanError> {
    let bad = |field, value, requirement| {
        Err(PlanError::Invalid {
            field,
            value,
            requirement,
        })
    };
    if !(4..=720).contains(&settings.bins) {
        return bad("bins", settings.bins as f64, "must be in [4, 720]");
    }
    if !(settings.max_tilt.is_finite() && (0.0..PI / 2.0).contains(&settings.max_tilt)) {
        return bad("max_tilt", settings.max_tilt, "must be in [0, pi/2) rad");
    }
    if !(sail.area_to_mass.is_finite() && sail.area_to_mass >= 0.0) {
        return bad(
            "area_to_mass",
            sail.area_to_mass,
            "must be finite and >= 0 m^2/kg",
        );
    }
    if !(0.0..=1.0).contains(&sail.reflectivity) {
        return bad("reflectivity", sail.reflectivity, "must be in [0, 1]");
    }
    if target.iter().any(|t| !t.is_finite()) {
        return bad("target", f64::NAN, "must be finite");
    }
    let cands = candidates(settings, sail.reflectivity);
    let nb = settings.bins;
    let du = TAU / nb as f64;
    let wts = weights(el);
    // Columns: (bin, candidate) for lit bins.
    let mut cols: Vec<(usize, usize, [f64; 5])> = Vec::with_capacity(nb * cands.len());
    let mut shadowed = 0usize;
    for b in 0..nb {
        let (u1, u2) = (b as f64 * du, (b + 1) as f64 * du);
        let mid = OrbitElements {
            u: 0.5 * (u1 + u2),
            ..*el
        };
        let st = mid.to_state(mu);
        let r = Vector3::new(st[0], st[1], st[2]);
        let lit = match shadow {
            ShadowModel::None => 1.0,
            model => model.illumination(
                &r,
                &(sun.at(mid.u) * crate::body::ASTRONOMICAL_UNIT),
                body_radius,
            ),
        };
        if lit < 0.5 {
            shadowed += 1;
            continue;
        }
        for (c, att) in cands.iter().enumerate() {
            let g = arc_sensitivity(mu, el, raan_rate, sun, pressure, sail, att, u1, u2);
            if g.iter().any(|x| x.abs() > 0.0) {
                cols.push((b, c, g));
            }
        }
    }
    let n = cols.len();
    let mut x = vec![0.0; n];
    let mut status = "no usable sail (no area, or the whole orbit in shadow)".to_string();
    if n > 0 && sail.area_to_mass > 0.0 {
        // Weighted least squares in its sparse form: variables (x, z) with z = W (G x - t),
        // objective 1/2 |z|² + rho sum(x); P = diag(0, I5) has rank 5, whatever the number of
        // (bin, normal) columns.
        let nv = n + 5;
        let mut colptr = vec![0usize; n + 1];
        let mut rowval = Vec::with_capacity(5);
        let mut nzval = Vec::with_capacity(5);
        for e in 0..5 {
            rowval.push(n + e);
            nzval.push(1.0);
            colptr.push(rowval.len());
        }
        let p_csc = CscMatrix::new(nv, nv, colptr, rowval, nzval);
        let mut q_vec = vec![settings.usage_weight; n];
        q_vec.extend([0.0; 5]);
        // Rows: 5 equalities W G x - z = W t; n rows -x <= 0; nb rows of per-bin sums <= 1.
        let m = 5 + n + nb;
        let mut colptr = vec![0usize];
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        for (j, (b, _, g)) in cols.iter().enumerate() {
            for e in 0..5 {
                let v = wts[e] * g[e];
                if v != 0.0 {
                    rowval.push(e);
                    nzval.push(v);
                }
            }
            rowval.push(5 + j);
            nzval.push(-1.0);
            rowval.push(5 + n + b);
            nzval.push(1.0);
            colptr.push(rowval.len());
        }
        for e in 0..5 {
            rowval.push(e);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
        let a_csc = CscMatrix::new(m, nv, colptr, rowval, nzval);
        let mut bvec: Vec<f64> = (0..5).map(|e| wts[e] * target[e]).collect();
        bvec.extend(std::iter::repeat_n(0.0, n));
        bvec.extend(std::iter::repeat_n(1.0, nb));
        let cones = [ZeroConeT(5), NonnegativeConeT(n + nb)];
        let qp_settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .max_iter(200)
            .build()
            .map_err(|e| PlanError::Solver(format!("{e:?}")))?;
        let mut solver =
            DefaultSolver::new(&p_csc, q_vec.as_slice(), &a_csc, &bvec, &cones, qp_settings)
                .map_err(|e| PlanError::Solver(format!("{e:?}")))?;
        solver.solve();
        status = format!("{:?}", solver.solution.status);
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {
                // Interior-point solutions sit a hair inside the bounds: snap fractions
                // within 1e-3 of 0 or 1 (a 1e-3 change of a bin's duty is far below what
                // the averaged theory resolves).
                x = solver.solution.x[..n]
                    .iter()
                    .map(|v| {
                        let v = v.clamp(0.0, 1.0);
                        if v < 1e-3 {
                            0.0
                        } else if v > 1.0 - 1e-3 {
                            1.0
                        } else {
                            v
                        }
                    })
                    .collect();
            }
            other => return Err(PlanError::Solver(format!("{other:?}"))),
        }
    }
    // Achieved change and the schedule.
    let mut achieved = [0.0; 5];
    for ((_, _, g), xi) in cols.iter().zip(&x) {
        for e in 0..5 {
            achieved[e] += xi * g[e];
        }
    }
    let mut arcs = Vec::new();
    let mut duty = 0.0;
    let mut eff = 0.0;
    for b in 0..nb {
        let u1 = b as f64 * du;
        // The bin's sub-arcs are centred in it: the sensitivity of a fraction x of the bin is
        // x times the whole bin's, which a centred sub-arc matches to second order in the bin
        // width (one at the bin's start would be off at first order).
        let used: f64 = cols
            .iter()
            .zip(&x)
            .filter(|((bb, _, _), _)| *bb == b)
            .map(|(_, xi)| *xi)
            .sum();
        let mut cursor = u1 + 0.5 * (1.0 - used.min(1.0)) * du;
        for ((bb, c, _), xi) in cols.iter().zip(&x) {
            if *bb != b || *xi == 0.0 {
                continue;
            }
            let len = xi * du;
            let att = cands[*c];
            if let Attitude::SunCone { cos_beta, .. } = att {
                eff += xi * sail.area_to_mass * cos_beta;
            }
            duty += xi;
            arcs.push(Arc {
                u_start: cursor,
                u_end: (cursor + len).min(u1 + du),
                area_to_mass: sail.area_to_mass,
                attitude: att,
            });
            cursor += len;
        }
    }
    let arcs = merge_arcs(arcs);
    let schedule =
        ArcSchedule::new(arcs).map_err(|e| PlanError::Solver(format!("profile: {e}")))?;
    let mut residual_m = [0.0; 5];
    for e in 0..5 {
        residual_m[e] = wts[e] * (achieved[e] - target[e]);
    }
    let limits = explain(
        el,
        &sun.at(0.0),
        sail,
        target,
        &achieved,
        &residual_m,
        &wts,
        duty / nb as f64,
        shadowed,
    );
    Ok(Plan {
        schedule,
        target: *target,
        achieved,
        residual_m,
        duty: duty / nb as f64,
        mean_effective_area_to_mass: eff / nb as f64,
        shadow_fraction: shadowed as f64 / nb as f64,
        limits,
        status,
    })
}

/// Joins consecutive arcs with the same attitude.
fn merge_arcs(arcs: Vec<Arc>) -> Vec<Arc> {
    let mut out: Vec<Arc> = Vec::with_capacity(arcs.len());
    for a in arcs {
        if let Some(last) = out.last_mut()
            && last.attitude == a.attitude
            && (a.u_start - last.u_end).abs() < 1e-12
            && last.area_to_mass == a.area_to_mass
        {
            last.u_end = a.u_end;
            continue;
        }
        out.push(a);
    }
    out
}

fn explain(
    el: &OrbitElements,
    sun_dir: &Vector3<f64>,
    sail: &SailLimits,
    target: &[f64; 5],
    achieved: &[f64; 5],
    residual_m: &[f64; 5],
    wts: &[f64; 5],
    duty: f64,
    shadowed: usize,
) -> Vec<String> {
    let mut out = Vec::new();
    let total_target: f64 = (0..5)
        .map(|e| (wts[e] * target[e]).powi(2))
        .sum::<f64>()
        .sqrt();
    let total_res: f64 = residual_m.iter().map(|r| r * r).sum::<f64>().sqrt();
    if total_res <= 0.05 * total_target.max(1e-3) {
        return out;
    }
    let g = SunGeometry::new(sun_dir, el.raan, el.inc);
    if duty > 0.95 {
        out.push(format!(
            "the sail is on {:.0}% of the revolution: A/m0 = {:.3} m^2/kg is too small for the target",
            duty * 100.0,
            sail.area_to_mass
        ));
    }
    if sail.reflectivity == 0.0 && g.a.hypot(g.b) > 1e-3 {
        out.push(format!(
            "black sail with the Sun {:.2} deg off the orbit normal: its force is always -S, so \
             moving the node (S . X2 = {:.3}) also moves p and pumps e through the in-plane \
             components A = {:.3}, B = {:.3} of S (averaged Gauss equations)",
            g.a.hypot(g.b).clamp(-1.0, 1.0).asin().to_degrees(),
            g.d,
            g.a,
            g.b
        ));
    }
    if g.d.abs() < 1e-3 {
        out.push(
            "the Sun is in the orbit plane: no normal force, the node and i cannot be moved".into(),
        );
    }
    if shadowed > 0 {
        out.push(format!(
            "{shadowed} bins of the orbit are in shadow, where the sail gives no force"
        ));
    }
    for e in 0..5 {
        if residual_m[e].abs() > 0.2 * total_res {
            out.push(format!(
                "{} misses its target by {:.3e} ({:.3} m): wanted {:.3e}, achieved {:.3e}",
                CHANNELS[e],
                achieved[e] - target[e],
                residual_m[e],
                target[e],
                achieved[e]
            ));
        }
    }
    out
}
