//! Keeping a formation bounded for months (beyond the paper): the closed loop that, at every
//! node passage of the deputy, estimates both satellites' mean elements, updates the Sun, and
//! re-plans the next revolution's sail profile with the [`crate::control::planner`].
//!
//! ## The loop
//! - **Estimate.** Both satellites' osculating elements at their node passages are mapped to
//!   mean elements with the same first-order map ([`crate::orbit::mean::osculating_to_mean`]), so
//!   that the differential mean elements (Omega, i, a, q, k) and the equal-time along-track
//!   separation s = r (Delta lambda) are consistent (docs/method.md, sec. 8.2: mixing mean and osculating
//!   elements leaves metres per revolution). The along-track phase is
//!   lambda = (omega + M) + cos(i) Omega of the mean elements, carried to a common time with
//!   the mean rates.
//! - **Target.** The sail must produce, over the next revolution,
//!   - minus the differential J2 drift of the mean elements (first-order secular theory:
//!     dOmega/dt, and the rotation of the eccentricity vector at domega/dt),
//!   - minus the accumulated error over a time constant: (x - x0) / tau for Omega, i, q, k,
//!   - for a: the along-track drift rate measured over the last revolution (from node-passage
//!     times, [`along_track_at_node`]) against the rate -(s - s0) / tau_along that would
//!     close the along-track error, turned into a change of a over tau_a revolutions (a mean-a
//!     offset of 1 m drifts the deputy along-track by -3 pi m per revolution).
//!     The planner's a row also counts the along-track displacement D the plan gives within
//!     its own revolution ([`along_track_in_revolution`]), and the last plan's D, part of the
//!     rate just measured, is taken off its target (docs/method.md, sec. 8.2).
//! - **Observe.** [`Observer`] compares each revolution's measured change of the mean
//!   elements with the J2 drift plus what the plan predicted, and feeds its running estimate
//!   of the difference forward into the next target (integral action).
//! - **Plan.** [`crate::control::planner::plan_on`] picks the profile within the sail's area, normal
//!   cone and slew limit, on the deputy's osculating orbit; the shadowed parts of the orbit
//!   get no force.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::control::planner::{PlanLimit, PlannerSettings};
use crate::environment::body::Body;
use crate::orbit::elements::{OrbitElements, wrap_pi};
use crate::orbit::mean::{MeanError, MeanRates, mean_argument_of_latitude, osculating_to_mean};

/// Settings of the closed loop.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaintainSettings {
    /// The planner.
    pub planner: PlannerSettings,
    /// Time constant for the Omega, i, q, k errors [revolutions].
    pub tau_revs: f64,
    /// Time constant for the mean-a error [revolutions].
    pub tau_a_revs: f64,
    /// Time constant for the along-track error [revolutions] (longer than `tau_a_revs`).
    pub tau_along_revs: f64,
    /// Re-initialise the deputy's mean semi-major axis at t = 0 so that the differential mean
    /// rate of the along-track phase is zero ([`crate::orbit::mean::match_along_track_rate`]).
    pub match_along_track: bool,
    /// Gain in [0, 1] of the disturbance observer ([`Observer`]): the fraction of each
    /// revolution's prediction error (measured change minus J2 drift minus the plan) taken
    /// into the running estimate of what the averaged theory misses. 0 turns it off.
    pub observer_gain: f64,
    /// Largest angular rate of the sail normal [rad/s]: the normal turns along a great circle
    /// at this rate between the attitudes the plan holds (docs/method.md, sec. 8.5). 0 turns
    /// it instantly at the arc edges.
    pub max_slew_rate: f64,
    /// Weight in [0, 1] with which the planner counts the sail's along-track displacement
    /// within the revolution it plans, as a per-revolution drift, in its change of a
    /// ([`crate::control::planner::OrbitPath::along_track_weight`], docs/method.md, sec. 8.2);
    /// 0 plans on the averaged change of a alone. Used at `max_slew_rate` = 0 only.
    pub along_track_weight: f64,
}

