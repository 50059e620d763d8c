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
use std::f64::consts::{PI, TAU};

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
use crate::orbit::mean::MeanRates;
use crate::theory::averaged::{gauss_legendre, gauss_rates_first_order};

/// Fraction of the rate limit the planner plans its turns at, and the most any laid-out piece
/// may turn at ([`keeps_rate`]), in the mean argument of latitude at its largest rate over
/// the revolution ([`SlewLimit::u_rate`]), against the limit less the Sun-relative normals'
/// own motion ([`plan_revolution`]). Those two bounds make the flown time of a piece at least
/// its planned time and add the held normals' following of the Sun, so the margin is left for
/// what the first-order theory of the timing does not model: the first-order map to the
/// osculating u the profile is flown in (its error is of order J2², about 1e-6 of a
/// revolution) and the sail's own push on the orbit (1e-7 of the rate). See docs/method.md,
/// sec. 8.5.
pub const RATE_MARGIN: f64 = 0.99;

/// Most plans per revolution: the first and four corrected ones.
pub const PASSES: usize = 5;

/// The fraction of each revolution's miss the next pass corrects the target by.
pub const STEP: f64 = 0.5;

/// The share of its along-track lag's change (from none) that the first revolution's plan
/// makes up by its change of a (docs/method.md, sec. 8.5). A profile's lag recurs every
/// revolution, so it is held by a standing offset of a, -lag / (3 pi); the first pulse is
/// flown twice before a new one takes over (from the node in its own revolution, and again,
/// as the revolution that hands over, over most of the next one), so each flight sets up half
/// of that offset. Counting the whole change in the first plan raised a twice over and left
/// 50 m along-track within a quarter of a day on the dawn-dusk SSO at 0.05 deg/s.
pub const FIRST_LAG_SHARE: f64 = 0.5;

/// The slew limit and what the profile starts from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlewLimit {
    /// Largest angular rate of the normal relative to the Sun-cone frame its pointings are
    /// given in [rad/s] (> 0): the sail's limit less what the frame's own motion with the Sun
    /// adds ([`plan_revolution`]).
    pub rate: f64,
    /// The largest rate of the mean argument of latitude over the revolution [rad/s]: the
    /// turns are timed at it, so that a turn laid out in u lasts at least its planned time
    /// wherever it falls ([`fastest_u_rate`]).
    pub u_rate: f64,
    /// The normal (ECI) at the start of the revolution, where the last one ended (None: the
    /// sail starts at the attitude the profile wants at u = 0).
    pub start: Option<Vector3<f64>>,
    /// The last revolution's pulse, if it flew one: the first guess of this one's.
    pub pulse: Option<Pulse>,
    /// The along-track lag [m] of the last revolution's profile ([`change_and_lag`]; 0 for
    /// none).
    pub lag: f64,
}

impl SlewLimit {
    /// The rate [rad/s] the turns are planned at and no laid-out piece may exceed:
    /// [`RATE_MARGIN`] of the limit.
    pub fn planned_rate(&self) -> f64 {
        RATE_MARGIN * self.rate
    }

    /// The u-length [rad] of a turn through `angle` [rad] at the planned rate.
    pub fn turn_length(&self, angle: f64) -> f64 {
        self.u_rate * angle / self.planned_rate()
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
        let omega_u = limit.planned_rate() / limit.u_rate;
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

/// [`change_and_lag`]'s change alone: the first-order change of the mean (Omega, i, a, q, k)
/// over one revolution from the sail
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
    change_and_lag(
        mu,
        body_radius,
        orbit,
        sun,
        pressure,
        shadow,
        reflectivity,
        pieces,
    )
    .0
}

/// The first-order change of the mean (Omega, i, a, q, k) over one revolution from the sail
/// flying `pieces`, as [`change`], and the along-track lag [m] the profile's path gives at
/// the next node beyond what a uniform change over the revolution would: with x(u) the
/// change of (p, q, k) so far, the time to the next node moves by int (r²/h) (1.5 x_p / p -
/// 2 cos(u) x_q - 2 sin(u) x_k) du (circular orbit), times the speed, less the part of the
/// net change spread uniformly (1.5 pi Delta p and 2 p Delta k). Turns that push in the
/// plane and then push back leave the net change small but the lag large.
#[expect(
    clippy::too_many_arguments,
    reason = "the physics of one revolution: orbit, Sun, pressure, shadow, sail and profile"
)]
pub fn change_and_lag(
    mu: f64,
    body_radius: f64,
    orbit: &OrbitPath,
    sun: &SunPath,
    pressure: f64,
    shadow: ShadowModel,
    reflectivity: f64,
    pieces: &[SlewPiece],
) -> ([f64; 5], f64) {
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
    let mut lag = 0.0;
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
                    // The lag's weights G(u) = int from u to 2 pi of the sensitivity of
                    // v dt/du to p, q and k (circular orbit): 1.5 (2 pi - u), 2 p sin(u),
                    // 2 p (1 - cos(u)).
                    lag += hw
                        * (1.5 * (TAU - u) * r[2]
                            + 2.0 * el.p * (u.sin() * r[3] + (1.0 - u.cos()) * r[4]));
                }
            }
        }
    }
    // The part of the net change a uniform profile would give: int of the weights times
    // u / 2 pi.
    let p0 = orbit.at(0.0).p;
    lag -= 1.5 * PI * acc_p(&acc, orbit) + 2.0 * p0 * acc[4];
    (acc, lag)
}

