//! Unit tests of the integrators that need crate-private items: tableau consistency, the
//! convergence order of the fixed-step propagating formulas on the Kepler problem, and the
//! order of the dense outputs.

use super::*;
use std::f64::consts::PI;

/// Planar two-body problem, mu = 1: y = (x, y, vx, vy).
fn kepler(_t: f64, y: &Vector<4>) -> Vector<4> {
    let r2 = y[0] * y[0] + y[1] * y[1];
    let r3 = r2 * r2.sqrt();
    Vector::<4>::new(y[2], y[3], -y[0] / r3, -y[1] / r3)
}

/// Exact Kepler orbit with a = 1, mu = 1 (period 2 pi), periapsis on +x at t = 0, solved by
/// Newton's method on Kepler's equation M = E - e sin E (Hairer, Nørsett & Wanner, sec. II.10,
/// use the same test problem).
fn kepler_exact(e: f64, t: f64) -> Vector<4> {
    let m = t.rem_euclid(2.0 * PI);
    let mut ea = if e > 0.8 { PI } else { m };
    for _ in 0..50 {
        let d = (ea - e * ea.sin() - m) / (1.0 - e * ea.cos());
        ea -= d;
        if d.abs() < 1e-16 {
            break;
        }
    }
    let (s, c) = ea.sin_cos();
    let b = (1.0 - e * e).sqrt();
    let den = 1.0 - e * c;
    Vector::<4>::new(c - e, b * s, -s / den, b * c / den)
}

/// Global error after one period with `n` fixed steps of `step`.
fn kepler_fixed_error<S>(e: f64, n: usize, mut step: S) -> f64
where
    S: FnMut(&mut fn(f64, &Vector<4>) -> Vector<4>, f64, &Vector<4>, f64) -> Vector<4>,
{
    let mut f: fn(f64, &Vector<4>) -> Vector<4> = kepler;
    let y0 = kepler_exact(e, 0.0);
    let h = 2.0 * PI / n as f64;
    let mut y = y0;
    for i in 0..n {
        y = step(&mut f, i as f64 * h, &y, h);
    }
    (y - y0).norm()
}

