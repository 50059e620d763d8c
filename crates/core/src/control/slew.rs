//! The finite slew rate on the planner's side (docs/method.md, sec. 8.5): from a plan's arcs
//! (each holding one normal, nothing in between), the attitude profile a sail whose normal
//! turns at most at a given angular rate can fly, its exact first-order change of the mean
//! elements, and the plan corrected so that the flown profile, turns included, meets the
//! target.
//!
//! ## The profile
//! The revolution is a cycle of *holds*: the plan's arcs, and between them "off" holds, in
//! which the sail is edge-on to the Sun (its normal perpendicular to S, on the azimuth nearest
//! the two neighbouring normals: the projection of their sum on the plane perpendicular to
//! S). Between two holds the normal turns along the great circle at the rate limit, taking
//! angle / rate seconds, which is `angle / rate * n_u` of u with n_u the mean rate of the
//! argument of latitude. Each turn is centred on the boundary of the two holds (so that to
//! first order it delivers what the instantaneous switch would: half the force is lost
//! before the boundary and half gained after). A hold too short for the turns at both of its
//! ends is flown as a triangle centred on it: the normal turns towards the hold's pointing
//! and straight back, for the half-width whose integral of cos(beta) (a black sail's
//! effective area) matches the hold's. A turn still under way when the next is due is cut
//! there, and the next starts from where it got to. The flat sail is two-sided, so each turn
//! goes to whichever of N and -N is nearer.
//!
//! The revolution is then cut at its node: it starts with a turn from the normal the last
//! revolution ended with to the pointing the cycle holds (or turns towards) at u = 0, and
//! flies the turns in order, each starting where the cycle places it or when the previous
//! one ends, whichever is later; the last one may be cut at u = 2 pi (the next revolution
//! carries on from there). A turn that crosses edge-on (where the force has a kink) is split
//! there, so that the integrator restarts at the kink.
//!
//! ## The correction
//! The plan's linear model knows nothing of the turns, so the flown profile's exact change
//! (quadrature of the first-order Gauss rates along the turning normal, shadow included) is
//! compared with the target and the target corrected by [`STEP`] of the difference,
//! re-planned up to [`PASSES`] times, keeping the profile nearest the target (the profile's
//! change does not follow the target one for one, and a full step diverged). Its exact change is the plan's
//! `achieved`, so the loop's observer predicts with the turns' force included.

use nalgebra::{Matrix3, Vector3};
use std::f64::consts::TAU;

use crate::control::maintain::osculating_u;
use crate::control::planner::{
    OrbitPath, Plan, PlanError, PlanLimit, PlanWarm, PlannerSettings, SHORTFALL_M, SailLimits,
    ShortfallCause, SunPath, plan_on_warm, weights,
};
use crate::environment::body::{ASTRONOMICAL_UNIT, Body};
use crate::environment::shadow::ShadowModel;
use crate::forces::attitude::{Arc, Attitude, Pointing, SlewPiece, SlewedSchedule, sun_cone_frame};
use crate::forces::sail_acceleration;
use crate::orbit::frames::osc_matrix;
use crate::theory::averaged::{gauss_legendre, gauss_rates_first_order};

/// Fraction of the rate limit the planner plans its turns at. The profile is laid out in the
/// mean argument of latitude at its mean rate, while the flown normal turns uniformly in the
/// osculating u, whose rate differs from the mean by J2's short-period terms and the
/// eccentricity (a few 1e-3 for the shipped orbits) and the held normals follow the Sun
/// (1e-5 deg/s): planning at 99% keeps the flown rate under the limit.
pub const RATE_MARGIN: f64 = 0.99;

/// Most plans per revolution: the first and four corrected ones.
pub const PASSES: usize = 5;

/// The fraction of each revolution's miss the next pass corrects the target by.
pub const STEP: f64 = 0.5;

/// The slew limit and what the profile starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlewLimit {
    /// Largest angular rate of the normal [rad/s] (> 0).
    pub rate: f64,
    /// Mean rate of the argument of latitude [rad/s].
    pub u_rate: f64,
    /// The normal (ECI) at the start of the revolution, where the last one ended (None: the
    /// sail starts at the attitude the profile wants at u = 0).
    pub start: Option<Vector3<f64>>,
}

impl SlewLimit {
    /// The u-length [rad] of a turn through `angle` [rad] at the planned rate.
    pub fn turn_length(&self, angle: f64) -> f64 {
        self.u_rate * angle / (RATE_MARGIN * self.rate)
    }
}

