//! Earth's shadow: the illumination factor nu in [0, 1] that multiplies the sail force
//! (Montenbruck & Gill, *Satellite Orbits*, 2000, sec. 3.4.2, eqs. 3.80–3.87).
//!
//! Two shadow models are offered besides "always lit": the cylindrical one (Earth casts a
//! shadow cylinder of radius R_e parallel to the Sun direction, nu is 0 or 1) and the conical
//! one (the Sun's finite disc gives an umbra, a penumbra where nu falls smoothly from 1 to 0,
//! and an annular zone behind the umbra's vertex). For circular orbits [`orbit_shadow_free`]
//! and [`eclipse_onset_angle`] tell in closed form whether the cylindrical shadow is ever met.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which shadow model to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ShadowModel {
    /// Always lit (nu = 1), as the paper assumes.
    #[default]
    None,
    /// Cylindrical shadow of radius R_e behind the Earth: nu is 0 or 1.
    Cylindrical,
    /// Conical umbra and penumbra with the Sun's finite disc (nu in [0, 1]).
    Conical,
}

/// An unknown name for a [`ShadowModel`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("shadow = {name:?} is unknown: use \"none\", \"cylindrical\" or \"conical\"")]
pub struct ShadowModelError {
    /// The name given.
    pub name: String,
}

impl std::str::FromStr for ShadowModel {
    type Err = ShadowModelError;
    /// From its snake_case name, as in scenario files.
    fn from_str(name: &str) -> Result<Self, ShadowModelError> {
        match name {
            "none" => Ok(ShadowModel::None),
            "cylindrical" => Ok(ShadowModel::Cylindrical),
            "conical" => Ok(ShadowModel::Conical),
            other => Err(ShadowModelError {
                name: other.to_string(),
            }),
        }
    }
}

impl ShadowModel {
    /// The illumination factor in [0, 1] for a satellite at `r_sat` [m, ECI], the Sun at
    /// `r_sun` [m, ECI], and an occulting body of radius `body_radius` [m].
    ///
    /// - [`ShadowModel::None`]: always 1.
    /// - [`ShadowModel::Cylindrical`] (Montenbruck & Gill, sec. 3.4.2, and the function
    ///   `Illumination` of their accompanying software): with ŝ = r_sun/|r_sun|, nu = 0 if
    ///   r_sat·ŝ < 0 (behind the body) and |r_sat − (r_sat·ŝ) ŝ| < `body_radius` (inside the
    ///   shadow cylinder), else 1; points on the cylinder's surface or in the terminator
    ///   plane count as lit. Only the direction of `r_sun` matters.
    /// - [`ShadowModel::Conical`] (Montenbruck & Gill, sec. 3.4.2): the
    ///   apparent radii of the Sun, a = asin(R_sun/|r_sun − r_sat|) with R_sun =
    ///   [`crate::environment::body::SUN_RADIUS`], and of the body, b = asin(R/|r_sat|), and their apparent
    ///   separation c = ∠(−r_sat, r_sun − r_sat) give
    ///   - nu = 1 if c ≥ a + b (no overlap),
    ///   - nu = 0 if c ≤ b − a (total eclipse, umbra),
    ///   - nu = 1 − b²/a² if c ≤ a − b (annular eclipse: the body's disc lies inside the
    ///     Sun's),
    ///   - otherwise (penumbra) nu = 1 − A/(π a²) with the overlap area of the two discs
    ///     A = a² acos(x/a) + b² acos((c − x)/b) − c y, x = (c² + a² − b²)/(2c),
    ///     y = √(a² − x²).
    ///
    ///   The boundaries c = a + b and c = b − a are exactly the cones tangent to both the Sun
    ///   and the body; the area formula treats the two discs as plane circles, as Montenbruck
    ///   & Gill do. The formulas are evaluated in equivalent but better-conditioned forms
    ///   (see [`illumination_from_angles`]): c as atan2(|u × v|, u·v) rather than
    ///   acos(u·v/(|u||v|)), and the overlap as two circular segments with atan2 angles, so
    ///   nu is accurate to ~1e-14 absolute across the penumbra and keeps its relative accuracy
    ///   as it goes to 0 at the umbra's edge (the literal formula errs by up to ~2e-4 at the
    ///   edges); the result is clamped to [0, 1].
    ///
    /// **Totality.** The function never panics and always returns a finite value in [0, 1].
    /// Degenerate inputs are treated as "no shadow can be cast" and give nu = 1: any
    /// non-finite component or radius, `body_radius` ≤ 0, `r_sun` = 0, `r_sat` = 0 (the body's
    /// centre; the cylindrical test gives 1 there anyway, since r_sat·ŝ = 0 is not behind),
    /// and, for the conical model, `r_sat` = `r_sun`. Inside the body (|r_sat| <
    /// `body_radius`) the conical model takes b = 90°, its value at the surface. All lengths
    /// are rescaled by their largest magnitude before use, so no intermediate overflows for
    /// any finite input.
    pub fn illumination(
        &self,
        r_sat: &Vector3<f64>,
        r_sun: &Vector3<f64>,
        body_radius: f64,
    ) -> f64 {
        if *self == ShadowModel::None {
            return 1.0;
        }
        let finite = r_sat.iter().chain(r_sun.iter()).all(|v| v.is_finite());
        let no_body = !(body_radius.is_finite() && body_radius > 0.0);
        if *self == ShadowModel::None || !finite || no_body || r_sun.amax() == 0.0 {
            return 1.0;
        }
        match self {
            ShadowModel::None => 1.0,
            ShadowModel::Cylindrical => cylindrical(r_sat, r_sun, body_radius),
            ShadowModel::Conical => conical(
                r_sat,
                r_sun,
                body_radius,
                crate::environment::body::SUN_RADIUS,
            ),
        }
    }
}

