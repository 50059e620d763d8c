//! The equations of motion in their three forms — the paper's Gauss equations (1) in u, the
//! same in t, and Cartesian Cowell — against each other (docs/method.md, sec. 7), against the
//! conservation laws of point mass + J2, and the cost and accuracy of the tolerance.
//!
//! Expected values come from theory (conservation of E and h_z for an axisymmetric
//! potential, the convergence of an adaptive order-8 method) or from the three forms agreeing
//! with one another; no number here is copied from the program's output. Run with
//! `cargo test -p sailform-core --test forms -- --nocapture` to see the measured numbers.

use nalgebra::Vector3;
use sailform_core::averaged::{SunGeometry, black_arcs, sail_drift_circular_black};
use sailform_core::control::{Arc, ArcSchedule, Attitude, NoSail, SailControl};
use sailform_core::design::longitudes_from_13a;
use sailform_core::dynamics::{
    Dynamics, Environment, PropagationEnd, propagate_cowell, propagate_gauss_t, propagate_gauss_u,
};
use sailform_core::integrators::{DenseStep, Settings};
use sailform_core::perturbations::{Force, J2, Sail, j2_potential};
use sailform_core::shadow::ShadowModel;
use sailform_core::sun::{MEAN_SOLAR_RATE, SunModel};
use sailform_core::{Body, OBLIQUITY_PAPER, OrbitElements, SOLAR_PRESSURE, State};
use std::f64::consts::PI;

/// Lengths [m].
const METER: f64 = 1.0;
const MILLIMETER: f64 = 1e-3 * METER;

/// The paper's effective sail area-to-mass ratio A cos(beta) / m0 [m²/kg]: "about 10 m0 m²/kg"
/// (docs/method.md, sec. 5, the paper's case); 9.3 is the value the design gives for the paper's pair.
const PAPER_AREA_TO_MASS: f64 = 9.3;

/// DOP853 (the default method) with rtol = atol = `tol`.
fn settings(tol: f64) -> Settings {
    Settings {
        rtol: tol,
        atol: tol,
        ..Settings::default()
    }
}

/// The paper's deputy: Omega = -32.2 deg, i = -69.8 deg, p = 7.4e6 m, circular, u = 0.
fn paper_deputy() -> OrbitElements {
    OrbitElements::circular((-32.2f64).to_radians(), (-69.8f64).to_radians(), 7.4e6, 0.0)
        .expect("the paper's deputy is a valid orbit")
}

/// The paper's environment, with the Sun fixed at the longitude where (13a) holds for the
/// deputy's node.
fn paper_env() -> Environment {
    Environment::paper(longitudes_from_13a(paper_deputy().raan, OBLIQUITY_PAPER)[0])
}

fn position(s: &State) -> Vector3<f64> {
    Vector3::new(s[0], s[1], s[2])
}

fn velocity(s: &State) -> Vector3<f64> {
    Vector3::new(s[3], s[4], s[5])
}

/// The ends of the same run in the three forms: Gauss-in-u to u = u0 + 10 pi (5 revolutions)
/// gives t_end, and Gauss-in-t and Cowell integrate to that t_end.
struct ThreeWays {
    gauss_u: PropagationEnd,
    gauss_t: PropagationEnd,
    cowell: PropagationEnd,
}

impl ThreeWays {
    /// The paper's deputy.
    fn run<C: SailControl>(env: &Environment, forces: &[Force], control: &C, tol: f64) -> Self {
        Self::run_from(&paper_deputy(), env, forces, control, tol)
    }

    fn run_from<C: SailControl>(
        el: &OrbitElements,
        env: &Environment,
        forces: &[Force],
        control: &C,
        tol: f64,
    ) -> Self {
        let dynamics = Dynamics {
            env,
            forces,
            control,
        };
        let s = settings(tol);
        let gauss_u = propagate_gauss_u(&dynamics, el, 0.0, el.u + 10.0 * PI, &s, |_| {})
            .expect("Gauss-in-u propagation");
        let gauss_t = propagate_gauss_t(&dynamics, el, 0.0, gauss_u.t, &s, |_| {})
            .expect("Gauss-in-t propagation");
        let cowell = propagate_cowell(&dynamics, el, 0.0, gauss_u.t, &s, |_| {})
            .expect("Cowell propagation");
        ThreeWays {
            gauss_u,
            gauss_t,
            cowell,
        }
    }