/// One hold of the cycle: its start in u [rad] (the first's may be negative: it wraps through
/// the node), its area-to-mass ratio [m²/kg] and its attitude (None: off, edge-on).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Hold {
    start: f64,
    area_to_mass: f64,
    attitude: Option<Attitude>,
}

fn unit_normal(a: &Attitude, s: &Vector3<f64>) -> Vector3<f64> {
    a.normal(s, &Matrix3::identity())
}

/// The angle between two attitudes of the two-sided sail (N and -N alike) [rad].
fn line_angle(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.dot(b).abs().clamp(0.0, 1.0).acos()
}

/// The edge-on attitude nearest the unit normals `a` and `b` for Sun direction `s`: the
/// projection of a + b (b turned to a's side) on the plane perpendicular to S, or the cone
/// frame's azimuth 0 when that projection vanishes (both along S: every edge-on normal is
/// 90 deg away).
fn edge_on_between(a: &Vector3<f64>, b: &Vector3<f64>, s: &Vector3<f64>) -> Attitude {
    let b = if a.dot(b) < 0.0 { -*b } else { *b };
    let m = a + b;
    let e = m - s * m.dot(s);
    let (e1, e2) = sun_cone_frame(s);
    let azimuth = if e.norm() > 1e-9 {
        e.dot(&e2).atan2(e.dot(&e1))
    } else {
        0.0
    };
    Attitude::SunCone {
        cos_beta: 0.0,
        azimuth,
    }
}

/// The cycle of holds of the arcs `arcs` (one revolution, u in [0, 2 pi), an arc may run past
/// 2 pi), with gaps as off holds.
fn cycle(arcs: &[Arc], area_to_mass: f64) -> Vec<(f64, f64, f64, Option<Attitude>)> {
    let mut parts: Vec<(f64, f64, f64, Option<Attitude>)> = Vec::new();
    for a in arcs.iter().filter(|a| a.area_to_mass > 0.0) {
        let att = Some(a.attitude);
        if a.u_end > TAU {
            parts.push((a.u_start, TAU, a.area_to_mass, att));
            parts.push((0.0, a.u_end - TAU, a.area_to_mass, att));
        } else {
            parts.push((a.u_start, a.u_end, a.area_to_mass, att));
        }
    }
    parts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out: Vec<(f64, f64, f64, Option<Attitude>)> = Vec::new();
    let mut cursor = 0.0;
    for (s, e, am, att) in parts {
        let s = s.max(cursor);
        if e <= s {
            continue;
        }
        if s > cursor + 1e-12 {
            out.push((cursor, s, area_to_mass, None));
        }
        out.push((s, e, am, att));
        cursor = e;
    }
    if cursor < TAU - 1e-12 || out.is_empty() {
        out.push((cursor, TAU, area_to_mass, None));
    }
    out
}

/// Merges neighbours with the same attitude (the cycle's last and first included).
fn merge(holds: &mut Vec<Hold>) {
    let mut k = 0;
    while holds.len() > 1 && k < holds.len() {
        let next = (k + 1) % holds.len();
        if holds[k].attitude == holds[next].attitude
            && holds[k].area_to_mass == holds[next].area_to_mass
        {
            if next == 0 {
                // The last hold runs into the first: the first starts earlier.
                holds[0].start = holds[k].start - TAU;
            }
            holds.remove(if next == 0 { k } else { next });
            if next == 0 {
                break;
            }
        } else {
            k += 1;
        }
    }
}

/// The length of hold `k` of the cycle [rad].
fn hold_length(holds: &[Hold], k: usize) -> f64 {
    let m = holds.len();
    if m == 1 {
        return TAU;
    }
    let end = if k + 1 < m {
        holds[k + 1].start
    } else {
        holds[0].start + TAU
    };
    end - holds[k].start
}

/// The unit normal of each hold for Sun direction `s`; off holds edge-on, nearest their
/// neighbours (or `start` for a cycle that is all off).
fn hold_normals(holds: &[Hold], s: &Vector3<f64>, start: Option<Vector3<f64>>) -> Vec<Attitude> {
    let m = holds.len();
    let on: Vec<Option<Vector3<f64>>> = holds
        .iter()
        .map(|h| h.attitude.map(|a| unit_normal(&a, s)))
        .collect();
    (0..m)
        .map(|k| match holds[k].attitude {
            Some(a) => a,
            None => {
                let prev = on[(k + m - 1) % m];
                let next = on[(k + 1) % m];
                let fallback = start.unwrap_or(*s);
                edge_on_between(
                    &prev.or(next).unwrap_or(fallback),
                    &next.or(prev).unwrap_or(fallback),
                    s,
                )
            }
        })
        .collect()
}

