//! Property tests (proptest) of the core over random orbits: p from 6.6e6 m to 4.2e7 m,
//! inclinations away from 0 and 180 deg of both signs (the paper's negative inclinations
//! included), and near-circular orbits (e < 0.01) unless said otherwise.
//!
//! Each property says where its expected value comes from: closed-form theory, an independent
//! model, or the paper. Integration-heavy properties run 32-64 cases.

use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use sailform_core::averaged::{black_arcs, j2_drift, sail_drift, sail_drift_circular_black};
use sailform_core::control::{Arc, ArcSchedule, Attitude, NoSail};
use sailform_core::dynamics::{Dynamics, Environment, propagate_gauss_u};
use sailform_core::elements::wrap_pi;
use sailform_core::frames::{osc_matrix, osc_matrix_of_state, relative_position};
use sailform_core::integrators::Settings;
use sailform_core::perturbations::{
    Force, J2, Sail, j2_acceleration_eci, j2_acceleration_osc, sail_acceleration,
};
use sailform_core::shadow::ShadowModel;
use sailform_core::{Body, KeplerElements, OrbitElements, SOLAR_PRESSURE, State};
use std::f64::consts::{PI, TAU};

const MU: f64 = Body::EARTH.mu;

/// Angles [rad].
const RAD: f64 = 1.0;

/// Smallest and largest semi-latus rectum of the random orbits [m]: just above the
/// atmosphere to geostationary.
const P_MIN: f64 = 6.6e6;
const P_MAX: f64 = 4.2e7;

/// DOP853 at rtol = atol = 1e-12.
fn tight() -> Settings {
    Settings {
        rtol: 1e-12,
        atol: 1e-12,
        ..Settings::default()
    }
}

/// An inclination with |i| in [i_min, 180 deg - i_min], either sign.
fn inclination(i_min_deg: f64) -> impl Strategy<Value = f64> {
    (
        i_min_deg.to_radians()..(180.0 - i_min_deg).to_radians(),
        any::<bool>(),
    )
        .prop_map(|(i, negative)| if negative { -i } else { i })
}

/// Random elements with p in [P_MIN, P_MAX], e in [0, e_max), any node, perigee and u.
fn orbit(e_max: f64, i_min_deg: f64) -> impl Strategy<Value = OrbitElements> {
    (
        -PI..TAU,
        inclination(i_min_deg),
        P_MIN..P_MAX,
        0.0..e_max,
        0.0..TAU,
        -PI..3.0 * PI,
    )
        .prop_map(|(raan, inc, p, e, argp, u)| {
            OrbitElements::new(raan, inc, p, e * argp.cos(), e * argp.sin(), u)
                .expect("the strategy generates valid elements")
        })
}

/// A unit vector from two uniform numbers (uniform on the sphere).
fn unit_vector() -> impl Strategy<Value = Vector3<f64>> {
    (-1.0..=1.0f64, 0.0..TAU).prop_map(|(z, phi): (f64, f64)| {
        let s = (1.0 - z * z).max(0.0).sqrt();
        Vector3::new(s * phi.cos(), s * phi.sin(), z)
    })
}

fn position(s: &State) -> Vector3<f64> {
    Vector3::new(s[0], s[1], s[2])
}

fn velocity(s: &State) -> Vector3<f64> {
    Vector3::new(s[3], s[4], s[5])
}

/// Largest entry of |a - b|.
fn max_abs_diff(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).amax()
}

/// Integration floor of a one-revolution Gauss-in-u run at rtol = atol = 1e-12: ~50 steps,
/// each with a local error at most ~1e-12 (relative for p, absolute for the angles and q, k),
/// gives at most ~1e-11 (we observe ~1e-13).
const FLOOR: f64 = 1e-11;