    /// Final position gaps [m]: (u vs t, u vs Cowell, t vs Cowell).
    fn gaps(&self) -> [f64; 3] {
        let (u, t, c) = (
            position(&self.gauss_u.state),
            position(&self.gauss_t.state),
            position(&self.cowell.state),
        );
        [(u - t).norm(), (u - c).norm(), (t - c).norm()]
    }
}

fn paper_forces(env: &Environment) -> [Force; 2] {
    [
        Force::J2(J2 { body: env.body }),
        Force::Sail(Sail { reflectivity: 0.0 }),
    ]
}

/// The three forms agree over the paper's 5 periods with the black sail on for u in [0, pi].
///
/// Expected: the same trajectory, from three independent formulations (eq. 1 in u with eq. 3
/// for J2; eq. 1 in t; Cartesian point mass + ECI J2 gradient + eq. 7 in ECI). docs/method.md,
/// sec. 7 asks for "well under a millimetre" at tight tolerance; we require < 1 mm at
/// rtol = atol = 1e-13. Cowell's global error dominates the gap (the Cartesian state carries
/// the full 7.4e6 m radius, so rtol 1e-13 is ~1e-6 m per step; over ~500 steps the gap is a
/// few µm), which leaves two orders of magnitude of margin.
#[test]
fn three_forms_agree_with_the_sail_on_the_first_half_orbit() {
    let env = paper_env();
    let forces = paper_forces(&env);
    let schedule = ArcSchedule::half_orbit(0.0, PAPER_AREA_TO_MASS).expect("valid arc");
    let run = ThreeWays::run(&env, &forces, &schedule, 1e-13);
    let gaps = run.gaps();
    println!("with sail, tol 1e-13: gaps (u-t, u-Cowell, t-Cowell) = {gaps:?} m");
    for g in gaps {
        assert!(g < MILLIMETER, "gap {g:e} m >= 1 mm: {gaps:?}");
    }
    // Gauss-in-t and Cowell stop at Gauss-in-u's final time, and Gauss-in-t's u lands on
    // 10 pi there (to its positional agreement / r: 1e-3 m / 7.4e6 m ~ 1e-10 rad).
    assert_eq!(run.gauss_t.t, run.gauss_u.t);
    assert_eq!(run.cowell.t, run.gauss_u.t);
    assert!((run.gauss_t.elements.u - 10.0 * PI).abs() < 1e-9);

    // The agreement is not vacuous: the sail moves the deputy by far more than the gap. With
    // the Sun along the deputy's orbit normal ((13a-b) at the design instant), the averaged
    // theory (sec. 4, circular black sail) says the sail moves only the node, by 5 dOmega_s
    // over 5 revolutions, i.e. by r |5 dOmega_s| at the node where the run ends (~460 m). The
    // with- minus without-sail displacement must match that to 5% (the remainder is of second
    // order in the sail, ~1e-5 relative, plus the small in-plane effect of the Sun being off
    // the normal by the rounding of the paper's i2 = -69.8 deg).
    let no_sail = ThreeWays::run(&env, &forces[..1], &NoSail, 1e-13);
    let el = paper_deputy();
    let drift = sail_drift_circular_black(
        env.body.mu,
        &el,
        &env.sun.direction(0.0),
        SOLAR_PRESSURE,
        &black_arcs(&schedule),
    );
    let expected_shift = el.p * (5.0 * drift.raan).abs();
    let shift = (position(&run.cowell.state) - position(&no_sail.cowell.state)).norm();
    println!(
        "sail displacement after 5 revs: {shift:.1} m (node-shift estimate {expected_shift:.1} m)"
    );
    assert!(expected_shift > 100.0 * METER);
    assert!(
        (shift / expected_shift - 1.0).abs() < 0.05,
        "{shift} m vs {expected_shift} m"
    );
}

