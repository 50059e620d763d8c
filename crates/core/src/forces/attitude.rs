//! The attitude profile a sail flies: what its area and normal are at each point of the orbit.
//! The profile is what the forces act with, so it sits with them, below the dynamics; the code
//! that *chooses* a profile (design, planner, closed loop) is in [`crate::control`].
//!
//! A law implements [`SailControl`]. The propagators split the integration at the law's
//! switching points ([`SailControl::next_switch`]) and hand the law the current
//! [`Segment`] between two switches, so that the arc in force is chosen from the segment and
//! not from a value of u that round-off may have put on the wrong side of a switch.
//!
//! [`ArcSchedule`] is the first law: on/off arcs in u, repeated every revolution, each with
//! its own area and attitude. The paper's design ([`ArcSchedule::half_orbit`]) is one arc of
//! length pi. Later controllers implement the same trait.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// The sail's state at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SailCommand {
    /// Sail area-to-mass ratio A/m0 [m²/kg]; 0 when the sail is off.
    pub area_to_mass: f64,
    /// Unit sail normal N in ECI.
    pub normal: Vector3<f64>,
}

impl SailCommand {
    /// The sail off (zero area).
    pub const OFF: SailCommand = SailCommand {
        area_to_mass: 0.0,
        normal: Vector3::new(1.0, 0.0, 0.0),
    };
}

/// The part of the orbit between two consecutive switches, in the law's argument of latitude
/// [rad] (unwrapped: it keeps growing revolution after revolution).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start [rad].
    pub u_start: f64,
    /// End [rad].
    pub u_end: f64,
}

impl Segment {
    /// The midpoint, which lies strictly inside the segment.
    pub fn mid(&self) -> f64 {
        0.5 * (self.u_start + self.u_end)
    }
}

/// A sail control law.
pub trait SailControl {
    /// The first switching value of u strictly greater than `u` [rad] (unwrapped), or
    /// `f64::INFINITY` if the command never switches.
    fn next_switch(&self, u: f64) -> f64;

    /// The command at time `t` [s] and argument of latitude `u` [rad] inside `segment`, with
    /// the unit Sun direction `sun_dir` (ECI) and the satellite's OSC matrix `osc` (rows X1,
    /// X2, X3 in ECI).
    fn command(
        &self,
        segment: &Segment,
        t: f64,
        u: f64,
        sun_dir: &Vector3<f64>,
        osc: &Matrix3<f64>,
    ) -> SailCommand;

    /// Whether [`SailControl::command`] is [`SailCommand::OFF`] (or has no area) throughout
    /// `segment`, whatever the time, position and Sun: the right-hand side then skips the
    /// sail's geometry there. The default, false, is always correct.
    fn off_throughout(&self, _segment: &Segment) -> bool {
        false
    }
}

/// No sail at all.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoSail;

impl SailControl for NoSail {
    fn next_switch(&self, _u: f64) -> f64 {
        f64::INFINITY
    }

    fn command(
        &self,
        _: &Segment,
        _: f64,
        _: f64,
        _: &Vector3<f64>,
        _: &Matrix3<f64>,
    ) -> SailCommand {
        SailCommand::OFF
    }

    fn off_throughout(&self, _: &Segment) -> bool {
        true
    }
}

/// How the sail is pointed on an arc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Attitude {
    /// The normal makes the angle beta with the Sun direction, tilted towards the orbit normal
    /// X2 (or X1 when S is along X2): N = cos(beta) S + sin(beta) e, with e the unit part of X2
    /// perpendicular to S. For a black sail only cos(beta) matters (eq. 7).
    SunTilt {
        /// cos(beta) in [0, 1].
        cos_beta: f64,
    },
    /// The normal on a cone about the Sun direction: N = cos(beta) S + sin(beta) (cos(phi) e1 +
    /// sin(phi) e2), with e1 = Z x S / |Z x S| (in the equatorial plane, perpendicular to S)
    /// and e2 = S x e1. The frame depends on the Sun only, so the sail holds its attitude in
    /// inertial space over a revolution, and any estimate of the orbit gives the same normal.
    SunCone {
        /// cos(beta) in [0, 1].
        cos_beta: f64,
        /// Azimuth phi about S from e1 [rad].
        azimuth: f64,
    },
    /// A normal fixed in the satellite's OSC frame: (n1, n2, n3) on (X1, X2, X3), normalised.
    Osc {
        /// The normal's OSC components.
        normal: Vector3<f64>,
    },
}