/// The one-revolution change (Omega, i, p, q, k) of a Gauss-in-u run from u0 to u0 + 2 pi.
fn one_revolution(
    env: &Environment,
    forces: &[Force],
    schedule: Option<&ArcSchedule>,
    el: &OrbitElements,
) -> [f64; 5] {
    let end = match schedule {
        Some(s) => {
            let d = Dynamics {
                env,
                forces,
                control: s,
            };
            propagate_gauss_u(&d, el, 0.0, el.u + TAU, &tight(), |_| {})
        }
        None => {
            let d = Dynamics {
                env,
                forces,
                control: &NoSail,
            };
            propagate_gauss_u(&d, el, 0.0, el.u + TAU, &tight(), |_| {})
        }
    }
    .expect("one-revolution propagation");
    let f = end.elements;
    [
        f.raan - el.raan,
        f.inc - el.inc,
        f.p - el.p,
        f.q - el.q,
        f.k - el.k,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Eq. (3) (J2 in the OSC frame) equals the ECI gradient of the J2 potential (Montenbruck
    /// & Gill eq. 3.30) rotated into OSC, both with the paper's matrix (sec. 3) and with the
    /// frame built from r and v: two independent formulas of the same vector. Tolerance:
    /// 1e-12 of |F|, a few hundred ulps for ~30 floating-point operations in each.
    #[test]
    fn eq3_equals_the_rotated_eci_gradient(el in orbit(0.01, 10.0)) {
        let body = Body::EARTH;
        let s = el.to_state(body.mu);
        let eci = j2_acceleration_eci(&body, &position(&s));
        let eq3 = j2_acceleration_osc(&body, el.radius(), el.inc, el.u);
        let tol = 1e-12 * eq3.norm();
        let paper = osc_matrix(el.raan, el.inc, el.u) * eci;
        let of_state = osc_matrix_of_state(&s) * eci;
        prop_assert!((paper - eq3).amax() <= tol, "paper matrix: {paper} vs eq3 {eq3}");
        prop_assert!((of_state - eq3).amax() <= tol, "state frame: {of_state} vs eq3 {eq3}");
    }

    /// Element round trip OrbitElements -> state -> elements returns the canonical
    /// representation (i in (0, pi)) of the same orbit (`from_state` is documented to). Near
    /// e = 0 the perigee is undefined, so q, k and u are compared, never omega. Tolerances:
    /// 1e-12 relative for p and 1e-12 rad / 1e-12 absolute for angles and q, k, some 1e3-1e4
    /// ulps: the conversions are a few dozen operations, and |sin i| >= sin 5 deg keeps the
    /// node well conditioned.
    #[test]
    fn elements_state_elements_round_trip(
        el in prop_oneof![orbit(0.01, 5.0), orbit(0.8, 5.0)],
        circular in any::<bool>(),
    ) {
        let el = if circular { OrbitElements { q: 0.0, k: 0.0, ..el } } else { el };
        let back = OrbitElements::from_state(&el.to_state(MU), MU).expect("valid state");
        let c = el.canonical();
        prop_assert!(back.inc > 0.0 && back.inc < PI);
        prop_assert!(((back.p - c.p) / c.p).abs() <= 1e-12, "p {} vs {}", back.p, c.p);
        prop_assert!(wrap_pi(back.raan - c.raan).abs() <= 1e-12 * RAD);
        prop_assert!((back.inc - c.inc).abs() <= 1e-12 * RAD);
        prop_assert!(wrap_pi(back.u - c.u).abs() <= 1e-12 * RAD);
        prop_assert!((back.q - c.q).abs() <= 1e-12, "q {} vs {}", back.q, c.q);
        prop_assert!((back.k - c.k).abs() <= 1e-12, "k {} vs {}", back.k, c.k);
    }

    /// Kepler <-> nonsingular: p = a (1 - e²), q = e cos omega, k = e sin omega,
    /// u = omega + nu (eq. 2 and the definitions) and back, including through the flipped
    /// (negative-inclination) representation, which `to_kepler` must map back to i in (0, pi).
    /// e >= 1e-3 so that omega is defined to ~1e-13 rad; tolerances as in the round trip above.
    #[test]
    fn kepler_nonsingular_round_trip(
        a in P_MIN..P_MAX,
        e in 1e-3..0.8,
        inc in 5f64.to_radians()..175f64.to_radians(),
        raan in 0.0..TAU,
        argp in 0.0..TAU,
        nu in 0.0..TAU,
        flip in any::<bool>(),
    ) {
        let kep = KeplerElements { a, e, inc, raan, argp, true_anomaly: nu };
        let el = OrbitElements::from_kepler(&kep).expect("valid Kepler elements");
        prop_assert!(((el.p - a * (1.0 - e * e)) / el.p).abs() <= 1e-15);
        prop_assert!((el.e() - e).abs() <= 1e-15);
        let el = if flip { el.flipped() } else { el };
        let back = el.to_kepler();
        prop_assert!(((back.a - a) / a).abs() <= 1e-12);
        prop_assert!((back.e - e).abs() <= 1e-12);
        prop_assert!((back.inc - inc).abs() <= 1e-12 * RAD);
        prop_assert!(wrap_pi(back.raan - raan).abs() <= 1e-12 * RAD);
        prop_assert!(wrap_pi(back.argp - argp).abs() <= 1e-12 * RAD);
        prop_assert!(wrap_pi(back.true_anomaly - nu).abs() <= 1e-12 * RAD);
        // Through Cartesian too: both routes give the same state.
        let s1 = kep.to_state(MU).expect("valid");
        let s2 = back.to_state(MU).expect("valid");
        prop_assert!((position(&s1) - position(&s2)).norm() <= 1e-12 * position(&s1).norm());
    }

    /// (Omega, i, q, k, u) and (Omega + pi, -i, -q, -k, u + pi) are the same orbit and point
    /// (docs/method.md, sec. 6.4): `flipped` and `canonical` give the same Cartesian state. The
    /// state is a product of sines and cosines of shifted angles, so it agrees to round-off:
    /// 1e-13 of |r| and |v|.
    #[test]
    fn flipped_and_canonical_are_the_same_state(el in orbit(0.01, 1.0)) {
        let s = el.to_state(MU);
        let (r, v) = (position(&s).norm(), velocity(&s).norm());
        for other in [el.flipped(), el.canonical(), el.flipped().flipped()] {
            let o = other.to_state(MU);
            prop_assert!((position(&o) - position(&s)).norm() <= 1e-13 * r);
            prop_assert!((velocity(&o) - velocity(&s)).norm() <= 1e-13 * v);
        }
        prop_assert!(el.canonical().inc > 0.0 && el.canonical().inc < PI);
    }

    /// The paper's OSC matrix is a rotation: M Mᵀ = I and det M = +1 (X2 = X3 x X1, a
    /// right-handed frame), to round-off (1e-14); its third row is r / |r| and its second row
    /// h / |h| of the state the elements give (the definitions of X3 and X2, sec. 2).
    #[test]
    fn osc_matrix_is_a_rotation(el in orbit(0.01, 1.0)) {
        let m = osc_matrix(el.raan, el.inc, el.u);
        prop_assert!(max_abs_diff(&(m * m.transpose()), &Matrix3::identity()) <= 1e-14);
        prop_assert!((m.determinant() - 1.0).abs() <= 1e-14);
        let s = el.to_state(MU);
        let r = position(&s);
        let h = r.cross(&velocity(&s));
        prop_assert!((m.row(2).transpose() - r / r.norm()).amax() <= 1e-14);
        prop_assert!((m.row(1).transpose() - h / h.norm()).amax() <= 1e-13);
        let ms = osc_matrix_of_state(&s);
        prop_assert!(max_abs_diff(&(ms * ms.transpose()), &Matrix3::identity()) <= 1e-14);
        prop_assert!((ms.determinant() - 1.0).abs() <= 1e-14);
    }

    /// The chief sits exactly at the origin of its own relative frame, and a deputy placed at
    /// the offset d1 X1 + d2 X2 + d3 X3 (built from the paper's matrix, not the state's) comes
    /// back as (d1, d2, d3). Tolerance 1e-7 m: a few ulps of a coordinate of 4.2e7 m (7.5e-9 m).
    #[test]
    fn relative_position_has_the_chief_at_the_origin(
        el in orbit(0.01, 1.0),
        d in prop::array::uniform3(-1e4..1e4f64),
    ) {
        let chief = el.to_state(MU);
        prop_assert_eq!(relative_position(&chief, &chief), Vector3::zeros());
        let m = osc_matrix(el.raan, el.inc, el.u);
        let offset = m.transpose() * Vector3::from(d);
        let mut deputy = chief;
        for j in 0..3 {
            deputy[j] += offset[j];
        }
        let rel = relative_position(&chief, &deputy);
        prop_assert!((rel - Vector3::from(d)).amax() <= 1e-7, "{rel} vs {d:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Every shadow model returns a finite illumination in [0, 1] (Montenbruck & Gill sec.
    /// 3.4.2: a fraction of the Sun's disc), for random satellites from inside the body to
    /// beyond GEO, and in particular near the shadow's edge, where the conical model's
    /// penumbra formula is evaluated.
    #[test]
    fn illumination_is_in_the_unit_interval(
        s in unit_vector(),
        sun_distance in 0.97e11..1.03e11f64,
        dir in unit_vector(),
        radius in 0.0..5e7f64,
        behind in 0.0..5e7f64,
        side in 0.9..1.1f64,
        body_radius in prop_oneof![Just(6_378_137.0), 1e6..1e7f64],
        near_edge in any::<bool>(),
    ) {
        let r_sun = s * sun_distance * 1.5;
        let r_sat = if near_edge {
            // Behind the body at `side` body radii from the Sun line.
            let perp = (dir - s * dir.dot(&s)).try_normalize(1e-9).unwrap_or_else(|| s.cross(&Vector3::x()).normalize());
            -s * behind + perp * (side * body_radius)
        } else {
            dir * radius
        };
        for model in [ShadowModel::None, ShadowModel::Cylindrical, ShadowModel::Conical] {
            let nu = model.illumination(&r_sat, &r_sun, body_radius);
            prop_assert!(nu.is_finite() && (0.0..=1.0).contains(&nu), "{model:?}: {nu}");
        }
    }

    /// Radiation pressure pushes away from the Sun (eq. 6: the sail is two-sided, its lit
    /// face's normal n has n . S = |N . S|). Independent closed form of the along-Sun
    /// component (eq. 6 dotted with S): F . S = -P (A/m) c [(1 - eps') + 2 eps' c²] with
    /// c = |N . S|, which is <= 0. Checked to 1e-12 of P A/m plus the sign itself.
    #[test]
    fn sail_force_never_points_to_the_sun(
        s in unit_vector(),
        n in unit_vector(),
        pressure in 1e-7..1e-5f64,
        area_to_mass in prop_oneof![Just(0.0), 0.0..100.0f64],
        reflectivity in 0.0..=1.0f64,
    ) {
        let f = sail_acceleration(pressure, area_to_mass, reflectivity, &s, &n);
        let along = f.dot(&s);
        prop_assert!(along <= 0.0, "F . S = {along:e} > 0");
        let c = n.dot(&s).abs();
        let expected = -pressure * area_to_mass * c * ((1.0 - reflectivity) + 2.0 * reflectivity * c * c);
        prop_assert!((along - expected).abs() <= 1e-12 * pressure * area_to_mass);
    }
}

// ---------------------------------------------------------------------------------------------
// Averaged theory against one integrated revolution.

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The integrated one-revolution change under J2 (Gauss in u from the node u0 = 0 to 2 pi,
    /// exact gamma) matches the paper's eq. (4) (`averaged::j2_drift`) to first order.
    ///
    /// Why: eq. (4) is the first-order integral of eq. (1) over one revolution with frozen
    /// elements. Osculating short-period terms are 2 pi-periodic in u, so they cancel over a
    /// full revolution at first order; what is left is of second order. With
    /// eps = J2 (R/p)² and s = 3 pi eps = 2 pi delta / (mu p²) (the coefficient of eq. 4; a
    /// first-order change per revolution is at most ~s), the bounds are:
    /// - Omega: |dOmega - eq.4| <= s² (second order: products of two first-order changes; gamma
    ///   - 1 = O(eps) is one of them). For dOmega eq. (4) is the exact first-order integral for
    ///   any e (the e terms of dOmega/du integrate to zero).
    /// - q, k: |dq - eq.4| <= s² + s e³. The s² is mostly eq. (4) being evaluated at the
    ///   osculating q, k instead of the mean ones, which differ by O(eps) short-period terms:
    ///   s times O(eps), present even when e = 0. The s e³: eq. (4) is the first-order integral
    ///   only to first order in e; the integral is odd in (q, k) (u -> u + pi with
    ///   (q, k) -> (-q, -k) flips its sign), so the remainder is O(e³).
    /// - i, p: eq. (4) gives 0; |di|, |dp|/p <= s² (e + s). J2 conserves h_z = sqrt(mu p) cos i
    ///   and the energy, and Brouwer's mean i and p have no secular change; after one
    ///   revolution only the short-period terms' change through the O(eps) turn of the perigee
    ///   is left, and their dependence on the perigee comes with a factor e (plus a third-order
    ///   rest s³).
    ///
    /// The second-order parts of these bounds use constant 1 (over 3000 random cases: up to 0.32
    /// of s² for k and 0.02 for q, largest near i = 0 and 180 deg; 0.16 for Omega; 0.06 and 0.10
    /// of s² (e + s) for i and p), plus the integration floor [`FLOOR`]. At LEO (s ~ 1e-2) the
    /// Omega bound is ~1% of the drift: a 1% error in eq. (4) fails the property.
    #[test]
    fn one_revolution_j2_change_matches_eq4(el in orbit(0.01, 10.0)) {
        let body = Body::EARTH;
        let env = Environment::paper(0.0);
        let forces = [Force::J2(J2 { body })];
        let el = OrbitElements { u: 0.0, ..el };
        let d = one_revolution(&env, &forces, None, &el);
        let avg = j2_drift(&body, &el);
        prop_assert_eq!((avg.inc, avg.p), (0.0, 0.0));
        let eps = body.j2 * (body.radius / el.p).powi(2);
        let s = 3.0 * PI * eps;
        let e = el.e();
        let b_raan = s * s + FLOOR;
        let b_qk = s * s + s * e.powi(3) + FLOOR;
        let b_ip = s * s * (e + s) + FLOOR;
        prop_assert!((d[0] - avg.raan).abs() <= b_raan, "Omega: {} vs {} (bound {b_raan:e})", d[0], avg.raan);
        prop_assert!(d[1].abs() <= b_ip, "i: {} (bound {b_ip:e})", d[1]);
        prop_assert!((d[2] / el.p).abs() <= b_ip, "p: {} m (bound {:e} m)", d[2], b_ip * el.p);
        prop_assert!((d[3] - avg.q).abs() <= b_qk, "q: {} vs {} (bound {b_qk:e})", d[3], avg.q);
        prop_assert!((d[4] - avg.k).abs() <= b_qk, "k: {} vs {} (bound {b_qk:e})", d[4], avg.k);
        // The node drift itself is first order: the bound is a small fraction of it unless
        // the orbit is nearly polar.
        prop_assert!(((d[0] / avg.raan) - 1.0).abs() <= b_raan / avg.raan.abs());
    }
}

/// Random sail arcs: one or two non-overlapping arcs, each with its own effective area and
/// a Sun-tilted attitude (cos beta in [0.2, 1]); the second may run past 2 pi.
fn sail_schedule() -> impl Strategy<Value = ArcSchedule> {
    (
        0.0..TAU,
        0.2..PI,
        0.1..1.0f64,
        0.05..0.95f64,
        any::<bool>(),
        prop::array::uniform2(0.5..10.0f64),
        prop::array::uniform2(0.2..=1.0f64),
    )
        .prop_map(|(u1, l1, gap, frac, two, area, cos_beta)| {
            let mut arcs = vec![Arc {
                u_start: u1,
                u_end: u1 + l1,
                area_to_mass: area[0],
                attitude: Attitude::SunTilt {
                    cos_beta: cos_beta[0],
                },
            }];
            if two {
                // Starts `gap` after the first ends and stops 0.05 rad before it starts again.
                let u2 = (u1 + l1 + gap).rem_euclid(TAU);
                let l2 = frac * (TAU - l1 - gap - 0.05);
                arcs.push(Arc {
                    u_start: u2,
                    u_end: u2 + l2,
                    area_to_mass: area[1],
                    attitude: Attitude::SunTilt {
                        cos_beta: cos_beta[1],
                    },
                });
            }
            ArcSchedule::new(arcs).expect("the strategy generates valid arcs")
        })
}

/// The sail's perturbation size a_sail / (mu / r²) = P (A/m)_max r_max² / mu, and the bound
/// K (2 pi eps_s)² / sin² i + floor on the second-order remainder of one revolution, per
/// element (unit 1 for Omega, i, q, k and p for p).
///
/// Why: the first-order change per revolution is at most ~2 pi eps_s (times 1/|sin i| for
/// Omega, eq. 1), and the integrated change differs from the frozen-element quadrature only
/// by second-order terms, products of two such changes (the elements moving during the
/// revolution, and gamma - 1 = O(eps_s cot i)), hence (2 pi eps_s)² with up to two factors
/// 1/|sin i|. K = 10: over 3000 random cases the remainder reached 1.7 (p; dp/du carries a
/// factor 2) and at most 0.9 (Omega, i, q, k) times (2 pi eps_s)² / sin² i, so the margin is
/// at least ~6; a 1% error in the averaged drift fails the property. Relative to the first-order drift the bound is ~10 (2 pi eps_s) / sin² i: below 1e-3
/// at LEO and at most ~0.1 at GEO with 10 m²/kg and i = 20 deg.
fn sail_bounds(el: &OrbitElements, schedule: &ArcSchedule) -> [f64; 5] {
    const K: f64 = 10.0;
    let area = schedule
        .arcs()
        .iter()
        .map(|a| a.area_to_mass)
        .fold(0.0, f64::max);
    let r_max = el.p / (1.0 - el.e());
    let eps_s = SOLAR_PRESSURE * area * r_max * r_max / MU;
    let b = K * (TAU * eps_s).powi(2) / el.inc.sin().powi(2);
    [
        b + FLOOR,
        b + FLOOR,
        (b + FLOOR) * el.p,
        b + FLOOR,
        b + FLOOR,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The integrated one-revolution change under the sail alone (J2 off, fixed Sun at a random
    /// longitude, random arcs, areas, attitudes and reflectivity) matches the first-order
    /// average `averaged::sail_drift` (eq. 1 with gamma = 1 and frozen elements, integrated by
    /// quadrature over the arcs) to within the second-order bound of [`sail_bounds`].
    #[test]
    fn one_revolution_sail_change_matches_the_averaged_drift(
        el in orbit(0.01, 20.0),
        th in 0.0..TAU,
        schedule in sail_schedule(),
        reflectivity in prop_oneof![Just(0.0), 0.0..=1.0f64],
    ) {
        let env = Environment::paper(th);
        let forces = [Force::Sail(Sail { reflectivity })];
        let el = OrbitElements { u: 0.0, ..el };
        let d = one_revolution(&env, &forces, Some(&schedule), &el);
        let avg = sail_drift(MU, &el, &env.sun.direction(0.0), SOLAR_PRESSURE, reflectivity, &schedule);
        let bounds = sail_bounds(&el, &schedule);
        for (j, name) in ["Omega", "i", "p", "q", "k"].iter().enumerate() {
            let a = avg.to_array()[j];
            prop_assert!((d[j] - a).abs() <= bounds[j], "{name}: {} vs {a} (bound {:e})", d[j], bounds[j]);
        }
    }

    /// The same for a circular orbit and a black sail against the paper's closed form
    /// (sec. 4, `averaged::sail_drift_circular_black`), an independent formula from the
    /// quadrature above.
    #[test]
    fn one_revolution_black_sail_change_matches_the_closed_form(
        el in orbit(0.01, 20.0),
        th in 0.0..TAU,
        schedule in sail_schedule(),
    ) {
        let env = Environment::paper(th);
        let forces = [Force::Sail(Sail { reflectivity: 0.0 })];
        let el = OrbitElements { q: 0.0, k: 0.0, u: 0.0, ..el };
        let d = one_revolution(&env, &forces, Some(&schedule), &el);
        let closed = sail_drift_circular_black(
            MU, &el, &env.sun.direction(0.0), SOLAR_PRESSURE, &black_arcs(&schedule),
        );
        let bounds = sail_bounds(&el, &schedule);
        for (j, name) in ["Omega", "i", "p", "q", "k"].iter().enumerate() {
            let a = closed.to_array()[j];
            prop_assert!((d[j] - a).abs() <= bounds[j], "{name}: {} vs {a} (bound {:e})", d[j], bounds[j]);
        }
    }
}