/// The three forms agree without the sail (J2 only): same reasoning and bound as above.
#[test]
fn three_forms_agree_without_the_sail() {
    let env = paper_env();
    let forces = [Force::J2(J2 { body: env.body })];
    let run = ThreeWays::run(&env, &forces, &NoSail, 1e-13);
    let gaps = run.gaps();
    println!("J2 only, tol 1e-13: gaps (u-t, u-Cowell, t-Cowell) = {gaps:?} m");
    for g in gaps {
        assert!(g < MILLIMETER, "gap {g:e} m >= 1 mm: {gaps:?}");
    }
}

/// The Cowell-vs-Gauss gap is integration error, not a modelling difference: it shrinks as the
/// tolerance tightens. DOP853 controls the error per step, so its global error is roughly
/// proportional to the tolerance; over four decades (1e-9 -> 1e-13) we require the gap to fall
/// at every step and by at least a factor 100 overall (the ideal is ~1e4). A modelling
/// difference between the forms (a wrong sign in eq. 3, a sail switch at the wrong u) would
/// instead leave a floor that does not shrink.
#[test]
fn cowell_gauss_gap_shrinks_as_the_tolerance_tightens() {
    let env = paper_env();
    let forces = paper_forces(&env);
    let schedule = ArcSchedule::half_orbit(0.0, PAPER_AREA_TO_MASS).expect("valid arc");
    let tols = [1e-9, 1e-11, 1e-13];
    let gaps: Vec<f64> = tols
        .iter()
        .map(|&tol| ThreeWays::run(&env, &forces, &schedule, tol).gaps()[1])
        .collect();
    for (tol, g) in tols.iter().zip(&gaps) {
        println!("tol {tol:e}: |Gauss-u - Cowell| = {g:.3e} m");
    }
    assert!(gaps[0] > gaps[1] && gaps[1] > gaps[2], "{gaps:?}");
    assert!(gaps[2] < gaps[0] / 100.0, "{gaps:?}");
}

/// The three forms agree in a general sunlit configuration, beyond the paper's: an eccentric
/// orbit (e = 0.005) in the negative-inclination representation, a Sun moving at its mean
/// rate and 0.8 rad away from the (13a) longitude (so the sail also acts in the orbit plane),
/// a partly reflective sail (eps' = 0.4, eq. 6), and two arcs — one Sun-tilted (cos beta =
/// 0.6), one with a normal fixed along the orbit normal X2 (`Attitude::Osc`) that runs past
/// 2 pi. Every force stays smooth inside each arc (S . X2 ~ 0.7 keeps the fixed normal lit), so
/// the same bound as for the paper's case holds: < 1 mm at rtol = atol = 1e-13.
#[test]
fn three_forms_agree_in_a_general_sunlit_configuration() {
    let deputy = paper_deputy();
    let el = OrbitElements::new(deputy.raan, deputy.inc, 7.0e6, 0.004, -0.003, 0.1)
        .expect("valid orbit");
    let env = Environment {
        sun: SunModel::MeanMotion {
            longitude0: longitudes_from_13a(el.raan, OBLIQUITY_PAPER)[0] + 0.8,
            rate: MEAN_SOLAR_RATE,
            obliquity: OBLIQUITY_PAPER,
        },
        ..paper_env()
    };
    let forces = [
        Force::J2(J2 { body: env.body }),
        Force::Sail(Sail { reflectivity: 0.4 }),
    ];
    let schedule = ArcSchedule::new(vec![
        Arc {
            u_start: 0.4,
            u_end: 2.0,
            area_to_mass: 5.0,
            attitude: Attitude::SunTilt { cos_beta: 0.6 },
        },
        Arc {
            u_start: 4.5,
            u_end: 6.6,
            area_to_mass: 8.0,
            attitude: Attitude::Osc {
                normal: Vector3::new(0.0, 1.0, 0.0),
            },
        },
    ])
    .expect("valid arcs");
    let s_dot_x2 = SunGeometry::new(&env.sun.direction(0.0), el.raan, el.inc).d;
    assert!(
        s_dot_x2.abs() > 0.5,
        "the fixed normal must stay lit: S . X2 = {s_dot_x2}"
    );
    let run = ThreeWays::run_from(&el, &env, &forces, &schedule, 1e-13);
    let gaps = run.gaps();
    println!("general sunlit case, tol 1e-13: gaps (u-t, u-Cowell, t-Cowell) = {gaps:?} m");
    for g in gaps {
        assert!(g < MILLIMETER, "gap {g:e} m >= 1 mm: {gaps:?}");
    }
}