impl MaintainSettings {
    /// The closed loop's default tilt limit [rad]: 80 deg.
    pub const MAX_TILT: f64 = 80.0 * PI / 180.0;
    /// The closed loop's default number of tilts in (0, max_tilt]: 8 (10 deg apart).
    pub const TILTS: usize = 8;

    /// The closed loop's planner: [`PlannerSettings::default`] with normals tilted up to
    /// [`MaintainSettings::MAX_TILT`] in [`MaintainSettings::TILTS`] steps.
    ///
    /// Why: on the dawn-dusk SSO near the solstice (the Sun some 32 deg from the orbit
    /// normal, 12% of the orbit in shadow) a 7 m^2/kg mirror restricted to the planner's
    /// default 60 deg in three steps missed its target by more than 0.2 m in 196 of 410
    /// revolutions (up to 1.7 m, a 47 m along-track excursion in 30 days), while with
    /// normals every 10 deg up to 80 deg it missed once (0.47 m) and stayed within 11 m:
    /// the shortfalls came from the coarse cone of normals, not from the sail's size.
    pub fn default_planner() -> PlannerSettings {
        PlannerSettings {
            max_tilt: Self::MAX_TILT,
            tilts: Self::TILTS,
            ..PlannerSettings::default()
        }
    }
}

impl Default for MaintainSettings {
    fn default() -> Self {
        MaintainSettings {
            planner: Self::default_planner(),
            tau_revs: 15.0,
            tau_a_revs: 4.0,
            tau_along_revs: 15.0,
            match_along_track: true,
            observer_gain: 0.5,
            max_slew_rate: 0.0,
            along_track_weight: 1.0,
        }
    }
}

/// The differential mean state at a node passage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiffState {
    /// Deputy minus chief mean (Omega [rad], i [rad], a [m], q, k).
    pub elements: [f64; 5],
    /// Equal-time along-track separation r Delta lambda [m].
    pub along_track: f64,
}

/// One re-plan of the loop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanEvent {
    /// Time [s].
    pub t: f64,
    /// The measured differential state minus the designed one.
    pub error: DiffState,
    /// The per-revolution change asked of the sail (Omega, i, a, q, k); for a, of the
    /// planner's a row, da - w D / (3 pi) ([`MaintainSettings::along_track_weight`]).
    pub target: [f64; 5],
    /// What the plan achieves, by the averaged theory (a as in `target`).
    pub achieved: [f64; 5],
    /// The plan's residual [m], per element.
    pub residual_m: [f64; 5],
    /// Fraction of the revolution with the sail on.
    pub duty: f64,
    /// Mean effective area-to-mass ratio flown [m²/kg].
    pub mean_effective_area_to_mass: f64,
    /// The smallest A/m0 [m²/kg] with which some profile on the revolution's own columns
    /// meets its target ([`crate::control::planner::Plan::required_area_to_mass`]; None when
    /// no sail of any size does with these normals). Its largest value over a run is the
    /// sail the run needed.
    pub required_area_to_mass: Option<f64>,
    /// Fraction of the orbit in shadow (the planner's cylindrical model on the mean orbit).
    pub shadow_fraction: f64,
    /// Angle through which the sail normal turns over the revolution, arc to arc and back
    /// to the first arc [rad] (bounded by [`PlannerSettings::max_slew`] when it is set).
    pub slew: f64,
    /// Angle between S and the deputy's orbit normal [rad].
    pub sun_normal_angle: f64,
    /// The planner's explanation of its residual, if any (serialised with each limit's
    /// `message`).
    #[serde(serialize_with = "crate::control::planner::serialize_limits")]
    pub limits: Vec<PlanLimit>,
    /// The profile flown over the revolution (arcs in the deputy's osculating u, each with
    /// its attitude): the sail's duty and attitude history.
    pub arcs: Vec<crate::forces::attitude::Arc>,
    /// The along-track displacement [m] the plan gives within its own revolution, beyond the
    /// averaged model's drift ([`along_track_in_revolution`]).
    pub along_track_in_revolution: f64,
    /// The observer's running estimate of what the averaged theory misses per revolution
    /// (Omega [rad], i [rad], a [m], q, k), as fed into this revolution's target.
    pub observer_estimate: [f64; 5],
}

