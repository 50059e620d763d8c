//! Averaged theory: per-revolution changes of the elements (Omega, i, p, q, k) to first order
//! in the perturbation, from J2 (the paper's eqs. 4-5) and from a sail on any set of arcs
//! (closed form for circular orbits and a black sail, the paper's sec. 4; Gauss-Legendre
//! quadrature of eq. (1) with frozen elements otherwise).
//!
//! "Per revolution" means per 2 pi of the argument of latitude u (the paper's dA/dN).

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::ops::{Add, Mul, Sub};

use crate::environment::body::Body;
use crate::forces::attitude::{ArcSchedule, Attitude};
use crate::forces::sail_acceleration;
use crate::orbit::elements::OrbitElements;
use crate::orbit::frames::osc_matrix;

/// Per-revolution changes of (Omega, i, p, q, k).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ElementDrift {
    /// Change of Omega [rad/rev].
    pub raan: f64,
    /// Change of i [rad/rev].
    pub inc: f64,
    /// Change of p [m/rev].
    pub p: f64,
    /// Change of q [1/rev].
    pub q: f64,
    /// Change of k [1/rev].
    pub k: f64,
}

impl ElementDrift {
    /// As an array (Omega, i, p, q, k).
    pub fn to_array(&self) -> [f64; 5] {
        [self.raan, self.inc, self.p, self.q, self.k]
    }
}

impl Add for ElementDrift {
    type Output = ElementDrift;
    fn add(self, o: ElementDrift) -> ElementDrift {
        ElementDrift {
            raan: self.raan + o.raan,
            inc: self.inc + o.inc,
            p: self.p + o.p,
            q: self.q + o.q,
            k: self.k + o.k,
        }
    }
}

impl Sub for ElementDrift {
    type Output = ElementDrift;
    fn sub(self, o: ElementDrift) -> ElementDrift {
        self + o * -1.0
    }
}

impl Mul<f64> for ElementDrift {
    type Output = ElementDrift;
    fn mul(self, s: f64) -> ElementDrift {
        ElementDrift {
            raan: self.raan * s,
            inc: self.inc * s,
            p: self.p * s,
            q: self.q * s,
            k: self.k * s,
        }
    }
}

/// J2 drift per revolution, the paper's eq. (4) with gamma = 1:
/// dOmega/dN = -2 pi delta cos i / (mu p²), di = dp = 0,
/// dq/dN = pi delta (5 sin² i - 4) k / (mu p²), dk/dN = -pi delta (5 sin² i - 4) q / (mu p²).
pub fn j2_drift(body: &Body, el: &OrbitElements) -> ElementDrift {
    let c = PI * body.delta() / (body.mu * el.p * el.p);
    let s2 = el.inc.sin().powi(2);
    ElementDrift {
        raan: -2.0 * c * el.inc.cos(),
        inc: 0.0,
        p: 0.0,
        q: c * (5.0 * s2 - 4.0) * el.k,
        k: -c * (5.0 * s2 - 4.0) * el.q,
    }
}

/// Differential J2 drift per revolution, deputy minus chief (eq. 4; eq. 5 for circular
/// orbits).
pub fn differential_j2_drift(
    body: &Body,
    chief: &OrbitElements,
    deputy: &OrbitElements,
) -> ElementDrift {
    j2_drift(body, deputy) - j2_drift(body, chief)
}

/// The Sun direction's components in a satellite's orbit geometry, for the closed forms:
/// S . X1(u) = -A sin u + B cos u, S . X3(u) = A cos u + B sin u, S . X2 = D, with
/// A = s1 cos Omega + s2 sin Omega (the paper's (9)),
/// B = -s1 sin Omega cos i + s2 cos Omega cos i + s3 sin i (after (9)),
/// D = s1 sin Omega sin i - s2 cos Omega sin i + s3 cos i (after (7); (8c)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SunGeometry {
    /// A [-].
    pub a: f64,
    /// B [-].
    pub b: f64,
    /// D = S . X2 [-].
    pub d: f64,
}

impl SunGeometry {
    /// A, B, D of Sun direction `s` for node `raan` and inclination `inc` [rad].
    pub fn new(s: &Vector3<f64>, raan: f64, inc: f64) -> Self {
        let (so, co) = raan.sin_cos();
        let (si, ci) = inc.sin_cos();
        SunGeometry {
            a: s.x * co + s.y * so,
            b: -s.x * so * ci + s.y * co * ci + s.z * si,
            d: s.x * so * si - s.y * co * si + s.z * ci,
        }
    }

    /// The angle between S and the orbit normal X2 [rad], in [0, pi].
    pub fn normal_angle(&self) -> f64 {
        self.d.clamp(-1.0, 1.0).acos()
    }
}