/// Shadow entry and exit are located as events (`dynamics::ShadowStops`). This test found
/// them missing:
///
/// With the Sun 1 rad from the (13a) longitude, the paper's deputy spends ~29% of each orbit
/// in Earth's shadow (cylindrical model), and the sail is on for part of it. The cylindrical
/// model switches the sail force off and on discontinuously; the conical one does so within a
/// few seconds through the penumbra, with an unbounded derivative at its edges. The
/// propagators split the integration only at the control law's switches in u (docs/method.md,
/// sec. 6.7), so adaptive steps straddle these jumps and the three forms no longer agree to the
/// requirement of docs/method.md, sec. 7 (< 1 mm at 1e-13, as the sunlit tests above). Measured: at
/// 1e-13 the gaps are ~1 mm (cylindrical) and ~4 cm (conical); at 1e-9, ~50-160 m against
/// 5 cm sunlit. With the events, 0.29 mm (cylindrical) and 0.15 mm (conical) at 1e-13.
#[test]

fn three_forms_agree_through_eclipses() {
    let forces = paper_forces(&paper_env());
    let schedule = ArcSchedule::half_orbit(0.0, PAPER_AREA_TO_MASS).expect("valid arc");
    let th = longitudes_from_13a(paper_deputy().raan, OBLIQUITY_PAPER)[0] + 1.0;
    let mut failures = vec![];
    for shadow in [ShadowModel::Cylindrical, ShadowModel::Conical] {
        let env = Environment {
            shadow,
            ..Environment::paper(th)
        };
        let gaps = ThreeWays::run(&env, &forces, &schedule, 1e-13).gaps();
        println!("{shadow:?} shadow, tol 1e-13: gaps = {gaps:?} m");
        if gaps.iter().any(|&g| g >= MILLIMETER) {
            failures.push(format!("{shadow:?}: {gaps:?}"));
        }
    }
    assert!(failures.is_empty(), "gaps >= 1 mm: {failures:?}");
}

/// BUG (src/dynamics.rs with `Attitude::Osc`): the edge-on crossing of an OSC-fixed sail is
/// not located as an event.
///
/// The sail is flat and two-sided (`sail_acceleration`): its force is -P (A/m) |N . S| [...],
/// so when an OSC-fixed normal N turns edge-on to the Sun inside an arc, the force has a
/// corner (a kink in t and u). With N radial (X3), N . S = A cos u + B sin u vanishes once in
/// every half-orbit arc. DOP853's embedded error estimate does not see the corner (a single
/// ~80 s step crosses it without a rejection), and the three forms disagree by 0.7-10 mm at
/// 1e-13 (against 6 µm for a Sun-tilted attitude in the same geometry) and by 9-90 m at 1e-9
/// (against 5 cm). Fix: add the roots of N . S to the control law's switching events (or let
/// `SailControl` report state-dependent events), integrate up to each and restart there.
#[test]
#[ignore = "bug: the edge-on kink of an OSC-fixed sail is stepped across; three forms disagree by ~1 cm at 1e-13"]
fn three_forms_agree_when_an_osc_fixed_sail_goes_edge_on() {
    // The Sun 0.5 rad from the (13a) longitude: well lit, no shadow model, so the only
    // non-smoothness is the edge-on corner.
    let env =
        Environment::paper(longitudes_from_13a(paper_deputy().raan, OBLIQUITY_PAPER)[0] + 0.5);
    let forces = paper_forces(&env);
    let schedule = ArcSchedule::new(vec![Arc {
        u_start: 0.0,
        u_end: PI,
        area_to_mass: PAPER_AREA_TO_MASS,
        attitude: Attitude::Osc {
            normal: Vector3::new(0.0, 0.0, 1.0),
        },
    }])
    .expect("valid arc");
    let gaps = ThreeWays::run(&env, &forces, &schedule, 1e-13).gaps();
    println!("radial OSC-fixed normal, tol 1e-13: gaps = {gaps:?} m");
    for g in gaps {
        assert!(g < MILLIMETER, "gap {g:e} m >= 1 mm: {gaps:?}");
    }
}

