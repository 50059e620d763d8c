//! The paper's 5-period formation (chief and deputy, the deputy's sail on half of each orbit,
//! both views sampled every 5 deg) at tolerances 1e-9 and 1e-12, and a sweep of 1,000
//! scenarios on 1 and 2 threads, and on 1 thread sampling only the node passages
//! ([`Sampling::Nodes`]).
//!
//! Run with `cargo bench -p sailform-core --bench formation` (or `cargo bench` from the root).

use criterion::{Criterion, criterion_group, criterion_main};
use sailform_core::formation::{Sampling, Strategy, simulate};
use sailform_core::scenario::Scenario;
use sailform_core::sweep::{Axis, Grid, SweepOptions, SweepStrategy, sweep};
use std::hint::black_box;
use std::sync::atomic::{AtomicBool, AtomicUsize};
use std::time::Duration;

fn bench_formation(c: &mut Criterion) {
    let mut group = c.benchmark_group("formation_5_periods_sail_on");
    group
        .sample_size(30)
        .measurement_time(Duration::from_secs(4));
    for tol in [1e-9, 1e-12] {
        let mut f = Scenario::paper().resolve().unwrap().formation;
        f.integrator.rtol = tol;
        f.integrator.atol = tol;
        group.bench_function(format!("tol_{tol:e}"), |b| {
            b.iter(|| {
                let run = simulate(black_box(&f), &Strategy::Kept, false, &mut |_| true).unwrap();
                black_box(run.metrics.equal_u.mean_change_per_period)
            })
        });
    }
    group.finish();
}

/// 1,000 paper-like scenarios: 10 radii x 10 inclination differences x 10 Sun longitudes,
/// each simulated with the kept design for 5 periods at tolerance 1e-9.
fn sweep_scenarios() -> Vec<Scenario> {
    let mut base = Scenario::paper();
    base.integrator.rtol = 1e-9;
    base.integrator.atol = 1e-9;
    base.sun = sailform_core::scenario::SunFile::Fixed {
        longitude_deg: Some(60.0),
        from_13a: None,
        obliquity: Default::default(),
        obliquity_deg: None,
    };
    let lin = |a: f64, b: f64| {
        (0..10)
            .map(|k| a + (b - a) * k as f64 / 9.0)
            .collect::<Vec<_>>()
    };
    Grid {
        base,
        axes: vec![
            Axis {
                field: "radius_m".into(),
                values: lin(7.0e6, 8.0e6),
            },
            Axis {
                field: "dinc_deg".into(),
                values: lin(0.01, 0.2),
            },
            Axis {
                field: "sun.longitude_deg".into(),
                values: lin(55.0, 65.0),
            },
        ],
    }
    .scenarios()
    .unwrap()
}

fn bench_sweep(c: &mut Criterion) {
    let scenarios = sweep_scenarios();
    let mut group = c.benchmark_group("sweep_1000_scenarios");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(10));
    for (threads, sampling, name) in [
        (1, Sampling::Grid, "threads_1"),
        (2, Sampling::Grid, "threads_2"),
        (1, Sampling::Nodes, "threads_1_nodes"),
    ] {
        let opts = SweepOptions {
            threads,
            strategies: vec![SweepStrategy::Kept],
            sampling,
            ..SweepOptions::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                let res = sweep(
                    black_box(&scenarios),
                    &opts,
                    &AtomicUsize::new(0),
                    &AtomicBool::new(false),
                )
                .unwrap();
                black_box(res.rows.len())
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench_formation, bench_sweep);
criterion_main!(benches);