/// The net change of p [m] from that of (Omega, i, a, q, k) on a near-circular orbit: p = a
/// (1 - e²), so dp = da to first order in e.
fn acc_p(acc: &[f64; 5], _orbit: &OrbitPath) -> f64 {
    acc[2]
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
    /// The pulse flown, when the pulse met the target better than the plan's own arcs.
    pub pulse: Option<Pulse>,
    /// The profile's along-track lag [m] ([`change_and_lag`]).
    pub lag: f64,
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
    let mut fit = PulseFit {
        body,
        orbit,
        sun,
        pressure,
        shadow,
        sail,
        max_tilt: if sail.reflectivity > 0.0 {
            settings.max_tilt
        } else {
            0.0
        },
        limit,
        target,
        wts,
        lag_share: 1.0,
    };
    // The plan's own arcs flown with their turns, the target corrected by half the miss.
    let mut goal = *target;
    let mut best: Option<(f64, Plan, Flown)> = None;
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
        let (exact, lag) = change_and_lag(
            body.mu,
            body.radius,
            orbit,
            sun,
            pressure,
            shadow,
            sail.reflectivity,
            &pieces,
        );
        let off = fit.residual(&exact, lag);
        let miss = norm2(&off).sqrt();
        if best.as_ref().is_none_or(|b| miss < b.0) {
            best = Some((miss, p, (pieces, exact, lag)));
        }
        if off.iter().all(|r| r.abs() < 1e-3) {
            break;
        }
        for e in 0..5 {
            goal[e] -= STEP * off[e] / wts[e];
        }
    }
    let (mut miss, mut plan, (mut pieces, mut exact, mut lag)) = best.expect("at least one pass");
    // The pulse, fitted on the change of its own periodic cycle, flown after the last
    // revolution's pulse has run its course (`handover`).
    let periodic = SlewLimit {
        start: None,
        ..*limit
    };
    let fit_p = PulseFit {
        limit: &periodic,
        ..fit
    };
    // A revolution that starts inside the last pulse (its turn in begun before the node)
    // flies that pulse on until it is edge-on, and hands over to the new one there
    // ([`handover`]). The new pulse is fitted to this revolution's target on its own
    // periodic cycle, which is what it gives from the next revolution on; what the last
    // pulse, flown on from the node, leaves of this revolution's target is not made up here
    // but measured and fed back by the loop. Making it up (fitting the new pulse to 2 T - C,
    // C the last pulse's change flown on) leaves a mode that alternates from one revolution
    // to the next undamped: a pulse that gives T + x is followed by one fitted to T - x,
    // then T + x again, and every plan meets its own target while the mode, unseen by the
    // plans, grows (docs/method.md, sec. 8.5).
    let carried = limit
        .start
        .filter(|n0| n0.dot(&s0).abs() > CARRY_ON_MIN)
        .zip(limit.pulse);
    let mut fit_p = fit_p;
    let (mut fitted, mut pp, mut pe, mut plag) = fit_pulse(&fit_p, limit.pulse);
    // The first revolution (the sail starts at the profile's own attitude, with no pulse
    // before it) whose pulse runs through the node is flown twice: refitted with
    // [`FIRST_LAG_SHARE`] of its lag's change.
    let id = Matrix3::identity();
    if limit.start.is_none()
        && limit.pulse.is_none()
        && pp[0].normal_at(0.0, &s0, &id).dot(&s0).abs() > CARRY_ON_MIN
    {
        fit.lag_share = FIRST_LAG_SHARE;
        fit_p.lag_share = FIRST_LAG_SHARE;
        (fitted, pp, pe, plag) = fit_pulse(&fit_p, Some(fitted));
        miss = norm2(&fit.residual(&exact, lag)).sqrt();
    }
    let (pulse, pp, pe, plag, planned_residual) = match carried {
        Some((n0, old)) => {
            match handover(
                &old,
                &fitted,
                &n0,
                sail.area_to_mass,
                &s0,
                fit.max_tilt,
                limit,
            ) {
                Some(h) => {
                    let (ex, lg) = change_and_lag(
                        body.mu,
                        body.radius,
                        orbit,
                        sun,
                        pressure,
                        shadow,
                        sail.reflectivity,
                        &h,
                    );
                    (fitted, h, ex, lg, fit_p.residual(&pe, plag))
                }
                // No room for the hand-over: the last pulse flown on for one more
                // revolution.
                None => {
                    let (pc, ex, lg) = fit.fly(&old);
                    (old, pc, ex, lg, fit.residual(&ex, lg))
                }
            }
        }
        // From where another profile ended, or edge-on: the turn into the cycle first.
        None if limit.start.is_some() => {
            let (pc, ex, lg) = fit.fly(&fitted);
            (fitted, pc, ex, lg, fit.residual(&ex, lg))
        }
        None => (fitted, pp, pe, plag, fit.residual(&pe, plag)),
    };
    // Where that profile turns faster than the limit somewhere (a hand-over whose pieces
    // do not keep the rate), the pulses flown on from where the revolution starts, turning
    // into their cycles at the rate (the new one's, and the last one's when the revolution
    // starts inside it): the better of those that keep the rate. The plan's own arcs with
    // their turns, which are otherwise the fall-back, miss by tens to hundreds of metres.
    let (pulse, pp, pe, plag, planned_residual) = if keeps_rate(&pp, &s0, limit) {
        (pulse, pp, pe, plag, planned_residual)
    } else {
        let mut alt = vec![fitted];
        alt.extend(carried.map(|(_, old)| old));
        alt.into_iter()
            .map(|q| {
                let (pc, ex, lg) = fit.fly(&q);
                let r = fit.residual(&ex, lg);
                (q, pc, ex, lg, r)
            })
            .filter(|c| keeps_rate(&c.1, &s0, limit))
            .min_by(|x, y| norm2(&x.4).total_cmp(&norm2(&y.4)))
            .unwrap_or((pulse, pp, pe, plag, planned_residual))
    };
    let pm = norm2(&planned_residual).sqrt();
    let mut flown_pulse = None;
    if pm < miss && keeps_rate(&pp, &s0, limit) {
        flown_pulse = Some(pulse);
        let (_, arcs) = pulse_pieces(&pulse, sail.area_to_mass, &s0, fit.max_tilt, limit);
        plan.schedule = crate::forces::attitude::ArcSchedule::new(arcs).unwrap_or_default();
        (miss, pieces, exact, lag) = (pm, pp, pe, plag);
        plan.slew = pieces.iter().map(|q| q.turn_angle(&s0)).sum();
        let (mut duty, mut eff) = (0.0, 0.0);
        for q in &pieces {
            let c = q
                .normal_at(0.5 * (q.u_start + q.u_end), &s0, &id)
                .dot(&s0)
                .abs();
            if c > 1e-9 {
                duty += (q.u_end - q.u_start) / TAU;
                eff += (q.u_end - q.u_start) / TAU * q.area_to_mass * c;
            }
        }
        plan.duty = duty;
        plan.mean_effective_area_to_mass = eff;
    }
    plan.target = *target;
    plan.achieved = exact;
    plan.residual_m = if flown_pulse.is_some() {
        planned_residual
    } else {
        fit.residual(&exact, lag)
    };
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
        pulse: flown_pulse,
        lag,
    })
}