/// Closed-form per-revolution drift of a circular orbit (q = k = 0, r = p) from a **black**
/// sail facing the Sun with effective area-to-mass ratio `c_eff` = A cos(beta) / m0 [m²/kg],
/// constant on each arc `[u1, u2]` of `arcs` (u1 < u2, radians), under pressure `pressure`
/// [N/m²] (the paper's sec. 4, generalised to A != 0):
/// - dOmega = -(C p² D / (mu sin i)) int sin u,
/// - di = -(C p² D / mu) int cos u,
/// - dp = -(2 C p³ / mu) int (-A sin u + B cos u),
/// - dq = -(C p² / mu) int (-A sin u cos u + B (1 + cos² u)),
/// - dk = -(C p² / mu) int (-A (1 + sin² u) + B sin u cos u),
///
/// with C = P c_eff and the integrals over the arcs.
pub fn sail_drift_circular_black(
    mu: f64,
    el: &OrbitElements,
    sun_dir: &Vector3<f64>,
    pressure: f64,
    arcs: &[(f64, f64, f64)],
) -> ElementDrift {
    let g = SunGeometry::new(sun_dir, el.raan, el.inc);
    let p = el.p;
    let mut out = ElementDrift::default();
    for &(u1, u2, c_eff) in arcs {
        let c = pressure * c_eff;
        let i_s = u1.cos() - u2.cos();
        let i_c = u2.sin() - u1.sin();
        let i_sc = 0.5 * (u2.sin().powi(2) - u1.sin().powi(2));
        let half = 0.5 * (u2 - u1);
        let quarter = 0.25 * ((2.0 * u2).sin() - (2.0 * u1).sin());
        let i_cc = half + quarter;
        let i_ss = half - quarter;
        let k2 = c * p * p / mu;
        out.raan += -k2 * g.d / el.inc.sin() * i_s;
        out.inc += -k2 * g.d * i_c;
        out.p += -2.0 * k2 * p * (-g.a * i_s + g.b * i_c);
        out.q += -k2 * (-g.a * i_sc + g.b * (u2 - u1 + i_cc));
        out.k += -k2 * (-g.a * (u2 - u1 + i_ss) + g.b * i_sc);
    }
    out
}

