//! The paper's case (Zaramenskikh & Ovchinnikov 2009, sec. 5) reproduced, with expected values
//! from the paper or from closed-form theory computed here, never from the program's output.

use sailform_core::averaged::differential_j2_drift;
use sailform_core::body::{Body, OBLIQUITY_PAPER, SOLAR_PRESSURE};
use sailform_core::control::{ArcSchedule, NoSail};
use sailform_core::design::WarningCode;
use sailform_core::dynamics::{Dynamics, propagate_cowell};
use sailform_core::formation::{Formation, Run, Strategy, Trajectory, col, compare, simulate_all};
use sailform_core::frames::relative_position;
use sailform_core::integrators::{DenseStep, Settings};
use sailform_core::perturbations::{Force, J2, Sail};
use sailform_core::scenario::Scenario;
use sailform_core::{OrbitElements, State};
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;
/// Tolerances with physical names.
const MILLIMETRE: f64 = 1e-3;
const CENTIMETRE: f64 = 1e-2;

fn paper() -> Formation {
    Scenario::paper()
        .resolve()
        .expect("the paper scenario resolves")
        .formation
}

fn run_paper(strategies: &[Strategy]) -> Vec<Run> {
    simulate_all(&paper(), strategies, true, &mut |_| true).expect("the paper case simulates")
}

/// delta = (3/2) J2 mu Re² (after eq. 3).
fn delta(b: &Body) -> f64 {
    1.5 * b.j2 * b.mu * b.radius * b.radius
}

/// The Sun longitude from (13a), written out: cot th = -tan(Omega2) cos(eps), principal
/// branch in (0, pi).
fn th_13a(raan: f64, eps: f64) -> f64 {
    let cot = -raan.tan() * eps.cos();
    (1.0 / cot).atan().rem_euclid(PI)
}

#[test]
fn sun_longitude_and_inclination_from_13a_13b() {
    let f = paper();
    let eps = OBLIQUITY_PAPER;
    let th = th_13a(-32.2 * DEG, eps);
    let rep = f.design().unwrap();
    assert!(
        (rep.conditions.sun_longitude - th).abs() < 1e-12,
        "th = {}",
        rep.conditions.sun_longitude
    );
    assert!((th / DEG - 60.0).abs() < 0.05, "th = {} deg", th / DEG);
    // (13b): tan i2 = -(cot² th + cos² eps) / (cos eps sin eps) cos Omega2.
    let cot = 1.0 / th.tan();
    let i2 =
        (-(cot * cot + eps.cos().powi(2)) / (eps.cos() * eps.sin()) * (-32.2 * DEG).cos()).atan();
    // The paper rounds to -69.8 deg: the exact value is within rounding (0.05 deg) of it.
    assert!(
        (i2 / DEG + 69.8).abs() < 0.06,
        "i2 from (13b) = {} deg",
        i2 / DEG
    );
    // The report gives (13b) for Omega2's branch of (13a) that contains -32.2 deg.
    let k = if (rep.conditions.raan_13a[0] - (-32.2 * DEG).rem_euclid(2.0 * PI)).abs() < 1e-9 {
        0
    } else {
        1
    };
    assert!((rep.conditions.raan_13a[k] - (-32.2 * DEG).rem_euclid(2.0 * PI)).abs() < 1e-9);
    assert!((rep.conditions.inc_13b[k] - i2).abs() < 1e-12);
}