/// The pulse: over part of the revolution the sail's normal turns from edge-on through
/// attitudes near the Sun direction to edge-on on the far side, and stays edge-on the rest
/// of the time. With the cone frame's azimuths psi1 = psi - delta and psi2 = psi + delta
/// and e(phi) = cos(phi) e1 + sin(phi) e2, the normal turns at the rate limit from
/// -e(psi1) to N1 = cos(theta1) S + sin(theta1) e(psi1), holds N1 over w1 of u, turns to
/// N2 = cos(theta2) S + sin(theta2) e(psi2) (the turn centred on uc), holds N2 over w2,
/// turns on to +e(psi2), and, edge-on and so without force, turns back to the line of
/// e(psi1). The holds' tilts may lean off the turns' plane by alpha (their azimuths
/// psi1 + alpha and psi2 + alpha), so that the turns pass the Sun direction at a distance.
/// Its eight numbers: (uc, w1, w2 [rad of u], theta1, theta2, psi, delta, alpha [rad]).
pub type Pulse = [f64; 8];

/// The pulse's pieces over one revolution (mean u from the node [rad]) for the sail's
/// area-to-mass ratio `area_to_mass` [m²/kg], Sun direction `s`, tilts clamped to
/// `max_tilt` [rad], and slew limit `limit`: the cycle laid out in u, cut at the node, and,
/// when the last revolution ended elsewhere, begun with a turn from there to the point of
/// the cycle it reaches at the rate limit. Returns the pieces and the two holds as arcs.
fn pulse_pieces(
    p: &Pulse,
    area_to_mass: f64,
    s: &Vector3<f64>,
    max_tilt: f64,
    limit: &SlewLimit,
) -> (Vec<SlewPiece>, Vec<Arc>) {
    let [uc, w1, w2, th1, th2, psi, delta, alpha] = *p;
    let (e1, e2) = sun_cone_frame(s);
    let (psi1, psi2) = (psi - delta, psi + delta);
    let ax = |phi: f64| e1 * phi.cos() + e2 * phi.sin();
    let th1 = th1.clamp(-max_tilt, max_tilt);
    let th2 = th2.clamp(-max_tilt, max_tilt);
    let n1 = s * th1.cos() + ax(psi1 + alpha) * th1.sin();
    let n2 = s * th2.cos() + ax(psi2 + alpha) * th2.sin();
    let (start, end) = (-ax(psi1), ax(psi2));
    let ang = |a: &Vector3<f64>, b: &Vector3<f64>| a.dot(b).clamp(-1.0, 1.0).acos();
    let l_in = limit.turn_length(ang(&start, &n1));
    let l_mid = limit.turn_length(ang(&n1, &n2));
    let l_out = limit.turn_length(ang(&n2, &end));
    // Back to the line of e(psi1), the nearer of its two normals.
    let back = if end.dot(&start) >= 0.0 {
        start
    } else {
        -start
    };
    let l_back = limit.turn_length(ang(&end, &back));
    let room = (TAU - 1e-3 - l_in - l_mid - l_out - l_back).max(2e-4);
    let mut w1 = w1.clamp(1e-4, room);
    let mut w2 = w2.clamp(1e-4, room);
    if w1 + w2 > room {
        let k = room / (w1 + w2);
        w1 *= k;
        w2 *= k;
    }
    // The cycle, unwrapped from the start of the turn in: (start, end, from, to).
    type Part = (f64, f64, Vector3<f64>, Vector3<f64>);
    let c0 = uc - 0.5 * l_mid - w1 - l_in;
    let mut parts: Vec<Part> = Vec::with_capacity(7);
    let mut u = c0;
    for (len, a, b) in [
        (l_in, start, n1),
        (w1, n1, n1),
        (l_mid, n1, n2),
        (w2, n2, n2),
        (l_out, n2, end),
        (l_back, end, back),
    ] {
        parts.push((u, u + len, a, b));
        u += len;
    }
    parts.push((u, c0 + TAU, back, back));
    // Shifted so that the cycle runs over [c, c + 2 pi) with c in (-2 pi, 0].
    let shift = (-c0 / TAU).floor() * TAU + TAU;
    let shift = if c0 + shift > 0.0 { shift - TAU } else { shift };
    let cyc: Vec<Part> = parts
        .iter()
        .map(|&(a, b, x, y)| (a + shift, b + shift, x, y))
        .collect();
    let along = |a: f64, b: f64, x: &Vector3<f64>, y: &Vector3<f64>, w: f64| {
        if b > a && x != y {
            crate::forces::attitude::great_circle(x, y, ((w - a) / (b - a)).clamp(0.0, 1.0))
        } else {
            *y
        }
    };
    // The cycle's normal at u in [0, 2 pi].
    let normal_at = |u: f64| {
        let w = if u < cyc[0].0 { u + TAU } else { u };
        let w = if w >= cyc[0].0 + TAU { w - TAU } else { w };
        cyc.iter()
            .find(|(a, b, _, _)| w >= *a && w <= *b)
            .map_or(back, |(a, b, x, y)| along(*a, *b, x, y, w))
    };
    let mut pieces: Vec<SlewPiece> = Vec::new();
    // The transition from where the last revolution ended.
    let mut u0 = 0.0;
    if let Some(n0) = limit.start {
        // The first t at which a turn at the planned rate from n0 reaches the cycle: the
        // smallest root of turn_length(angle(n0, N(t))) - t, bracketed by a scan and
        // bisected (the cycle's normal moves too, so a fixed point may not converge).
        let gap = |t: f64| limit.turn_length(line_angle(&n0, &normal_at(t))) - t;
        // A start within 1e-6 rad of the cycle (rounding of the Sun-relative pointings, far
        // below any attitude control's resolution) joins the cycle at once: a turn that
        // short would be timed below the precision of the angle itself.
        let mut t = 0.0;
        if line_angle(&n0, &normal_at(0.0)) > 1e-6 && gap(0.0) > 1e-12 {
            let (mut lo, mut hi) = (0.0, TAU - 1e-3);
            let mut u = 0.0;
            while u < TAU - 1e-3 {
                let v = (u + 0.02).min(TAU - 1e-3);
                if gap(v) <= 0.0 {
                    (lo, hi) = (u, v);
                    break;
                }
                u = v;
            }
            for _ in 0..50 {
                let mid = 0.5 * (lo + hi);
                if gap(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            t = hi;
        }
        if t > 1e-9 {
            let goal = normal_at(t);
            let goal = if n0.dot(&goal) < 0.0 { -goal } else { goal };
            push_turn(
                &mut pieces,
                0.0,
                t,
                area_to_mass,
                Pointing::of_normal(&n0, s),
                Pointing::of_normal(&goal, s),
                1.0,
                s,
            );
            u0 = t;
        }
    }
    // The cycle's parts over [u0, 2 pi): those past 0, then those shifted by 2 pi.
    let mut segs: Vec<Part> = Vec::new();
    for &(a, b, x, y) in &cyc {
        for off in [0.0, TAU] {
            let (a, b) = (a + off, b + off);
            let (lo, hi) = (a.max(u0), b.min(TAU));
            if hi > lo + 1e-12 {
                segs.push((lo, hi, along(a, b, &x, &y, lo), along(a, b, &x, &y, hi)));
            }
        }
    }
    segs.sort_by(|p, q| p.0.total_cmp(&q.0));
    for (a, b, x, y) in segs {
        if (x - y).norm() < 1e-12 {
            pieces.push(SlewPiece::hold(
                a,
                b,
                area_to_mass,
                Pointing::of_normal(&x, s),
            ));
        } else {
            pieces.push(SlewPiece {
                u_start: a,
                u_end: b,
                area_to_mass,
                from: Pointing::of_normal(&x, s),
                to: Pointing::of_normal(&y, s),
                f_start: 0.0,
                f_end: 1.0,
            });
        }
    }
    // Lined up exactly (the transition ends at the cycle's point there).
    for k in 1..pieces.len() {
        pieces[k].u_start = pieces[k - 1].u_end;
    }
    if let Some(last) = pieces.last_mut() {
        last.u_end = TAU;
    }
    let holds = [
        (w1, th1, psi1 + alpha, uc - 0.5 * l_mid - w1),
        (w2, th2, psi2 + alpha, uc + 0.5 * l_mid),
    ]
    .into_iter()
    .map(|(w, th, phi, a)| {
        let a = a.rem_euclid(TAU);
        Arc {
            u_start: a,
            u_end: a + w,
            area_to_mass,
            attitude: Attitude::SunCone {
                cos_beta: th.abs().cos(),
                azimuth: if th >= 0.0 { phi } else { phi + PI },
            },
        }
    })
    .collect();
    (pieces, holds)
}

/// |N . S| above which the normal a revolution starts from is inside the last pulse (not
/// edge-on), so that the revolution flies that pulse on and hands over ([`handover`]).
const CARRY_ON_MIN: f64 = 1e-6;

/// The flown pieces of a revolution that starts at `n0` on the way through the last
/// revolution's pulse `old` and hands over to `new`: `old`'s cycle (from `n0`) until its turn
/// out ends edge-on, a turn edge-on (no force) to the line `new` starts its turn in from,
/// held until `new`'s periodic cycle begins that turn, and `new`'s cycle from there to 2 pi.
/// None when there is no room for the turn between the two or a cycle is not laid out so.
fn handover(
    old: &Pulse,
    new: &Pulse,
    n0: &Vector3<f64>,
    area_to_mass: f64,
    s: &Vector3<f64>,
    max_tilt: f64,
    limit: &SlewLimit,
) -> Option<Vec<SlewPiece>> {
    let id = Matrix3::identity();
    let edge = |n: &Vector3<f64>| n.dot(s).abs() < 1e-9;
    let from_n0 = SlewLimit {
        start: Some(*n0),
        ..*limit
    };
    let (op, _) = pulse_pieces(old, area_to_mass, s, max_tilt, &from_n0);
    let ue = op.iter().position(|q| {
        !edge(&q.normal_at(q.u_start, s, &id)) && edge(&q.normal_at(q.u_end, s, &id))
    })?;
    let periodic = SlewLimit {
        start: None,
        ..*limit
    };
    let (np, _) = pulse_pieces(new, area_to_mass, s, max_tilt, &periodic);
    let un = np.iter().rposition(|q| {
        edge(&q.normal_at(q.u_start, s, &id)) && !edge(&q.normal_at(q.u_end, s, &id))
    })?;
    let (u_e, u_n) = (op[ue].u_end, np[un].u_start);
    let a = op[ue].normal_at(u_e, s, &id);
    let b0 = np[un].normal_at(u_n, s, &id);
    let flip = a.dot(&b0) < 0.0;
    let b = if flip { -b0 } else { b0 };
    let l_t = limit.turn_length(line_angle(&a, &b));
    if u_e + l_t > u_n {
        return None;
    }
    let mut pieces: Vec<SlewPiece> = op[..=ue].to_vec();
    if l_t > 1e-12 {
        pieces.push(SlewPiece {
            u_start: u_e,
            u_end: u_e + l_t,
            area_to_mass,
            from: Pointing::of_normal(&a, s),
            to: Pointing::of_normal(&b, s),
            f_start: 0.0,
            f_end: 1.0,
        });
    }
    if u_n > u_e + l_t + 1e-12 {
        pieces.push(SlewPiece::hold(
            u_e + l_t,
            u_n,
            area_to_mass,
            Pointing::of_normal(&b, s),
        ));
    }
    for q in &np[un..] {
        let mut q = *q;
        if flip {
            q.from.sign = -q.from.sign;
            q.to.sign = -q.to.sign;
        }
        pieces.push(q);
    }
    for k in 1..pieces.len() {
        pieces[k].u_start = pieces[k - 1].u_end;
    }
    if let Some(last) = pieces.last_mut() {
        last.u_end = TAU;
    }
    Some(pieces)
}

/// The revolution's problem for [`fit_pulse`]: the physics of [`change`] and the target.
struct PulseFit<'a> {
    body: &'a Body,
    orbit: &'a OrbitPath<'a>,
    sun: &'a SunPath,
    pressure: f64,
    shadow: ShadowModel,
    sail: &'a SailLimits,
    max_tilt: f64,
    limit: &'a SlewLimit,
    target: &'a [f64; 5],
    wts: [f64; 5],
    /// The share of the lag's change counted in the a row: [`FIRST_LAG_SHARE`] in the first
    /// revolution, else 1.
    lag_share: f64,
}

impl PulseFit<'_> {
    /// The flown pieces of pulse `p`, their exact change and along-track lag [m].
    fn fly(&self, p: &Pulse) -> (Vec<SlewPiece>, [f64; 5], f64) {
        let s0 = self.sun.at(0.0);
        let (pieces, _) = pulse_pieces(p, self.sail.area_to_mass, &s0, self.max_tilt, self.limit);
        let (exact, lag) = change_and_lag(
            self.body.mu,
            self.body.radius,
            self.orbit,
            self.sun,
            self.pressure,
            self.shadow,
            self.sail.reflectivity,
            &pieces,
        );
        (pieces, exact, lag)
    }

    /// The weighted residual [m] of an exact change and lag: in a, the along-track
    /// equivalent, 3 pi times the miss in a plus the change of the lag from the last
    /// revolution's (a lag that stays the same is held by a standing offset of a, which
    /// the along-track loop keeps; one that changes drifts the formation as a miss in a
    /// does).
    fn residual(&self, exact: &[f64; 5], lag: f64) -> [f64; 5] {
        let mut r: [f64; 5] = std::array::from_fn(|e| self.wts[e] * (exact[e] - self.target[e]));
        r[2] += self.lag_share * (lag - self.limit.lag);
        r
    }
}