impl Attitude {
    /// The unit normal in ECI for Sun direction `s` and OSC matrix `osc` (through
    /// [`Attitude::prepared`]; callers that evaluate one attitude at many points keep the
    /// prepared form).
    #[inline]
    pub fn normal(&self, s: &Vector3<f64>, osc: &Matrix3<f64>) -> Vector3<f64> {
        self.prepared().normal(s, osc)
    }
}

/// An [`Attitude`] with the parts of its normal that depend on neither the Sun nor the orbit
/// taken once (sin beta, and the azimuth's sine and cosine), for callers that evaluate one
/// attitude at many points (an arc's quadrature, an integration segment);
/// [`Attitude::normal`] goes through it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreparedAttitude {
    attitude: Attitude,
    /// sin(beta) = sqrt(1 - cos²(beta)), clamped at 0 (0 for `Osc`).
    sin_beta: f64,
    /// (sin, cos) of the azimuth for `SunCone` ((0, 1) otherwise).
    azimuth: (f64, f64),
}

impl Attitude {
    /// This attitude with its constant parts taken once ([`PreparedAttitude`]).
    #[inline]
    pub fn prepared(&self) -> PreparedAttitude {
        let (sin_beta, azimuth) = match *self {
            Attitude::SunTilt { cos_beta } => {
                ((1.0 - cos_beta * cos_beta).max(0.0).sqrt(), (0.0, 1.0))
            }
            Attitude::SunCone { cos_beta, azimuth } => (
                (1.0 - cos_beta * cos_beta).max(0.0).sqrt(),
                azimuth.sin_cos(),
            ),
            Attitude::Osc { .. } => (0.0, (0.0, 1.0)),
        };
        PreparedAttitude {
            attitude: *self,
            sin_beta,
            azimuth,
        }
    }
}

impl PreparedAttitude {
    /// The attitude it was made from.
    pub fn attitude(&self) -> &Attitude {
        &self.attitude
    }

    /// The unit normal in ECI for Sun direction `s` (unit) and OSC matrix `osc` (rows X1,
    /// X2, X3 in ECI): `SunTilt` tilts it from the Sun towards X2 (towards X1 when the Sun
    /// lies along X2), `SunCone` turns it about the Sun by the azimuth from e1 of
    /// [`sun_cone_frame`], `Osc` takes its OSC components.
    #[inline]
    pub fn normal(&self, s: &Vector3<f64>, osc: &Matrix3<f64>) -> Vector3<f64> {
        match self.attitude {
            Attitude::SunTilt { cos_beta } => {
                if cos_beta >= 1.0 {
                    return *s;
                }
                let x2 = osc.row(1).transpose();
                let mut e = x2 - s * x2.dot(s);
                if e.norm_squared() < 1e-20 {
                    let x1 = osc.row(0).transpose();
                    e = x1 - s * x1.dot(s);
                }
                let e = e.normalize();
                s * cos_beta + e * self.sin_beta
            }
            Attitude::SunCone { cos_beta, .. } => {
                let (e1, e2) = sun_cone_frame(s);
                let (sp, cp) = self.azimuth;
                s * cos_beta + (e1 * cp + e2 * sp) * self.sin_beta
            }
            Attitude::Osc { normal } => (osc.transpose() * normal).normalize(),
        }
    }
}

/// The frame of [`Attitude::SunCone`] about the unit Sun direction `s`: e1 = Z x S / |Z x S|
/// (X when S is along Z) and e2 = S x e1. It depends on the Sun alone, so it is the same for
/// any estimate of the orbit.
pub fn sun_cone_frame(s: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let mut e1 = Vector3::new(-s.y, s.x, 0.0);
    if e1.norm_squared() < 1e-20 {
        e1 = Vector3::x();
    }
    let e1 = e1.normalize();
    let e2 = s.cross(&e1);
    (e1, e2)
}

/// One arc of an [`ArcSchedule`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arc {
    /// Start of the arc in u [rad], within [0, 2 pi).
    pub u_start: f64,
    /// End of the arc in u [rad], with u_start < u_end <= u_start + 2 pi (it may run past 2 pi).
    pub u_end: f64,
    /// Sail area-to-mass ratio A/m0 on the arc [m²/kg].
    pub area_to_mass: f64,
    /// The sail's attitude on the arc.
    pub attitude: Attitude,
}