#[test]
fn on_arc_and_area_from_the_closed_form() {
    let f = paper();
    let (c, d) = (f.chief, f.deputy);
    let b = f.env.body;
    let eps = OBLIQUITY_PAPER;
    let th = th_13a(d.raan, eps);
    let s = [th.cos(), th.sin() * eps.cos(), th.sin() * eps.sin()];
    // S . X2 with X2 = (sin O sin i, -cos O sin i, cos i) (the paper's OSC matrix, row 2).
    let sx2 =
        s[0] * d.raan.sin() * d.inc.sin() - s[1] * d.raan.cos() * d.inc.sin() + s[2] * d.inc.cos();
    let kj = 2.0 * PI * delta(&b) * (d.inc.cos() / d.p.powi(2) - c.inc.cos() / c.p.powi(2));
    // The sign rule after (13c): negative -> sail on u in [0, pi].
    let sign = d.inc.sin() / sx2 * kj;
    let expect_arc = if sign < 0.0 {
        [0.0, PI]
    } else {
        [PI, 2.0 * PI]
    };
    // A cos(beta) / m0 = |K| |sin i2| / (P p2² |cos u1 - cos u2| |S . X2|).
    let area = kj.abs() * d.inc.sin().abs() / (SOLAR_PRESSURE * d.p.powi(2) * 2.0 * sx2.abs());
    let rep = f.design().unwrap();
    assert_eq!(rep.on_arc, expect_arc);
    assert_eq!(
        rep.on_arc,
        [0.0, PI],
        "for th from branch 0 of (13a) the sail is on [0, pi]"
    );
    assert!((rep.required_area_to_mass - area).abs() < 1e-12 * area);
    // The paper: A cos(beta) ~ 10 m0 m^2/kg.
    assert!(
        (rep.required_area_to_mass - 10.0).abs() < 1.0,
        "A cos(beta)/m0 = {}",
        rep.required_area_to_mass
    );
    assert!(rep.feasible && rep.shadow_free);
    // (13a-b) hold only approximately for the rounded -69.8 deg: the report says so.
    assert!(
        rep.warnings
            .iter()
            .any(|w| w.code == WarningCode::SunOffNormal)
    );
}

#[test]
fn equal_u_drift_matches_the_averaged_node_drift() {
    let runs = run_paper(&[Strategy::NoSail, Strategy::Kept]);
    let f = paper();
    let (c, d) = (f.chief, f.deputy);
    // Eq. (5): Delta Omega_J per revolution, evaluated here.
    let b = f.env.body;
    let d_omega =
        -2.0 * delta(&b) * PI / b.mu * (d.inc.cos() / d.p.powi(2) - c.inc.cos() / c.p.powi(2));
    // At a node passage the node shift displaces the deputy by r dOmega (-sin O, cos O, 0),
    // i.e. r cos(i1) dOmega along X1 and -r sin(i1) dOmega along X2 of the chief's OSC frame.
    let along = c.p * c.inc.cos() * d_omega;
    let cross = -c.p * c.inc.sin() * d_omega;
    let none = &runs[0].metrics;
    let j2 = b.j2;
    // First-order averaging: the integrated rate differs by O(J2) relative; 5 J2 allows for
    // the constant.
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    assert!(
        rel(none.equal_u.mean_change_per_period[0], along) < 5.0 * j2,
        "{} vs {along}",
        none.equal_u.mean_change_per_period[0]
    );
    assert!(
        rel(none.equal_u.mean_change_per_period[1], cross) < 5.0 * j2,
        "{} vs {cross}",
        none.equal_u.mean_change_per_period[1]
    );
    // The integrated/averaged node-drift ratio is within O(J2) of 1.
    let ratio = none.raan_drift_per_rev / d_omega;
    assert!((ratio - 1.0).abs() < 5.0 * j2, "ratio {ratio}");
    // With the sail: "practically none". The residual is second order (the node regresses
    // during the on-arc, J2 x sail): below 1 % of the no-sail drift.
    let kept = &runs[1].metrics;
    assert!(kept.equal_u.mean_change_per_period[0].abs() < 0.01 * along.abs());
    assert!(kept.equal_u.mean_change_per_period[1].abs() < 0.01 * cross.abs());
    assert!(kept.raan_drift_per_rev.abs() < 0.01 * d_omega.abs());
    // The sail's own node drift, integrated (with - without), over its averaged value.
    let cmp = compare(&runs, f.samples_per_rev);
    let sail_ratio = cmp.sail_raan_ratio[0].1.unwrap();
    assert!(
        (sail_ratio - 1.0).abs() < 5.0 * j2,
        "sail ratio {sail_ratio}"
    );
}

/// First-order J2 nodal period (time per 2 pi of u) of an orbit that is circular and
/// osculating at the node (u = 0), derived from eqs. (1)-(3):
/// with eps = delta / (mu p²), the first-order solution from u = 0 is
/// p(u) = p0 (1 - 2 eps sin² i sin² u),
/// q(u) = eps [(3 sin² i - 1)(1 - cos u) - (7/3) sin² i (1 - cos³ u)],
/// k(u) = eps [sin u - (7/3) sin² i sin³ u], gamma = 1 + 2 eps cos² i sin² u,
/// and integrating dt/du = r² / (sqrt(mu p) gamma) over a revolution gives
/// T_N = 2 pi sqrt(p0³/mu) [1 + (eps/2)(5 sin² i - 6)].
fn nodal_period(b: &Body, p: f64, inc: f64) -> f64 {
    let eps = delta(b) / (b.mu * p * p);
    2.0 * PI * (p.powi(3) / b.mu).sqrt() * (1.0 + 0.5 * eps * (5.0 * inc.sin().powi(2) - 6.0))
}

