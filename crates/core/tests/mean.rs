//! The mean-osculating map and the along-track initialiser (`sailform_core::mean`).
//!
//! Expected behaviour comes from the theory, not from the program's output: the map and its
//! inverse compose to the identity; mean elements of a numerically integrated J2 orbit move
//! linearly at the first-order secular rates (Schaub & Junkins, appendix F and sec. 9.4;
//! Vallado, eqs. 9-41); a deputy given the mean a that zeroes the differential mean
//! along-track rate stops drifting along-track at equal time (docs/method.md, secs. 6.5-6.6).

use nalgebra::{DMatrix, DVector};
use sailform_core::OrbitElements;
use sailform_core::averaged::j2_secular_rates;
use sailform_core::body::Body;
use sailform_core::control::NoSail;
use sailform_core::dynamics::{Dynamics, Environment, propagate_gauss_u};
use sailform_core::formation::{Formation, Strategy, simulate_all};
use sailform_core::integrators::{DenseStep, Settings};
use sailform_core::mean::{
    E_MAX, EccentricityTarget, MeanError, match_along_track_rate, mean_argument_of_latitude,
    mean_to_osculating, osculating_to_mean,
};
use sailform_core::perturbations::{Force, J2};
use sailform_core::scenario::Scenario;
use std::f64::consts::{PI, TAU};

const DEG: f64 = PI / 180.0;
const DAY: f64 = 86_400.0;

fn paper() -> Formation {
    Scenario::paper()
        .resolve()
        .expect("the paper scenario resolves")
        .formation
}

/// Mean elements spanning the module's range: the paper's chief (negative inclination),
/// prograde and retrograde, eccentric up to 0.09, u and Omega on several branches.
fn cases() -> Vec<OrbitElements> {
    let mk = |raan: f64, inc: f64, p: f64, e: f64, w: f64, u: f64| {
        OrbitElements::new(raan, inc, p, e * w.cos(), e * w.sin(), u).unwrap()
    };
    vec![
        mk(-32.2 * DEG, -69.9 * DEG, 7.4e6, 0.0, 0.0, 0.0),
        mk(-32.2 * DEG, -69.8 * DEG, 7.4e6, 7e-4, 1.0, 0.0),
        mk(147.8 * DEG, 69.8 * DEG, 7.4e6, 7e-4, 2.0, PI),
        mk(0.3, 0.5, 6.9e6, 0.05, 2.5, 13.0),
        mk(5.9, 1.9, 7.1e6, 0.09, -1.0, -4.0),
        mk(1.0, 98.7 * DEG, 7.15e6, 1e-3, 1.5, TAU - 1e-9),
        mk(2.0, 0.2, 4.2e7, 0.02, 0.1, 1.0),
    ]
}

/// Largest component difference: a relative, q, k, i, Omega, u absolute.
fn distance(x: &OrbitElements, y: &OrbitElements) -> f64 {
    [
        (x.a() - y.a()) / y.a(),
        x.q - y.q,
        x.k - y.k,
        x.inc - y.inc,
        x.raan - y.raan,
        x.u - y.u,
    ]
    .iter()
    .fold(0.0, |m: f64, v| m.max(v.abs()))
}

#[test]
fn mean_osc_mean_round_trips_to_round_off() {
    let body = Body::EARTH;
    let mut worst: f64 = 0.0;
    for mean in cases() {
        let osc = mean_to_osculating(&body, &mean).unwrap();
        // The short-period terms are O(J2 (Re/a)²) ~ 1e-3: the map does move the elements.
        assert!(distance(&osc, &mean) > 1e-5, "{osc:?}");
        // Same representation and branch as the input.
        assert_eq!(osc.inc.signum(), mean.inc.signum());
        assert!((osc.u - mean.u).abs() < 0.1 && (osc.raan - mean.raan).abs() < 0.1);
        let back = osculating_to_mean(&body, &osc).unwrap();
        worst = worst.max(distance(&back, &mean));
        // And the other way round, from osculating elements.
        let again = mean_to_osculating(&body, &osculating_to_mean(&body, &mean).unwrap()).unwrap();
        worst = worst.max(distance(&again, &mean));
    }
    eprintln!("round trip: largest error {worst:.3e} (a relative, angles rad, q, k)");
    assert!(worst < 1e-12, "round trip error {worst:e}");
}