/// Errors of [`ArcSchedule::new`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ScheduleError {
    /// An arc field is out of range.
    #[error("sail arc {index}: `{field}` = {value} is invalid: {requirement}")]
    InvalidArc {
        /// Index of the arc.
        index: usize,
        /// The field's name.
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// Two arcs overlap.
    #[error("sail arcs {first} and {second} overlap")]
    Overlap {
        /// Index of the first arc.
        first: usize,
        /// Index of the second arc.
        second: usize,
    },
}

/// On/off arcs in u, the same every revolution. Off the arcs the sail is off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ArcSchedule {
    arcs: Vec<Arc>,
}

impl ArcSchedule {
    /// A schedule of non-overlapping arcs, each inside [0, 4 pi) with length in (0, 2 pi].
    ///
    /// # Errors
    /// [`ScheduleError`] naming the arc and field.
    pub fn new(mut arcs: Vec<Arc>) -> Result<Self, ScheduleError> {
        for (index, a) in arcs.iter().enumerate() {
            let bad = |field, value, requirement| ScheduleError::InvalidArc {
                index,
                field,
                value,
                requirement,
            };
            if !(a.u_start.is_finite() && (0.0..TAU).contains(&a.u_start)) {
                return Err(bad("u_start", a.u_start, "must be in [0, 2 pi)"));
            }
            if !(a.u_end.is_finite() && a.u_end > a.u_start && a.u_end <= a.u_start + TAU) {
                return Err(bad(
                    "u_end",
                    a.u_end,
                    "must satisfy u_start < u_end <= u_start + 2 pi",
                ));
            }
            if !(a.area_to_mass.is_finite() && a.area_to_mass >= 0.0) {
                return Err(bad(
                    "area_to_mass",
                    a.area_to_mass,
                    "must be finite and >= 0 m^2/kg",
                ));
            }
            match a.attitude {
                Attitude::SunTilt { cos_beta } | Attitude::SunCone { cos_beta, .. }
                    if !(0.0..=1.0).contains(&cos_beta) =>
                {
                    return Err(bad("cos_beta", cos_beta, "must be in [0, 1]"));
                }
                Attitude::SunCone { azimuth, .. } if !azimuth.is_finite() => {
                    return Err(bad("azimuth", azimuth, "must be finite"));
                }
                Attitude::Osc { normal }
                    if !(normal.iter().all(|x| x.is_finite()) && normal.norm() > 0.0) =>
                {
                    return Err(bad(
                        "normal",
                        normal.norm(),
                        "must be a finite non-zero vector",
                    ));
                }
                _ => {}
            }
        }
        arcs.sort_by(|a, b| a.u_start.total_cmp(&b.u_start));
        for j in 0..arcs.len() {
            let next_start = if j + 1 < arcs.len() {
                arcs[j + 1].u_start
            } else {
                arcs.first().map_or(f64::INFINITY, |a| a.u_start + TAU)
            };
            if arcs.len() > 1 && arcs[j].u_end > next_start {
                return Err(ScheduleError::Overlap {
                    first: j,
                    second: (j + 1) % arcs.len(),
                });
            }
        }
        Ok(ArcSchedule { arcs })
    }

    /// The paper's design: the sail on for u in [u_start, u_start + pi] with effective
    /// area-to-mass ratio `area_to_mass` [m²/kg] facing the Sun (cos(beta) = 1), off elsewhere.
    ///
    /// # Errors
    /// As [`ArcSchedule::new`].
    pub fn half_orbit(u_start: f64, area_to_mass: f64) -> Result<Self, ScheduleError> {
        Self::new(vec![Arc {
            u_start,
            u_end: u_start + std::f64::consts::PI,
            area_to_mass,
            attitude: Attitude::SunTilt { cos_beta: 1.0 },
        }])
    }

    /// The arcs, sorted by start.
    pub fn arcs(&self) -> &[Arc] {
        &self.arcs
    }