#[test]
fn equal_time_shows_the_along_track_drift_the_paper_leaves() {
    let runs = run_paper(&[Strategy::NoSail, Strategy::Kept]);
    let f = paper();
    let (c, d) = (f.chief, f.deputy);
    let b = f.env.body;
    // The deputy's nodal period differs by dT; at equal time it is r (2 pi / T) (-dT) ahead,
    // plus the node term r cos(i1) dOmega of the equal-u view.
    let dt = nodal_period(&b, d.p, d.inc) - nodal_period(&b, c.p, c.inc);
    let t = nodal_period(&b, c.p, c.inc);
    let d_omega = differential_j2_drift(&b, &c, &d).raan;
    let along = -c.p * 2.0 * PI / t * dt + c.p * c.inc.cos() * d_omega;
    let none = &runs[0];
    // The time offset at equal u grows by dT per revolution.
    let tr = none.trajectory.as_ref().unwrap();
    let spr = f.samples_per_rev;
    let n = none.metrics.revolutions;
    let measured_dt = (tr.get(n * spr, col::T_DEP_EU) - tr.get(n * spr, col::T)) / n as f64;
    assert!(
        (measured_dt - dt).abs() < 5.0 * b.j2 * dt.abs(),
        "dT {measured_dt} vs {dt}"
    );
    // The design report's prediction is the same first-order theory.
    let rep = f.design().unwrap();
    assert!((rep.along_track_equal_time_per_rev - along).abs() < 1e-9 * along.abs());
    let et = none.metrics.equal_time.mean_change_per_period[0];
    assert!(
        (et - along).abs() < 5.0 * b.j2 * along.abs(),
        "along-track {et} vs {along} m/rev"
    );
    // About a hundred metres per revolution remain with the sail at equal time, although the
    // equal-u view shows practically none.
    let kept = &runs[1].metrics;
    assert!(kept.equal_time.mean_change_per_period[0] > 100.0);
    assert!(kept.equal_u.mean_change_per_period[0].abs() < 1.0);
}

#[test]
fn sail_on_the_wrong_half_orbit_doubles_the_node_drift() {
    let f = paper();
    let rep = f.design().unwrap();
    let wrong = ArcSchedule::half_orbit(PI, rep.required_area_to_mass).unwrap();
    let runs = simulate_all(
        &f,
        &[Strategy::NoSail, Strategy::Schedule(wrong)],
        false,
        &mut |_| true,
    )
    .unwrap();
    let ratio = runs[1].metrics.raan_drift_per_rev / runs[0].metrics.raan_drift_per_rev;
    // The averaged sail drift on [pi, 2 pi] is +Delta Omega_J instead of -Delta Omega_J.
    assert!((ratio - 2.0).abs() < 0.02, "ratio {ratio}");
}

/// Samples a Cowell propagation at given times from its dense steps.
fn cowell_at(
    f: &Formation,
    el: &OrbitElements,
    sail: Option<&ArcSchedule>,
    times: &[f64],
    settings: &Settings,
) -> Vec<State> {
    let forces_sail = [
        Force::J2(J2 { body: f.env.body }),
        Force::Sail(Sail { reflectivity: 0.0 }),
    ];
    let mut out = vec![State::zeros(); times.len()];
    let mut order: Vec<usize> = (0..times.len()).collect();
    order.sort_by(|&a, &b| times[a].total_cmp(&times[b]));
    let mut next = 0;
    let t_end = times.iter().cloned().fold(0.0, f64::max);
    let mut on_step = |s: &DenseStep<6>| {
        while next < order.len() && times[order[next]] <= s.x1 {
            out[order[next]] = s.eval(times[order[next]]);
            next += 1;
        }
    };
    match sail {
        Some(schedule) => {
            let dy = Dynamics {
                env: &f.env,
                forces: &forces_sail,
                control: schedule,
            };
            propagate_cowell(&dy, el, 0.0, t_end, settings, &mut on_step).unwrap();
        }
        None => {
            let dy = Dynamics {
                env: &f.env,
                forces: &forces_sail[..1],
                control: &NoSail,
            };
            propagate_cowell(&dy, el, 0.0, t_end, settings, &mut on_step).unwrap();
        }
    }
    out
}

