//! The closed loop's pieces (docs/method.md, sec. 8.2): one revolution's plan (the QP over 24 bins x 25
//! normals of a reflective sail, with its polish and its exact-arc corrections), one
//! requirement LP (the smallest A/m0, black and reflective), and one day of the paper's
//! formation under the closed loop (about 14 plans and the propagation).
//!
//! Run with `cargo bench -p sailform-core --bench maintain` (or `cargo bench` from the root).
//!
//! First it prints the closed loop's cost against the propagation alone, as `sailform
//! maintain` reports them (each run's `wall_time_s`, the chief shared): the dawn-dusk SSO of
//! `scenarios/maintain-sso.toml` with a 7 m²/kg reflective sail against no sail, over
//! three days (the year's target is a ratio of at most 10).

use criterion::{Criterion, criterion_group, criterion_main};
use sailform_core::formation::{Strategy, simulate, simulate_runs};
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
        short_period: None,
    }
    .with_fit(); // as the closed loop plans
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

/// The reflective closed loop's wall time over the no-sail run's in one `simulate_runs` (as
/// `sailform maintain` reports them), on `days` days of the SSO scenario at 7 m²/kg; the
/// median of three.
fn loop_ratio(days: f64) -> (f64, f64, f64) {
    let text = include_str!("../scenarios/maintain-sso.toml")
        .replacen("area_to_mass = 8.0", "area_to_mass = 7.0", 1)
        .replacen("duration_days = 365", &format!("duration_days = {days}"), 1)
        .replacen(
            "strategies = [\"no_sail\", \"kept\", \"retargeted\", \"maintain\"]",
            "strategies = [\"no_sail\", \"maintain\"]",
            1,
        )
        .replacen(
            "sails = [\"black\", \"reflective\"]",
            "sails = [\"reflective\"]",
            1,
        );
    let r = Scenario::from_toml_str(&text).unwrap().resolve().unwrap();
    // The file's text as this edits it: no sail, and the 7 m²/kg reflective loop.
    assert_eq!(r.runs.len(), 2);
    assert_eq!(r.runs[1].sail.area_to_mass, Some(7.0));
    let mut times: Vec<(f64, f64)> = (0..3)
        .map(|_| {
            let runs = simulate_runs(&r.formation, &r.runs, false, &mut |_| true).unwrap();
            (runs[0].wall_time, runs[1].wall_time)
        })
        .collect();
    times.sort_by(|a, b| (a.1 / a.0).total_cmp(&(b.1 / b.0)));
    let (plain, closed) = times[1];
    (plain, closed, closed / plain)
}

fn print_ratio(_: &mut Criterion) {
    let days = 3.0;
    let (plain, closed, ratio) = loop_ratio(days);
    println!(
        "closed loop / no sail, SSO 7 m^2/kg reflective, {days} days: {ratio:.1} \
         ({:.1} ms vs {:.2} ms; the year's target: <= 10)",
        1e3 * closed,
        1e3 * plain
    );
}

criterion_group!(benches, print_ratio, bench_plan);
criterion_main!(benches);