    /// The arc active at u [rad], if any (arcs are closed on the left, open on the right).
    pub fn arc_at(&self, u: f64) -> Option<&Arc> {
        // u mod 2 pi without fmod (slow in software): floor is exact enough here, since arcs
        // are chosen from segment midpoints, far from their edges.
        let w = u - (u / TAU).floor() * TAU;
        self.arcs.iter().find(|a| {
            (w >= a.u_start && w < a.u_end) || (w + TAU >= a.u_start && w + TAU < a.u_end)
        })
    }
}

impl SailControl for ArcSchedule {
    fn next_switch(&self, u: f64) -> f64 {
        if self.arcs.is_empty() {
            return f64::INFINITY;
        }
        let base = (u / TAU).floor() * TAU;
        let mut best = f64::INFINITY;
        for rev in [-TAU, 0.0, TAU, 2.0 * TAU] {
            for a in &self.arcs {
                for edge in [a.u_start, a.u_end] {
                    let x = base + rev + edge;
                    if x > u && x < best {
                        best = x;
                    }
                }
            }
        }
        best
    }

    fn command(
        &self,
        segment: &Segment,
        _t: f64,
        _u: f64,
        sun_dir: &Vector3<f64>,
        osc: &Matrix3<f64>,
    ) -> SailCommand {
        match self.arc_at(segment.mid()) {
            Some(a) if a.area_to_mass > 0.0 => SailCommand {
                area_to_mass: a.area_to_mass,
                normal: a.attitude.normal(sun_dir, osc),
            },
            _ => SailCommand::OFF,
        }
    }

    fn off_throughout(&self, segment: &Segment) -> bool {
        !matches!(self.arc_at(segment.mid()), Some(a) if a.area_to_mass > 0.0)
    }
}

/// A sail pointing: an attitude ([`Attitude::SunCone`] in the closed loop) and the face turned
/// along it. The flat sail is two-sided (eq. 6 with the lit face's normal), so N and -N push
/// alike; a turn picks the sign that makes it shorter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pointing {
    /// The attitude.
    pub attitude: Attitude,
    /// +1 or -1: the normal flown is `sign` times the attitude's.
    pub sign: f64,
}

impl Pointing {
    /// An attitude flown with its own normal (sign +1).
    pub fn of(attitude: Attitude) -> Self {
        Pointing {
            attitude,
            sign: 1.0,
        }
    }

    /// The unit normal in ECI for Sun direction `s` and OSC matrix `osc`.
    pub fn normal(&self, s: &Vector3<f64>, osc: &Matrix3<f64>) -> Vector3<f64> {
        self.attitude.normal(s, osc) * self.sign
    }

    /// The pointing of the unit normal `n` (ECI) for the unit Sun direction `s`: the
    /// [`Attitude::SunCone`] of n or of -n, whichever faces the Sun (cos(beta) >= 0), with
    /// the sign that gives n back.
    pub fn of_normal(n: &Vector3<f64>, s: &Vector3<f64>) -> Self {
        let (m, sign) = if n.dot(s) >= 0.0 {
            (*n, 1.0)
        } else {
            (-*n, -1.0)
        };
        let (e1, e2) = sun_cone_frame(s);
        Pointing {
            attitude: Attitude::SunCone {
                cos_beta: m.dot(s).clamp(0.0, 1.0),
                azimuth: m.dot(&e2).atan2(m.dot(&e1)),
            },
            sign,
        }
    }
}

/// The point at fraction `f` in [0, 1] of the great circle from the unit vector `a` to the
/// unit vector `b` (spherical linear interpolation: a rotation at a constant rate about
/// a x b; Shoemake, "Animating rotation with quaternion curves", 1985). `a` and `b` must not
/// be antipodal.
pub fn great_circle(a: &Vector3<f64>, b: &Vector3<f64>, f: f64) -> Vector3<f64> {
    let c = a.dot(b).clamp(-1.0, 1.0);
    let theta = c.acos();
    if theta < 1e-9 {
        return (a + (b - a) * f).normalize();
    }
    let st = theta.sin();
    (a * ((1.0 - f) * theta).sin() + b * (f * theta).sin()) / st
}