fn max_cowell_gap(
    f: &Formation,
    run: &Run,
    schedule: Option<&ArcSchedule>,
    settings: &Settings,
) -> (f64, f64) {
    let tr: &Trajectory = run.trajectory.as_ref().unwrap();
    let t = tr.column(col::T);
    let t_dep = tr.column(col::T_DEP_EU);
    let chief = cowell_at(f, &f.chief, None, &t, settings);
    let dep_t = cowell_at(f, &f.deputy, schedule, &t, settings);
    let dep_u = cowell_at(f, &f.deputy, schedule, &t_dep, settings);
    let (mut gap_t, mut gap_u) = (0.0f64, 0.0f64);
    for row in 0..tr.n_rows {
        let et = relative_position(&chief[row], &dep_t[row]);
        let eu = relative_position(&chief[row], &dep_u[row]);
        for k in 0..3 {
            gap_t = gap_t.max((et[k] - tr.get(row, col::REL_ET + k)).abs());
            gap_u = gap_u.max((eu[k] - tr.get(row, col::REL_EU + k)).abs());
        }
    }
    (gap_t, gap_u)
}

#[test]
fn relative_positions_agree_with_independent_cowell() {
    // The formation simulation (Gauss in u, both views) against Cartesian Cowell propagations
    // of both satellites (docs/method.md, sec. 7): under 1 mm over 5 periods.
    let mut f = paper();
    f.integrator.rtol = 1e-13;
    f.integrator.atol = 1e-13;
    let runs = simulate_all(&f, &[Strategy::NoSail, Strategy::Kept], true, &mut |_| true).unwrap();
    let schedule = runs[1].design.as_ref().unwrap().schedule().unwrap();
    let settings = f.integrator;
    let (a, b) = max_cowell_gap(&f, &runs[0], None, &settings);
    assert!(a < MILLIMETRE && b < MILLIMETRE, "no sail: {a} {b} m");
    let (a, b) = max_cowell_gap(&f, &runs[1], Some(&schedule), &settings);
    eprintln!("5-period gaps with sail {a:e} {b:e}");
    assert!(a < MILLIMETRE && b < MILLIMETRE, "sail: {a} {b} m");
}

#[test]
fn relative_positions_agree_with_cowell_over_a_day() {
    let mut f = paper();
    f.duration = 86_400.0;
    f.samples_per_rev = 24;
    let runs = simulate_all(&f, &[Strategy::Kept], true, &mut |_| true).unwrap();
    let schedule = runs[0].design.as_ref().unwrap().schedule().unwrap();
    let settings = Settings {
        rtol: 1e-13,
        atol: 1e-13,
        ..f.integrator
    };
    let (a, b) = max_cowell_gap(&f, &runs[0], Some(&schedule), &settings);
    eprintln!("one day gaps {a:e} {b:e}");
    assert!(a < CENTIMETRE && b < CENTIMETRE, "one day: {a} {b} m");
}

#[test]
fn relative_positions_agree_with_cowell_through_eclipses() {
    // The Sun 1 rad away from the (13a) longitude puts the deputy in Earth's shadow for about
    // 29% of each orbit; with the conical model the sail force fades through the penumbra.
    // Both propagations stop at the shadow's switching points, so they still agree.
    let mut f = paper();
    let th = th_13a(f.deputy.raan, OBLIQUITY_PAPER) + 1.0;
    f.env.sun = sailform_core::sun::SunModel::paper(th);
    f.env.shadow = sailform_core::shadow::ShadowModel::Conical;
    f.integrator.rtol = 1e-13;
    f.integrator.atol = 1e-13;
    let schedule = ArcSchedule::half_orbit(0.0, 9.3).unwrap();
    let runs = simulate_all(
        &f,
        &[Strategy::Schedule(schedule.clone())],
        true,
        &mut |_| true,
    )
    .unwrap();
    assert!(
        runs[0].metrics.eclipse_fraction > 0.2,
        "{}",
        runs[0].metrics.eclipse_fraction
    );
    let settings = f.integrator;
    let (a, b) = max_cowell_gap(&f, &runs[0], Some(&schedule), &settings);
    assert!(a < MILLIMETRE && b < MILLIMETRE, "eclipses: {a} {b} m");
}