/// Whether every piece of `pieces` (mean u) turns no faster than the planned rate
/// ([`SlewLimit::planned_rate`]) with u at `limit.u_rate`, for Sun direction `s` (within
/// 1e-9 of it, the rounding of the lay-out).
///
/// The planned rate, not the limit: a pulse whose turns do not fit its cycle has the turn
/// in squeezed into what the cycle leaves it (`pulse_pieces`), and the fit, which accepts
/// only pulses that pass this check, then ends on the check's boundary. Checked at the limit,
/// that left such a piece at the limit itself in the mean u, and the flown one 4e-4 over it
/// (the dawn-dusk SSO at 0.05 deg/s, day 198.8: 0.0500217 deg/s, where the time per radian of
/// u was 4e-4 short of the mean rate's).
fn keeps_rate(pieces: &[SlewPiece], s: &Vector3<f64>, limit: &SlewLimit) -> bool {
    pieces.iter().all(|q| {
        let dt = (q.u_end - q.u_start) / limit.u_rate;
        q.turn_angle(s) <= limit.planned_rate() * dt * (1.0 + 1e-9)
    })
}

/// A flown profile: its pieces, exact change and along-track lag [m].
type Flown = (Vec<SlewPiece>, [f64; 5], f64);

fn norm2(r: &[f64]) -> f64 {
    r.iter().map(|x| x * x).sum()
}

