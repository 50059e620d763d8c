//! The flown normal of the closed loop at a finite slew rate never turns faster than the
//! limit (docs/method.md, sec. 8.5), over the days of the dawn-dusk SSO year where it used
//! to: day 113.2 at 0.1 deg/s and day 198.8 at 0.05 deg/s.
//!
//! Each run flies the year from its start up to those days (the loop's state there is the
//! year's own), which takes about a minute in release (more in the test profile): the tests
//! are ignored by default and run with
//! `cargo test --release -p sailform-core --test slew_rate -- --ignored`.

mod common;

use sailform_core::formation::Run;

/// The fastest the flown normal turns over the run [rad/s], measured on the attitude
/// history independently of the lay-out: the angle between the flown normals at each
/// piece's two ends over the integrated time between them. Panics where the normal jumps (two
/// rows at one time whose angles to the Sun differ) by more than 1e-6 rad: a revolution that
/// starts within 1e-6 rad of its profile's cycle joins it at once (docs/method.md, sec. 8.5:
/// a turn that small would be timed below the rounding of the angle itself), and the sliver
/// this guards against jumped 2.4 deg.
fn fastest_flown(run: &Run) -> f64 {
    let h = run.attitude.as_ref().expect("the history is kept");
    for j in 1..h.t.len() {
        if h.t[j] == h.t[j - 1] {
            let (a, b) = (h.sun_angle[j - 1], h.sun_angle[j]);
            assert!(
                a.is_nan() || b.is_nan() || (a - b).abs() <= 1e-6,
                "the normal jumps from {} to {} deg at t = {} s",
                a.to_degrees(),
                b.to_degrees(),
                h.t[j]
            );
        }
    }
    h.max_slew_rate()
}

/// The SSO year at `rate_deg_s` [deg/s] flown up to day `days`: the fastest flown rate
/// must not exceed the limit (the expected value is the limit itself).
fn assert_flown_within_limit(rate_deg_s: f64, days: f64) {
    let span = |s: &str| s.replacen("duration_days = 365", &format!("duration_days = {days}"), 1);
    let run = common::fly_slewed_sso_at(rate_deg_s, span).1;
    let flown = fastest_flown(&run);
    eprintln!("fastest flown rate {} deg/s", flown.to_degrees());
    assert!(
        flown <= rate_deg_s.to_radians(),
        "{} deg/s",
        flown.to_degrees()
    );
}

#[test]
#[ignore = "flies 114 days of the closed loop (some 20 s in release)"]
fn the_flown_rate_keeps_the_limit_at_0_1_deg_s_through_day_113() {
    // Before, the integration ended each revolution at its running sum of 2 pi steps, which
    // by day 113 lay tens of ulps past the node as the profile placed it: in that sliver
    // (6e-11 rad of u, 6e-8 s) the normal jumped to the profile's start (2.4 deg away) and
    // back, and the history measured 0.100545 deg/s there.
    assert_flown_within_limit(0.1, 114.0);
}

#[test]
#[ignore = "flies 199 days of the closed loop (some 50 s in release)"]
fn the_flown_rate_keeps_the_limit_at_0_05_deg_s_through_day_199() {
    // Before, the fit could end on a pulse whose squeezed turn in turned at the limit itself
    // in the mean u, and flown, with the time per radian of u 4e-4 short of the mean rate's,
    // at 0.0500217 deg/s (day 198.8).
    assert_flown_within_limit(0.05, 199.0);
}