/// Asserts the ratios err(h) / err(h/2) are within [2^(p-0.6), 2^(p+0.6)].
fn assert_order(name: &str, p: f64, errs: &[f64]) {
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        let observed = ratio.log2();
        eprintln!(
            "{name}: err {:.3e} -> {:.3e}, observed order {observed:.3}",
            w[0], w[1]
        );
        assert!(
            (observed - p).abs() <= 0.6,
            "{name}: observed order {observed} (errors {errs:?}), expected {p}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Tableau consistency: catches typos in the constants. Expected values: the row-sum condition
// c_i = sum_j a_ij and the quadrature conditions sum_i b_i c_i^(q-1) = 1/q for q <= p
// (Hairer, Nørsett & Wanner, sec. II.1 and II.2, eq. (1.9) and Table 2.2).

fn check_rows(name: &str, c: &[f64], a: &[&[f64]]) {
    for (i, row) in a.iter().enumerate() {
        assert_eq!(row.len(), i, "{name}: row {i} length");
        let sum: f64 = row.iter().sum();
        // Round-off of the summation: a few ulps of the sum of magnitudes.
        let scale: f64 = row.iter().map(|a| a.abs()).sum::<f64>() + c[i].abs();
        assert!(
            (sum - c[i]).abs() <= 4.0 * f64::EPSILON * scale,
            "{name}: row {i} sums to {sum}, c = {}",
            c[i]
        );
    }
}

fn quadrature(b: &[f64], c: &[f64], q: i32) -> f64 {
    b.iter().zip(c).map(|(bi, ci)| bi * ci.powi(q - 1)).sum()
}

#[test]
fn tableau_rk4_consistent() {
    check_rows("rk4", &rk4::C, &rk4::A);
    for q in 1..=4 {
        let s = quadrature(&rk4::B, &rk4::C, q);
        assert!((s - 1.0 / f64::from(q)).abs() < 1e-15, "rk4 q = {q}: {s}");
    }
}

#[test]
fn tableau_dopri5_consistent() {
    check_rows("dopri5", &dopri5::C, &dopri5::A);
    for q in 1..=5 {
        let s = quadrature(&dopri5::B, &dopri5::C, q);
        assert!(
            (s - 1.0 / f64::from(q)).abs() < 1e-15,
            "dopri5 b, q = {q}: {s}"
        );
        // The embedded 4th-order weights b - e satisfy the conditions up to q = 4, so e does
        // up to q = 4 with zero right-hand side.
        if q <= 4 {
            let e = quadrature(&dopri5::E, &dopri5::C, q);
            assert!(e.abs() < 1e-15, "dopri5 e, q = {q}: {e}");
        }
    }
    // The dense weights: b(theta) at theta = 1 must reproduce b; with Hairer's form this is
    // sum_i d_i = 0 (the rcont5 term vanishes at theta = 1 anyway), checked for sanity.
    let d: f64 = dopri5::D.iter().sum();
    assert!(d.abs() < 1e-14, "dopri5 sum d = {d}");
}

#[test]
fn tableau_dop853_consistent() {
    check_rows("dop853", &dop853::C, &dop853::A);
    let c12 = &dop853::C[..12];
    for q in 1..=8 {
        let s = quadrature(&dop853::B, c12, q);
        assert!(
            (s - 1.0 / f64::from(q)).abs() < 2e-14,
            "dop853 b, q = {q}: {s}"
        );
    }
    // er = b - b5 with b5 a 5th-order quadrature: sum er_i c_i^(q-1) = 0 for q <= 5.
    for q in 1..=5 {
        let s = quadrature(&dop853::ER, c12, q);
        assert!(s.abs() < 2e-14, "dop853 er, q = {q}: {s}");
    }
    // bhh is a 3rd-order quadrature on the nodes c1, c9, c12.
    let cb = [dop853::C[0], dop853::C[8], dop853::C[11]];
    for q in 1..=3 {
        let s = quadrature(&dop853::BHH, &cb, q);
        assert!(
            (s - 1.0 / f64::from(q)).abs() < 1e-14,
            "dop853 bhh, q = {q}: {s}"
        );
    }
    // Stage order 2 of the dense stages: sum_j a_ij c_j = c_i^2 / 2.
    for i in 13..16 {
        let s: f64 = dop853::A[i]
            .iter()
            .zip(&dop853::C)
            .map(|(a, c)| a * c)
            .sum();
        let want = dop853::C[i] * dop853::C[i] / 2.0;
        assert!((s - want).abs() < 1e-14, "dop853 stage {i}: {s} vs {want}");
    }
}

// ---------------------------------------------------------------------------------------------
// Convergence order of the propagating formulas with fixed steps on the Kepler problem
// (e = 0.1, one period; exact answer = initial state). Expected: the global error is
// O(h^p), p = 4, 5, 8 (Hairer, Nørsett & Wanner, sec. II.3, Theorem 3.6), so halving h divides
// it by about 2^p. Step counts are in the asymptotic regime and well above round-off.

#[test]
fn order_rk4_kepler() {
    let errs: Vec<f64> = [200, 400, 800]
        .iter()
        .map(|&n| kepler_fixed_error(0.1, n, |f, x, y, h| rk4::fixed_step(f, x, y, h)))
        .collect();
    assert_order("rk4", 4.0, &errs);
}

#[test]
fn order_dopri5_kepler() {
    let errs: Vec<f64> = [100, 200, 400]
        .iter()
        .map(|&n| kepler_fixed_error(0.1, n, |f, x, y, h| dopri5::fixed_step(f, x, y, h)))
        .collect();
    assert_order("dopri5", 5.0, &errs);
}

#[test]
fn order_dop853_kepler() {
    let errs: Vec<f64> = [20, 40, 80]
        .iter()
        .map(|&n| kepler_fixed_error(0.1, n, |f, x, y, h| dop853::fixed_step(f, x, y, h)))
        .collect();
    assert_order("dop853", 8.0, &errs);
}

// ---------------------------------------------------------------------------------------------
// Dense output order: the interpolation error inside one step from the exact state is
// O(h^(q+1)) for a continuous extension of order q (Hairer, Nørsett & Wanner, sec. II.6):
// q = 7 for DOP853 (ratio 2^8 when halving h), q = 4 for DOPRI5 (2^5) and q = 3 for the cubic
// Hermite interpolant (2^4).

/// One step of size h from periapsis of the e = 0.3 orbit with a loose tolerance (accepted),
/// returning the max interpolation error at s = 0.25, 0.5, 0.75.
fn dense_error(method: Method, dense: bool, h: f64) -> f64 {
    let e = 0.3;
    let settings = Settings {
        method,
        rtol: 1.0,
        atol: 1.0,
        h_init: h,
        dense,
        ..Settings::default()
    };
    let mut s = Solver::new(settings, 0.0, kepler_exact(e, 0.0)).unwrap();
    let st = s.step(&mut kepler, h).unwrap();
    assert_eq!(st.x1, h);
    assert_eq!(s.stats().n_accepted, 1);
    [0.25, 0.5, 0.75]
        .iter()
        .map(|&th| (st.eval(th * h) - kepler_exact(e, th * h)).norm())
        .fold(0.0, f64::max)
}

#[test]
fn dense_order_dop853() {
    let errs: Vec<f64> = [0.4, 0.2, 0.1]
        .iter()
        .map(|&h| dense_error(Method::Dop853, true, h))
        .collect();
    assert_order("dop853 dense", 8.0, &errs);
}

#[test]
fn dense_order_dopri5() {
    let errs: Vec<f64> = [0.2, 0.1, 0.05]
        .iter()
        .map(|&h| dense_error(Method::Dopri5, true, h))
        .collect();
    assert_order("dopri5 dense", 5.0, &errs);
}

#[test]
fn dense_order_hermite() {
    let errs: Vec<f64> = [0.2, 0.1, 0.05]
        .iter()
        .map(|&h| dense_error(Method::Dop853, false, h))
        .collect();
    assert_order("hermite", 4.0, &errs);
}

#[test]
fn dense_dop853_much_better_than_hermite() {
    // Same step (same y0, y1, f0, f1), two interpolants.
    let h = 0.2;
    let d = dense_error(Method::Dop853, true, h);
    let hm = dense_error(Method::Dop853, false, h);
    eprintln!("h = {h}: dop853 dense error {d:.3e}, hermite {hm:.3e}");
    assert!(d < 1e-3 * hm, "dop853 dense {d} vs hermite {hm}");
}

#[test]
fn lincomb_matches_naive() {
    let k = [
        Vector::<3>::new(1.0, 2.0, 3.0),
        Vector::<3>::new(-1.0, 0.5, 4.0),
    ];
    let y = Vector::<3>::new(10.0, 20.0, 30.0);
    let r = lincomb(&y, 0.5, &[2.0, 0.0], &k);
    assert_eq!(r, Vector::<3>::new(11.0, 22.0, 33.0));
    let r = lincomb(&y, 2.0, &[1.0, 1.0], &k);
    assert_eq!(r, y + (k[0] + k[1]) * 2.0);
}

// ---------------------------------------------------------------------------------------------
// The Runge-Kutta-Nyström 12(10) pair. Expected values: the row-sum condition of a Nyström
// method, sum_j a_ij = c_i^2 / 2, and the quadrature conditions of the position weights,
// sum_i bhat_i c_i^(q-2) = 1 / (q (q - 1)), and of the velocity weights,
// sum_i bphat_i c_i^(q-1) = 1 / q, for q up to the order (12 for the propagating pair, 10 for
// the embedded one) (Hairer, Nørsett & Wanner, sec. II.14, Table 14.3 and eq. (14.15)).

#[test]
fn tableau_rkn1210_consistent() {
    use rkn1210::{A, B, BHAT, BP, BPHAT, C};
    for (i, row) in A.iter().enumerate() {
        assert_eq!(row.len(), i, "rkn1210: row {i} length");
        let sum: f64 = row.iter().sum();
        let scale: f64 = row.iter().map(|a| a.abs()).sum::<f64>() + C[i] * C[i];
        assert!(
            (sum - C[i] * C[i] / 2.0).abs() <= 1e-18 + 8.0 * f64::EPSILON * scale,
            "rkn1210: row {i} sums to {sum}, c^2/2 = {}",
            C[i] * C[i] / 2.0
        );
    }
    let pos = |b: &[f64], q: i32| -> f64 { b.iter().zip(&C).map(|(b, c)| b * c.powi(q - 2)).sum() };
    let vel = |b: &[f64], q: i32| -> f64 { b.iter().zip(&C).map(|(b, c)| b * c.powi(q - 1)).sum() };
    for (name, bp, bv, order) in [("12th", &BHAT, &BPHAT, 12), ("10th", &B, &BP, 10)] {
        for q in 2..=order {
            let s = pos(bp, q);
            let want = 1.0 / f64::from(q * (q - 1));
            assert!(
                (s - want).abs() < 1e-15,
                "rkn1210 {name} position q = {q}: {s} vs {want}"
            );
        }
        for q in 1..=order {
            let s = vel(bv, q);
            let want = 1.0 / f64::from(q);
            assert!(
                (s - want).abs() < 1e-15,
                "rkn1210 {name} velocity q = {q}: {s} vs {want}"
            );
        }
    }
}

#[test]
fn order_rkn1210_kepler() {
    // e = 0.3 so that a few steps per period are still in the asymptotic regime above
    // round-off; expected order 12 (the propagating pair).
    let steps = [16usize, 20, 24];
    let errs: Vec<f64> = steps
        .iter()
        .map(|&n| kepler_fixed_error(0.3, n, |f, x, y, h| rkn1210::fixed_step(f, x, y, h)))
        .collect();
    for (w, n) in errs.windows(2).zip(steps.windows(2)) {
        let observed = (w[0] / w[1]).ln() / (n[1] as f64 / n[0] as f64).ln();
        eprintln!(
            "rkn1210: err {:.3e} -> {:.3e}, observed order {observed:.2}",
            w[0], w[1]
        );
        assert!(
            (observed - 12.0).abs() <= 1.0,
            "rkn1210: observed order {observed} ({errs:?})"
        );
    }
}

#[test]
fn rkn1210_adaptive_kepler_meets_its_tolerance_in_few_steps() {
    // One period of the e = 0.1 orbit, compared with the exact solution (Kepler's equation).
    let y0 = kepler_exact(0.1, 0.0);
    for tol in [1e-8, 1e-12] {
        let settings = Settings {
            rtol: tol,
            atol: tol,
            ..Settings::default()
        };
        let mut s = Solver::nystrom(settings, 0.0, y0).unwrap();
        let mut f = kepler;
        s.advance_to(&mut f, 2.0 * PI, |_| {}).unwrap();
        let err = (s.y() - y0).norm();
        let st = s.stats();
        eprintln!(
            "rkn1210 tol {tol:e}: error {err:.2e}, {} steps, {} evals",
            st.n_accepted, st.n_evals
        );
        assert!(err < 100.0 * tol, "tol {tol}: error {err}");
        assert!(st.n_accepted < 40, "tol {tol}: {} steps", st.n_accepted);
    }
    assert!(matches!(
        Solver::<3>::nystrom(Settings::default(), 0.0, Vector::<3>::zeros()),
        Err(IntegrationError::InvalidSettings { field: "N", .. })
    ));
}

/// A lazy solver takes the eager solver's steps, and a densified step carries the eager
/// step's DOP853 coefficients bit for bit (the reference is the eager path, which the dense
/// order tests above check against the exact Kepler orbit); densifying anything but the last
/// accepted step is refused.
#[test]
fn lazy_dense_output_equals_the_eager_one() {
    let settings = Settings {
        rtol: 1e-10,
        atol: 1e-10,
        ..Settings::default()
    };
    let y0 = kepler_exact(0.6, 0.0);
    let mut f: fn(f64, &Vector<4>) -> Vector<4> = kepler;
    let mut eager = Solver::new(settings, 0.0, y0).expect("solver");
    let mut lazy = Solver::new(settings, 0.0, y0).expect("solver").lazy_dense();
    let mut densified = 0;
    for j in 0..60 {
        let e = eager.step(&mut f, 4.0 * PI).expect("eager step");
        let mut l = lazy.step(&mut f, 4.0 * PI).expect("lazy step");
        assert_eq!((e.x0, e.x1, e.y1), (l.x0, l.x1, l.y1));
        assert_eq!(l.kind, DenseKind::Hermite);
        if j % 3 == 0 {
            lazy.densify(&mut f, &mut l).expect("densify");
            densified += 1;
            assert_eq!(l.kind, DenseKind::Dop853);
            assert_eq!(l.coeffs, e.coeffs);
            let x = 0.5 * (l.x0 + l.x1);
            assert_eq!(l.eval(x), e.eval(x));
        }
        if eager.x() >= 4.0 * PI {
            break;
        }
    }
    assert_eq!(
        lazy.stats().n_evals + (eager.stats().n_accepted - densified) * 3,
        eager.stats().n_evals
    );
    // A step that is not the last one.
    let mut old = lazy.step(&mut f, 8.0 * PI).expect("step");
    lazy.step(&mut f, 8.0 * PI).expect("step");
    assert!(matches!(
        lazy.densify(&mut f, &mut old),
        Err(IntegrationError::InvalidSettings {
            field: "densify",
            ..
        })
    ));
    // A solver that is not lazy keeps its steps as they are: RK4's cubic Hermite output,
    // the only one it has, and the eager DOP853 coefficients.
    let rk4 = Settings {
        method: crate::integrators::Method::Rk4,
        h_init: 0.01,
        ..settings
    };
    let mut fixed = Solver::new(rk4, 0.0, y0).expect("solver");
    let mut s = fixed.step(&mut f, 1.0).expect("step");
    let before = s;
    fixed.densify(&mut f, &mut s).expect("no-op");
    assert_eq!((s.kind, s.coeffs), (before.kind, before.coeffs));
    assert_eq!(s.kind, DenseKind::Hermite);
    let mut e = eager.step(&mut f, 8.0 * PI).expect("step");
    let coeffs = e.coeffs;
    eager.densify(&mut f, &mut e).expect("no-op");
    assert_eq!(e.coeffs, coeffs);
}