/// The pulse whose flown change, turns included, is nearest the target (weighted least
/// squares, Levenberg-Marquardt on forward-difference derivatives of [`change`]; Nocedal &
/// Wright, *Numerical Optimization*, sec. 10.3), from the best of a scan of pulse centres
/// and `guess` (the last revolution's pulse), with its pieces and exact change.
fn fit_pulse(fit: &PulseFit, guess: Option<Pulse>) -> (Pulse, Vec<SlewPiece>, [f64; 5], f64) {
    let s0 = fit.sun.at(0.0);
    let (e1, e2) = sun_cone_frame(&s0);
    let mt = fit.max_tilt;
    // The search runs on z = (uc, x1, x2, y1, y2, psi, delta, alpha) with w = x² and theta = max_tilt
    // sin(y): no bounds.
    let to_pulse = |z: &Pulse| -> Pulse {
        [
            z[0],
            z[1] * z[1],
            z[2] * z[2],
            mt * z[3].sin(),
            mt * z[4].sin(),
            z[5],
            z[6],
            z[7],
        ]
    };
    let of_pulse = |p: &Pulse| -> Pulse {
        let y = |th: f64| {
            if mt > 0.0 {
                (th / mt).clamp(-1.0, 1.0).asin()
            } else {
                0.0
            }
        };
        [
            p[0],
            p[1].max(0.0).sqrt(),
            p[2].max(0.0).sqrt(),
            y(p[3]),
            y(p[4]),
            p[5],
            p[6],
            p[7],
        ]
    };
    // Starting pulses: centred every 45 deg, holds facing the Sun of two widths, the turns'
    // axis along the velocity at the centre (the turns' in-plane pushes, opposite and half a
    // revolution apart, then cancel in a, q and k to first order); and the last
    // revolution's pulse.
    let mut starts: Vec<Pulse> = Vec::with_capacity(41);
    for k in 0..8 {
        let uc = k as f64 * PI / 4.0;
        let st = fit.orbit.at(uc).to_state(fit.body.mu);
        let v = Vector3::new(st[3], st[4], st[5]).normalize();
        let psi = v.dot(&e2).atan2(v.dot(&e1));
        for w in [0.3, 0.65] {
            starts.push([uc, w, w, 0.0, 0.0, psi, 0.0, 0.0]);
        }
        // Leaning off the turns' plane: a weaker push across the plane.
        starts.push([uc, 0.1, 0.1, 0.5, 0.5, psi, 0.0, 0.5 * PI]);
        // And with the turns' axes split (SPLIT).
        for d in [-SPLIT, SPLIT] {
            starts.push([uc, 0.0, 0.0, 0.5, 0.5, psi, d, 0.5 * PI]);
        }
    }
    starts.extend(guess);
    // Only pulses whose cycle fits the revolution at the rate limit are candidates: where
    // the turns a pulse asks for take longer than a revolution, its laid-out pieces overlap
    // and turn faster than the limit, and their computed change is not one a sail can fly
    // (a start that fits is preferred to any that does not).
    let fits = |pieces: &[SlewPiece]| keeps_rate(pieces, &s0, fit.limit);
    let mut best: Option<(bool, f64, Pulse, Flown)> = None;
    for p in starts {
        let (pieces, exact, lag) = fit.fly(&p);
        let ok = fits(&pieces);
        let c = norm2(&fit.residual(&exact, lag));
        if best.as_ref().is_none_or(|b| (ok, -c) > (b.0, -b.1)) {
            best = Some((ok, c, of_pulse(&p), (pieces, exact, lag)));
        }
    }
    let (_, mut cost, mut z, (mut pieces, mut exact, mut lag)) = best.expect("starts");
    let mut lambda = 1e-3;
    let h = 1e-4;
    for _ in 0..LM_ITERATIONS {
        if cost < LM_TOL_M * LM_TOL_M {
            break;
        }
        let r = fit.residual(&exact, lag);
        let mut jac = nalgebra::SMatrix::<f64, 5, 8>::zeros();
        for j in 0..8 {
            let mut q = z;
            q[j] += h;
            let (_, ex, lq) = fit.fly(&to_pulse(&q));
            let rq = fit.residual(&ex, lq);
            for e in 0..5 {
                jac[(e, j)] = (rq[e] - r[e]) / h;
            }
        }
        let rv = nalgebra::SVector::<f64, 5>::from(r);
        let jtj = jac.transpose() * jac;
        let g = jac.transpose() * rv;
        let scale = (0..8).map(|d| jtj[(d, d)]).fold(0.0, f64::max).max(1e-12);
        let mut improved = false;
        for _ in 0..8 {
            let mut a = jtj;
            for d in 0..8 {
                a[(d, d)] += lambda * (jtj[(d, d)] + 1e-6 * scale);
            }
            let Some(delta) = a.cholesky().map(|c| c.solve(&(-g))) else {
                lambda *= 10.0;
                continue;
            };
            let mut q = z;
            for j in 0..8 {
                q[j] += delta[j].clamp(-0.5, 0.5);
            }
            let (pq, ex, lq) = fit.fly(&to_pulse(&q));
            let cq = norm2(&fit.residual(&ex, lq));
            if cq < cost && fits(&pq) {
                (cost, z, pieces, exact, lag) = (cq, q, pq, ex, lq);
                lambda = (lambda / 5.0).max(1e-9);
                improved = true;
                break;
            }
            lambda *= 5.0;
        }
        if !improved {
            break;
        }
    }
    (to_pulse(&z), pieces, exact, lag)
}

