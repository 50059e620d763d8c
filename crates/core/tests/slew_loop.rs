//! The closed loop at a finite slew rate on the dawn-dusk SSO (docs/method.md, sec. 8.5): the
//! first planned revolution, flown by the full simulation with the normal turning at the
//! rate limit, against what the planner's model of the flown profile says it does.

mod common;

use std::f64::consts::PI;

#[test]
fn the_first_slewed_sso_revolutions_do_what_their_plans_say_within_the_rate() {
    // The shipped dawn-dusk SSO (8 m^2/kg mirror) at 0.05 deg/s, for two revolutions and a
    // half. The independent model is the simulation itself: the integrated equations
    // of motion with J2 and the sail's force at the attitude of the moment, measured at the
    // deputy's next node passage through the same mean-element map the loop uses. The plan's
    // numbers are the planner's first-order quadrature along the flown turns
    // (`control::slew::change_and_lag`):
    // - the node: the plan's own residual (0.4 mm here: the fitted pulse, its holds some
    //   30 deg off the Sun and its two turns' axes 100 deg apart, meets the target; the
    //   pass straight through the Sun overshoots, sec. 8.5), and the measured error of
    //   the node after the revolution (the J2 drift plus the sail's change, minus the
    //   target, which is minus the J2 drift) is that residual: within 0.05 m, some 5e-4 of
    //   the node change itself (the first-order model's relative error, sec. 8.2);
    // - the mean a: the plan's change (+1.20 m here, the turns' in-plane pushes of some
    //   50 m of a each way not quite cancelling) within 0.05 m (1e-3 of those pushes);
    // - the along-track separation at the next node: with no standing offset of a yet, the
    //   drift within the revolution is -(3/2) pi da (a change spread over the revolution)
    //   less the profile's lag (its path's displacement beyond that), which the plan's a
    //   residual carries (3 pi (da - target) + lag / 2 in the first revolution,
    //   `FIRST_LAG_SHARE`). Within 1 m: 4 % of the 22.6 m lag, the
    //   order of what the circular-orbit lag model leaves out (J2's short-period terms and
    //   the eccentricity, a few 1e-3 of the 50 m pushes each way).
    // The second revolution starts inside the first one's pulse and hands over to its own
    // (docs/method.md, sec. 8.5): its plan meets what it aims at (its own target, on the new
    // pulse's periodic cycle) within 3 m weighted (3e-4 m measured; chasing the new pulse
    // from mid-turn instead missed by 32 m),
    // and the flown revolution changes the mean a as the plan's quadrature of the flown
    // pieces says, within the same 0.05 m (the J2 drift of the mean a is nil).
    // The start-up (sec. 8.5): a lag L that recurs every revolution is held by a standing
    // offset of a, -L / (3 pi) (the drift of a over one revolution is -3 pi da, closed
    // form); the first pulse is flown twice, so the two revolutions together set it up: the
    // measured change of the mean a over both within 10 % of -L / (3 pi) (2.33 m against
    // 2.40 m: the second revolution's own target and the new pulse's start, from 344 deg
    // of u, change a too; counting the whole lag in the first plan raised a by twice the
    // offset, 7.8 m against 3.95 m, with the pulses found before the split starting
    // pulses of the fit).
    // The flown normal (the attitude history sampled by the integration, at every piece
    // edge, against the run's own clock) never turns faster than the limit, and does turn
    // at it.
    let (formation, run) = &common::fly_slewed_sso_at(0.05, |s| {
        s.replacen("duration_days = 365", "duration_periods = 2.5", 1)
    });
    let limit = 0.05f64.to_radians();
    let flown = run.attitude.as_ref().unwrap();
    assert!(flown.max_slew_rate() <= limit, "{}", flown.max_slew_rate());
    assert!(
        flown.max_slew_rate() > 0.9 * limit,
        "{}",
        flown.max_slew_rate()
    );

    let ev = &run.plan_events;
    assert_eq!(ev.len(), 3, "three node passages");
    let (plan, after) = (&ev[0], &ev[1]);
    assert_eq!(plan.error.elements, [0.0; 5]);
    let chief = formation.chief;
    let w_node = chief.p * chief.inc.sin();
    // The node.
    let node = after.error.elements[0] * w_node;
    assert!(
        (node - plan.residual_m[0]).abs() < 0.05,
        "node {node} m vs the plan's residual {} m",
        plan.residual_m[0]
    );
    // The mean a.
    let da = plan.achieved[2];
    assert!(da > 1.0, "{da}");
    assert!(
        (after.error.elements[2] - da).abs() < 0.05,
        "a {} m vs the plan's {da} m",
        after.error.elements[2]
    );
    // The along-track separation at the next node.
    let lag = (plan.residual_m[2] - 3.0 * PI * (plan.achieved[2] - plan.target[2]))
        / sailform_core::control::slew::FIRST_LAG_SHARE;
    assert!(lag.abs() > 10.0, "{lag}");
    let predicted = -1.5 * PI * da - lag;
    let second = &ev[1];
    let miss = second.residual_m.iter().map(|r| r * r).sum::<f64>().sqrt();
    assert!(miss < 3.0, "second plan misses by {miss} m");
    let da2 = ev[2].error.elements[2] - second.error.elements[2];
    assert!(
        (da2 - second.achieved[2]).abs() < 0.05,
        "second revolution: a {da2} m vs the plan's {} m",
        second.achieved[2]
    );
    let standing = -lag / (3.0 * PI);
    let both = ev[2].error.elements[2];
    assert!(
        (both - standing).abs() < 0.1 * standing.abs(),
        "a over two revolutions {both} m vs the standing offset {standing} m"
    );
    eprintln!(
        "node {node} vs {}; a {} vs {da}; along-track {} vs {predicted} (lag {lag}); rate {}; \
         second miss {miss}, a {da2} vs {}; a over both {both} vs {standing}",
        plan.residual_m[0],
        after.error.elements[2],
        after.error.along_track,
        flown.max_slew_rate().to_degrees(),
        second.achieved[2]
    );
    assert!(
        (after.error.along_track - predicted).abs() < 1.0,
        "along-track {} m vs {predicted} m (lag {lag} m)",
        after.error.along_track
    );
}

