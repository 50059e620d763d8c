//! The closed loop's pieces (docs/method.md, sec. 8.2): one revolution's plan (the QP over 24 bins x 25
//! normals of a reflective sail, with its polish and its exact-arc corrections), one
//! requirement LP (the smallest A/m0, black and reflective), and one day of the paper's
//! formation under the closed loop (about 14 plans and the propagation).
//!
//! Run with `cargo bench -p sailform-core --bench maintain` (or `cargo bench` from the root).

use criterion::{Criterion, criterion_group, criterion_main};
use sailform_core::formation::{Strategy, simulate};
use sailform_core::io::maps::requirement_for_scenario;
use sailform_core::maintain::{MaintainSettings, j2_mean_drift};
use sailform_core::mean::{MeanRates, osculating_to_mean};
use sailform_core::planner::{OrbitPath, PlannerSettings, SailLimits, SunPath, plan_on};
use sailform_core::requirement::RequirementSettings;
use sailform_core::scenario::{ObliquityChoice, Scenario, SunFile};
use sailform_core::shadow::ShadowModel;
use std::hint::black_box;
use std::time::Duration;

fn moving_sun_paper(days: f64) -> Scenario {
    let mut sc = Scenario::paper();
    sc.sun = SunFile::MeanMotion {
        longitude0_deg: None,
        from_13a: Some(0),
        rate_deg_per_day: None,
        obliquity: ObliquityChoice::Paper,
        obliquity_deg: None,
    };
    sc.shadow.model = ShadowModel::Cylindrical;
    sc.simulation.duration_periods = None;
    sc.simulation.duration_days = Some(days);
    sc.simulation.samples_per_rev = 24;
    sc.sail.area_to_mass = Some(15.0);
    sc.sail.reflectivity = 1.0;
    sc
}

fn bench_plan(c: &mut Criterion) {
    let f = moving_sun_paper(1.0).resolve().unwrap().formation;
    let body = f.env.body;
    let c_mean = osculating_to_mean(&body, &f.chief).unwrap();
    let d_mean = osculating_to_mean(&body, &f.deputy).unwrap();
    let inp = f.design_input(0.0, &f.chief, &f.deputy);
    let j2 = j2_mean_drift(&body, &c_mean, &d_mean, body.period(c_mean.a()));
    let target = [-j2[0], 0.0, 0.05, 0.0, 0.0];
    let rates = MeanRates::of(&body, &d_mean);
    let orbit = OrbitPath {
        mean: d_mean,
        raan_rate: rates.raan / rates.arg_lat,
        body: Some(&body),
        along_track_weight: 1.0, // as the closed loop plans
    };
    let mut group = c.benchmark_group("maintain");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4));
    for (label, reflectivity) in [("plan_black", 0.0), ("plan_mirror", 1.0)] {
        let sail = SailLimits {
            area_to_mass: 15.0,
            reflectivity,
        };
        group.bench_function(label, |b| {
            b.iter(|| {
                let p = plan_on(
                    body.mu,
                    body.radius,
                    black_box(&orbit),
                    &SunPath::fixed(inp.sun_dir),
                    inp.pressure,
                    ShadowModel::Cylindrical,
                    &sail,
                    &target,
                    &PlannerSettings::default(),
                )
                .unwrap();
                black_box(p.achieved)
            })
        });
    }
    let sc = Scenario::paper();
    for (label, reflectivity) in [("requirement_black", 0.0), ("requirement_reflective", 0.9)] {
        group.bench_function(label, |b| {
            b.iter(|| {
                let r = requirement_for_scenario(
                    black_box(&sc),
                    reflectivity,
                    &RequirementSettings::default(),
                )
                .unwrap();
                black_box(r.area_to_mass)
            })
        });
    }
    let day = moving_sun_paper(1.0).resolve().unwrap().formation;
    group.sample_size(10);
    group.bench_function("closed_loop_one_day", |b| {
        b.iter(|| {
            let run = simulate(
                black_box(&day),
                &Strategy::Maintain(MaintainSettings::default()),
                false,
                &mut |_| true,
            )
            .unwrap();
            black_box(run.plan_events.len())
        })
    });
    group.finish();
}

criterion_group!(benches, bench_plan);
criterion_main!(benches);
