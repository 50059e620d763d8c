//! The closed loop at 0.05 deg/s on the dawn-dusk SSO (docs/method.md, sec. 8.5) holds the
//! formation through its start-up: the first day, every axis within the 50 m box.

mod common;

#[test]
fn the_sso_at_a_finite_slew_rate_holds_its_first_day() {
    // The shipped dawn-dusk SSO (8 m^2/kg mirror) with the normal turning at most at
    // 0.05 deg/s, for one day (14 revolutions), flown by the full simulation (the
    // integrated equations of motion with J2 and the sail's force at the attitude of the
    // moment). The bound is the 50 m box on each axis of the equal-time deviation from the
    // first revolution that the loop is asked to hold. Before the start-up counted half the
    // first lag and the fit started from pulses with split turn axes, the same day reached
    // 80.6 m along-track (the first exceedance at day 0.28); it now stays within 35 m
    // (measured 27.5 / 0.1 / 3.6 m; the longer runs: sec. 8.5). The flown normal
    // never turns faster than the limit.
    let (_, run) = &common::fly_slewed_sso_at(0.05, |s| {
        s.replacen("duration_days = 365", "duration_days = 1", 1)
    });
    let env = &run.metrics.equal_time.deviation_envelope;
    assert!(env.len() >= 13, "{} revolutions", env.len());
    let worst: [f64; 3] = std::array::from_fn(|a| env.iter().map(|e| e[a]).fold(0.0, f64::max));
    eprintln!("max deviation along / cross / radial: {worst:?} m");
    assert!(worst.iter().all(|&w| w < 35.0), "{worst:?} m");
    let limit = 0.05f64.to_radians();
    let flown = run.attitude.as_ref().unwrap().max_slew_rate();
    assert!(flown <= limit, "{} deg/s", flown.to_degrees());
}