/// The flown pieces of one revolution (u from the node in the planner's mean u [rad]) for
/// the arcs `arcs`, sail area-to-mass ratio `area_to_mass` [m²/kg] (the off holds' and the
/// turns'), Sun direction `s` and slew limit `limit`, with the normal the revolution ends
/// with. The attitudes must depend on the Sun only ([`Attitude::SunCone`], as the planner's).
pub fn profile(
    arcs: &[Arc],
    area_to_mass: f64,
    s: &Vector3<f64>,
    limit: &SlewLimit,
) -> (Vec<SlewPiece>, Vector3<f64>) {
    let mut holds: Vec<Hold> = cycle(arcs, area_to_mass)
        .into_iter()
        .map(|(start, _, am, attitude)| Hold {
            start,
            area_to_mass: am,
            attitude,
        })
        .collect();
    merge(&mut holds);
    let m = holds.len();
    let atts = hold_normals(&holds, s, limit.start);
    let pointing: Vec<Pointing> = atts.iter().map(|a| Pointing::of(*a)).collect();
    let normals: Vec<Vector3<f64>> = atts.iter().map(|a| unit_normal(a, s)).collect();
    // Where each turn into hold k starts (unwrapped, in the cycle's order): centred on the
    // hold's start; into a hold too short for its two turns, the triangle centred on it
    // (in from its centre minus the half-width, out from its centre).
    let mut windows: Vec<f64> = Vec::with_capacity(m);
    let mut turns: Vec<(f64, usize)> = Vec::new();
    let mut at_zero = 0usize;
    if m > 1 {
        let len: Vec<f64> = (0..m)
            .map(|k| limit.turn_length(line_angle(&normals[(k + m - 1) % m], &normals[k])))
            .collect();
        let omega_u = RATE_MARGIN * limit.rate / limit.u_rate;
        let short: Vec<bool> = (0..m)
            .map(|k| 0.5 * (len[k] + len[(k + 1) % m]) > hold_length(&holds, k))
            .collect();
        for k in 0..m {
            let l = hold_length(&holds, k);
            windows.push(if short[k] {
                holds[k].start + 0.5 * l - triangle_half_width(l, omega_u).min(len[k])
            } else {
                holds[k].start - 0.5 * len[k]
            });
        }
        for k in 0..m {
            if short[k] {
                let centre = holds[k].start + 0.5 * hold_length(&holds, k);
                let next = (k + 1) % m;
                let c = if next == 0 { centre - TAU } else { centre };
                windows[next] = windows[next].max(c);
            }
        }
        // In the cycle's order: no turn starts before the one into the hold before it.
        for _ in 0..2 {
            for k in 0..m {
                let prev = if k == 0 {
                    windows[m - 1] - TAU
                } else {
                    windows[k - 1]
                };
                windows[k] = windows[k].max(prev);
            }
        }
        for k in 0..m {
            let next = if k + 1 == m {
                windows[0] + TAU
            } else {
                windows[k + 1]
            };
            turns.push((windows[k].rem_euclid(TAU), k));
            if (-windows[k]).rem_euclid(TAU) < next - windows[k] {
                at_zero = k;
            }
        }
        turns.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    let area_of = |k: usize| {
        if holds[k].attitude.is_some() {
            holds[k].area_to_mass
        } else {
            area_to_mass
        }
    };
    let mut pieces: Vec<SlewPiece> = Vec::new();
    let mut cur = limit.start.unwrap_or(normals[at_zero]);
    let mut cursor = 0.0;
    let mut hold_area = area_of(at_zero);
    let events: Vec<(f64, usize)> = std::iter::once((0.0, at_zero))
        .chain(turns.iter().copied())
        .collect();
    for (i, &(start, k)) in events.iter().enumerate() {
        if cursor >= TAU {
            break;
        }
        let target = if cur.dot(&normals[k]) < 0.0 {
            Pointing {
                sign: -1.0,
                ..pointing[k]
            }
        } else {
            pointing[k]
        };
        let tn = normals[k] * target.sign;
        let angle = cur.dot(&tn).clamp(-1.0, 1.0).acos();
        let t0 = start.max(cursor).min(TAU);
        // A turn runs until it is done or the next one is due.
        let stop = events.get(i + 1).map_or(TAU, |e| e.0).max(t0).min(TAU);
        if angle < 1e-9 || stop <= t0 {
            hold_area = if angle < 1e-9 { area_of(k) } else { hold_area };
            continue;
        }
        if t0 > cursor {
            pieces.push(SlewPiece::hold(
                cursor,
                t0,
                hold_area,
                Pointing::of_normal(&cur, s),
            ));
        }
        let len = limit.turn_length(angle);
        let from = Pointing::of_normal(&cur, s);
        let u_end = (t0 + len).min(stop);
        let f_end = ((u_end - t0) / len).min(1.0);
        push_turn(&mut pieces, t0, u_end, area_to_mass, from, target, f_end, s);
        cur = if f_end < 1.0 {
            pieces
                .last()
                .expect("pushed")
                .normal_at(u_end, s, &Matrix3::identity())
        } else {
            tn
        };
        cursor = u_end;
        hold_area = if f_end < 1.0 {
            area_to_mass
        } else {
            area_of(k)
        };
    }
    if cursor < TAU {
        pieces.push(SlewPiece::hold(
            cursor,
            TAU,
            hold_area,
            Pointing::of_normal(&cur, s),
        ));
    }
    (pieces, cur)
}

/// The half-width [rad of u] of the triangle (a turn from edge-on towards the Sun and
/// straight back, at `omega_u` rad of angle per rad of u) whose integral of cos(beta), the
/// black sail's effective area, equals that of a hold of length `l` facing the Sun:
/// 2 (1 - cos(omega_u tau)) / omega_u = l; a quarter turn when even that falls short.
fn triangle_half_width(l: f64, omega_u: f64) -> f64 {
    (1.0 - 0.5 * l * omega_u).max(0.0).acos() / omega_u
}

/// Pushes the turn from `from` to `to` over [u0, u1) reaching fraction `f_end`, split where
/// the normal crosses edge-on (the force's kink) for Sun direction `s`.
#[expect(
    clippy::too_many_arguments,
    reason = "one turn: its span, area, ends, reach and the Sun"
)]
fn push_turn(
    pieces: &mut Vec<SlewPiece>,
    u0: f64,
    u1: f64,
    area_to_mass: f64,
    from: Pointing,
    to: Pointing,
    f_end: f64,
    s: &Vector3<f64>,
) {
    let id = Matrix3::identity();
    let (a, b) = (from.normal(s, &id), to.normal(s, &id));
    let theta = a.dot(&b).clamp(-1.0, 1.0).acos();
    let (ca, cb) = (a.dot(s), b.dot(s));
    let piece = |u_start, u_end, f_start, f_end| SlewPiece {
        u_start,
        u_end,
        area_to_mass,
        from,
        to,
        f_start,
        f_end,
    };
    // sin((1 - f) theta) ca + sin(f theta) cb = 0: f theta = atan2(sin(theta) ca, cos(theta) ca - cb).
    if ca * cb < 0.0 && theta > 1e-9 {
        let fc = (theta.sin() * ca).atan2(theta.cos() * ca - cb) / theta;
        if fc > 0.0 && fc < f_end {
            let uc = u0 + (u1 - u0) * fc / f_end;
            if uc > u0 && uc < u1 {
                pieces.push(piece(u0, uc, 0.0, fc));
                pieces.push(piece(uc, u1, fc, f_end));
                return;
            }
        }
    }
    pieces.push(piece(u0, u1, 0.0, f_end));
}