/// Mean elements of both satellites at their node passages, and the differential state at
/// the deputy's node time `t_d` (the chief passed its node at `t_c`).
///
/// # Errors
/// [`MeanError`] if the map refuses the elements.
pub fn measure(
    body: &Body,
    chief_osc: &OrbitElements,
    t_c: f64,
    deputy_osc: &OrbitElements,
    t_d: f64,
) -> Result<(DiffState, OrbitElements, OrbitElements), MeanError> {
    let c = osculating_to_mean(body, chief_osc)?;
    let d = osculating_to_mean(body, deputy_osc)?;
    let rc = MeanRates::of(body, &c);
    // Along-track phase of each, carried to t_d with its mean rate.
    let lam_c =
        mean_argument_of_latitude(&c) + c.inc.cos() * c.raan + rc.along_track(c.inc) * (t_d - t_c);
    let lam_d = mean_argument_of_latitude(&d) + c.inc.cos() * d.raan;
    let along = c.a() * wrap_pi(lam_d - lam_c);
    Ok((
        DiffState {
            elements: [
                wrap_pi(d.raan - c.raan),
                d.inc - c.inc,
                d.a() - c.a(),
                d.q - c.q,
                d.k - c.k,
            ],
            along_track: along,
        },
        c,
        d,
    ))
}

/// The deputy's osculating argument of latitude [rad] at which its mean argument of latitude
/// is `u_mean` [rad], for mean elements `mean` (the first-order map at that point). The
/// planner works in mean u, the integration and the sail's switches in osculating u; the two
/// differ by J2 short-period terms of order J2 (about 1e-3 rad), which would otherwise shift
/// every arc's edges and bias the changes of a and i the plan delivers.
pub fn osculating_u(body: &Body, mean: &OrbitElements, u_mean: f64) -> f64 {
    let at = OrbitElements { u: u_mean, ..*mean };
    match crate::orbit::mean::mean_to_osculating(body, &at) {
        Ok(osc) => u_mean + wrap_pi(osc.u - u_mean),
        Err(_) => u_mean,
    }
}

/// A plan's schedule (arcs in mean u from the mean node) with its arc edges moved to the
/// osculating u the integration switches on ([`osculating_u`]), for the revolution that
/// starts at the osculating node, u = 0. Falls back to `schedule` itself if the moved arcs
/// do not form a valid schedule.
pub fn osculating_schedule(
    body: &Body,
    mean: &OrbitElements,
    schedule: &crate::forces::attitude::ArcSchedule,
) -> crate::forces::attitude::ArcSchedule {
    // Neighbouring arcs often share an edge (one ends where the next starts, in the same
    // bits): the map, some 5000 instructions, is taken once per distinct edge.
    let mut mapped: Vec<(u64, f64)> = Vec::with_capacity(2 * schedule.arcs().len());
    let mut osc = |u: f64| match mapped.iter().find(|(b, _)| *b == u.to_bits()) {
        Some(&(_, o)) => o,
        None => {
            let o = osculating_u(body, mean, u);
            mapped.push((u.to_bits(), o));
            o
        }
    };
    let arcs: Vec<crate::forces::attitude::Arc> = schedule
        .arcs()
        .iter()
        .map(|a| {
            let s0 = osc(a.u_start).clamp(0.0, 2.0 * PI - 1e-9);
            let s1 = osc(a.u_end).min(s0 + 2.0 * PI);
            crate::forces::attitude::Arc {
                u_start: s0,
                u_end: s1.max(s0 + 1e-9),
                ..*a
            }
        })
        .collect();
    // Neighbouring arcs may overlap by the map's differences (the last arc's end past 2 pi
    // beyond the first's start, which stays at 0): each ends where the next starts.
    let mut arcs = arcs;
    arcs.sort_by(|a, b| a.u_start.total_cmp(&b.u_start));
    let n = arcs.len();
    for j in 0..n {
        let next = if j + 1 < n {
            arcs[j + 1].u_start
        } else {
            arcs[0].u_start + 2.0 * PI
        };
        if n > 1 && arcs[j].u_end > next {
            arcs[j].u_end = next.max(arcs[j].u_start + 1e-9);
        }
    }
    crate::forces::attitude::ArcSchedule::new(arcs).unwrap_or_else(|_| schedule.clone())
}