#[test]
fn both_representations_give_the_same_orbit() {
    let body = Body::EARTH;
    for mean in cases() {
        let a = mean_to_osculating(&body, &mean).unwrap();
        let b = mean_to_osculating(&body, &mean.flipped()).unwrap();
        let mu = body.mu;
        let (sa, sb) = (a.to_state(mu), b.to_state(mu));
        assert!((sa - sb).fixed_rows::<3>(0).norm() < 1e-6, "{sa} vs {sb}");
        assert!((sa - sb).fixed_rows::<3>(3).norm() < 1e-9);
    }
}

#[test]
fn out_of_range_elements_are_refused() {
    let body = Body::EARTH;
    let el = OrbitElements::new(0.0, 1.0, 7e6, E_MAX, 0.0, 0.0).unwrap();
    let err = mean_to_osculating(&body, &el).unwrap_err();
    assert_eq!(
        err,
        MeanError::Eccentric {
            e: E_MAX,
            max: E_MAX
        }
    );
    assert!(matches!(
        osculating_to_mean(&body, &el),
        Err(MeanError::Eccentric { .. })
    ));
    // 63.4 deg with e = 0.01: the long-period terms ~ e / (1 - 5 cos² i) are not small.
    let crit = (1.0f64 / 5.0).sqrt().acos();
    let el = OrbitElements::new(0.0, crit + 1e-3, 7e6, 0.01, 0.0, 0.0).unwrap();
    let err = mean_to_osculating(&body, &el).unwrap_err();
    assert!(
        matches!(err, MeanError::CriticalInclination { .. }),
        "{err}"
    );
    // Far enough from it for that e, the map works.
    let el = OrbitElements::new(0.0, crit + 3.0 * DEG, 7e6, 0.01, 0.0, 0.0).unwrap();
    assert!(mean_to_osculating(&body, &el).is_ok());
    let bad = OrbitElements { p: f64::NAN, ..el };
    assert!(matches!(
        mean_to_osculating(&body, &bad),
        Err(MeanError::Elements(_))
    ));
}

/// Osculating elements and times sampled `per_rev` times per revolution of u over `revs`
/// revolutions of a J2-only Gauss-in-u propagation at tight tolerance from `el0`.
fn propagate_j2(el0: &OrbitElements, revs: usize, per_rev: usize) -> Vec<(f64, OrbitElements)> {
    let env = Environment::paper(0.0);
    let forces = [Force::J2(J2 { body: env.body })];
    let dynamics = Dynamics {
        env: &env,
        forces: &forces,
        control: &NoSail,
    };
    let settings = Settings {
        rtol: 1e-13,
        atol: 1e-13,
        ..Settings::default()
    };
    let n = revs * per_rev;
    let du = TAU / per_rev as f64;
    let mut out = Vec::with_capacity(n + 1);
    let mut j = 0usize;
    let u_end = el0.u + revs as f64 * TAU;
    propagate_gauss_u(&dynamics, el0, 0.0, u_end, &settings, |s: &DenseStep<6>| {
        while j <= n && el0.u + j as f64 * du <= s.x1 {
            let u = el0.u + j as f64 * du;
            let y = s.eval(u);
            let el = OrbitElements {
                raan: y[0],
                inc: y[1],
                p: y[2],
                q: y[3],
                k: y[4],
                u,
            };
            out.push((y[5], el));
            j += 1;
        }
    })
    .unwrap();
    out
}

/// Least-squares polynomial of degree `deg` (<= 2) through (t, y), in t scaled to [-1, 1]:
/// (slope at the centre dy/dt, largest |residual|).
fn poly_fit(t: &[f64], y: &[f64], deg: usize) -> (f64, f64) {
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let (tc, th) = (0.5 * (t0 + t1), 0.5 * (t1 - t0));
    let x: Vec<f64> = t.iter().map(|t| (t - tc) / th).collect();
    let m = deg + 1;
    let vander = DMatrix::from_fn(x.len(), m, |r, c| x[r].powi(c as i32));
    let coef = vander
        .svd(true, true)
        .solve(&DVector::from_column_slice(y), 1e-14)
        .expect("the least-squares problem is well posed");
    let resid = x
        .iter()
        .zip(y)
        .map(|(xi, yi)| (yi - (0..m).map(|j| coef[j] * xi.powi(j as i32)).sum::<f64>()).abs())
        .fold(0.0, f64::max);
    (coef[1] / th, resid)
}