/// The first-order change of the mean (Omega, i, a, q, k) over one revolution from the sail
/// flying `pieces` (mean u) along `orbit`, with the Sun along `sun`, pressure `pressure`
/// [N/m²], reflectivity `reflectivity`, and no force where `shadow` says the deputy is dark
/// (half-lit or more counts as lit; the shadow edges are located by bisection). Each piece
/// is cut into spans of at most 2 pi / 48 and integrated with 8-point Gauss-Legendre.
#[expect(
    clippy::too_many_arguments,
    reason = "the physics of one revolution: orbit, Sun, pressure, shadow, sail and profile"
)]
pub fn change(
    mu: f64,
    body_radius: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    reflectivity: f64,
    pieces: &[SlewPiece],
) -> [f64; 5] {
    let lit = |u: f64| {
        if shadow == ShadowModel::None {
            return true;
        }
        let st = orbit.at(u).to_state(mu);
        let r = Vector3::new(st[0], st[1], st[2]);
        shadow.illumination(&r, &(sun.at(u) * ASTRONOMICAL_UNIT), body_radius) >= 0.5
    };
    let (x, w) = gauss_legendre::<8>();
    let mut acc = [0.0; 5];
    for p in pieces.iter().filter(|p| p.area_to_mass > 0.0) {
        if !p.is_turn()
            && matches!(p.to.attitude, Attitude::SunCone { cos_beta, .. } if cos_beta == 0.0)
        {
            continue; // edge-on: no force
        }
        let n_spans = ((p.u_end - p.u_start) / (TAU / 48.0)).ceil().max(1.0) as usize;
        let h = (p.u_end - p.u_start) / n_spans as f64;
        for j in 0..n_spans {
            let (a, b) = (p.u_start + j as f64 * h, p.u_start + (j + 1) as f64 * h);
            let (la, lb) = (lit(a), lit(b));
            let mut spans = [(a, b, la); 2];
            let mut n = 1;
            if la != lb {
                let (mut lo, mut hi) = (a, b);
                for _ in 0..40 {
                    let mid = 0.5 * (lo + hi);
                    if lit(mid) == la {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                spans = [(a, lo, la), (lo, b, lb)];
                n = 2;
            }
            for &(s0, s1, is_lit) in &spans[..n] {
                if !is_lit || s1 <= s0 {
                    continue;
                }
                for (xj, wj) in x.iter().zip(w) {
                    let u = s0 + 0.5 * (s1 - s0) * (xj + 1.0);
                    let el = orbit.at(u);
                    let m = osc_matrix(el.raan, el.inc, el.u);
                    let sd = sun.at(u);
                    let nrm = p.normal_at(u, &sd, &m);
                    let f =
                        m * sail_acceleration(pressure, p.area_to_mass, reflectivity, &sd, &nrm);
                    let r = gauss_rates_first_order(mu, &el, el.u, &f);
                    let e2 = el.q * el.q + el.k * el.k;
                    let sma = el.p / (1.0 - e2);
                    let da = (r[2] + 2.0 * sma * (el.q * r[3] + el.k * r[4])) / (1.0 - e2);
                    let hw = 0.5 * (s1 - s0) * wj;
                    for (c, v) in [r[0], r[1], da, r[3], r[4]].into_iter().enumerate() {
                        acc[c] += hw * v;
                    }
                }
            }
        }
    }
    acc
}

/// A plan flown at a finite slew rate: the plan (its `achieved` the flown profile's exact
/// change, turns included), the profile in the osculating u the integration switches on, and
/// the normal (ECI) the revolution ends with.
#[derive(Debug, Clone, PartialEq)]
pub struct SlewedPlan {
    /// The plan.
    pub plan: Plan,
    /// The profile to fly, u from the osculating node [rad].
    pub schedule: SlewedSchedule,
    /// The profile's pieces in the planner's mean u.
    pub mean_pieces: Vec<SlewPiece>,
}

/// [`plan_on`] for a sail whose normal turns at most at `limit.rate`: plans, lays out the
/// turns ([`profile`]), and corrects the target by the flown profile's exact change
/// ([`change`]), up to [`PASSES`] plans, keeping the profile nearest the target. `body` and
/// `mean` (the deputy's mean elements at the node) move the profile to osculating u; `warm`
/// starts the plans' solvers ([`PlanWarm`]).
///
/// # Errors
/// As [`plan_on`]; [`PlanError::Profile`] if the profile is not one.
#[expect(
    clippy::too_many_arguments,
    reason = "plan_on's inputs plus the slew limit and the body"
)]
pub fn plan_slewed(
    body: &Body,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &SailLimits,
    target: &[f64; 5],
    settings: &PlannerSettings,
    limit: &SlewLimit,
    warm: &mut PlanWarm,
) -> Result<SlewedPlan, PlanError> {
    let wts = weights(&orbit.mean);
    let s0 = sun.at(0.0);
    let mut goal = *target;
    let mut best: Option<(f64, Plan, Vec<SlewPiece>, [f64; 5])> = None;
    for _ in 0..PASSES {
        let p = plan_on_warm(
            body.mu,
            body.radius,
            orbit,
            sun,
            pressure,
            shadow,
            sail,
            &goal,
            settings,
            warm,
        )?;
        let (pieces, _) = profile(p.schedule.arcs(), sail.area_to_mass, &s0, limit);
        let exact = change(
            body.mu,
            body.radius,
            orbit,
            sun,
            pressure,
            shadow,
            sail.reflectivity,
            &pieces,
        );
        let off: [f64; 5] = std::array::from_fn(|e| wts[e] * (exact[e] - target[e]));
        let miss = off.iter().map(|r| r * r).sum::<f64>().sqrt();
        if best.as_ref().is_none_or(|b| miss < b.0) {
            best = Some((miss, p, pieces, exact));
        }
        if off.iter().all(|r| r.abs() < 1e-3) {
            break;
        }
        for e in 0..5 {
            goal[e] += STEP * (target[e] - exact[e]);
        }
    }
    let (miss, mut plan, pieces, exact) = best.expect("at least one pass");
    plan.target = *target;
    plan.achieved = exact;
    plan.residual_m = std::array::from_fn(|e| wts[e] * (exact[e] - target[e]));
    if miss > SHORTFALL_M {
        let mut named = false;
        for l in &mut plan.limits {
            if let PlanLimit::Shortfall { miss_m, .. } = l {
                *miss_m = miss;
                named = true;
            }
        }
        if !named {
            plan.limits.push(PlanLimit::Shortfall {
                miss_m: miss,
                cause: ShortfallCause::SlewLimit,
                duty: plan.duty,
                lit_fraction: 1.0 - plan.shadow_fraction,
                at_max_tilt: 0.0,
                required_area_to_mass: plan.required_area_to_mass,
            });
        }
    }
    let schedule = osculating_profile(body, &orbit.mean, &pieces)?;
    Ok(SlewedPlan {
        plan,
        schedule,
        mean_pieces: pieces,
    })
}

