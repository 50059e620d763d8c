//! The closed loop at 0.05 deg/s on the dawn-dusk SSO in its hardest season, the Sun within a
//! few degrees of the orbit normal (docs/method.md, sec. 8.5): the hand-over from one
//! revolution's pulse to the next leaves no mode that alternates from one revolution to the
//! next.

mod common;

/// The shipped scenario's epoch, Julian date (TT).
const EPOCH_JD: f64 = 2461485.0;

#[test]
fn the_sso_near_its_normal_sun_season_hands_over_without_an_alternating_mode() {
    // The shipped dawn-dusk SSO (8 m^2/kg mirror, 0.05 deg/s), started 205 days after the
    // shipped epoch with its node moved so that the local time of the node stays 18:00 (the
    // node at the Sun's right ascension + 90 deg, as the shipped scenario sets it): the Sun
    // is 2.8 deg from the orbit normal (the node of the shipped year drifts a little against
    // the Sun; there it is 6.6 deg on day 205), the season in which the year at this rate
    // failed.
    // Flown by the full simulation for two days (27 revolutions).
    //
    // Each revolution starts inside the last one's pulse and hands over to its own. The
    // plans used to fit the new pulse to 2 T - C (T the target, C what the last pulse gives
    // flown on); then a pulse that gives T + x is followed by one fitted to T - x and then
    // T + x again, a mode of period two that no plan sees (each meets its own target) and
    // nothing damps. The independent measure is the simulation's own: the along-track
    // separation at each node passage, measured through the loop's mean-element map. Its
    // part that alternates from one revolution to the next, s_n - (s_(n-1) + s_(n+1)) / 2,
    // is for a loop without that mode the second difference of a smooth drift, a few
    // centimetres here once the start-up has settled (measured 0.14 m at the 14th
    // revolution, 0.01-0.02 m from the 17th on). Fitted to 2 T - C, the same two days gave
    // 0.74 m at the 14th revolution, growing steadily to 2.65 m at the 26th (the year then
    // left 50 m in this season and did not come back).
    // The bound, 0.5 m, lies between the two. The box of the loop's brief (50 m on every
    // axis) holds over the two days, and the flown normal never turns faster than the limit.
    use sailform_core::sun::SunModel;
    let start = 205.0;
    let jd = EPOCH_JD + start;
    let s = SunModel::Analytic { epoch_jd: jd }
        .prepared()
        .direction(0.0);
    let raan = s[1].atan2(s[0]).to_degrees() + 90.0;
    let (_, run) = &common::fly_slewed_sso_at(0.05, |text| {
        text.replacen(
            "epoch = \"2027-03-20T12:00:00\"",
            &format!("epoch_jd = {jd:?}"),
            1,
        )
        .replace("raan_deg = 89.253404", &format!("raan_deg = {raan:?}"))
        .replacen("duration_days = 365", "duration_days = 2", 1)
    });
    let ev = &run.plan_events;
    assert!(ev.len() >= 27, "{} node passages", ev.len());
    let angle = ev[0].sun_normal_angle.to_degrees();
    assert!(
        angle > 2.0 && angle < 4.0,
        "Sun {angle} deg from the normal"
    );
    let s: Vec<f64> = ev.iter().map(|e| e.error.along_track).collect();
    let alternating: Vec<f64> = (14..s.len() - 1)
        .map(|n| (s[n] - 0.5 * (s[n - 1] + s[n + 1])).abs())
        .collect();
    let worst_alt = alternating.iter().copied().fold(0.0, f64::max);
    let env = &run.metrics.equal_time.deviation_envelope;
    let worst: [f64; 3] = std::array::from_fn(|a| env.iter().map(|e| e[a]).fold(0.0, f64::max));
    eprintln!(
        "alternating part of the along-track at the nodes: {worst_alt} m; max deviation \
         along / cross / radial: {worst:?} m"
    );
    assert!(worst_alt < 0.5, "{alternating:?} m");
    assert!(worst.iter().all(|&w| w < 50.0), "{worst:?} m");
    let limit = 0.05f64.to_radians();
    let flown = run.attitude.as_ref().unwrap().max_slew_rate();
    assert!(flown <= limit, "{} deg/s", flown.to_degrees());
}