#[test]
fn one_pass_of_a_mirror_through_the_sun_at_the_rate_limit_matches_its_closed_form() {
    // A mirror (eps' = 1) on a circular frozen orbit with the Sun on the orbit normal turns
    // at the planned rate from edge-on, through the Sun direction at u = pi / 2, to edge-on
    // on the far side: N(x) = cos(w x) S + sin(w x) e, x = u - pi / 2, |x| <= L = pi / (2 w),
    // w = RATE_MARGIN rate / n_u (radians of turn per radian of u). By eq. (6) the force
    // across the plane is -2 P (A/m0) cos^3(w x), so by the Gauss equations (sec. 3.1)
    // p sin(i) Delta Omega = -(p^3 / mu) 2 P (A/m0) int cos^3(w x) cos(x) dx and Delta i = 0
    // (an odd integrand), with cos^3 y = (3 cos y + cos 3y) / 4 and
    // int_{-L}^{L} cos(k x) cos(x) dx = sin((k - 1) L) / (k - 1) + sin((k + 1) L) / (k + 1)
    // (closed form, independent of the code's quadrature). On the dawn-dusk SSO's orbit
    // (p = 7400 km, 8 m^2/kg, 0.05 deg/s) this weakest pass through the Sun moves the node
    // by 96.4 m, while the J2 drift it has to cancel is 95.4 m per revolution: with the Sun
    // within about 11 deg of the orbit normal no pulse whose turn passes through the Sun
    // direction can push the node as little as the drift asks, and the loop's pulses pass
    // it at a distance (docs/method.md, sec. 8.5).
    use nalgebra::Vector3;
    use sailform_core::control::Attitude;
    use sailform_core::control::slew::{RATE_MARGIN, SlewLimit, change};
    use sailform_core::forces::{Pointing, SlewPiece};
    use sailform_core::orbit::elements::OrbitElements;
    use sailform_core::planner::{OrbitPath, SunPath};
    use sailform_core::shadow::ShadowModel;
    const MU: f64 = 3.986_004_418e14;
    let (p, inc, raan) = (7.4e6, 99.58f64.to_radians(), 1.56);
    let el = OrbitElements::circular(raan, inc, p, 0.0).unwrap();
    let s = Vector3::new(raan.sin() * inc.sin(), -raan.cos() * inc.sin(), inc.cos());
    let (pressure, am) = (4.56e-6, 8.0);
    let limit = SlewLimit {
        rate: 0.05f64.to_radians(),
        u_rate: (MU / (p * p * p)).sqrt(),
        start: None,
        pulse: None,
        lag: 0.0,
    };
    let w = RATE_MARGIN * limit.rate / limit.u_rate;
    let half = limit.turn_length(PI / 2.0);
    assert!((half - PI / (2.0 * w)).abs() < 1e-12);
    let cone = |cos_beta: f64, azimuth: f64| Pointing::of(Attitude::SunCone { cos_beta, azimuth });
    let (off_in, on, off_out) = (cone(0.0, 0.3 + PI), cone(1.0, 0.3), cone(0.0, 0.3));
    let uc = PI / 2.0;
    let turn = |u_start, u_end, from, to| SlewPiece {
        u_start,
        u_end,
        area_to_mass: am,
        from,
        to,
        f_start: 0.0,
        f_end: 1.0,
    };
    let pieces = [
        turn(uc - half, uc, off_in, on),
        turn(uc, uc + half, on, off_out),
    ];
    let got = change(
        MU,
        6.378e6,
        &OrbitPath::frozen(&el, 0.0),
        &SunPath::fixed(s),
        pressure,
        ShadowModel::None,
        1.0,
        &pieces,
    );
    let int = |k: f64| ((k - 1.0) * half).sin() / (k - 1.0) + ((k + 1.0) * half).sin() / (k + 1.0);
    let node = -(p * p * p / MU) * 2.0 * pressure * am * (3.0 * int(w) + int(3.0 * w)) / 4.0;
    let got_node = got[0] * p * inc.sin();
    eprintln!("node {got_node} m vs {node} m; di {}", got[1] * p);
    assert!(
        (got_node - node).abs() < 1e-9 * node.abs(),
        "{got_node} vs {node}"
    );
    assert!(node.abs() > 96.0 && node.abs() < 97.0, "{node}");
    assert!((got[1] * p).abs() < 1e-9 * node.abs(), "{}", got[1] * p);
}