#[test]
fn mapped_mean_elements_of_a_j2_orbit_drift_linearly() {
    let body = Body::EARTH;
    // The paper's chief (osculating-circular at its node, negative inclination) and an
    // eccentric prograde orbit (e = 0.036).
    let orbits = [
        OrbitElements::circular(-32.2 * DEG, -69.9 * DEG, 7.4e6, 0.0).unwrap(),
        OrbitElements::new(0.7, 40.0 * DEG, 6.9e6, 0.02, -0.03, 1.0).unwrap(),
    ];
    for el0 in orbits {
        let samples = propagate_j2(&el0, 5, 48);
        let t: Vec<f64> = samples.iter().map(|s| s.0).collect();
        let osc: Vec<OrbitElements> = samples.iter().map(|s| s.1).collect();
        let mean: Vec<OrbitElements> = osc
            .iter()
            .map(|o| osculating_to_mean(&body, o).unwrap())
            .collect();
        let col = |v: &[OrbitElements], f: fn(&OrbitElements) -> f64| -> Vec<f64> {
            v.iter().map(f).collect()
        };
        // Fits of the osculating and of the mean series. a, e, i have no secular J2 change and
        // Omega, omega + M drift linearly (first-order secular theory), so degree 1; the mean
        // (q, k) turn at d(omega)/dt, by up to 0.04 rad over these 5 revolutions, so degree 2
        // (the cubic left over is e (0.04)³ / 6 ~ 4e-7 at most).
        let fit = |f: fn(&OrbitElements) -> f64, deg: usize| {
            (
                poly_fit(&t, &col(&osc, f), deg),
                poly_fit(&t, &col(&mean, f), deg),
            )
        };
        let a_osc = col(&osc, OrbitElements::a);
        let a_amp = (a_osc.iter().cloned().fold(f64::MIN, f64::max)
            - a_osc.iter().cloned().fold(f64::MAX, f64::min))
            / 2.0;
        let (_, (_, a_res)) = fit(OrbitElements::a, 1);
        let ((_, i_osc), (_, i_res)) = fit(|e| e.inc, 1);
        let ((_, q_osc), (_, q_res)) = fit(|e| e.q, 2);
        let ((_, k_osc), (_, k_res)) = fit(|e| e.k, 2);
        let ((_, o_osc), (o_rate, o_res)) = fit(|e| e.raan, 1);
        let ((_, l_osc), (l_rate, l_res)) = fit(mean_argument_of_latitude, 1);
        let avg = |v: Vec<f64>| v.iter().sum::<f64>() / v.len() as f64;
        let am = avg(col(&mean, OrbitElements::a));
        let em = avg(col(&mean, OrbitElements::e));
        let im = avg(col(&mean, |e| e.inc));
        let (dom, dw, dm) = j2_secular_rates(&body, am, em, im);
        let n = (body.mu / am.powi(3)).sqrt();
        let l_j2 = dw + dm - n;
        let o_rel = (o_rate - dom) / dom;
        let l_rel = (l_rate - n - l_j2) / l_j2;
        // gamma_2 = (J2 / 2)(Re / a)², the small parameter of the map.
        let g2 = 0.5 * body.j2 * (body.radius / am).powi(2);
        eprintln!(
            "orbit i = {:.1} deg, e = {:.3}, gamma_2 = {g2:.3e}:\n  \
             a: osculating amplitude {a_amp:.1} m, mean residual {a_res:.3} m \
             ({:.2e} of the amplitude, {:.2} gamma_2² a)\n  \
             residuals osculating / mean: i {i_osc:.2e} / {i_res:.2e} rad, \
             q {q_osc:.2e} / {q_res:.2e}, k {k_osc:.2e} / {k_res:.2e}, \
             Omega {o_osc:.2e} / {o_res:.2e} rad, omega + M {l_osc:.2e} / {l_res:.2e} rad\n  \
             rates fitted vs first-order: dOmega/dt {o_rate:.6e} vs {dom:.6e} rad/s \
             (rel {o_rel:.2e}); d(omega + M)/dt - n {:.6e} vs {l_j2:.6e} rad/s (rel {l_rel:.2e})",
            el0.inc.abs() / DEG,
            el0.e(),
            a_res / a_amp,
            a_res / (g2 * g2 * am),
            l_rate - n,
        );
        // What the map leaves is O(J2²): the neglected second-order short-period terms are
        // about gamma_2² a in a (1.2 m at 1000 km; the coefficients make it up to ~10 times
        // that) and gamma_2² in the dimensionless elements and angles; the osculating
        // short-period amplitudes are ~gamma_2 a (kilometres) and ~gamma_2. So:
        // - a: below 0.05 of the osculating amplitude (it is ~1e-3) and below 30 gamma_2² a;
        assert!(
            a_res < 0.05 * a_amp,
            "a: residual {a_res} m vs amplitude {a_amp} m"
        );
        assert!(a_res < 30.0 * g2 * g2 * am, "a: residual {a_res} m");
        // - i, q, k, Omega, omega + M: below 0.05 of the osculating residual and below
        //   30 gamma_2² rad. (Before the (F.11) correction, omega + M of the e = 0.036 orbit
        //   failed both, at 1.8e-5 rad = 0.1 of the osculating residual.)
        for (name, mean_res, osc_res) in [
            ("i", i_res, i_osc),
            ("q", q_res, q_osc),
            ("k", k_res, k_osc),
            ("Omega", o_res, o_osc),
            ("omega + M", l_res, l_osc),
        ] {
            assert!(mean_res < 0.05 * osc_res, "{name}: {mean_res} vs {osc_res}");
            assert!(mean_res < 30.0 * g2 * g2, "{name}: {mean_res}");
        }
        // The fitted rates are the first-order secular ones up to the second-order secular
        // terms, relative O(gamma_2): allow 15 gamma_2 (~6e-3). For omega + M compare the J2
        // part, rate - n(a_mean): n alone would agree to 1e-7 whatever the J2 terms did.
        assert!(o_rel.abs() < 15.0 * g2, "dOmega/dt relative error {o_rel}");
        assert!(
            l_rel.abs() < 15.0 * g2,
            "d(omega + M)/dt relative error {l_rel}"
        );
    }
}