impl ShadowModel {
    /// Two switching functions whose sign changes mark where the illumination factor stops
    /// being smooth, so that integrators can stop there instead of stepping across
    /// (docs/method.md, sec. 6.7): for the cylindrical model the shadow cylinder's surface
    /// (|r_perp| - R_e on the night side, |r| - R_e on the day side, continuous at the
    /// terminator); for the conical model the outer and inner penumbra cones, c - (a + b) and
    /// c - |b - a| with the angles of [`illumination_from_angles`]. Dimensionless; `[1, 1]`
    /// for no shadow or degenerate input.
    pub fn switching_functions(
        &self,
        r_sat: &Vector3<f64>,
        r_sun: &Vector3<f64>,
        body_radius: f64,
    ) -> [f64; 2] {
        let finite = r_sat.iter().chain(r_sun.iter()).all(|v| v.is_finite());
        if *self == ShadowModel::None || !finite || !(body_radius.is_finite() && body_radius > 0.0)
        {
            return [1.0, 1.0];
        }
        let r_norm = r_sat.norm();
        let sun_norm = r_sun.norm();
        if r_norm == 0.0 || sun_norm == 0.0 {
            return [1.0, 1.0];
        }
        match self {
            ShadowModel::None => [1.0, 1.0],
            ShadowModel::Cylindrical => {
                let s_hat = r_sun / sun_norm;
                let along = r_sat.dot(&s_hat);
                let g = if along < 0.0 {
                    (r_sat - s_hat * along).norm()
                } else {
                    r_norm
                };
                [(g - body_radius) / body_radius, 1.0]
            }
            ShadowModel::Conical => {
                match conical_angles(
                    r_sat,
                    r_sun,
                    body_radius,
                    crate::environment::body::SUN_RADIUS,
                ) {
                    Some((a, b, c)) => [c - (a + b), c - (b - a).abs()],
                    None => [1.0, 1.0],
                }
            }
        }
    }
}

/// Cylindrical shadow; inputs finite, `body_radius` > 0.
fn cylindrical(r_sat: &Vector3<f64>, r_sun: &Vector3<f64>, body_radius: f64) -> f64 {
    let sun_scale = r_sun.amax();
    if sun_scale == 0.0 {
        return 1.0;
    }
    let s_hat = (r_sun / sun_scale).normalize();
    // The test is invariant under scaling r_sat and body_radius together.
    let k = r_sat.amax().max(body_radius);
    let r = r_sat / k;
    let radius = body_radius / k;
    let along = r.dot(&s_hat);
    if along < 0.0 && (r - along * s_hat).norm() < radius {
        0.0
    } else {
        1.0
    }
}

/// Conical shadow; inputs finite, `body_radius` > 0, `sun_radius` > 0.
fn conical(r_sat: &Vector3<f64>, r_sun: &Vector3<f64>, body_radius: f64, sun_radius: f64) -> f64 {
    if clear_of_penumbra(r_sat, r_sun, body_radius, sun_radius) {
        // The same 1 that the angles give there (c >= a + b), without the asin and atan2.
        return 1.0;
    }
    match conical_angles(r_sat, r_sun, body_radius, sun_radius) {
        Some((a, b, c)) => illumination_from_angles(a, b, c),
        None => 1.0,
    }
}

/// How far outside the penumbra cone, in cos c, [`clear_of_penumbra`] asks the satellite to be
/// before it skips the angles: far above the ~1e-15 round-off of either side, far below any
/// geometry that matters (1e-6 in cos c is at least 1e-6 rad of c).
const PENUMBRA_MARGIN: f64 = 1e-6;

/// Whether the satellite at `r_sat` is certainly outside the conical model's penumbra (no
/// overlap of the discs, c > a + b in the notation of [`ShadowModel::illumination`]), by a
/// test without inverse trigonometry: cos c < cos(a + b) - [`PENUMBRA_MARGIN`], with
/// cos c = u.v / (|u| |v|) for u = -r_sat, v = r_sun - r_sat, and
/// cos(a + b) = cos a cos b - sin a sin b from sin a = R_sun/|v|, sin b = R/|u| (both at most
/// 1, as the angles take them). Since |cos x - cos y| <= |x - y| on [0, pi], the test passing
/// means c - (a + b) > 1e-6 rad, so the angles computed in full give 1 there too: the two
/// paths agree bit for bit wherever the test passes. False (undecided) for non-finite
/// values, a satellite at the body's centre or at the Sun, and lengths beyond 1e150 m
/// (whose products could overflow); the full computation then decides. Inputs finite, radii
/// > 0.
pub(crate) fn clear_of_penumbra(
    r_sat: &Vector3<f64>,
    r_sun: &Vector3<f64>,
    body_radius: f64,
    sun_radius: f64,
) -> bool {
    const BIG: f64 = 1e150;
    if !(r_sat.amax() < BIG && r_sun.amax() < BIG) {
        return false;
    }
    let u = -r_sat;
    let v = r_sun - r_sat;
    let (nu, nv) = (u.norm(), v.norm());
    let sa = (sun_radius / nv).min(1.0);
    let sb = (body_radius / nu).min(1.0);
    let cos_ab = (1.0 - sa * sa).sqrt() * (1.0 - sb * sb).sqrt() - sa * sb;
    // NaN (a zero length) compares false.
    u.dot(&v) < (cos_ab - PENUMBRA_MARGIN) * (nu * nv)
}