/// Half the angle [rad] between the turns' axes of [`fit_pulse`]'s split starting pulses.
const SPLIT: f64 = 0.9;

/// Most Levenberg-Marquardt iterations of [`fit_pulse`].
const LM_ITERATIONS: usize = 60;

/// The weighted miss [m] at which [`fit_pulse`] stops.
const LM_TOL_M: f64 = 1e-3;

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

/// The largest rate [rad/s] of the mean argument of latitude over a revolution of the mean
/// orbit `mean` whose mean rate is `u_rate` [rad/s]: u = omega + f, with omega at its secular
/// rate and the true anomaly's rate df/dt = dM/dt (1 + e cos f)² / (1 - e²)^(3/2) (Kepler's
/// second law), largest at perigee: omega' + M' (1 + e)² / (1 - e²)^(3/2) (M' including the
/// mean motion; first-order secular J2 rates, [`MeanRates`]). The planner's turns timed at this
/// rate last at least their planned time wherever they fall; at e = 0 it is `u_rate` itself.
/// On the dawn-dusk SSO (mean e about 5e-4) it is 1e-3 above the mean rate, the part of the
/// flown time per radian of u the mean rate misses.
fn fastest_u_rate(body: &Body, mean: &crate::orbit::elements::OrbitElements, u_rate: f64) -> f64 {
    let e = mean.e();
    let g = (1.0 + e).powi(2) / (1.0 - e * e).powf(1.5);
    u_rate + MeanRates::of(body, mean).mean_anomaly * (g - 1.0)
}