/// Energy per unit mass, point mass + J2 [J/kg].
fn energy(body: &Body, s: &State) -> f64 {
    let r = position(s);
    0.5 * velocity(s).norm_squared() - body.mu / r.norm() + j2_potential(body, &r)
}

/// Polar component of the specific angular momentum, h_z = x vy - y vx [m²/s].
fn h_z(s: &State) -> f64 {
    s[0] * s[4] - s[1] * s[3]
}

/// Largest relative drifts of E and h_z seen over the accepted steps.
#[derive(Default)]
struct Drift {
    energy: f64,
    h_z: f64,
}

impl Drift {
    fn see(&mut self, body: &Body, s0: &State, s: &State) {
        let e0 = energy(body, s0);
        let h = position(s0).cross(&velocity(s0)).norm();
        self.energy = self.energy.max(((energy(body, s) - e0) / e0).abs());
        self.h_z = self.h_z.max(((h_z(s) - h_z(s0)) / h).abs());
    }
}

/// Point mass + J2 (no sail) conserves the energy E = v²/2 - mu/r + U_J2 (the potential is
/// time-independent) and h_z (it is axisymmetric), whichever form integrates it.
///
/// Bound: 1e-10 relative over 100 orbits at rtol = atol = 1e-12 (DOP853). Each accepted step
/// keeps its local error near or below rtol · |y|, but DOP853's 8th-order solution is far more
/// accurate than its embedded error estimate, and the energy error of a non-symplectic method
/// grows about linearly; over the ~5000 steps of 100 orbits we expect ~1e-12 to 1e-11. The bound
/// is 100 rtol, about one tolerance per orbit. Its sensitivity: a J2 force that is not the
/// gradient of `j2_potential` (a wrong factor, sign or frame in eq. 3 or the ECI gradient)
/// makes E oscillate at the J2 level, J2 (R/r)² ~ 8e-4, seven orders above the bound.
/// The Gauss forms are checked too: they use eq. (3) in the OSC frame, not the ECI gradient,
/// so their conserving E is an independent check that eq. (3) is -grad U.
#[test]
fn point_mass_plus_j2_conserves_energy_and_polar_angular_momentum() {
    const BOUND: f64 = 1e-10;
    let body = Body::EARTH;
    let env = Environment::paper(0.0);
    let forces = [Force::J2(J2 { body })];
    let dynamics = Dynamics {
        env: &env,
        forces: &forces,
        control: &NoSail,
    };
    let el = OrbitElements::new(0.7, 1.1, 7.4e6, 0.003, -0.002, 0.4).expect("valid orbit");
    let s0 = el.to_state(body.mu);
    let t_end = 100.0 * body.period(el.a());
    let tol = settings(1e-12);

    let mut cowell = Drift::default();
    let end = propagate_cowell(&dynamics, &el, 0.0, t_end, &tol, |st: &DenseStep<6>| {
        cowell.see(&body, &s0, &st.y1)
    })
    .expect("Cowell propagation");
    println!(
        "Cowell, 100 orbits: dE/E = {:.2e}, dh_z/h = {:.2e}, {} steps",
        cowell.energy, cowell.h_z, end.stats.n_accepted
    );

    let mut gauss_t = Drift::default();
    propagate_gauss_t(&dynamics, &el, 0.0, t_end, &tol, |st: &DenseStep<6>| {
        let y = st.y1;
        let e = OrbitElements {
            raan: y[0],
            inc: y[1],
            p: y[2],
            q: y[3],
            k: y[4],
            u: y[5],
        };
        gauss_t.see(&body, &s0, &e.to_state(body.mu));
    })
    .expect("Gauss-in-t propagation");

    let mut gauss_u = Drift::default();
    propagate_gauss_u(
        &dynamics,
        &el,
        0.0,
        el.u + 200.0 * PI,
        &tol,
        |st: &DenseStep<6>| {
            let y = st.y1;
            let e = OrbitElements {
                raan: y[0],
                inc: y[1],
                p: y[2],
                q: y[3],
                k: y[4],
                u: st.x1,
            };
            gauss_u.see(&body, &s0, &e.to_state(body.mu));
        },
    )
    .expect("Gauss-in-u propagation");
    println!(
        "Gauss-t: dE/E = {:.2e}, dh_z/h = {:.2e}; Gauss-u: dE/E = {:.2e}, dh_z/h = {:.2e}",
        gauss_t.energy, gauss_t.h_z, gauss_u.energy, gauss_u.h_z
    );
    for (name, d) in [
        ("Cowell", &cowell),
        ("Gauss-t", &gauss_t),
        ("Gauss-u", &gauss_u),
    ] {
        assert!(d.energy < BOUND, "{name}: dE/E = {:e}", d.energy);
        assert!(d.h_z < BOUND, "{name}: dh_z/h = {:e}", d.h_z);
    }
}