/// The apparent radii of the Sun `a` and of the body `b` and their apparent separation `c`
/// [rad] seen from the satellite; `None` when the satellite is at the body's centre or at the
/// Sun. Inputs finite, radii > 0.
fn conical_angles(
    r_sat: &Vector3<f64>,
    r_sun: &Vector3<f64>,
    body_radius: f64,
    sun_radius: f64,
) -> Option<(f64, f64, f64)> {
    // The apparent radii and separation are invariant under scaling every length together;
    // scaling to O(1) keeps r_sun − r_sat and the norms from overflowing.
    let k = r_sat
        .amax()
        .max(r_sun.amax())
        .max(body_radius)
        .max(sun_radius);
    let r = r_sat / k;
    let d = r_sun / k - r; // satellite → Sun
    let r_norm = r.norm();
    let d_norm = d.norm();
    if r_norm == 0.0 || d_norm == 0.0 {
        return None;
    }
    let a = (sun_radius / k / d_norm).min(1.0).asin();
    let b = (body_radius / k / r_norm).min(1.0).asin();
    let to_body = -r;
    let c = to_body.cross(&d).norm().atan2(to_body.dot(&d));
    Some((a, b, c))
}

/// The conical model's illumination factor from the apparent radius of the Sun `a`, of the
/// occulting body `b`, and their apparent separation `c` [rad, all ≥ 0] (Montenbruck & Gill,
/// *Satellite Orbits*, sec. 3.4.2, discs treated as plane circles).
///
/// Returns 1 − (overlapped fraction of the Sun's disc), in [0, 1]; see
/// [`ShadowModel::illumination`] for the cases. Never NaN: a NaN input gives 1 (lit), and
/// `a` = 0 (a point Sun) gives 0 for c < b and 1 otherwise.
pub fn illumination_from_angles(a: f64, b: f64, c: f64) -> f64 {
    if a.is_nan() || b.is_nan() || c.is_nan() || c >= a + b {
        // No overlap.
        return 1.0;
    }
    if c <= b - a {
        // Umbra: the body's disc covers the Sun's.
        return 0.0;
    }
    let nu = if c <= a - b {
        // Annular: the body's disc lies inside the Sun's.
        1.0 - (b * b) / (a * a)
    } else {
        // Penumbra: here |a − b| < c < a + b, so c > 0. The overlap is the sum of two
        // circular segments, a² (α − sin α cos α) + b² (β − sin β cos β) with cos α = x/a,
        // cos β = (c − x)/b; this equals A = a² acos(x/a) + b² acos((c − x)/b) − c y since
        // a sin α = b sin β = y and a cos α + b cos β = c. Taking α, β from atan2 and y from
        // Heron's formula avoids acos of arguments near ±1, whose round-off (≈ 1e-8 rad,
        // times b² ≈ 1 against π a² ≈ 7e-5 at LEO) shifts the literal formula's nu by
        // ~1e-9 mid-penumbra and by up to a few 1e-4 at its edges.
        let x = ((c - b) * (c + b) + a * a) / (2.0 * c);
        let cx = ((c - a) * (c + a) + b * b) / (2.0 * c); // c − x
        // Heron: y = √((a+b+c)(a+b−c)(c−a+b)(c+a−b)) / (2c). Each small factor is formed as
        // (larger − c) + smaller or (c − larger) + smaller, differences that are exact near
        // the corresponding edge (Sterbenz), so y keeps its relative accuracy there.
        let (big, small) = if a >= b { (a, b) } else { (b, a) };
        let f1 = (a + b + c) * ((big - c) + small).max(0.0); // a + b − c: full-light edge
        let f2 = if a >= b { (c - a) + b } else { c + (b - a) }.max(0.0); // annular edge
        let f3 = if b >= a { (c - b) + a } else { c + (a - b) }.max(0.0); // umbra edge
        let y = f1.sqrt() * f2.sqrt() * f3.sqrt() / (2.0 * c);
        let sun_disc = std::f64::consts::PI * a * a;
        let body_segment = 0.5 * b * b * theta_minus_sin(2.0 * y.atan2(cx));
        if x >= 0.0 {
            // Less than half the Sun covered: 1 − A/(π a²), accurate near full light.
            let sun_segment = 0.5 * a * a * theta_minus_sin(2.0 * y.atan2(x));
            1.0 - (sun_segment + body_segment) / sun_disc
        } else {
            // More than half covered: the visible part π a² − A directly, as the Sun's
            // segment beyond the chord (angle π − α) minus the body's, accurate near the umbra.
            let sun_outside = 0.5 * a * a * theta_minus_sin(2.0 * y.atan2(-x));
            (sun_outside - body_segment) / sun_disc
        }
    };
    if nu.is_nan() { 1.0 } else { nu.clamp(0.0, 1.0) }
}

/// θ − sin θ for θ in [0, 2π], without cancellation for small θ.
fn theta_minus_sin(theta: f64) -> f64 {
    if theta < 0.5 {
        // θ³/3! − θ⁵/5! + …; at θ = 0.5 the 8th term is below 1e-17 of the first.
        let t2 = theta * theta;
        let mut term = theta * t2 / 6.0;
        let mut sum = 0.0;
        for k in 1..=8 {
            sum += term;
            let n = f64::from(2 * k + 2);
            term *= -t2 / (n * (n + 1.0));
        }
        sum
    } else {
        theta - theta.sin()
    }
}