/// The differential J2 drift of the mean elements per revolution (deputy minus chief) of
/// duration `period` [s]: Omega from the secular rates, the eccentricity vector's rotation at
/// domega/dt (d(q, k)/dt = domega/dt (-k, q)); i and a have none.
pub fn j2_mean_drift(
    body: &Body,
    chief: &OrbitElements,
    deputy: &OrbitElements,
    period: f64,
) -> [f64; 5] {
    let rc = MeanRates::of(body, chief);
    let rd = MeanRates::of(body, deputy);
    [
        (rd.raan - rc.raan) * period,
        0.0,
        0.0,
        (-rd.argp * deputy.k + rc.argp * chief.k) * period,
        (rd.argp * deputy.q - rc.argp * chief.q) * period,
    ]
}

/// The along-track displacement [m] that the sail flying `schedule` (arcs in the planner's
/// mean u from the mean node, each at its own A/m0) gives the deputy by the end of the
/// revolution, relative to the same revolution without a sail, to first order.
///
/// The along-track phase lambda = u + cos(i) Omega advances at dlambda/dt = h / r², which
/// for r = p / (1 + q cos u + k sin u) and h = sqrt(mu p) changes, for changes dp, dq, dk
/// accumulated since the node, by (-3/2 dp / p + 2 (dq cos u + dk sin u)) times the mean
/// motion. Integrated over the rest of the revolution (swapping the order of integration),
/// a change of (p, q, k) at u moves the deputy along-track by
/// -(3/2) (2 pi - u) dp - 2 p sin(u) dq + 2 p (cos(u) - 1) dk by the next node. Over every
/// later revolution a change of p drifts it -3 pi dp (the averaged model's only term), and
/// a change of q or k none; so this is what the averaged model misses in the revolution
/// the sail flies, and it depends on where in the revolution the arcs lie, not only on
/// their net change (docs/method.md, sec. 8.2).
pub fn along_track_in_revolution(
    mu: f64,
    orbit: &crate::control::planner::OrbitPath,
    sun: &crate::control::planner::SunPath,
    pressure: f64,
    reflectivity: f64,
    schedule: &crate::forces::attitude::ArcSchedule,
) -> f64 {
    let (x, w) = crate::theory::averaged::gauss_legendre::<8>();
    let mut acc = 0.0;
    for arc in schedule.arcs().iter().filter(|a| a.area_to_mass > 0.0) {
        // The normal's sin beta and azimuth sine and cosine, once per arc (bit for bit).
        let attitude = arc.attitude.prepared();
        let n = ((arc.u_end - arc.u_start) / (2.0 * PI / 48.0))
            .ceil()
            .max(1.0) as usize;
        let h = (arc.u_end - arc.u_start) / n as f64;
        for j in 0..n {
            let u0 = arc.u_start + j as f64 * h;
            for (xj, wj) in x.iter().zip(w) {
                let u = u0 + 0.5 * h * (xj + 1.0);
                let el = orbit.at(u);
                let m = crate::orbit::frames::osc_matrix(el.raan, el.inc, el.u);
                let s = sun.at(u);
                let nrm = attitude.normal(&s, &m);
                let f = m * crate::forces::sail_acceleration(
                    pressure,
                    arc.area_to_mass,
                    reflectivity,
                    &s,
                    &nrm,
                );
                let r = crate::theory::averaged::gauss_rates_first_order(mu, &el, el.u, &f);
                let k = crate::theory::averaged::along_track_kernel(el.p, el.u, &r);
                acc += 0.5 * h * wj * k;
            }
        }
    }
    acc
}