/// Cost and accuracy of the tolerance on the paper's 5-period run (Gauss in u, J2 + sail on
/// [0, pi]), against a reference at rtol = atol = 1e-14. Prints the numbers of the report.
///
/// Expected (theory): DOP853's step grows as tol^(-1/8), so the evaluations grow by about
/// (1e-9 / 1e-12)^(1/8) = 2.4 from 1e-9 to 1e-12 (we accept 1.5 to 4: restarts at the 10 sail
/// switches add a fixed cost); the error falls with the tolerance; and at 1e-12 it is below
/// 1 mm (docs/method.md, sec. 7). Compared at equal u, the error has a position part |dr| and a
/// timing part dt, worth v |dt| along the track; we compare sqrt(|dr|² + (v dt)²).
#[test]
fn tolerance_cost_and_accuracy_of_the_paper_run() {
    let env = paper_env();
    let forces = paper_forces(&env);
    let schedule = ArcSchedule::half_orbit(0.0, PAPER_AREA_TO_MASS).expect("valid arc");
    let dynamics = Dynamics {
        env: &env,
        forces: &forces,
        control: &schedule,
    };
    let el = paper_deputy();
    let u_end = el.u + 10.0 * PI;
    let run = |tol: f64| {
        propagate_gauss_u(&dynamics, &el, 0.0, u_end, &settings(tol), |_| {})
            .expect("Gauss-in-u propagation")
    };
    let reference = run(1e-14);
    let v_ref = velocity(&reference.state).norm();
    let error = |end: &PropagationEnd| {
        let dr = (position(&end.state) - position(&reference.state)).norm();
        let dt = end.t - reference.t;
        (dr, dt, dr.hypot(v_ref * dt))
    };
    let coarse = run(1e-9);
    let fine = run(1e-12);
    let (dr9, dt9, e9) = error(&coarse);
    let (dr12, dt12, e12) = error(&fine);
    println!(
        "Gauss-u, 5 periods: tol 1e-9: {} evals ({} steps), |dr| = {dr9:.2e} m, dt = {dt9:.2e} s, \
         combined {e9:.2e} m",
        coarse.stats.n_evals, coarse.stats.n_accepted
    );
    println!(
        "Gauss-u, 5 periods: tol 1e-12: {} evals ({} steps), |dr| = {dr12:.2e} m, dt = {dt12:.2e} s, \
         combined {e12:.2e} m",
        fine.stats.n_evals, fine.stats.n_accepted
    );
    println!(
        "Gauss-u, 5 periods: tol 1e-14 (reference): {} evals",
        reference.stats.n_evals
    );
    // Cowell for comparison, errors at equal time against the same reference's final state.
    for tol in [1e-9, 1e-12] {
        let c = propagate_cowell(&dynamics, &el, 0.0, reference.t, &settings(tol), |_| {})
            .expect("Cowell propagation");
        let dr = (position(&c.state) - position(&reference.state)).norm();
        println!(
            "Cowell, 5 periods: tol {tol:e}: {} evals, |dr| vs Gauss-u 1e-14 = {dr:.2e} m",
            c.stats.n_evals
        );
    }
    assert!(
        e9 > e12,
        "error(1e-9) = {e9:e} m <= error(1e-12) = {e12:e} m"
    );
    assert!(e12 < MILLIMETER, "error(1e-12) = {e12:e} m");
    let ratio = fine.stats.n_evals as f64 / coarse.stats.n_evals as f64;
    assert!((1.5..4.0).contains(&ratio), "evals ratio {ratio}");
    assert!(reference.stats.n_evals > fine.stats.n_evals);
}