#[test]
fn matched_mean_semi_major_axis_stops_the_along_track_drift() {
    let f = paper();
    let body = f.env.body;
    let duration = DAY;
    let f = Formation {
        duration,
        samples_per_rev: 12,
        ..f
    };
    let fix =
        match_along_track_rate(&body, &f.chief, &f.deputy, EccentricityTarget::MatchChief).unwrap();
    let fixed = Formation {
        deputy: fix.deputy,
        ..f.clone()
    };
    let before = simulate_all(&f, &[Strategy::NoSail], false, &mut |_| true).unwrap();
    let after = simulate_all(&fixed, &[Strategy::NoSail], false, &mut |_| true).unwrap();
    let d_before = before[0].metrics.equal_time.mean_change_per_period[0];
    let d_after = after[0].metrics.equal_time.mean_change_per_period[0];
    let keep =
        match_along_track_rate(&body, &f.chief, &f.deputy, EccentricityTarget::KeepDeputy).unwrap();
    let kept = Formation {
        deputy: keep.deputy,
        ..f.clone()
    };
    let d_keep = simulate_all(&kept, &[Strategy::NoSail], false, &mut |_| true).unwrap()[0]
        .metrics
        .equal_time
        .mean_change_per_period[0];
    // Mixing: the mean-a offset applied as an osculating p offset.
    let naive = Formation {
        deputy: OrbitElements {
            p: f.chief.p + fix.mean_a_offset,
            ..f.deputy
        },
        ..f.clone()
    };
    let d_naive = simulate_all(&naive, &[Strategy::NoSail], false, &mut |_| true).unwrap()[0]
        .metrics
        .equal_time
        .mean_change_per_period[0];
    eprintln!(
        "along-track drift per rev over {} revs: before {d_before:.3} m (predicted {:.3}), \
         after {d_after:.4} m (keep deputy e-vector: {d_keep:.4} m; mean offset as osc p: \
         {d_naive:.3} m)\n mean-a offset {:.4} m, osc p offset {:.4} m, osc p change {:.4} m, \
         sensitivity {:.4} m/rev per m ({:.4} m of mean a per m/rev), nodal period {:.3} s",
        before[0].metrics.revolutions,
        fix.drift_per_rev_before,
        fix.mean_a_offset,
        fix.osc_p_offset,
        fix.osc_p_change,
        fix.sensitivity,
        1.0 / fix.sensitivity.abs(),
        fix.nodal_period,
    );
    let naive_predicted = fix.sensitivity * (fix.mean_a_offset - fix.osc_p_offset);
    let per_rev: Vec<f64> = after[0]
        .metrics
        .equal_time
        .change_per_period
        .iter()
        .map(|c| c[0])
        .collect();
    eprintln!(
        " after the fix, per revolution: {per_rev:.3?}\n naive predicted {naive_predicted:.3} m/rev"
    );
    // Without the fix: the differential J2 rate of u at 69.8 vs 69.9 deg, about 127 m/rev,
    // and the mean-rate prediction agrees with the simulation to the first-order theory's
    // accuracy (a fraction of a metre per revolution).
    assert!(d_before > 100.0, "before: {d_before}");
    assert!((fix.drift_per_rev_before - d_before).abs() < 1.0);
    // With it: well under a metre per revolution, whichever e-vector the deputy keeps.
    assert!(d_after.abs() < 1.0, "after: {d_after}");
    assert!(d_keep.abs() < 1.0, "after, deputy e-vector kept: {d_keep}");
    // Applying the mean-a offset to the osculating p instead leaves the differential
    // short-period term of a (about 10 m here) as a drift of sensitivity x 10 m ~ 95 m/rev.
    assert!(d_naive.abs() > 50.0);
    assert!(
        (d_naive - naive_predicted).abs() < 2.0,
        "{d_naive} vs {naive_predicted}"
    );
    // The sensitivity is a (dn/da) T = -3 pi to first order; 0.1 m of mean a is ~1 m/rev.
    assert!((fix.sensitivity / (-3.0 * PI) - 1.0).abs() < 1e-2);
}

