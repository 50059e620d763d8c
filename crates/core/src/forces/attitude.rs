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
    /// The unit normal in ECI for Sun direction `s` and OSC matrix `osc`.
    pub fn normal(&self, s: &Vector3<f64>, osc: &Matrix3<f64>) -> Vector3<f64> {
        match *self {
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
                let sb = (1.0 - cos_beta * cos_beta).max(0.0).sqrt();
                s * cos_beta + e * sb
            }
            Attitude::SunCone { cos_beta, azimuth } => {
                // e1 = Z x S: fixed by the Sun alone, the same for any estimate of the orbit.
                let mut e1 = Vector3::new(-s.y, s.x, 0.0);
                if e1.norm_squared() < 1e-20 {
                    e1 = Vector3::x();
                }
                let e1 = e1.normalize();
                let e2 = s.cross(&e1);
                let sb = (1.0 - cos_beta * cos_beta).max(0.0).sqrt();
                let (sp, cp) = azimuth.sin_cos();
                s * cos_beta + (e1 * cp + e2 * sp) * sb
            }
            Attitude::Osc { normal } => (osc.transpose() * normal).normalize(),
        }
    }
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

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