/// One piece of a [`SlewedSchedule`]: over [u_start, u_end) the normal moves along the great
/// circle from `from`'s normal to `to`'s, from fraction `f_start` to `f_end` of it, uniformly
/// in u (a hold has `from == to`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlewPiece {
    /// Start in the revolution's u from its node [rad], in [0, 2 pi).
    pub u_start: f64,
    /// End [rad], in (u_start, 2 pi].
    pub u_end: f64,
    /// Sail area-to-mass ratio A/m0 [m²/kg] (0: no sail force at all).
    pub area_to_mass: f64,
    /// The pointing the great circle starts from.
    pub from: Pointing,
    /// The pointing it ends at.
    pub to: Pointing,
    /// Fraction of the great circle reached at u_start, in [0, 1].
    pub f_start: f64,
    /// Fraction reached at u_end, in [0, 1].
    pub f_end: f64,
}

impl SlewPiece {
    /// A hold of `pointing` over [u_start, u_end).
    pub fn hold(u_start: f64, u_end: f64, area_to_mass: f64, pointing: Pointing) -> Self {
        SlewPiece {
            u_start,
            u_end,
            area_to_mass,
            from: pointing,
            to: pointing,
            f_start: 1.0,
            f_end: 1.0,
        }
    }

    /// Whether the normal moves (other than with the Sun) over the piece.
    pub fn is_turn(&self) -> bool {
        self.from != self.to && self.f_start != self.f_end
    }

    /// The unit normal [ECI] at `w` [rad of the revolution's u], clamped into the piece, for
    /// Sun direction `s` and OSC matrix `osc`.
    pub fn normal_at(&self, w: f64, s: &Vector3<f64>, osc: &Matrix3<f64>) -> Vector3<f64> {
        let b = self.to.normal(s, osc);
        if !self.is_turn() {
            return b;
        }
        let a = self.from.normal(s, osc);
        let x = ((w - self.u_start) / (self.u_end - self.u_start)).clamp(0.0, 1.0);
        great_circle(&a, &b, self.f_start + (self.f_end - self.f_start) * x)
    }

    /// The angle through which the normal turns over the piece [rad], for Sun direction `s`.
    pub fn turn_angle(&self, s: &Vector3<f64>) -> f64 {
        if !self.is_turn() {
            return 0.0;
        }
        let id = Matrix3::identity();
        let (a, b) = (self.from.normal(s, &id), self.to.normal(s, &id));
        a.dot(&b).clamp(-1.0, 1.0).acos() * (self.f_end - self.f_start).abs()
    }
}

/// An attitude profile flown at a finite slew rate: pieces that tile one revolution,
/// u in [0, 2 pi] from the node, each holding a pointing or turning along a great circle
/// between two (docs/method.md, sec. 8.5). The profile is one revolution's, not repeated
/// blindly: the closed loop gives a new one at every node passage, starting where the last
/// one ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct SlewedSchedule {
    pieces: Vec<SlewPiece>,
    /// The eight numbers of the closed loop's pulse the profile was laid out from
    /// (`control::slew::Pulse`), the next revolution's first guess; None for any other.
    #[serde(skip)]
    pulse: Option<[f64; 8]>,
    /// The along-track lag [m] the planner's model gives the profile at the next node
    /// (`control::slew::change_and_lag`), which the next revolution's plan carries on from.
    #[serde(skip)]
    lag: f64,
}

impl SlewedSchedule {
    /// A profile of contiguous pieces from u = 0 to u = 2 pi (within 1e-9 rad).
    ///
    /// # Errors
    /// [`ScheduleError::InvalidArc`] naming the piece and field.
    pub fn new(pieces: Vec<SlewPiece>) -> Result<Self, ScheduleError> {
        let mut cursor = 0.0;
        for (index, p) in pieces.iter().enumerate() {
            let bad = |field, value, requirement| ScheduleError::InvalidArc {
                index,
                field,
                value,
                requirement,
            };
            if !(p.u_start.is_finite() && (p.u_start - cursor).abs() <= 1e-9) {
                return Err(bad(
                    "u_start",
                    p.u_start,
                    "must equal the last piece's end (0 first)",
                ));
            }
            if !(p.u_end.is_finite() && p.u_end > p.u_start && p.u_end <= TAU + 1e-9) {
                return Err(bad("u_end", p.u_end, "must be in (u_start, 2 pi]"));
            }
            if !(p.area_to_mass.is_finite() && p.area_to_mass >= 0.0) {
                return Err(bad(
                    "area_to_mass",
                    p.area_to_mass,
                    "must be finite and >= 0 m^2/kg",
                ));
            }
            for f in [p.f_start, p.f_end] {
                if !(0.0..=1.0).contains(&f) {
                    return Err(bad("f_start", f, "fractions must be in [0, 1]"));
                }
            }
            for sign in [p.from.sign, p.to.sign] {
                if sign != 1.0 && sign != -1.0 {
                    return Err(bad("sign", sign, "must be +1 or -1"));
                }
            }
            cursor = p.u_end;
        }
        if !pieces.is_empty() && (cursor - TAU).abs() > 1e-9 {
            return Err(ScheduleError::InvalidArc {
                index: pieces.len() - 1,
                field: "u_end",
                value: cursor,
                requirement: "the last piece must end at 2 pi",
            });
        }
        Ok(SlewedSchedule {
            pieces,
            pulse: None,
            lag: 0.0,
        })
    }

