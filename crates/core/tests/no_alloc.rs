//! The integrators do not allocate per step: 1000 warmed-up steps of each method (with dense
//! output, dense evaluation, landing on stop values, retreat and root finding) are counted by
//! dhat's heap profiler in testing mode.
//!
//! dhat's testing profiler can be created only once per process, so every check is in the one
//! test of this binary. It counts every thread's allocations, so the binary runs without the
//! test harness (`harness = false`): libtest's own thread, which allocates when it reports a
//! slow test, would otherwise be counted too.

use sailform_core::integrators::{Method, Settings, Solver, Vector, find_root};

#[global_allocator]
static ALLOC: dhat::Alloc = dhat::Alloc;

/// Three-dimensional two-body problem, mu = 1: y = (r, v).
fn two_body(_t: f64, y: &Vector<6>) -> Vector<6> {
    let r = y.fixed_rows::<3>(0);
    let r3 = r.norm().powi(3);
    let a = -r / r3;
    Vector::<6>::new(y[3], y[4], y[5], a[0], a[1], a[2])
}

/// An inclined orbit with e = 0.2 at periapsis (a = 1).
fn initial_state() -> Vector<6> {
    let e: f64 = 0.2;
    let v = ((1.0 + e) / (1.0 - e)).sqrt();
    let (si, ci) = 0.5f64.sin_cos();
    Vector::<6>::new(1.0 - e, 0.0, 0.0, 0.0, v * ci, v * si)
}

fn run_steps(solver: &mut Solver<6>, n: usize) -> f64 {
    let mut f = two_body;
    let mut acc = 0.0;
    for i in 0..n {
        if i % 100 == 99 {
            // Land exactly on a stop value, then undo and redo the step.
            let x_stop = solver.x() + 0.3 * solver.h();
            let st = solver.step(&mut f, x_stop).expect("step");
            acc += st.eval(0.5 * (st.x0 + st.x1))[0];
            assert!(solver.retreat());
            solver.step(&mut f, x_stop).expect("step");
        } else {
            let st = solver.step(&mut f, 1e6).expect("step");
            acc += st.eval(0.5 * (st.x0 + st.x1))[0];
            if st.y0[1] <= 0.0 && st.y1[1] > 0.0 {
                acc += find_root(&st, |_, y| y[1], st.x0, st.x1, 1e-12).unwrap_or(0.0);
            }
        }
    }
    acc
}

fn main() {
    integrator_steps_do_not_allocate();
    println!("integrator_steps_do_not_allocate ... ok");
}

fn integrator_steps_do_not_allocate() {
    let _profiler = dhat::Profiler::builder().testing().build();
    let mut solvers = [Method::Dop853, Method::Dopri5, Method::Rk4].map(|method| {
        let settings = Settings {
            method,
            rtol: 1e-10,
            atol: 1e-10,
            h_init: if method == Method::Rk4 { 1e-2 } else { 0.0 },
            dense: true,
            ..Settings::default()
        };
        Solver::new(settings, 0.0, initial_state()).expect("solver")
    });
    // Warm up (first derivative, hinit, a few steps).
    for s in solvers.iter_mut() {
        std::hint::black_box(run_steps(s, 10));
    }
    let before = dhat::HeapStats::get();
    let mut acc = 0.0;
    for s in solvers.iter_mut() {
        acc += run_steps(s, 1000);
    }
    let after = dhat::HeapStats::get();
    std::hint::black_box(acc);
    dhat::assert_eq!(after.total_blocks, before.total_blocks);
    dhat::assert_eq!(after.total_bytes, before.total_bytes);
    // The steps really happened.
    for s in &solvers {
        assert!(s.stats().n_accepted >= 1010, "{:?}", s.stats());
    }
}
