//! Cost of one evaluation of the equations of motion in each form, for the paper's deputy
//! (Omega = -32.2 deg, i = -69.8 deg, p = 7.4e6 m, circular) at u = 0.7 rad, inside the
//! sail's on-arc [0, pi] (black sail, 9.3 m²/kg, Sun fixed at the (13a) longitude):
//!
//! - `rhs_j2_sail/*`: J2 + sail through [`Dynamics::gauss_u`] (eq. 1 in u with the exact
//!   gamma), [`Dynamics::gauss_t`] (eq. 1 in t) and [`Dynamics::cowell`] (Cartesian);
//! - `rhs_j2/*`: the same with J2 alone (no sail force, no control law);
//! - `j2/*`: the J2 acceleration alone, eq. (3) in OSC, the ECI gradient, and the ECI gradient
//!   rotated into OSC (what a generic force costs the Gauss forms).
//!
//! Run with `cargo bench -p sailform-core --bench forces`.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use sailform_core::control::{ArcSchedule, NoSail, Segment};
use sailform_core::design::longitudes_from_13a;
use sailform_core::dynamics::{Dynamics, Environment, is_flipped};
use sailform_core::frames::osc_matrix;
use sailform_core::perturbations::{Force, J2, Sail, j2_acceleration_eci, j2_acceleration_osc};
use sailform_core::{OBLIQUITY_PAPER, OrbitElements};
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

/// The paper's deputy at u = 0.7 rad (on the arc [0, pi]).
fn deputy() -> OrbitElements {
    OrbitElements::circular((-32.2f64).to_radians(), (-69.8f64).to_radians(), 7.4e6, 0.7)
        .expect("the paper's deputy is a valid orbit")
}

fn bench_forces(c: &mut Criterion) {
    let el = deputy();
    let env = Environment::paper(longitudes_from_13a(el.raan, OBLIQUITY_PAPER)[0]);
    let t = 1000.0;
    let seg = Segment {
        u_start: 0.0,
        u_end: PI,
    };
    let y_u = el.to_gauss(t);
    let y_t = el.to_gauss(el.u);
    let y_c = el.to_state(env.body.mu);
    let flipped = is_flipped(&el);

    let schedule = ArcSchedule::half_orbit(0.0, 9.3).expect("valid arc");
    let j2_sail = [
        Force::J2(J2 { body: env.body }),
        Force::Sail(Sail { reflectivity: 0.0 }),
    ];
    let with_sail = Dynamics {
        env: &env,
        forces: &j2_sail,
        control: &schedule,
    };
    let j2_only = [Force::J2(J2 { body: env.body })];
    let without_sail = Dynamics {
        env: &env,
        forces: &j2_only,
        control: &NoSail,
    };

    let mut group = c.benchmark_group("rhs_j2_sail");
    group.bench_function("gauss_u", |b| {
        b.iter(|| with_sail.gauss_u(black_box(&seg), black_box(el.u), black_box(&y_u)))
    });
    group.bench_function("gauss_t", |b| {
        b.iter(|| with_sail.gauss_t(black_box(&seg), black_box(t), black_box(&y_t)))
    });
    group.bench_function("cowell", |b| {
        b.iter(|| with_sail.cowell(black_box(&seg), black_box(t), black_box(&y_c), flipped))
    });
    group.finish();

    let mut group = c.benchmark_group("rhs_j2");
    group.bench_function("gauss_u", |b| {
        b.iter(|| without_sail.gauss_u(black_box(&seg), black_box(el.u), black_box(&y_u)))
    });
    group.bench_function("gauss_t", |b| {
        b.iter(|| without_sail.gauss_t(black_box(&seg), black_box(t), black_box(&y_t)))
    });
    group.bench_function("cowell", |b| {
        b.iter(|| without_sail.cowell(black_box(&seg), black_box(t), black_box(&y_c), flipped))
    });
    group.finish();

    let body = env.body;
    let r = Vector3::new(y_c[0], y_c[1], y_c[2]);
    let mut group = c.benchmark_group("j2");
    group.bench_function("eq3_osc", |b| {
        b.iter(|| {
            j2_acceleration_osc(
                black_box(&body),
                black_box(el.p),
                black_box(el.inc),
                black_box(el.u),
            )
        })
    });
    group.bench_function("eci_gradient", |b| {
        b.iter(|| j2_acceleration_eci(black_box(&body), black_box(&r)))
    });
    group.bench_function("eci_gradient_rotated", |b| {
        b.iter(|| {
            let m = osc_matrix(black_box(el.raan), black_box(el.inc), black_box(el.u));
            m * j2_acceleration_eci(black_box(&body), black_box(&r))
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = bench_forces
}
criterion_main!(benches);