/// Gauss-Legendre nodes and weights on [-1, 1] for `N` points (Newton on P_N; Abramowitz &
/// Stegun 25.4.29).
pub fn gauss_legendre<const N: usize>() -> ([f64; N], [f64; N]) {
    let mut x = [0.0; N];
    let mut w = [0.0; N];
    let n = N as f64;
    for i in 0..N {
        let mut z = (PI * (i as f64 + 0.75) / (n + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, z);
            for j in 2..=N {
                let jf = j as f64;
                let p2 = ((2.0 * jf - 1.0) * z * p1 - (jf - 1.0) * p0) / jf;
                p0 = p1;
                p1 = p2;
            }
            let pn = if N == 1 { z } else { p1 };
            let pnm1 = if N == 1 { 1.0 } else { p0 };
            dp = n * (z * pn - pnm1) / (z * z - 1.0);
            let dz = pn / dp;
            z -= dz;
            if dz.abs() < 1e-16 {
                break;
            }
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
    (x, w)
}

/// The integrand of the first-order average: eq. (1) with gamma = 1, frozen elements
/// (Omega, i, p, q, k) at argument of latitude u, for OSC acceleration f = (F1, F2, F3).
pub fn gauss_rates_first_order(mu: f64, el: &OrbitElements, u: f64, f: &Vector3<f64>) -> [f64; 5] {
    gauss_rates_first_order_trig(mu, el, u.sin_cos(), el.inc.sin_cos(), f)
}

/// [`gauss_rates_first_order`] with (sin u, cos u) and (sin i, cos i) given, for callers that
/// evaluate many forces at one point (the same numbers, bit for bit).
pub fn gauss_rates_first_order_trig(
    mu: f64,
    el: &OrbitElements,
    (su, cu): (f64, f64),
    (si, ci): (f64, f64),
    f: &Vector3<f64>,
) -> [f64; 5] {
    let cot = ci / si;
    let r = el.p / (1.0 + el.q * cu + el.k * su);
    let r2_mu = r * r / mu;
    let r3_mup = r2_mu * r / el.p;
    let rp = r / el.p;
    [
        r3_mup * su / si * f.y,
        r3_mup * f.y * cu,
        2.0 * r2_mu * r * f.x,
        r2_mu * (f.z * su + f.x * ((1.0 + rp) * cu + rp * el.q) + f.y * rp * el.k * su * cot),
        r2_mu * (-f.z * cu + f.x * ((1.0 + rp) * su + rp * el.k) - f.y * rp * el.q * su * cot),
    ]
}

/// The along-track displacement by the end of the revolution [m per rad of u], at the next
/// node, that the sail's first-order rates `rates` = d(Omega, i, p, q, k)/du at argument of
/// latitude `u` [rad] from the node give an orbit of semi-latus rectum `p` [m], near
/// circular: -(3/2) (2 pi - u) dp/du - 2 p sin(u) dq/du + 2 p (cos(u) - 1) dk/du.
///
/// Derivation: the along-track phase lambda = u + cos(i) Omega advances at
/// dlambda/dt = h / r² = sqrt(mu / p³) (1 + q cos u + k sin u)², which changes by the factor
/// 1 - (3/2) dp / p + 2 (dq cos u + dk sin u) (near circular) for changes dp, dq, dk
/// accumulated since the node (the node's own motion cancels in lambda). Integrating over the rest of the
/// revolution (and swapping the order of the integrals) gives the kernel above. Every later
/// revolution adds -3 pi dp (the averaged model's along-track drift) and nothing from dq,
/// dk (their cos u, sin u average to zero): the kernel is what the averaged model misses in
/// the revolution the sail flies (docs/method.md, sec. 8.2).
pub fn along_track_kernel(p: f64, u: f64, rates: &[f64; 5]) -> f64 {
    along_track_kernel_trig(p, u, u.sin_cos(), rates)
}

/// [`along_track_kernel`] with (sin u, cos u) given (the same number, bit for bit).
pub fn along_track_kernel_trig(p: f64, u: f64, (su, cu): (f64, f64), rates: &[f64; 5]) -> f64 {
    -1.5 * (2.0 * PI - u) * rates[2] - 2.0 * p * su * rates[3] + 2.0 * p * (cu - 1.0) * rates[4]
}

/// Integrates `rate(u)` (five components) over [u1, u2] by 16-point Gauss-Legendre on
/// sub-intervals of at most pi/8.
pub fn quadrature<F: FnMut(f64) -> [f64; 5]>(u1: f64, u2: f64, mut rate: F) -> [f64; 5] {
    let (x, w) = gauss_legendre::<16>();
    let n = (((u2 - u1) / (PI / 8.0)).ceil() as usize).max(1);
    let h = (u2 - u1) / n as f64;
    let mut acc = [0.0; 5];
    for j in 0..n {
        let a = u1 + j as f64 * h;
        for (xi, wi) in x.iter().zip(w.iter()) {
            let u = a + 0.5 * h * (xi + 1.0);
            let r = rate(u);
            for c in 0..5 {
                acc[c] += 0.5 * h * wi * r[c];
            }
        }
    }
    acc
}

/// Per-revolution drift from a sail with reflectivity `reflectivity` flying `schedule`, for
/// frozen elements `el` and a fixed Sun direction `sun_dir`, by quadrature of eq. (1) with
/// gamma = 1 (first order). Works for any eccentricity, attitude and reflectivity; shadow is
/// ignored (the sail is taken as lit).
pub fn sail_drift(
    mu: f64,
    el: &OrbitElements,
    sun_dir: &Vector3<f64>,
    pressure: f64,
    reflectivity: f64,
    schedule: &ArcSchedule,
) -> ElementDrift {
    let mut total = [0.0; 5];
    for arc in schedule.arcs() {
        let part = quadrature(arc.u_start, arc.u_end, |u| {
            let m: Matrix3<f64> = osc_matrix(el.raan, el.inc, u);
            let n = arc.attitude.normal(sun_dir, &m);
            let a = sail_acceleration(pressure, arc.area_to_mass, reflectivity, sun_dir, &n);
            gauss_rates_first_order(mu, el, u, &(m * a))
        });
        for c in 0..5 {
            total[c] += part[c];
        }
    }
    ElementDrift {
        raan: total[0],
        inc: total[1],
        p: total[2],
        q: total[3],
        k: total[4],
    }
}

/// The black-sail arcs of a schedule as (u1, u2, A cos(beta) / m0) triples, for
/// [`sail_drift_circular_black`]. Arcs with an [`Attitude::Osc`] normal are
/// skipped.
pub fn black_arcs(schedule: &ArcSchedule) -> Vec<(f64, f64, f64)> {
    schedule
        .arcs()
        .iter()
        .filter_map(|a| match a.attitude {
            Attitude::SunTilt { cos_beta } | Attitude::SunCone { cos_beta, .. } => {
                Some((a.u_start, a.u_end, a.area_to_mass * cos_beta))
            }
            Attitude::Osc { .. } => None,
        })
        .collect()
}

/// First-order J2 nodal period [s]: the time per 2 pi of u of an orbit that is circular and
/// osculating at its node (q = k = 0 at u = 0), of semi-latus rectum `p` [m] and inclination
/// `inc` [rad].
///
/// Derivation (eqs. 1-3, first order in eps = delta / (mu p²)): integrating from u = 0,
/// p(u) = p0 (1 - 2 eps sin² i sin² u),
/// q(u) = eps [(3 sin² i - 1)(1 - cos u) - (7/3) sin² i (1 - cos³ u)],
/// k(u) = eps [sin u - (7/3) sin² i sin³ u] and gamma = 1 + 2 eps cos² i sin² u; then
/// dt/du = r² / (sqrt(mu p) gamma) integrates over a revolution to
/// T_N = 2 pi sqrt(p0³ / mu) [1 + (eps / 2)(5 sin² i - 6)].
///
/// Two such orbits with different inclinations separate along-track at equal time by
/// -r (2 pi / T) dT_N per revolution (plus the node term r cos i dOmega): this is the
/// equal-time drift that the paper's conditions (8)-(13) never target (docs/method.md, sec. 6.5).
pub fn nodal_period_circular(body: &Body, p: f64, inc: f64) -> f64 {
    let eps = body.delta() / (body.mu * p * p);
    2.0 * PI * (p * p * p / body.mu).sqrt() * (1.0 + 0.5 * eps * (5.0 * inc.sin().powi(2) - 6.0))
}

pub use crate::orbit::mean::j2_secular_rates;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::attitude::Arc;
    use approx::assert_relative_eq;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        // 16 points are exact for degree <= 31: int_{-1}^{1} x^30 = 2/31.
        let (x, w) = gauss_legendre::<16>();
        let s: f64 = x.iter().zip(w.iter()).map(|(x, w)| w * x.powi(30)).sum();
        assert_relative_eq!(s, 2.0 / 31.0, max_relative = 1e-13);
        let total: f64 = w.iter().sum();
        assert_relative_eq!(total, 2.0, max_relative = 1e-14);
    }

    #[test]
    fn closed_form_and_quadrature_agree() {
        let mu = Body::EARTH.mu;
        let el = OrbitElements::circular(2.58, 1.218, 7.4e6, 0.0).unwrap();
        let s = Vector3::new(0.3, -0.5, 0.7).normalize();
        let schedule = ArcSchedule::new(vec![
            Arc {
                u_start: 0.3,
                u_end: 2.0,
                area_to_mass: 3.0,
                attitude: Attitude::SunTilt { cos_beta: 0.7 },
            },
            Arc {
                u_start: 4.0,
                u_end: 6.5,
                area_to_mass: 1.5,
                attitude: Attitude::SunTilt { cos_beta: 1.0 },
            },
        ])
        .unwrap();
        let quad = sail_drift(mu, &el, &s, 4.56e-6, 0.0, &schedule);
        let closed = sail_drift_circular_black(mu, &el, &s, 4.56e-6, &black_arcs(&schedule));
        for (a, b) in quad.to_array().iter().zip(closed.to_array().iter()) {
            assert_relative_eq!(a, b, max_relative = 1e-11, epsilon = 1e-25);
        }
    }

    #[test]
    fn paper_identities_hold_when_the_sun_is_on_the_normal() {
        // With S along X2 (A = B = 0) a half-orbit black sail moves only Omega (sec. 4).
        let mu = Body::EARTH.mu;
        let el = OrbitElements::circular(0.4, 1.1, 7.4e6, 0.0).unwrap();
        let x2 = osc_matrix(el.raan, el.inc, 0.0).row(1).transpose();
        let d = sail_drift_circular_black(mu, &el, &x2, 4.56e-6, &[(0.0, PI, 10.0)]);
        assert!(d.raan.abs() > 1e-6);
        assert!(d.inc.abs() < 1e-20 && d.p.abs() < 1e-12 && d.q.abs() < 1e-20 && d.k.abs() < 1e-20);
        // dOmega = -2 C p² / (mu sin i) on [0, pi] with D = 1.
        assert_relative_eq!(
            d.raan,
            -2.0 * 4.56e-5 * 7.4e6 * 7.4e6 / (mu * 1.1f64.sin()),
            max_relative = 1e-14
        );
    }

    #[test]
    fn j2_drift_is_eq5_for_circular_orbits() {
        let b = Body::EARTH;
        let c = OrbitElements::circular(0.0, 1.2, 7.4e6, 0.0).unwrap();
        let d = OrbitElements::circular(0.0, 1.21, 7.4e6, 0.0).unwrap();
        let diff = differential_j2_drift(&b, &c, &d);
        let expect =
            -2.0 * b.delta() * PI / b.mu * (1.21f64.cos() - 1.2f64.cos()) / 7.4e6f64.powi(2);
        assert_relative_eq!(diff.raan, expect, max_relative = 1e-12);
        assert_eq!((diff.inc, diff.p, diff.q, diff.k), (0.0, 0.0, 0.0, 0.0));
    }
}