/// Whether a circular orbit of radius `radius` [m] about a body of radius `body_radius` [m]
/// never enters the **cylindrical** shadow, for the Sun direction `sun_dir` and the orbit
/// normal `orbit_normal` (both in the same frame; they are normalised here, so any nonzero
/// length will do).
///
/// **Derivation.** Let S and n be the unit Sun direction and orbit normal, and e1, e2 unit
/// vectors completing n to a right-handed orthonormal basis. The orbit is
/// r(u) = radius (e1 cos u + e2 sin u), and its squared distance from the Sun line is
/// |r|² − (r·S)² = radius² (1 − (S_⊥·(e1 cos u + e2 sin u))²), with S_⊥ = S − (S·n) n the
/// projection of S on the orbit plane. Its minimum over u, reached at r ∥ ∓S_⊥, is
/// radius² (1 − |S_⊥|²) = radius² (S·n)², so the closest approach to the Sun line is
/// radius |S·n|. One of the two closest points (r ∥ −S_⊥) is behind the body (r·S =
/// −radius |S_⊥| < 0) whenever S_⊥ ≠ 0. Hence the orbit stays out of the shadow cylinder
/// (which needs r·S < 0 and distance < `body_radius`) if and only if
///
///   |S·n| ≥ `body_radius` / `radius`,
///
/// i.e. iff the angle between S and the nearer of ±n is at most [`eclipse_onset_angle`].
/// The equality case is "grazing" and counts as shadow-free, as in
/// [`ShadowModel::Cylindrical`], whose shadow is the open cylinder.
///
/// Meant for `radius` > `body_radius` > 0 (an orbit outside the body). A zero or non-finite
/// direction gives `false`.
pub fn orbit_shadow_free(
    sun_dir: &Vector3<f64>,
    orbit_normal: &Vector3<f64>,
    radius: f64,
    body_radius: f64,
) -> bool {
    let cos_angle = sun_dir.dot(orbit_normal) / (sun_dir.norm() * orbit_normal.norm());
    // A NaN from a zero direction compares false.
    cos_angle.abs() >= body_radius / radius
}