/// The Runge-Kutta-Nyström 12(10) pair on Cowell's equations (J2, no sail) against a truth from
/// another model: the Gauss equations in u at rtol = atol = 1e-13 (the three forms agree to a
/// few micrometres there, see above). Expected: the Nystrom run converges to the truth as its
/// tolerance tightens, reaches 1 mm and 1 m over the paper's 5 periods, and does so in fewer
/// steps than DOP853 on the same equations at the same accuracy (a 12th-order method against an
/// 8th-order one; Hairer, Nørsett & Wanner, sec. II.14). The scan is printed: it is how the
/// forms compare at equal error (`--nocapture`).
/// (tolerance, final position error [m], steps, evaluations) of one run of a scan.
type ScanRow = (f64, f64, u64, u64);

#[test]
fn nystrom_cowell_meets_the_gauss_truth_in_fewer_steps() {
    use sailform_core::dynamics::propagate_cowell_nystrom;
    let env = paper_env();
    let forces = [Force::J2(J2 { body: env.body })];
    let dynamics = Dynamics {
        env: &env,
        forces: &forces,
        control: &NoSail,
    };
    let el = paper_deputy();
    let truth = propagate_gauss_u(
        &dynamics,
        &el,
        0.0,
        el.u + 10.0 * PI,
        &settings(1e-13),
        |_| {},
    )
    .expect("Gauss-in-u truth");
    let t_end = truth.t;
    let err = |s: &State| (position(s) - position(&truth.state)).norm();
    let tols: Vec<f64> = (14..=26).map(|k| 10f64.powf(-f64::from(k) / 2.0)).collect();
    let mut nys: Vec<ScanRow> = Vec::new();
    let mut dop = Vec::new();
    let mut gt = Vec::new();
    for &tol in &tols {
        let n = propagate_cowell_nystrom(&env.body, true, &el, 0.0, t_end, &settings(tol), |_| {})
            .expect("Nystrom Cowell");
        nys.push((tol, err(&n.state), n.stats.n_accepted, n.stats.n_evals));
        let d = propagate_cowell(&dynamics, &el, 0.0, t_end, &settings(tol), |_| {})
            .expect("DOP853 Cowell");
        dop.push((tol, err(&d.state), d.stats.n_accepted, d.stats.n_evals));
        let g = propagate_gauss_t(&dynamics, &el, 0.0, t_end, &settings(tol), |_| {})
            .expect("Gauss in t");
        gt.push((tol, err(&g.state), g.stats.n_accepted, g.stats.n_evals));
    }
    for (name, rows) in [
        ("cowell rkn12(10)", &nys),
        ("cowell dop853", &dop),
        ("gauss_t dop853", &gt),
    ] {
        for (tol, e, steps, evals) in rows {
            println!(
                "{name:<18} tol {tol:8.1e}: error {e:9.2e} m, {steps:4} steps, {evals:5} evals"
            );
        }
    }
    // The loosest tolerance of a scan within `target` [m]: its (steps, evals).
    let best = |rows: &[ScanRow], target: f64| {
        rows.iter()
            .filter(|r| r.1 <= target)
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|r| (r.2, r.3))
    };
    for target in [MILLIMETER, METER] {
        let n = best(&nys, target).expect("the Nystrom run reaches the target");
        let d = best(&dop, target).expect("the DOP853 run reaches the target");
        println!("within {target} m: rkn12(10) {n:?} (steps, evals), dop853 {d:?}");
        assert!(n.0 < d.0, "target {target} m: rkn {n:?} vs dop853 {d:?}");
    }
    // Convergence: the tightest tolerance is far inside a millimetre.
    assert!(nys.last().expect("scan").1 < 0.05 * MILLIMETER, "{nys:?}");
}
