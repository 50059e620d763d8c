//! The flat-plate sail force against the published optical model and its 45 deg case.
//!
//! The general flat plate with specular reflectivity rho_s, diffuse reflectivity rho_d and
//! absorption 1 - rho_s - rho_d (McInnes, *Solar Sailing*, 1999, sec. 2.3.2; Montenbruck & Gill,
//! *Satellite Orbits*, sec. 3.4, with a Lambertian diffuse part) pushes with
//! F / (P A) = -cos(beta) [(1 - rho_s) S + (2 rho_s cos(beta) + 2 rho_d / 3) N]
//! for the unit Sun direction S and sail normal N (cos(beta) = N . S). The published case
//! rho_s = 0.2, rho_d = 0.1 at beta = 45 deg has its normal (N) term at 32.5 % of |F|.
//!
//! sailform models the paper's eq. 6, which is this with rho_d = 0: diffuse reflection is not
//! modelled. So the tests check the published case on the general formula (our reading of
//! it), then that the core's force equals the general formula with rho_d = 0, component by
//! component in (S, N), at 45 deg and elsewhere.

use nalgebra::Vector3;
use sailform_core::perturbations::sail_acceleration;

/// The general flat-plate force per P A/m0, as (S coefficient, N coefficient).
fn optical(rho_s: f64, rho_d: f64, beta: f64) -> (f64, f64) {
    let c = beta.cos();
    (
        -c * (1.0 - rho_s),
        -c * (2.0 * rho_s * c + 2.0 * rho_d / 3.0),
    )
}

/// |F| of S and N coefficients with S . N = cos(beta).
fn norm(cs: f64, cn: f64, beta: f64) -> f64 {
    (cs * cs + cn * cn + 2.0 * cs * cn * beta.cos()).sqrt()
}

/// Splits a vector in the plane of S and N into its S and N coefficients.
fn split(f: &Vector3<f64>, s: &Vector3<f64>, n: &Vector3<f64>) -> (f64, f64) {
    let c = s.dot(n);
    let (fs, fn_) = (f.dot(s), f.dot(n));
    let det = 1.0 - c * c;
    ((fs - c * fn_) / det, (fn_ - c * fs) / det)
}

#[test]
fn published_45_degree_case_on_the_general_model() {
    let beta = 45f64.to_radians();
    let (cs, cn) = optical(0.2, 0.1, beta);
    let share = cn.abs() / norm(cs, cn, beta);
    assert!((share - 0.325).abs() < 5e-4, "normal share {share}");
}

#[test]
fn core_force_is_the_general_model_without_diffuse_reflection() {
    let (p, am) = (4.56e-6, 12.5);
    let s = Vector3::new(0.3, -0.5, 0.8).normalize();
    // A normal at beta from S, in an arbitrary plane through S.
    let side = s.cross(&Vector3::new(1.0, 0.0, 0.0)).normalize();
    for &(rho_s, beta_deg) in &[
        (0.2, 45.0),
        (0.0, 45.0),
        (1.0, 45.0),
        (0.9, 10.0),
        (0.5, 80.0),
    ] {
        let beta = f64::to_radians(beta_deg);
        let n = s * beta.cos() + side * beta.sin();
        let f = sail_acceleration(p, am, rho_s, &s, &n);
        let (cs, cn) = split(&f, &s, &n);
        let (es, en) = optical(rho_s, 0.0, beta);
        assert!(
            (cs - p * am * es).abs() <= 1e-13 * p * am,
            "{rho_s} {beta_deg}: S {cs}"
        );
        assert!(
            (cn - p * am * en).abs() <= 1e-13 * p * am,
            "{rho_s} {beta_deg}: N {cn}"
        );
        // Nothing out of the (S, N) plane.
        assert!(f.dot(&s.cross(&n)).abs() <= 1e-15 * f.norm());
    }
    // The specular part of the published case at 45 deg: the N term is 27.7 % of |F| (the
    // diffuse 0.1 would raise it to 32.5 %).
    let beta = 45f64.to_radians();
    let (cs, cn) = optical(0.2, 0.0, beta);
    let share = cn.abs() / norm(cs, cn, beta);
    assert!((share - 0.2774).abs() < 5e-4, "{share}");
}