/// A bound [rad/s] on the angular rate at which a Sun-relative normal ([`Attitude::SunCone`]:
/// fixed cos(beta) and azimuth in the cone frame (e1, e2) of [`sun_cone_frame`]) moves with the
/// Sun over the revolution of `sun`, for the argument of latitude's rate `u_rate` [rad/s]. With
/// N = cos(beta) S + sin(beta) (cos(phi) e1 + sin(phi) e2), e1 = Z x S / |Z x S| and
/// e2 = S x e1: |de1| <= |dS| / |Z x S| and |de2| <= |dS| + |de1|, so |dN| <= sqrt(2) |dS|
/// (1 + 1 / |Z x S|); |dS|/dt is the Sun's sweep over the revolution over its period
/// 2 pi / u_rate. About 3 times the Sun's 2e-7 rad/s for the real Sun (|Z x S| >= cos 23.5 deg),
/// 7e-4 of a 0.05 deg/s limit.
fn sun_frame_rate(sun: &SunPath, u_rate: f64) -> f64 {
    let sweep = sun
        .start
        .cross(&sun.end)
        .norm()
        .atan2(sun.start.dot(&sun.end));
    if sweep == 0.0 {
        return 0.0;
    }
    // |Z x S| for a unit S; near the pole the frame turns as fast as it likes (no bound).
    let zs = |s: &Vector3<f64>| s.x.hypot(s.y);
    let zs_min = zs(&sun.start).min(zs(&sun.end));
    if zs_min < 1e-6 {
        return f64::INFINITY;
    }
    std::f64::consts::SQRT_2 * sweep * u_rate / TAU * (1.0 + 1.0 / zs_min)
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
    // The turns timed at the fastest the mean u runs, against the limit less what the Sun's
    // motion adds to the Sun-relative normals: a piece laid out within the planned rate is
    // then flown within the limit (docs/method.md, sec. 8.5). (A limit below twice that
    // bound, some 1e-4 deg/s for the real Sun, is planned at half the limit, without the
    // guarantee: the sail could not even follow the Sun.)
    let limit = SlewLimit {
        rate: rate - sun_frame_rate(sun, u_rate).min(0.5 * rate),
        u_rate: fastest_u_rate(body, &orbit.mean, u_rate),
        start,
        pulse: slewed.as_ref().and_then(SlewedSchedule::pulse),
        lag: slewed.as_ref().map_or(0.0, SlewedSchedule::lag),
    };
    let sp = plan_slewed(
        body, orbit, sun, pressure, shadow, sail, target, settings, &limit, warm,
    )?;
    *slewed = Some(sp.schedule.with_plan(sp.pulse, sp.lag));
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
    fn a_pulse_whose_turn_in_is_squeezed_is_not_one_the_fit_may_fly() {
        // The pulse the fit ended on at day 198.8 of the dawn-dusk SSO year at 0.05 deg/s
        // (8 m^2/kg mirror, tilts to 80 deg), as recorded then: its eight numbers, the Sun and
        // the mean rate of u. Its turns do not fit its cycle, so the turn in is squeezed into
        // what the cycle leaves it. Measured here on its laid-out pieces, independently of
        // the lay-out (the angle between each piece's end normals over its time at the rate
        // of u), that piece turns at the limit itself, 1% above the planned rate: the old
        // check, at the limit, let the fit end there, and the flown piece then turned at
        // 0.0500217 deg/s. Every other piece turns at the planned rate (the lay-out's).
        let pulse = [
            1.6944894814741867,
            0.0,
            0.0,
            0.6743687839334477,
            0.2844445612879911,
            -2.9336512758979922,
            -0.8798363322259289,
            1.0300214877573919,
        ];
        let s = Vector3::new(
            -0.9807038664831942,
            -0.17936698348807015,
            -0.07776510463764374,
        )
        .normalize();
        let limit = SlewLimit {
            rate: 0.05f64.to_radians(),
            u_rate: 9.924731151461645e-4,
            start: None,
            pulse: None,
            lag: 0.0,
        };
        let (pieces, _) = pulse_pieces(&pulse, 8.0, &s, 80f64.to_radians(), &limit);
        let id = Matrix3::identity();
        let rates: Vec<f64> = pieces
            .iter()
            .map(|q| {
                let (a, b) = (
                    q.normal_at(q.u_start, &s, &id),
                    q.normal_at(q.u_end, &s, &id),
                );
                a.cross(&b).norm().atan2(a.dot(&b)) / ((q.u_end - q.u_start) / limit.u_rate)
            })
            .collect();
        let fastest = rates.iter().copied().fold(0.0, f64::max);
        assert!(
            (fastest / limit.rate - 1.0).abs() < 1e-6,
            "{} of the limit",
            fastest / limit.rate
        );
        assert!(!keeps_rate(&pieces, &s, &limit));
        for r in rates.iter().filter(|&&r| r < fastest) {
            assert!(*r <= limit.planned_rate() * (1.0 + 1e-9), "{r}");
        }
    }

    #[test]
    fn profiles_join_and_keep_the_rate() {
        let s = Vector3::new(0.3, -0.5, 0.8).normalize();
        let limit = SlewLimit {
            rate: 0.05f64.to_radians(),
            u_rate: TAU / 6300.0,
            start: None,
            pulse: None,
            lag: 0.0,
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
}