    /// The profile with the pulse `pulse` it was laid out from (None: not a pulse) and its
    /// along-track lag `lag` [m].
    pub fn with_plan(self, pulse: Option<[f64; 8]>, lag: f64) -> Self {
        SlewedSchedule { pulse, lag, ..self }
    }

    /// The along-track lag [m] the planner's model gives the profile at the next node.
    pub fn lag(&self) -> f64 {
        self.lag
    }

    /// The pulse the profile was laid out from, if any.
    pub fn pulse(&self) -> Option<[f64; 8]> {
        self.pulse
    }

    /// The pieces, in order of u.
    pub fn pieces(&self) -> &[SlewPiece] {
        &self.pieces
    }

    /// The piece at `w` [rad] in [0, 2 pi) (the last one at or past its end).
    pub fn piece_at(&self, w: f64) -> Option<&SlewPiece> {
        let j = self.pieces.partition_point(|p| p.u_end <= w);
        self.pieces.get(j.min(self.pieces.len().saturating_sub(1)))
    }

    /// The node [rad of unwrapped u] at which the revolution that starts at `u_start` (its
    /// node, within a rounding error) ends, as this profile's switches place it: 2 pi n as
    /// `next_switch` computes it plus 2 pi, its last piece's end to the bit.
    ///
    /// The integration must end the revolution here, not at its own running sum of 2 pi
    /// steps: after some thousand revolutions the two differ by tens of ulps (6e-11 rad at
    /// day 113 of the dawn-dusk SSO), and in the sliver between them the profile was asked
    /// for the next revolution's first pieces, so that the normal jumped to where this
    /// profile began (2.4 deg there) for 6e-8 s and back.
    pub fn node_after(&self, u_start: f64) -> f64 {
        ((u_start + 1e-9) / TAU).floor() * TAU + TAU
    }
}

impl SailControl for SlewedSchedule {
    fn next_switch(&self, u: f64) -> f64 {
        if self.pieces.is_empty() {
            return f64::INFINITY;
        }
        let base = ((u + 1e-9) / TAU).floor() * TAU;
        for rev in [0.0, TAU] {
            for p in &self.pieces {
                let x = base + rev + p.u_end;
                if x > u {
                    return x;
                }
            }
        }
        base + 2.0 * TAU
    }