#[test]
fn the_fix_holds_at_other_initial_phases_and_in_either_representation() {
    // The map's O(J2²) error differs between the satellites by its inclination derivative
    // times 0.1 deg; its twice-per-revolution part makes the residual depend on the
    // argument of latitude at which the formation is initialised (measured: +0.24 m/rev at
    // u = 0, -0.30 at pi/4, -0.73 at pi/2). All stay under 1 m/rev, against 127-318 m/rev
    // before the fix at these phases.
    let body = Body::EARTH;
    for u0 in [PI / 4.0, PI / 2.0] {
        let mut f = Formation {
            duration: DAY,
            samples_per_rev: 12,
            ..paper()
        };
        f.chief.u = u0;
        f.deputy.u = u0;
        let fix =
            match_along_track_rate(&body, &f.chief, &f.deputy, EccentricityTarget::MatchChief)
                .unwrap();
        let fixed = Formation {
            deputy: fix.deputy,
            ..f.clone()
        };
        let d = simulate_all(&fixed, &[Strategy::NoSail], false, &mut |_| true).unwrap()[0]
            .metrics
            .equal_time
            .mean_change_per_period[0];
        eprintln!(
            "u0 = {u0:.4} rad: drift before (predicted) {:.3} m/rev, after {d:.4} m/rev",
            fix.drift_per_rev_before
        );
        assert!(fix.drift_per_rev_before > 100.0);
        assert!(d.abs() < 1.0, "after the fix at u0 = {u0}: {d} m/rev");

        // The same satellites in the canonical representation give the same deputy orbit.
        let canon = match_along_track_rate(
            &body,
            &f.chief.canonical(),
            &f.deputy.canonical(),
            EccentricityTarget::MatchChief,
        )
        .unwrap();
        assert!(canon.deputy.inc > 0.0 && fix.deputy.inc < 0.0);
        let (s1, s2) = (fix.deputy.to_state(body.mu), canon.deputy.to_state(body.mu));
        assert!((s1 - s2).fixed_rows::<3>(0).norm() < 1e-6, "{s1} vs {s2}");
        assert!((fix.mean_a_offset - canon.mean_a_offset).abs() < 1e-6);
        assert!((fix.drift_per_rev_before - canon.drift_per_rev_before).abs() < 1e-6);
    }
}
