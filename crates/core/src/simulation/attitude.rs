//! The sail's attitude history over a run: where the normal pointed and how fast it turned,
//! recorded at the edges of every piece of the flown profile (and halfway through each turn).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::dynamics::Environment;
use crate::forces::attitude::{SailControl, Segment};
use crate::orbit::elements::{OrbitElements, State};
use crate::orbit::frames::osc_matrix;

/// The sail normal's history, one row per recorded instant, in time order. Where the normal
/// jumps (instantaneous slews), two rows share a time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct AttitudeHistory {
    /// Time [s].
    pub t: Vec<f64>,
    /// Angle between the lit face's normal and the Sun direction [rad], in [0, pi/2]
    /// (pi/2: edge-on); NaN while the sail is off (no area).
    pub sun_angle: Vec<f64>,
    /// Mean angular rate of the normal over the piece the row belongs to [rad/s]: the angle
    /// between its normals at the piece's ends over its duration (the Sun's own motion,
    /// about 2e-7 rad/s, on a hold).
    pub slew_rate: Vec<f64>,
}

impl AttitudeHistory {
    /// Records the piece of the profile `control` flown over `seg`, from the Gauss state
    /// `y0` at its start to `y1` at its end (time in component 5 [s]).
    pub(crate) fn record<C: SailControl + ?Sized>(
        &mut self,
        env: &Environment,
        control: &C,
        seg: &Segment,
        y0: &State,
        y1: &State,
    ) {
        let (t0, t1) = (y0[5], y1[5]);
        if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
            return;
        }
        let at = |u: f64, y: &State, t: f64| {
            let el = OrbitElements::from_gauss(y, u);
            let sun = env.sun.position(t);
            let s = sun / sun.norm();
            let m = osc_matrix(el.raan, el.inc, u);
            let c = control.command(seg, t, u, &s, &m);
            let angle = if c.area_to_mass > 0.0 {
                c.normal.dot(&s).abs().clamp(0.0, 1.0).acos()
            } else {
                f64::NAN
            };
            (c.normal, angle, c.area_to_mass > 0.0)
        };
        let (n0, a0, on0) = at(seg.u_start, y0, t0);
        let (n1, a1, on1) = at(seg.u_end, y1, t1);
        // Edge-on at both ends, the two-sided sail's N and -N are one attitude (a profile
        // may change the sign there): the turn is the line's.
        let edge = |a: f64| (a - std::f64::consts::FRAC_PI_2).abs() < 1e-6;
        let turned = if edge(a0) && edge(a1) {
            angle_between(&n0, &n1).min(angle_between(&n0, &-n1))
        } else {
            angle_between(&n0, &n1)
        };
        // A turn under 1e-10 rad is below what the normals resolve (pieces a few
        // microseconds long at the edges): no measurable rate.
        let rate = if on0 && on1 && turned > 1e-10 {
            turned / (t1 - t0)
        } else {
            0.0
        };
        self.push(t0, a0, rate);
        if turned > 1e-6 {
            // Halfway in u, at the time interpolated linearly (t(u) is nearly linear).
            let um = 0.5 * (seg.u_start + seg.u_end);
            let tm = 0.5 * (t0 + t1);
            let (_, am, _) = at(um, y0, tm);
            self.push(tm, am, rate);
        }
        self.push(t1, a1, rate);
    }

    fn push(&mut self, t: f64, angle: f64, rate: f64) {
        self.t.push(t);
        self.sun_angle.push(angle);
        self.slew_rate.push(rate);
    }

    /// The largest slew rate recorded [rad/s] (0 for an empty history).
    pub fn max_slew_rate(&self) -> f64 {
        self.slew_rate.iter().copied().fold(0.0, f64::max)
    }
}

/// The angle between two vectors [rad], accurate for small angles too.
fn angle_between(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}
