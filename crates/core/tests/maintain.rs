//! The closed loop's mechanisms (issue 6): re-planned every revolution, it holds the node
//! drift that J2 would open, with the Sun moving, and its disturbance observer gives the
//! along-track loop the integral action that keeps the equal-time separation near its
//! designed relative orbit. (The 15-day and 365-day targets are measured in the closing note.)

use sailform_core::formation::{Strategy, simulate_all};
use sailform_core::maintain::MaintainSettings;
use sailform_core::scenario::{ObliquityChoice, Scenario, SunFile};
use sailform_core::shadow::ShadowModel;

/// The paper's formation with the Sun moving at the mean rate from the (13a) longitude, a
/// perfectly reflecting sail of `area_to_mass` [m²/kg], cylindrical shadow, `days` long.
fn moving_sun_paper(days: f64, area_to_mass: f64) -> Scenario {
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
    sc.sail.area_to_mass = Some(area_to_mass);
    sc.sail.reflectivity = 1.0;
    sc
}

#[test]
fn the_observer_keeps_the_equal_time_separation_on_its_designed_orbit() {
    // Without the observer the planner's first-order error in the change of a (some 0.02 m
    // per revolution, measured open loop) is integrated twice by the along-track dynamics
    // and stands off as tens of metres; with it the loop has integral action. Four days, the
    // Sun moving 11.5 deg off the normal.
    let f = moving_sun_paper(4.0, 15.0).resolve().unwrap().formation;
    let without = MaintainSettings {
        observer_gain: 0.0,
        ..MaintainSettings::default()
    };
    // (Scenario files refuse a strategy named twice; the core runs two settings of one.)
    let runs = simulate_all(
        &f,
        &[
            Strategy::NoSail,
            Strategy::Maintain(MaintainSettings::default()),
            Strategy::Maintain(without),
        ],
        false,
        &mut |_| true,
    )
    .unwrap();
    let worst = |k: usize| {
        runs[k]
            .metrics
            .equal_time
            .deviation_envelope
            .iter()
            .map(|e| e[0].max(e[1]).max(e[2]))
            .fold(0.0, f64::max)
    };
    let (none, with, bare) = (worst(0), worst(1), worst(2));
    assert!(with < 0.5 * bare, "observer {with} m vs none {bare} m");
    // The 50 m bound, with the no-sail drift (kilometres) for scale.
    assert!(with < 50.0 && none > 1000.0, "{with} m, no sail {none} m");
}

#[test]
fn the_closed_loop_holds_the_node_with_the_sun_moving() {
    let mut sc = Scenario::paper();
    sc.sun = SunFile::MeanMotion {
        longitude0_deg: None,
        from_13a: Some(0),
        rate_deg_per_day: None,
        obliquity: ObliquityChoice::Paper,
        obliquity_deg: None,
    };
    sc.simulation.duration_periods = None;
    sc.simulation.duration_days = Some(2.0);
    sc.simulation.samples_per_rev = 12;
    sc.sail.area_to_mass = Some(15.0);
    sc.sail.reflectivity = 1.0;
    let f = sc.resolve().unwrap().formation;
    let runs = simulate_all(
        &f,
        &[
            Strategy::NoSail,
            Strategy::Maintain(MaintainSettings::default()),
        ],
        false,
        &mut |_| true,
    )
    .unwrap();
    let (none, held) = (&runs[0], &runs[1]);
    // One plan per deputy revolution.
    assert!(held.plan_events.len() >= none.metrics.revolutions);
    // The node drift J2 opens (eq. 5, about 1.2e-5 rad per revolution) is held: the measured
    // differential mean node stays within 1% of what two days of J2 open without the sail.
    let opened = none.metrics.raan_drift_per_rev.abs() * none.metrics.revolutions as f64;
    let worst = held
        .plan_events
        .iter()
        .map(|e| e.error.elements[0].abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 0.01 * opened,
        "node error {worst:e} rad vs {opened:e} rad opened without the sail"
    );
    // And the equal-u separation stays far below the no-sail drift.
    assert!(held.metrics.equal_u.max_deviation < 0.05 * none.metrics.equal_u.max_deviation);
}

#[test]
fn maintain_needs_the_sail_size() {
    let f = Scenario::paper().resolve().unwrap().formation;
    let err = simulate_all(
        &f,
        &[Strategy::Maintain(MaintainSettings::default())],
        false,
        &mut |_| true,
    )
    .unwrap_err();
    assert!(err.to_string().contains("sail.area_to_mass"), "{err}");
}