/// Estimates, revolution by revolution, the part of the change of the differential mean
/// elements (Omega, i, a, q, k) that neither the J2 drift nor the planned sail profile
/// predicts, and feeds it forward into the next target (integral action).
///
/// Why: the planner's sensitivities are first order (frozen elements, gamma = 1), so each
/// (bin, normal) pair's change of a is right to about 1e-3 of itself. On the paper's orbit a
/// full-area mirror bin moves a by tens of metres, the bins the plan combines cancel to
/// centimetres, and 1e-3 of each leaves a bias of some 0.01-0.04 m of a per revolution,
/// slowly varying with the Sun geometry (measured one revolution open loop against the
/// integrated Gauss equations; docs/method.md, sec. 8.2). Through the along-track loop's
/// double integration a constant bias b of a turns into a standing along-track error of
/// 3 pi b tau_a tau_along (about 110 m for b = 0.05 m/rev): the observer removes it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observer {
    /// The running estimate of the unpredicted change per revolution.
    pub estimate: [f64; 5],
    last: Option<([f64; 5], [f64; 5])>,
}

impl Observer {
    /// Updates the estimate with the differential mean elements `now` measured at this node
    /// passage (the gain as in [`MaintainSettings::observer_gain`]).
    pub fn measure(&mut self, gain: f64, now: &[f64; 5]) {
        if let Some((before, predicted)) = self.last {
            for e in 0..5 {
                let mut change = now[e] - before[e];
                if e == 0 {
                    change = wrap_pi(change);
                }
                self.estimate[e] += gain * (change - predicted[e] - self.estimate[e]);
            }
        }
        self.last = None;
    }

    /// Records what the next revolution is predicted to do: the J2 drift `j2` plus the
    /// plan's `achieved` change, from the state `now`.
    pub fn predict(&mut self, now: &[f64; 5], j2: &[f64; 5], achieved: &[f64; 5]) {
        self.last = Some((*now, std::array::from_fn(|e| j2[e] + achieved[e])));
    }
}

/// The equal-time along-track separation at a node passage [m], from raw (osculating) data:
/// the deputy reaches its node `dt` = t_d - t_c [s] after the chief, so it is -v dt behind
/// along-track, plus the node term r cos(i_c) dOmega. Differences of this quantity between
/// successive node passages measure the along-track drift per revolution directly, without
/// the mean-element map (whose second-order error in a, a few metres, would swamp the
/// 0.1 m of a that 1 m/rev of drift corresponds to).
pub fn along_track_at_node(mu: f64, chief: &OrbitElements, dt: f64, d_raan: f64) -> f64 {
    let v = (mu / chief.p).sqrt();
    -v * dt + chief.p * chief.inc.cos() * d_raan
}