/// The pieces (mean u from the mean node) moved to the osculating u the integration switches
/// on ([`osculating_u`]), the first starting at 0 and the last ending at 2 pi.
///
/// # Errors
/// [`PlanError::Profile`] if the moved pieces are not a profile.
pub fn osculating_profile(
    body: &Body,
    mean: &crate::orbit::elements::OrbitElements,
    pieces: &[SlewPiece],
) -> Result<SlewedSchedule, PlanError> {
    // The map moves the node itself by J2's short-period term: it is taken out linearly
    // over the revolution, so that the profile still starts at the osculating node and ends
    // at the next (the edges move by about 1e-3 rad, as the arcs' do).
    let (o0, o1) = (
        osculating_u(body, mean, 0.0),
        osculating_u(body, mean, TAU) - TAU,
    );
    let n = pieces.len();
    let mut edges: Vec<f64> = Vec::with_capacity(n + 1);
    edges.push(0.0);
    for p in &pieces[..n.saturating_sub(1)] {
        let x = p.u_end / TAU;
        let e = osculating_u(body, mean, p.u_end) - o0 * (1.0 - x) - o1 * x;
        let last = *edges.last().expect("non-empty");
        edges.push(e.clamp(last + 1e-12, TAU - 1e-12));
    }
    edges.push(TAU);
    let moved = pieces
        .iter()
        .enumerate()
        .map(|(j, p)| SlewPiece {
            u_start: edges[j],
            u_end: edges[j + 1],
            ..*p
        })
        .collect();
    Ok(SlewedSchedule::new(moved)?)
}