/// The largest angle [rad] between the Sun direction and the orbit normal (or its opposite)
/// for which a circular orbit of radius `radius` [m] about a body of radius `body_radius` [m]
/// has no cylindrical-shadow eclipses: acos(`body_radius`/`radius`) (see
/// [`orbit_shadow_free`] for the derivation).
///
/// Equivalently, eclipses occur when the Sun's elevation above the orbit plane,
/// β = 90° − (Sun–normal angle), is below asin(`body_radius`/`radius`). The ratio is clamped
/// to [0, 1]: an orbit inside the body (`radius` ≤ `body_radius`) gives 0, a body of zero
/// radius π/2. NaN inputs give NaN.
pub fn eclipse_onset_angle(radius: f64, body_radius: f64) -> f64 {
    (body_radius / radius).clamp(0.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::environment::body::{ASTRONOMICAL_UNIT, SUN_RADIUS};
    use proptest::prelude::*;

    const R_E: f64 = 6_378_137.0;
    const ALL: [ShadowModel; 3] = [
        ShadowModel::None,
        ShadowModel::Cylindrical,
        ShadowModel::Conical,
    ];

    fn sun() -> Vector3<f64> {
        Vector3::new(ASTRONOMICAL_UNIT, 0.0, 0.0)
    }

    /// Unit vector from a z coordinate in [-1, 1] and an azimuth [rad].
    fn unit(z: f64, phi: f64) -> Vector3<f64> {
        let rho = (1.0 - z * z).max(0.0).sqrt();
        Vector3::new(rho * phi.cos(), rho * phi.sin(), z)
    }

    /// Exact radii [m] of the umbra and outer penumbra cones at a distance `x` [m] behind the
    /// body's centre, for the Sun at distance `d` on the axis: the cones tangent to both
    /// spheres (external tangents for the umbra, internal ones for the penumbra).
    fn cone_radii(x: f64, d: f64) -> (f64, f64) {
        // Umbra vertex behind the body at d_u = d R/(R_s - R), half-angle asin((R_s - R)/d).
        let d_u = d * R_E / (SUN_RADIUS - R_E);
        let f_u = ((SUN_RADIUS - R_E) / d).asin();
        // Penumbra vertex in front of the body at d_p = d R/(R_s + R), asin((R_s + R)/d).
        let d_p = d * R_E / (SUN_RADIUS + R_E);
        let f_p = ((SUN_RADIUS + R_E) / d).asin();
        ((d_u - x) * f_u.tan(), (x + d_p) * f_p.tan())
    }

    /// Bisection for the ρ where `pred(nu(ρ))` switches from true to false along the line
    /// (−x, ρ, 0), ρ in [lo, hi].
    fn boundary(x: f64, mut lo: f64, mut hi: f64, pred: impl Fn(f64) -> bool) -> f64 {
        let nu =
            |rho: f64| ShadowModel::Conical.illumination(&Vector3::new(-x, rho, 0.0), &sun(), R_E);
        assert!(pred(nu(lo)) && !pred(nu(hi)));
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if pred(nu(mid)) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// The full conical computation (the angles, then the disc overlap), without the test
    /// that skips it.
    fn conical_in_full(r: &Vector3<f64>, sun: &Vector3<f64>) -> f64 {
        conical_angles(r, sun, R_E, SUN_RADIUS)
            .map_or(1.0, |(a, b, c)| illumination_from_angles(a, b, c))
    }

    #[test]
    fn the_penumbra_test_skips_only_where_the_full_computation_gives_1_and_is_tight() {
        // The reference is the full computation (asin and atan2 of the angles, then the
        // overlap): wherever the cheap test passes, the full value must be exactly 1, and the
        // separation c - (a + b) must exceed the test's margin; and the test must pass
        // wherever cos(a + b) - cos c exceeds the margin, so that it skips all it can.
        let sun = sun();
        let mut passed = 0;
        let mut checked = 0;
        for radius in [6.5e6, 7.4e6, 4.2e7, 4.0e8] {
            for i in 0..400 {
                for j in 0..60 {
                    let z = -1.0 + 2.0 * (f64::from(j) + 0.5) / 60.0;
                    let phi = f64::from(i) * std::f64::consts::TAU / 400.0;
                    let r = unit(z, phi) * radius;
                    let (a, b, c) = conical_angles(&r, &sun, R_E, SUN_RADIUS).unwrap();
                    let clear = clear_of_penumbra(&r, &sun, R_E, SUN_RADIUS);
                    checked += 1;
                    if clear {
                        passed += 1;
                        assert_eq!(conical_in_full(&r, &sun), 1.0, "{r:?}");
                        assert!(c - (a + b) > PENUMBRA_MARGIN, "{r:?}");
                        assert_eq!(
                            ShadowModel::Conical.illumination(&r, &sun, R_E),
                            1.0,
                            "{r:?}"
                        );
                    } else {
                        // Not passed: cos(a + b) - cos c, from the angles, is within the
                        // margin (to round-off).
                        let gap = (a + b).cos() - c.cos();
                        assert!(gap <= PENUMBRA_MARGIN + 1e-12, "{r:?}: {a} {b} {c}");
                        assert_eq!(
                            ShadowModel::Conical.illumination(&r, &sun, R_E),
                            conical_in_full(&r, &sun)
                        );
                    }
                }
            }
        }
        assert!(passed > checked / 2, "{passed} of {checked}");
        // Points straddling the outer penumbra cone (c = a + b), 7400 km from the centre:
        // just outside by 1e-5 rad of c the test passes, closer it must leave the decision
        // to the full computation.
        let rho_of = |c_target: f64| {
            // Along (-x, rho, 0) at |r| = 7.4e6: c is the angle at the satellite between the
            // body's centre and the Sun; bisection on rho for c - (a + b) = c_target.
            let f = |t: f64| {
                let r = Vector3::new(-t.cos(), t.sin(), 0.0) * 7.4e6;
                let (a, b, c) = conical_angles(&r, &sun, R_E, SUN_RADIUS).unwrap();
                (r, c - (a + b) - c_target)
            };
            let (mut lo, mut hi) = (0.3, 1.5);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid).1 < 0.0 { lo = mid } else { hi = mid }
            }
            f(hi).0
        };
        let outside = rho_of(1e-5);
        assert!(clear_of_penumbra(&outside, &sun, R_E, SUN_RADIUS));
        for gap in [5e-7, 0.0, -1e-7] {
            let r = rho_of(gap);
            assert!(!clear_of_penumbra(&r, &sun, R_E, SUN_RADIUS), "{gap}");
        }
        // Degenerate input is left to the full computation.
        assert!(!clear_of_penumbra(&Vector3::zeros(), &sun, R_E, SUN_RADIUS));
        assert!(!clear_of_penumbra(&sun, &sun, R_E, SUN_RADIUS));
        let huge = Vector3::new(1e200, 0.0, 0.0);
        assert!(!clear_of_penumbra(&huge, &sun, R_E, SUN_RADIUS));
    }

    #[test]
    fn sunward_satellite_is_lit_in_every_model() {
        for model in ALL {
            for r in [6.6e6, 7.0e6, 4.2e7] {
                assert_eq!(
                    model.illumination(&Vector3::new(r, 0.0, 0.0), &sun(), R_E),
                    1.0
                );
            }
            // Above the terminator, off the Sun line.
            let r = Vector3::new(0.0, 7.0e6, 0.0);
            assert_eq!(model.illumination(&r, &sun(), R_E), 1.0, "{model:?}");
        }
    }

    #[test]
    fn satellite_behind_the_earth_is_dark() {
        let r = Vector3::new(-7.0e6, 0.0, 0.0);
        assert_eq!(ShadowModel::None.illumination(&r, &sun(), R_E), 1.0);
        assert_eq!(ShadowModel::Cylindrical.illumination(&r, &sun(), R_E), 0.0);
        assert_eq!(ShadowModel::Conical.illumination(&r, &sun(), R_E), 0.0);
        // Also at GEO distance and off-axis but well inside the cylinder.
        let r = Vector3::new(-4.2e7, 3.0e6, 2.0e6);
        assert_eq!(ShadowModel::Cylindrical.illumination(&r, &sun(), R_E), 0.0);
        assert_eq!(ShadowModel::Conical.illumination(&r, &sun(), R_E), 0.0);
    }

    #[test]
    fn penumbra_width_matches_the_tangent_cones_and_the_small_angle_estimate() {
        // A satellite 7000 km from the Earth's centre near the shadow edge is
        // x = sqrt(7000² - R_e²) ≈ 2885 km behind the terminator plane.
        let d = ASTRONOMICAL_UNIT;
        let x = (7.0e6_f64.powi(2) - R_E * R_E).sqrt();
        let rho_umbra = boundary(x, 0.0, 2.0 * R_E, |nu| nu == 0.0);
        let rho_full = boundary(x, 0.0, 2.0 * R_E, |nu| nu < 1.0);
        let (cone_u, cone_p) = cone_radii(x, d);
        // The model's boundaries c = b - a and c = a + b are exactly the tangent cones.
        assert!((rho_umbra - cone_u).abs() < 1e-3, "{rho_umbra} vs {cone_u}");
        assert!((rho_full - cone_p).abs() < 1e-3, "{rho_full} vs {cone_p}");
        // Small-angle estimate: width ≈ 2 x α with α = R_sun/d the Sun's angular radius
        // (≈ 0.2665°), i.e. ≈ 26.83 km here. The cones' width exceeds it by
        // ≈ 2 R_sun R_e²/d² ≈ 2.5 m plus O(α²) relative terms. Measured: 26829.80 m against
        // 26826.98 m (+1.05e-4 relative).
        let width = rho_full - rho_umbra;
        let estimate = 2.0 * x * SUN_RADIUS / d;
        assert!(
            (width / estimate - 1.0).abs() < 1e-3,
            "width {width} m vs estimate {estimate} m"
        );
        let correction = 2.0 * SUN_RADIUS * R_E * R_E / (d * d);
        assert!(
            (width - estimate - correction).abs() < 0.5,
            "{}",
            width - estimate
        );
        assert!((20e3..35e3).contains(&width), "{width}");
    }

    #[test]
    fn conical_falls_monotonically_from_1_to_0_across_the_penumbra() {
        let x = (7.0e6_f64.powi(2) - R_E * R_E).sqrt();
        let (cone_u, cone_p) = cone_radii(x, ASTRONOMICAL_UNIT);
        // Straight path at fixed x, from inside the umbra to full light.
        let n = 4000;
        let (lo, hi) = (cone_u - 2e3, cone_p + 2e3);
        let mut prev = -1.0;
        let mut intermediate = 0;
        for k in 0..=n {
            let rho = lo + (hi - lo) * f64::from(k) / f64::from(n);
            let nu = ShadowModel::Conical.illumination(&Vector3::new(-x, rho, 0.0), &sun(), R_E);
            assert!(
                nu >= prev - 1e-12,
                "not monotonic at rho = {rho}: {nu} < {prev}"
            );
            if nu > 0.01 && nu < 0.99 {
                intermediate += 1;
            }
            prev = nu;
        }
        assert_eq!(
            ShadowModel::Conical.illumination(&Vector3::new(-x, lo, 0.0), &sun(), R_E),
            0.0
        );
        assert_eq!(prev, 1.0);
        assert!(intermediate > n / 2, "{intermediate}");
        // Along a circular orbit of radius 7000 km in the ecliptic plane, leaving the shadow:
        // u from 180° (anti-Sun) back towards 90°.
        let r = 7.0e6;
        let u_edge = std::f64::consts::PI - (R_E / r).asin();
        let mut prev = -1.0;
        let mut seen_partial = false;
        for k in 0..=n {
            let u = u_edge + 0.01 - 0.02 * f64::from(k) / f64::from(n);
            let pos = Vector3::new(r * u.cos(), r * u.sin(), 0.0);
            let nu = ShadowModel::Conical.illumination(&pos, &sun(), R_E);
            assert!(nu >= prev - 1e-12, "not monotonic at u = {u}");
            seen_partial |= nu > 0.0 && nu < 1.0;
            prev = nu;
        }
        assert!(seen_partial);
        assert_eq!(prev, 1.0);
    }

    #[test]
    fn annular_zone_beyond_the_umbra_vertex() {
        // Beyond the umbra's vertex (≈ 1.38e9 m) on the axis, the Earth's disc lies inside the
        // Sun's: nu = 1 - b²/a² (Montenbruck & Gill, sec. 3.4.2).
        let x = 3.0e9;
        let r = Vector3::new(-x, 0.0, 0.0);
        let nu = ShadowModel::Conical.illumination(&r, &sun(), R_E);
        let a = (SUN_RADIUS / (ASTRONOMICAL_UNIT + x)).asin();
        let b = (R_E / x).asin();
        assert!((nu - (1.0 - b * b / (a * a))).abs() < 1e-12);
        assert!(nu > 0.0 && nu < 1.0);
    }

    #[test]
    fn angle_formula_is_continuous_at_the_case_boundaries() {
        let (a, b) = (0.0047, 1.1);
        for (c, expected) in [(a + b, 1.0), (b - a, 0.0)] {
            for dc in [-1e-12, 0.0, 1e-12] {
                let nu = illumination_from_angles(a, b, c + dc);
                assert!((nu - expected).abs() < 1e-4, "c = {c} + {dc}: {nu}");
            }
        }
        let (a, b) = (0.01, 0.004);
        let annular = 1.0 - b * b / (a * a);
        for dc in [-1e-12, 0.0, 1e-12] {
            let nu = illumination_from_angles(a, b, a - b + dc);
            assert!((nu - annular).abs() < 1e-4, "{nu} vs {annular}");
        }
        // Equal discs, concentric: total.
        assert_eq!(illumination_from_angles(0.01, 0.01, 0.0), 0.0);
        // Half overlap of equal discs at c = a: the lens area is (2π/3 - √3/2) a².
        let lens = 2.0 * std::f64::consts::PI / 3.0 - 3f64.sqrt() / 2.0;
        let nu = illumination_from_angles(0.01, 0.01, 0.01);
        assert!((nu - (1.0 - lens / std::f64::consts::PI)).abs() < 1e-12);
        // Point Sun and NaN.
        assert_eq!(illumination_from_angles(0.0, 0.5, 0.4), 0.0);
        assert_eq!(illumination_from_angles(0.0, 0.5, 0.6), 1.0);
        assert_eq!(illumination_from_angles(f64::NAN, 0.5, 0.6), 1.0);
    }

    /// Montenbruck & Gill's penumbra formula written out literally (sec. 3.4.2).
    fn literal_penumbra(a: f64, b: f64, c: f64) -> f64 {
        let x = (c * c + a * a - b * b) / (2.0 * c);
        let y = (a * a - x * x).sqrt();
        let area = a * a * (x / a).acos() + b * b * ((c - x) / b).acos() - c * y;
        1.0 - area / (std::f64::consts::PI * a * a)
    }

    #[test]
    fn penumbra_formula_matches_high_precision_values_of_the_literal_one() {
        // References: the literal formula evaluated with 60-digit arithmetic (mpmath) at
        // the exact f64 values of the inputs. LEO-like discs (a = 0.00465, b = 1.146) and a
        // small-body case (a = 0.01, b = 0.004).
        let cases = [
            (0.00465, 1.146, 1.14136, 0.000_059_960_608_473_073_47),
            (0.00465, 1.146, 1.1414, 0.000_669_506_647_346_620_7),
            (0.00465, 1.146, 1.143, 0.120_077_071_946_713_1),
            (0.00465, 1.146, 1.146, 0.500_430_524_019_774_1),
            (0.00465, 1.146, 1.149, 0.880_306_978_591_772_9),
            (0.00465, 1.146, 1.1506, 0.999_333_186_997_464_7),
            (0.00465, 1.146, 1.15064, 0.999_940_281_882_943_1),
            (0.01, 0.004, 0.0061, 0.840_485_335_086_169_9),
            (0.01, 0.004, 0.01, 0.926_818_129_195_274_3),
            (0.01, 0.004, 0.0139, 0.999_679_829_288_629_2),
        ];
        for (a, b, c, reference) in cases {
            let nu = illumination_from_angles(a, b, c);
            assert!(
                (nu - reference).abs() < 2e-14,
                "c = {c}: {nu} vs {reference}"
            );
            // The literal f64 evaluation loses ~1e-9 here (b² acos(·) cancels against c y).
            assert!((literal_penumbra(a, b, c) - reference).abs() < 1e-8);
        }
    }

    #[test]
    fn penumbra_formula_stays_accurate_at_the_edges() {
        // LEO geometry: Sun's apparent radius ≈ 0.2665°, Earth's at 7000 km ≈ 65.65°.
        let a = (SUN_RADIUS / ASTRONOMICAL_UNIT).asin();
        let b = (R_E / 7.0e6_f64).asin();
        // Near the edges the visible sliver (near the umbra) and the covered lens (near full
        // light) grow like δ^(3/2) in the distance δ of c from the edge. Check
        // nu(4δ)/nu(δ) = 8 to 1e-4, with δ recovered exactly from the f64 value of c, down
        // to δ ≈ 1e-13 a (≈ 2 ulp of b). The literal acos formula is off by up to ~2e-4
        // absolute there.
        for e in 5..=13 {
            let d = a * 10f64.powi(-e);
            let c1 = b - a + d;
            let c4 = b - a + 4.0 * d;
            let (d1, d4) = ((c1 - b) + a, (c4 - b) + a); // exact
            let ratio = illumination_from_angles(a, b, c4) / illumination_from_angles(a, b, c1);
            let law = (d4 / d1).powf(1.5);
            assert!(
                (ratio / law - 1.0).abs() < 1e-4,
                "umbra edge {e}: {ratio} vs {law}"
            );
            let c1 = a + b - d;
            let c4 = a + b - 4.0 * d;
            let (d1, d4) = ((b - c1) + a, (b - c4) + a); // exact
            let ratio = (1.0 - illumination_from_angles(a, b, c4))
                / (1.0 - illumination_from_angles(a, b, c1));
            let law = (d4 / d1).powf(1.5);
            // 1 − nu is only accurate to ~1e-16 absolute, and 1 − nu ≈ 1e-20 at e = 13:
            // check the full-light edge down to e = 7 (1 − nu ≈ 1e-11).
            if e <= 7 {
                assert!(
                    (ratio / law - 1.0).abs() < 1e-4,
                    "light edge {e}: {ratio} vs {law}"
                );
            }
        }
    }

    #[test]
    fn exact_boundaries_and_degenerate_inputs_are_finite() {
        // On the cylinder's surface (distance = R_e exactly) the cylindrical model is lit.
        let r = Vector3::new(-7.0e6, R_E, 0.0);
        assert_eq!(ShadowModel::Cylindrical.illumination(&r, &sun(), R_E), 1.0);
        // In the terminator plane (r·s = 0): lit.
        let r = Vector3::new(0.0, 1.0e6, 0.0);
        assert_eq!(ShadowModel::Cylindrical.illumination(&r, &sun(), R_E), 1.0);
        // Exactly on the tangent cones.
        let x = 2.0e7;
        let (cone_u, cone_p) = cone_radii(x, ASTRONOMICAL_UNIT);
        for rho in [cone_u, cone_p] {
            let nu = ShadowModel::Conical.illumination(&Vector3::new(-x, rho, 0.0), &sun(), R_E);
            assert!((0.0..=1.0).contains(&nu));
        }
        let inf = f64::INFINITY;
        let big = f64::MAX;
        let cases = [
            (Vector3::zeros(), sun(), R_E, 1.0),
            (Vector3::new(1.0, 2.0, 3.0), Vector3::zeros(), R_E, 1.0),
            (sun(), sun(), R_E, 1.0),
            (Vector3::new(f64::NAN, 0.0, 0.0), sun(), R_E, 1.0),
            (
                Vector3::new(-7e6, 0.0, 0.0),
                Vector3::new(inf, 0.0, 0.0),
                R_E,
                1.0,
            ),
            (Vector3::new(-7e6, 0.0, 0.0), sun(), f64::NAN, 1.0),
            (Vector3::new(-7e6, 0.0, 0.0), sun(), 0.0, 1.0),
            (Vector3::new(-7e6, 0.0, 0.0), sun(), -R_E, 1.0),
        ];
        for model in ALL {
            for (r, s, radius, expected) in cases {
                let nu = model.illumination(&r, &s, radius);
                assert_eq!(nu, expected, "{model:?} {r:?} {s:?} {radius}");
            }
            // Extreme but finite magnitudes: no overflow to NaN.
            let extremes = [
                (
                    Vector3::new(-big, big, -big),
                    Vector3::new(big, -big, big),
                    big,
                ),
                (
                    Vector3::new(-big, 0.0, 0.0),
                    Vector3::new(big, 0.0, 0.0),
                    R_E,
                ),
                (Vector3::new(-1e-300, 0.0, 0.0), sun(), 1e-310),
                (
                    Vector3::new(-1e-300, 0.0, 0.0),
                    Vector3::new(1e-300, 0.0, 0.0),
                    5e-324,
                ),
                (Vector3::new(-1.0, 0.0, 0.0), sun(), R_E),
                (Vector3::new(-1e5, 2e5, 0.0), sun(), R_E),
            ];
            for (r, s, radius) in extremes {
                let nu = model.illumination(&r, &s, radius);
                assert!(
                    nu.is_finite() && (0.0..=1.0).contains(&nu),
                    "{model:?} {r:?}: {nu}"
                );
            }
        }
        // Inside the Earth, behind its centre: dark in both shadow models.
        let inside = Vector3::new(-1e6, 0.0, 0.0);
        assert_eq!(ShadowModel::Conical.illumination(&inside, &sun(), R_E), 0.0);
        assert_eq!(
            ShadowModel::Cylindrical.illumination(&inside, &sun(), R_E),
            0.0
        );
    }

    #[test]
    fn eclipse_onset_angle_values() {
        // acos(R/r): 7000 km gives 24.34°, GEO (42164 km) gives 81.30°.
        let leo = eclipse_onset_angle(7.0e6, R_E).to_degrees();
        assert!((leo - (R_E / 7.0e6_f64).acos().to_degrees()).abs() < 1e-12);
        assert!((leo - 24.34).abs() < 0.01, "{leo}");
        let geo = eclipse_onset_angle(42_164e3, R_E).to_degrees();
        assert!((geo - 81.30).abs() < 0.01, "{geo}");
        assert_eq!(eclipse_onset_angle(R_E * 0.5, R_E), 0.0);
        assert_eq!(eclipse_onset_angle(7e6, 0.0), std::f64::consts::FRAC_PI_2);
        assert!(eclipse_onset_angle(f64::NAN, R_E).is_nan());
        // Just inside / outside the onset angle, for a normal on either side of the plane.
        let r = 7.0e6;
        let onset = eclipse_onset_angle(r, R_E);
        let n = Vector3::z();
        for sign in [1.0, -1.0] {
            for (angle, free) in [(onset - 1e-6, true), (onset + 1e-6, false)] {
                let s = Vector3::new(angle.sin(), 0.0, sign * angle.cos());
                assert_eq!(orbit_shadow_free(&s, &n, r, R_E), free, "{angle}");
            }
        }
        assert!(!orbit_shadow_free(&Vector3::zeros(), &n, r, R_E));
        // Unnormalised inputs are fine.
        assert!(orbit_shadow_free(&(5.0 * n), &(0.1 * n), r, R_E));
    }

    proptest! {
        #[test]
        fn illumination_is_in_unit_interval_and_finite(
            r in 6.6e6..4.2e7_f64,
            z in -1.0..=1.0_f64,
            phi in 0.0..std::f64::consts::TAU,
            sz in -1.0..=1.0_f64,
            sphi in 0.0..std::f64::consts::TAU,
            sun_au in 0.98..1.02_f64,
        ) {
            let pos = r * unit(z, phi);
            let s = sun_au * ASTRONOMICAL_UNIT * unit(sz, sphi);
            for model in ALL {
                let nu = model.illumination(&pos, &s, R_E);
                prop_assert!(nu.is_finite() && (0.0..=1.0).contains(&nu), "{:?}: {}", model, nu);
            }
        }

        #[test]
        fn conical_agrees_with_cylindrical_away_from_the_boundary(
            r in 6.6e6..4.2e7_f64,
            z in -1.0..=1.0_f64,
            phi in 0.0..std::f64::consts::TAU,
            sz in -1.0..=1.0_f64,
            sphi in 0.0..std::f64::consts::TAU,
        ) {
            let pos = r * unit(z, phi);
            let s_hat = unit(sz, sphi);
            let behind = -pos.dot(&s_hat);
            let off_axis = (pos + behind * s_hat).norm();
            // The penumbra is about x·R_sun/AU ≈ 0.0047 x wide on each side of the cylinder;
            // skip a generous 0.01 x + 10 km around it.
            prop_assume!(behind < -1e5 || (off_axis - R_E).abs() > 0.01 * behind.abs() + 1e4);
            let s = ASTRONOMICAL_UNIT * s_hat;
            let cyl = ShadowModel::Cylindrical.illumination(&pos, &s, R_E);
            let con = ShadowModel::Conical.illumination(&pos, &s, R_E);
            prop_assert_eq!(cyl, con);
        }

        #[test]
        fn orbit_shadow_free_agrees_with_sampling_the_cylindrical_model(
            radius in 6.6e6..4.2e7_f64,
            nz in -1.0..=1.0_f64,
            nphi in 0.0..std::f64::consts::TAU,
            sz in -1.0..=1.0_f64,
            sphi in 0.0..std::f64::consts::TAU,
        ) {
            let n = unit(nz, nphi);
            let s_hat = unit(sz, sphi);
            // Keep away from grazing geometries, where sampling could miss a tiny shadow arc.
            prop_assume!((s_hat.dot(&n).abs() - R_E / radius).abs() > 1e-3);
            let helper = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            let e1 = n.cross(&helper).normalize();
            let e2 = n.cross(&e1);
            let s = ASTRONOMICAL_UNIT * s_hat;
            let samples = 7200;
            let sampled_free = (0..samples).all(|k| {
                let u = std::f64::consts::TAU * f64::from(k) / f64::from(samples);
                let pos = radius * (u.cos() * e1 + u.sin() * e2);
                ShadowModel::Cylindrical.illumination(&pos, &s, R_E) == 1.0
            });
            prop_assert_eq!(orbit_shadow_free(&s_hat, &n, radius, R_E), sampled_free);
        }
    }
}