/// The per-revolution change asked of the sail, from the J2 drift `j2` and the error of the
/// measured state `now` from the designed one `design`. `along_rate` is the along-track drift
/// over the last revolution [m/rev] measured with [`along_track_at_node`] (None at the
/// first revolution). The along-track loop asks for the rate -(s - s0) / tau_along and turns
/// the rate error into a change of a over tau_a revolutions (-3 pi m/rev per metre of a).
pub fn target(
    settings: &MaintainSettings,
    j2: &[f64; 5],
    now: &DiffState,
    design: &DiffState,
    along_rate: Option<f64>,
) -> [f64; 5] {
    let mut t = [0.0; 5];
    for e in [0usize, 1, 3, 4] {
        t[e] = -j2[e] - (now.elements[e] - design.elements[e]) / settings.tau_revs;
    }
    if let Some(rate) = along_rate {
        let wanted = -(now.along_track - design.along_track) / settings.tau_along_revs;
        t[2] = (rate - wanted) / (3.0 * PI * settings.tau_a_revs);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn osculating_schedule_maps_each_edge_as_osculating_u_does() {
        // The schedule's edges, some shared by neighbouring arcs (each edge's map taken once
        // and reused), against osculating_u at every arc's start and end as the arcs were
        // mapped one by one (the computation it replaces): the same bits. An SSO-like mean
        // orbit (7078 km, 98.2 deg, e = 1e-3).
        use crate::forces::attitude::{Arc, ArcSchedule, Attitude};
        let body = Body::EARTH;
        let mean = OrbitElements {
            raan: 0.3,
            inc: 98.2_f64.to_radians(),
            p: 7.078e6,
            q: 8e-4,
            k: -6e-4,
            u: 0.0,
        };
        let arc = |u_start: f64, u_end: f64, cos_beta: f64| Arc {
            u_start,
            u_end,
            area_to_mass: 7.0,
            attitude: Attitude::SunCone {
                cos_beta,
                azimuth: 0.4,
            },
        };
        let edges = [0.0, 0.37, 0.52, 1.9, 2.61, 4.0, 4.4, 5.95, 6.2];
        let schedule = ArcSchedule::new(vec![
            arc(edges[0], edges[1], 0.9),
            arc(edges[1], edges[2], 0.5),
            arc(edges[2], edges[3], 0.7),
            arc(edges[4], edges[5], 0.8),
            arc(edges[5], edges[6], 0.6),
            arc(edges[7], edges[8], 0.3),
        ])
        .unwrap();
        let got = osculating_schedule(&body, &mean, &schedule);
        assert_eq!(got.arcs().len(), schedule.arcs().len());
        for (g, a) in got.arcs().iter().zip(schedule.arcs()) {
            let s0 = osculating_u(&body, &mean, a.u_start).clamp(0.0, 2.0 * PI - 1e-9);
            let s1 = osculating_u(&body, &mean, a.u_end).min(s0 + 2.0 * PI);
            assert_eq!(g.u_start.to_bits(), s0.to_bits());
            assert_eq!(g.u_end.to_bits(), s1.max(s0 + 1e-9).to_bits());
            assert_eq!(g.attitude, a.attitude);
            // The map moves the edges by J2's short-period terms, of order 1e-3 rad.
            assert!(g.u_start != a.u_start || a.u_start == 0.0);
            assert!((g.u_end - a.u_end).abs() < 1e-2);
        }
    }

    #[test]
    fn the_observer_learns_a_constant_bias_and_removes_it() {
        // A plant whose change per revolution is the J2 drift plus the plan plus a constant
        // bias b that the model misses: the estimate converges to b geometrically, with ratio
        // (1 - gain) per revolution.
        let bias = [1e-8, -2e-9, 0.03, 5e-9, 0.0];
        let j2 = [1.2e-5, 0.0, 0.0, 1e-9, -1e-9];
        let mut obs = Observer::default();
        let mut state = [0.0; 5];
        let gain = 0.5;
        for rev in 0..40 {
            obs.measure(gain, &state);
            // The plan cancels J2 and what the observer has learnt.
            let achieved: [f64; 5] = std::array::from_fn(|e| -j2[e] - obs.estimate[e]);
            obs.predict(&state, &j2, &achieved);
            for e in 0..5 {
                state[e] += j2[e] + achieved[e] + bias[e];
            }
            if rev == 0 {
                assert_eq!(obs.estimate, [0.0; 5]);
            }
        }
        for (e, (est, b)) in obs.estimate.iter().zip(bias).enumerate() {
            assert!(
                (est - b).abs() <= 1e-9 * b.abs().max(1e-12),
                "{e}: {est} vs {b}"
            );
        }
        // With the estimate fed forward the state stops drifting.
        let before = state;
        obs.measure(gain, &state);
        let achieved: [f64; 5] = std::array::from_fn(|e| -j2[e] - obs.estimate[e]);
        for e in 0..5 {
            let next = before[e] + j2[e] + achieved[e] + bias[e];
            assert!((next - before[e]).abs() < 1e-9 * bias[e].abs().max(1e-12));
        }
    }
}