    fn command(
        &self,
        segment: &Segment,
        _t: f64,
        u: f64,
        sun_dir: &Vector3<f64>,
        osc: &Matrix3<f64>,
    ) -> SailCommand {
        // The revolution from the segment's start (segments never straddle a node; the
        // nudge keeps a start a rounding error short of 2 pi n in the revolution it starts).
        let base = ((segment.u_start + 1e-9) / TAU).floor() * TAU;
        match self.piece_at(segment.mid() - base) {
            Some(p) if p.area_to_mass > 0.0 => SailCommand {
                area_to_mass: p.area_to_mass,
                normal: p.normal_at(u - base, sun_dir, osc),
            },
            _ => SailCommand::OFF,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn the_normal_is_what_each_attitude_defines() {
        // The definitions, checked by geometry over random Sun directions, orbital frames
        // and attitudes (with the edge cases cos beta = 0 and 1 and a Sun along the orbit
        // normal X2 and along Z): a unit vector; for SunTilt and SunCone at beta from the
        // Sun (n . s = cos beta); SunTilt in the plane of the Sun and X2 (X1 when the Sun lies
        // along X2), on X2's side; SunCone at the azimuth on (e1, e2) of sun_cone_frame,
        // n . e1 = sin beta cos phi and n . e2 = sin beta sin phi; Osc along the OSC
        // components given.
        let mut r = crate::control::test_uniform(17);
        for k in 0..4000 {
            let mut s = Vector3::new(r(), r(), r()).normalize();
            let m = crate::orbit::frames::osc_matrix(PI * r(), 0.5 * PI * (r() + 1.0), PI * r());
            match k % 50 {
                0 => s = m.row(1).transpose(),
                1 => s = Vector3::z(),
                _ => {}
            }
            let cb = match k % 7 {
                0 => 0.0,
                1 => 1.0,
                _ => 0.5 * (r() + 1.0),
            };
            let sb = (1.0 - cb * cb).sqrt();
            let phi = 4.0 * PI * r();
            let osc_n = Vector3::new(r(), r(), r());
            for a in [
                Attitude::SunTilt { cos_beta: cb },
                Attitude::SunCone {
                    cos_beta: cb,
                    azimuth: phi,
                },
                Attitude::Osc { normal: osc_n },
            ] {
                let n = a.normal(&s, &m);
                assert!((n.norm() - 1.0).abs() < 1e-14, "{a:?} at {s:?}: {n:?}");
                match a {
                    Attitude::SunTilt { .. } => {
                        assert!((n.dot(&s) - cb).abs() < 1e-13, "{a:?} at {s:?}");
                        let x2 = m.row(1).transpose();
                        let toward = if (x2 - s * x2.dot(&s)).norm_squared() >= 1e-20 {
                            x2
                        } else {
                            m.row(0).transpose()
                        };
                        let side = (toward - s * toward.dot(&s)).normalize();
                        assert!((n.dot(&side) - sb).abs() < 1e-13, "{a:?} at {s:?}");
                    }
                    Attitude::SunCone { .. } => {
                        assert!((n.dot(&s) - cb).abs() < 1e-13, "{a:?} at {s:?}");
                        let (e1, e2) = sun_cone_frame(&s);
                        assert!((n.dot(&e1) - sb * phi.cos()).abs() < 1e-13, "{a:?}");
                        assert!((n.dot(&e2) - sb * phi.sin()).abs() < 1e-13, "{a:?}");
                    }
                    Attitude::Osc { normal } => {
                        let got = m * n;
                        assert!((got - normal.normalize()).norm() < 1e-14, "{a:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_slewed_profile_flown_for_thousands_of_revolutions_has_no_jump_at_the_node() {
        // The simulation flies each revolution segment by segment, from where the last
        // segment ended to the profile's next switch or the revolution's end, and keeps its
        // node as a running sum of 2 pi steps, while the profile places its switches at 2 pi n
        // as a product: after some thousand revolutions the two differ in the last bits.
        // Ended at the profile's own node (node_after), every revolution's segments tile it
        // up to its last piece's end and the normal is continuous from one segment to the
        // next (closed form: a profile that turns at a finite rate has no jump; to the rounding of u), and on each
        // segment it turns no faster than the profile's fastest piece (the angle between its
        // ends over its length in u). Ended at the running sum instead, as before, some
        // revolutions end with a sliver past the profile's node, in which the profile is
        // asked for the next revolution's first piece and the normal jumps to where the
        // profile starts (here 64 deg) and back: the test counts those too.
        let s = Vector3::new(0.3, -0.5, 0.8).normalize();
        let cone =
            |cos_beta: f64, azimuth: f64| Pointing::of(Attitude::SunCone { cos_beta, azimuth });
        let (a, b, c) = (cone(0.9, 0.2), cone(0.5, 1.0), cone(0.0, 2.0));
        let turn = |u_start, u_end, from, to| SlewPiece {
            u_start,
            u_end,
            area_to_mass: 8.0,
            from,
            to,
            f_start: 0.0,
            f_end: 1.0,
        };
        let p = SlewedSchedule::new(vec![
            turn(0.0, 1e-12, a, a),
            turn(1e-12, 1.0, a, b),
            SlewPiece::hold(1.0, 5.0, 8.0, b),
            turn(5.0, TAU, b, c),
        ])
        .unwrap();
        let id = Matrix3::identity();
        let fastest = p
            .pieces()
            .iter()
            .map(|q| q.turn_angle(&s) / (q.u_end - q.u_start))
            .fold(0.0, f64::max);
        let normal = |seg: &Segment, u: f64| p.command(seg, 0.0, u, &s, &id).normal;
        // The largest jump of the normal between two segments of one revolution [rad].
        let fly = |own_node: bool| {
            let (mut rev_start, mut worst) = (0.0, 0.0f64);
            for _ in 0..3000 {
                let rev_end = if own_node {
                    p.node_after(rev_start)
                } else {
                    rev_start + TAU
                };
                let mut x = rev_start;
                let mut last: Option<Vector3<f64>> = None;
                while x < rev_end {
                    let seg = Segment {
                        u_start: x,
                        u_end: p.next_switch(x).min(rev_end),
                    };
                    let (n0, n1) = (normal(&seg, seg.u_start), normal(&seg, seg.u_end));
                    if let Some(prev) = last {
                        worst = worst.max(n0.cross(&prev).norm().atan2(n0.dot(&prev)));
                    }
                    let turned = n0.cross(&n1).norm().atan2(n0.dot(&n1));
                    assert!(
                        turned <= fastest * (seg.u_end - seg.u_start) * (1.0 + 1e-6) + 1e-15,
                        "{turned} rad over {} rad of u",
                        seg.u_end - seg.u_start
                    );
                    last = Some(n1);
                    x = seg.u_end;
                }
                rev_start += TAU;
            }
            worst
        };
        // Continuous to the rounding of u - 2 pi n (ulps of 4e-12 rad at 2 pi 3000).
        let own = fly(true);
        assert!(own < 1e-10, "a jump of {own} rad");
        let summed = fly(false);
        assert!(summed > 1.0, "{summed} rad");
    }

    #[test]
    fn half_orbit_switches_at_multiples_of_pi() {
        let s = ArcSchedule::half_orbit(0.0, 2.0).unwrap();
        assert_eq!(s.next_switch(0.0), PI);
        assert_eq!(s.next_switch(-0.1), 0.0);
        assert!((s.next_switch(PI) - TAU).abs() < 1e-15);
        assert!((s.next_switch(5.0 * PI + 0.5) - 6.0 * PI).abs() < 1e-14);
        let seg_on = Segment {
            u_start: 2.0 * PI,
            u_end: 3.0 * PI,
        };
        let seg_off = Segment {
            u_start: 3.0 * PI,
            u_end: 4.0 * PI,
        };
        let s_dir = Vector3::new(0.0, 0.0, 1.0);
        let m = Matrix3::identity();
        assert_eq!(
            s.command(&seg_on, 0.0, 2.0 * PI, &s_dir, &m).area_to_mass,
            2.0
        );
        assert_eq!(
            s.command(&seg_off, 0.0, 3.0 * PI, &s_dir, &m).area_to_mass,
            0.0
        );
    }

    #[test]
    fn tilted_normal_has_the_requested_cos_beta() {
        let s = Vector3::new(0.6, 0.0, 0.8);
        let m = Matrix3::identity();
        let n = Attitude::SunTilt { cos_beta: 0.3 }.normal(&s, &m);
        assert!((n.norm() - 1.0).abs() < 1e-15);
        assert!((n.dot(&s) - 0.3).abs() < 1e-15);
    }

    #[test]
    fn bad_arcs_are_refused_with_the_field() {
        let arc = Arc {
            u_start: 0.0,
            u_end: 1.0,
            area_to_mass: -1.0,
            attitude: Attitude::SunTilt { cos_beta: 1.0 },
        };
        let e = ArcSchedule::new(vec![arc]).unwrap_err().to_string();
        assert!(e.contains("`area_to_mass` = -1"), "{e}");
        let arc2 = Arc {
            area_to_mass: 1.0,
            u_start: 0.5,
            u_end: 2.0,
            ..arc
        };
        let arc1 = Arc {
            area_to_mass: 1.0,
            ..arc
        };
        assert!(matches!(
            ArcSchedule::new(vec![arc1, arc2]),
            Err(ScheduleError::Overlap { .. })
        ));
        let arc3 = Arc {
            area_to_mass: 1.0,
            u_end: f64::NAN,
            ..arc
        };
        assert!(
            ArcSchedule::new(vec![arc3])
                .unwrap_err()
                .to_string()
                .contains("`u_end` = NaN")
        );
    }
}
