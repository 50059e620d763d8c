//! The shadow stops of a lazy solver (`ShadowStops::check_densifying`, which densifies a step
//! only when a switching function changes sign in it, and skips the functions where the
//! satellite is clear of the penumbra) against the exact switching functions.
//!
//! The paper's deputy with the Sun 1 rad from its (13a) longitude spends about 29 % of each
//! orbit in Earth's shadow, so it crosses both penumbra cones twice a revolution. References:
//! the conical model's switching functions themselves (`ShadowModel::switching_functions`),
//! sampled finely along the run, for where the crossings are; and the eager solver with
//! `ShadowStops::check` for the run itself.

use nalgebra::Vector3;
use sailform_core::control::{ArcSchedule, SailControl};
use sailform_core::design::longitudes_from_13a;
use sailform_core::dynamics::{Dynamics, Environment, ShadowStops, gauss_u_position};
use sailform_core::forces::attitude::Segment;
use sailform_core::integrators::{DenseStep, Settings, Solver};
use sailform_core::perturbations::{Force, J2, Sail};
use sailform_core::shadow::ShadowModel;
use sailform_core::{OBLIQUITY_PAPER, OrbitElements, State};
use std::f64::consts::PI;

/// One run of five revolutions with a sail on [0, pi]: the stops (u where the solver was
/// restarted at a shadow root), the final state, and every accepted step.
struct Run {
    stops: Vec<f64>,
    end: State,
    steps: Vec<DenseStep<6>>,
}

fn run(env: &Environment, lazy: bool) -> Run {
    let forces = [
        Force::J2(J2 { body: env.body }),
        Force::Sail(Sail { reflectivity: 0.5 }),
    ];
    let schedule = ArcSchedule::half_orbit(0.0, 20.0).expect("valid arc");
    let dynamics = Dynamics {
        env,
        forces: &forces,
        control: &schedule,
    };
    let el = OrbitElements::circular((-32.2f64).to_radians(), (-69.8f64).to_radians(), 7.4e6, 0.0)
        .expect("valid orbit");
    let settings = Settings {
        rtol: 1e-12,
        atol: 1e-12,
        ..Settings::default()
    };
    let y0 = el.to_gauss(0.0);
    let mut solver = Solver::new(settings, el.u, y0).expect("solver");
    if lazy {
        solver = solver.lazy_dense();
    }
    let mu = env.body.mu;
    let pos = |u: f64, y: &State| gauss_u_position(mu, u, y);
    let mut shadow = ShadowStops::new(env, true, &pos(el.u, &y0).0, 0.0);
    let u_end = el.u + 10.0 * PI;
    let mut out = Run {
        stops: Vec::new(),
        end: y0,
        steps: Vec::new(),
    };
    while solver.x() < u_end {
        let seg = Segment {
            u_start: solver.x(),
            u_end: schedule.next_switch(solver.x()).min(u_end),
        };
        let mut f = |u: f64, y: &State| dynamics.gauss_u(&seg, u, y);
        while solver.x() < seg.u_end {
            let stop = shadow.stop().unwrap_or(seg.u_end);
            let mut step = solver.step(&mut f, stop).expect("step");
            let undone = if lazy {
                shadow
                    .check_densifying(&mut solver, &mut step, &mut f, pos)
                    .expect("densify")
            } else {
                shadow.check(&mut solver, &step, pos)
            };
            if undone {
                continue;
            }
            out.steps.push(step);
            if shadow.stop() == Some(solver.x()) {
                out.stops.push(solver.x());
                shadow.reached(&mut solver, pos);
            }
        }
        let y = *solver.y();
        solver.restart(seg.u_end, y);
    }
    out.end = *solver.y();
    out
}

#[test]
fn the_lazy_shadow_stops_are_the_eager_ones_and_every_crossing_of_the_exact_functions() {
    let th = longitudes_from_13a((-32.2f64).to_radians(), OBLIQUITY_PAPER)[0] + 1.0;
    let env = Environment {
        shadow: ShadowModel::Conical,
        ..Environment::paper(th)
    };
    let eager = run(&env, false);
    let lazy = run(&env, true);
    // The same run bit for bit: the same stops and the same final state.
    assert_eq!(lazy.stops, eager.stops);
    assert_eq!(lazy.end, eager.end);
    assert_eq!(lazy.steps.len(), eager.steps.len());
    // Two cones, entered and left once a revolution: 4 stops in each of 5 revolutions.
    assert_eq!(eager.stops.len(), 20, "{:?}", eager.stops);
    // The exact switching functions, sampled 64 times in every accepted step of the eager
    // run (its dense output), change sign only next to the stops (within one sample): no
    // crossing is hidden by the test that skips them; and each stop is a root (|value| below
    // 1e-9 there).
    let sun = env.sun.position(0.0);
    let mu = env.body.mu;
    let values = |u: f64, y: &State| {
        let (r, _): (Vector3<f64>, f64) = gauss_u_position(mu, u, y);
        env.shadow.switching_functions(&r, &sun, env.body.radius)
    };
    let mut crossings = Vec::new();
    let first = &eager.steps[0];
    let mut last = values(first.x0, &first.y0);
    for s in &eager.steps {
        for j in 1..=64 {
            let u = s.x0 + (s.x1 - s.x0) * f64::from(j) / 64.0;
            let v = values(u, &s.eval(u));
            for k in 0..2 {
                if (v[k] > 0.0) != (last[k] > 0.0) {
                    crossings.push(u);
                }
            }
            last = v;
        }
    }
    assert_eq!(crossings.len(), eager.stops.len(), "{crossings:?}");
    for (c, s) in crossings.iter().zip(&eager.stops) {
        // A crossing is seen at the first sample on or after its root, the stop (a step ends
        // there; steps are shorter than 0.5 rad, so a sample is at most 0.008 rad on).
        assert!(
            *c >= s - 1e-9 && c - s < 0.01,
            "crossing {c} against stop {s}"
        );
    }
    for s in &eager.steps {
        if eager.stops.contains(&s.x1) {
            let v = values(s.x1, &s.y1);
            assert!(v[0].abs().min(v[1].abs()) < 1e-9, "{v:?} at {}", s.x1);
        }
    }
}
