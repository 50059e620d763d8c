//! The kept design's failure over days with the Sun moving (docs/method.md, sec. 6.6), and what
//! retargeting does. Expected behaviour comes from the averaged theory's statements (the
//! in-plane sail force is rectified once the Sun leaves the normal, eclipses begin beyond
//! acos(Re/r)), not from numbers of the program's output.

use sailform_core::formation::{Strategy, col, compare, simulate_all};
use sailform_core::scenario::{ObliquityChoice, Scenario, SunFile};
use sailform_core::shadow::eclipse_onset_angle;
use std::f64::consts::FRAC_PI_2;

const DAY: f64 = 86_400.0;

#[test]
fn kept_design_fails_within_days_and_eclipses_start_past_acos_re_over_r() {
    let mut sc = Scenario::paper();
    sc.sun = SunFile::MeanMotion {
        longitude0_deg: None,
        from_13a: Some(0),
        rate_deg_per_day: None,
        obliquity: ObliquityChoice::Paper,
        obliquity_deg: None,
    };
    sc.simulation.duration_periods = None;
    sc.simulation.duration_days = Some(14.0);
    sc.simulation.samples_per_rev = 36;
    let f = sc.resolve().unwrap().formation;
    let runs = simulate_all(
        &f,
        &[Strategy::NoSail, Strategy::Kept, Strategy::Retargeted],
        true,
        &mut |_| true,
    )
    .unwrap();
    let (none, kept, re) = (&runs[0], &runs[1], &runs[2]);
    let period = f.env.body.period(f.chief.a());
    let rev_of = |days: f64| (days * DAY / period) as usize;
    let dp = |r: &sailform_core::formation::Run, days: f64| {
        r.metrics.element_diffs_at_nodes[rev_of(days)][2]
    };
    let draan = |r: &sailform_core::formation::Run, days: f64| {
        r.metrics.element_diffs_at_nodes[rev_of(days)][0]
    };

    // Without a sail J2 leaves p alone (eq. 4: dp/dN = 0).
    assert!(dp(none, 10.0).abs() < 1.0);
    // Kept: p decays secularly and faster and faster as the Sun leaves the normal.
    assert!(dp(kept, 1.0) < -1.0);
    assert!(dp(kept, 10.0) < 20.0 * dp(kept, 1.0));
    // Kept: the node drift returns; over days 9-10 it is a sizeable part of the no-sail drift.
    let rate = |r: &sailform_core::formation::Run, a: f64, b: f64| {
        (draan(r, b) - draan(r, a)) / (rev_of(b) - rev_of(a)) as f64
    };
    assert!(rate(kept, 0.0, 1.0).abs() < 0.05 * rate(none, 0.0, 1.0).abs());
    assert!(rate(kept, 9.0, 10.0).abs() > 0.3 * rate(none, 9.0, 10.0).abs());
    // Retargeting keeps cancelling the node drift.
    assert!(rate(re, 9.0, 10.0).abs() < 0.05 * rate(none, 9.0, 10.0).abs());
    // The kept design is worse than no sail at equal time within about a day.
    let cmp = compare(&runs, f.samples_per_rev);
    let worse = cmp.first_worse_than_no_sail[0]
        .1
        .expect("the kept design becomes worse");
    assert!(worse < DAY, "worse after {} days", worse / DAY);

    // Eclipses: none while the Sun is within acos(Re/r) of the normal, some after.
    let onset = eclipse_onset_angle(f.deputy.p, f.env.body.radius);
    let tr = kept.trajectory.as_ref().unwrap();
    let first = kept
        .metrics
        .first_eclipse
        .expect("eclipses appear within two weeks");
    let margin = 0.5f64.to_radians(); // the conical penumbra reaches a little past the cylinder
    for row in 0..tr.n_rows {
        let t = tr.get(row, col::T);
        let a = tr.get(row, col::SUN_NORMAL);
        let off = FRAC_PI_2 - (FRAC_PI_2 - a).abs(); // angle to the normal line, in [0, pi/2]
        if t < first {
            assert!(
                off < onset + margin,
                "no eclipse yet at {} deg off the normal",
                off.to_degrees()
            );
        } else if (t - first).abs() < 1.0 {
            assert!(
                off > onset - margin,
                "first eclipse at {} deg, onset {} deg",
                off.to_degrees(),
                onset.to_degrees()
            );
        }
    }
    assert!(first > 5.0 * DAY && first < 14.0 * DAY);
}