/// One revolution's plan for the closed loop: [`plan_on`] when `rate` is 0 (the normal jumps
/// at the arc edges; `slewed` is left None), else [`plan_slewed`] at `rate` [rad/s] with the
/// argument of latitude's mean rate `u_rate` [rad/s], starting from where the last flown
/// profile `slewed` ended (replaced by this revolution's). `warm` carries the planner's solver
/// state from one revolution to the next ([`PlanWarm`]).
///
/// # Errors
/// As [`plan_slewed`].
#[expect(
    clippy::too_many_arguments,
    reason = "plan_on's inputs plus the slew rate and the last profile"
)]
pub fn plan_revolution(
    body: &Body,
    rate: f64,
    u_rate: f64,
    slewed: &mut Option<SlewedSchedule>,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &SailLimits,
    target: &[f64; 5],
    settings: &PlannerSettings,
    warm: &mut PlanWarm,
) -> Result<Plan, PlanError> {
    if rate <= 0.0 {
        return plan_on_warm(
            body.mu,
            body.radius,
            orbit,
            sun,
            pressure,
            shadow,
            sail,
            target,
            settings,
            warm,
        );
    }
    let s0 = sun.at(0.0);
    let start = slewed
        .as_ref()
        .and_then(|p| p.pieces().last())
        .map(|last| last.normal_at(TAU, &s0, &Matrix3::identity()));
    let limit = SlewLimit {
        rate,
        u_rate,
        start,
    };
    let sp = plan_slewed(
        body, orbit, sun, pressure, shadow, sail, target, settings, &limit, warm,
    )?;
    *slewed = Some(sp.schedule);
    Ok(sp.plan)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cone(cos_beta: f64, azimuth: f64) -> Attitude {
        Attitude::SunCone { cos_beta, azimuth }
    }

    fn arc(u_start: f64, u_end: f64, attitude: Attitude) -> Arc {
        Arc {
            u_start,
            u_end,
            area_to_mass: 30.0,
            attitude,
        }
    }

    /// Checks that the pieces tile the revolution, join without a jump and turn no faster
    /// than the limit (angle over the piece's time at the mean rate of u).
    fn check(pieces: &[SlewPiece], s: &Vector3<f64>, limit: &SlewLimit) {
        let id = Matrix3::identity();
        assert_eq!(pieces[0].u_start, 0.0);
        assert!((pieces.last().unwrap().u_end - TAU).abs() < 1e-12);
        if let Some(n0) = limit.start {
            let a = pieces[0].normal_at(0.0, s, &id);
            assert!((a - n0).norm() < 1e-7, "start {a} vs {n0}");
        }
        for w in pieces.windows(2) {
            assert!((w[0].u_end - w[1].u_start).abs() < 1e-12);
            let a = w[0].normal_at(w[0].u_end, s, &id);
            let b = w[1].normal_at(w[1].u_start, s, &id);
            assert!(
                (a - b).norm() < 1e-7,
                "jump {} at {}: {w:?}",
                (a - b).norm(),
                w[0].u_end
            );
        }
        for p in pieces {
            let dt = (p.u_end - p.u_start) / limit.u_rate;
            let rate = p.turn_angle(s) / dt;
            assert!(
                rate <= limit.rate * (1.0 + 1e-9),
                "{rate} > {}: {p:?}",
                limit.rate
            );
        }
    }

    #[test]
    fn profiles_join_and_keep_the_rate() {
        let s = Vector3::new(0.3, -0.5, 0.8).normalize();
        let limit = SlewLimit {
            rate: 0.05f64.to_radians(),
            u_rate: TAU / 6300.0,
            start: None,
        };
        let cases: Vec<Vec<Arc>> = vec![
            vec![arc(0.0, PI, cone(1.0, 0.0))],
            vec![
                arc(1.0, 2.0, cone(1.0, 0.0)),
                arc(2.0, 2.01, cone(0.94, 1.5)),
                arc(2.5, 2.6, cone(1.0, 0.0)),
            ],
            vec![
                arc(5.5, 7.0, cone(0.5, 4.7)),
                arc(3.0, 4.0, cone(0.94, 0.0)),
            ],
            vec![
                arc(0.0, 0.52, cone(0.94, 4.7)),
                arc(0.52, 0.55, cone(1.0, 0.0)),
                arc(0.55, 0.78, cone(0.94, 4.7)),
                arc(0.78, 1.9, cone(1.0, 0.0)),
                arc(1.9, 2.35, cone(0.94, 3.9)),
                arc(2.35, 2.8, cone(0.94, 4.7)),
                arc(2.8, 3.4, cone(0.77, 4.7)),
                arc(3.4, 3.66, cone(0.5, 4.7)),
                arc(3.66, 4.19, cone(0.5, 5.5)),
                arc(4.25, 4.39, cone(0.5, 5.5)),
                arc(5.5, 5.76, cone(0.5, 4.7)),
                arc(5.76, 6.02, cone(0.77, 4.7)),
                arc(6.02, TAU, cone(0.94, 4.7)),
            ],
        ];
        for arcs in &cases {
            let (p1, end) = profile(arcs, 30.0, &s, &limit);
            check(&p1, &s, &limit);
            let next = SlewLimit {
                start: Some(end),
                ..limit
            };
            let (p2, _) = profile(arcs, 30.0, &s, &next);
            check(&p2, &s, &next);
        }
    }

    use std::f64::consts::PI;
}
