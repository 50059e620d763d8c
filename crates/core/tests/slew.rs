//! The finite slew rate (docs/method.md, sec. 8.5): the length of a turn and the force along
//! it, against closed forms.

use nalgebra::Vector3;
use sailform_core::control::planner::{OrbitPath, SunPath};
use sailform_core::control::slew::{RATE_MARGIN, SlewLimit, change, profile};
use sailform_core::control::{Arc, Attitude};
use sailform_core::forces::{Pointing, SlewPiece};
use sailform_core::orbit::elements::OrbitElements;
use sailform_core::shadow::ShadowModel;
use std::f64::consts::{FRAC_PI_2, TAU};

const MU: f64 = 3.986_004_418e14;

#[test]
fn a_turn_lasts_its_angle_over_the_rate() {
    // One arc facing the Sun on [1, 3) rad, off (edge-on) elsewhere: the turns into and out
    // of it are quarter turns (90 deg), each lasting (pi / 2) / rate seconds, that is
    // (pi / 2) / rate * n_u of u at the planned rate (closed form).
    let s = Vector3::new(0.0, 0.6, 0.8);
    let limit = SlewLimit {
        rate: 0.05f64.to_radians(),
        u_rate: TAU / 6300.0,
        start: None,
        pulse: None,
        lag: 0.0,
    };
    let arcs = [Arc {
        u_start: 1.0,
        u_end: 3.0,
        area_to_mass: 10.0,
        attitude: Attitude::SunCone {
            cos_beta: 1.0,
            azimuth: 0.0,
        },
    }];
    let (pieces, _) = profile(&arcs, 10.0, &s, &limit);
    let turns: Vec<&SlewPiece> = pieces.iter().filter(|p| p.is_turn()).collect();
    assert_eq!(turns.len(), 2, "{pieces:?}");
    let expected = FRAC_PI_2 / (RATE_MARGIN * limit.rate) * limit.u_rate;
    for t in &turns {
        assert!((t.u_end - t.u_start - expected).abs() < 1e-12, "{t:?}");
        assert!((t.turn_angle(&s) - FRAC_PI_2).abs() < 1e-12);
    }
    // Centred on the arc's edges.
    assert!((0.5 * (turns[0].u_start + turns[0].u_end) - 1.0).abs() < 1e-12);
    assert!((0.5 * (turns[1].u_start + turns[1].u_end) - 3.0).abs() < 1e-12);
}

#[test]
fn the_force_along_a_turn_matches_the_averaged_theory_in_closed_form() {
    // A black sail on a circular frozen orbit turning uniformly in u from facing the Sun
    // (beta = 0) to edge-on (beta = pi / 2) over [u0, u1]: cos(beta(u)) = cos(k (u - u0)),
    // k = (pi / 2) / (u1 - u0). With eq. (7) the force is -C cos(beta) S, so by sec. 4 of
    // docs/method.md, Delta Omega = -(C p² D / (mu sin i)) int cos(beta) sin u du and
    // Delta i = -(C p² D / mu) int cos(beta) cos u du, whose integrals have the closed forms
    // below (product to sum). Independent of the code's quadrature.
    let (p, inc, raan) = (7.4e6, 1.2, 0.4);
    let el = OrbitElements::circular(raan, inc, p, 0.0).unwrap();
    let s = Vector3::new(0.2, -0.5, 0.7).normalize();
    let x2 = Vector3::new(raan.sin() * inc.sin(), -raan.cos() * inc.sin(), inc.cos());
    let d = s.dot(&x2);
    let (pressure, am) = (4.56e-6, 20.0);
    let c = pressure * am;
    let (u0, u1) = (0.7, 2.3);
    let k = FRAC_PI_2 / (u1 - u0);
    let on = Pointing::of(Attitude::SunCone {
        cos_beta: 1.0,
        azimuth: 0.0,
    });
    let off = Pointing::of(Attitude::SunCone {
        cos_beta: 0.0,
        azimuth: 1.0,
    });
    let turn = SlewPiece {
        u_start: u0,
        u_end: u1,
        area_to_mass: am,
        from: on,
        to: off,
        f_start: 0.0,
        f_end: 1.0,
    };
    let got = change(
        MU,
        6.378e6,
        &OrbitPath::frozen(&el, 0.0),
        &SunPath::fixed(s),
        pressure,
        ShadowModel::None,
        0.0,
        &[turn],
    );
    // int cos(k (u - u0)) sin u du = [ -cos((1+k) u - k u0) / (2 (1+k)) - cos((1-k) u + k u0) / (2 (1-k)) ]
    let prim_sin = |u: f64| {
        -((1.0 + k) * u - k * u0).cos() / (2.0 * (1.0 + k))
            - ((1.0 - k) * u + k * u0).cos() / (2.0 * (1.0 - k))
    };
    // int cos(k (u - u0)) cos u du = [ sin((1+k) u - k u0) / (2 (1+k)) + sin((1-k) u + k u0) / (2 (1-k)) ]
    let prim_cos = |u: f64| {
        ((1.0 + k) * u - k * u0).sin() / (2.0 * (1.0 + k))
            + ((1.0 - k) * u + k * u0).sin() / (2.0 * (1.0 - k))
    };
    let d_raan = -(c * p * p * d / (MU * inc.sin())) * (prim_sin(u1) - prim_sin(u0));
    let d_inc = -(c * p * p * d / MU) * (prim_cos(u1) - prim_cos(u0));
    assert!(
        (got[0] - d_raan).abs() < 1e-9 * d_raan.abs(),
        "{} vs {d_raan}",
        got[0]
    );
    assert!(
        (got[1] - d_inc).abs() < 1e-9 * d_inc.abs(),
        "{} vs {d_inc}",
        got[1]
    );
}

#[test]
fn the_closed_loop_flies_its_turns_within_the_rate_and_at_rate_zero_jumps() {
    // The paper's orbit, Sun moving, a 30 m^2/kg mirror, three periods. At 0.05 deg/s the
    // flown normal (the attitude history measured on the integrated run, at every piece
    // edge, against the run's own clock) never turns faster than the limit, and its turns
    // are real (the rate is reached); at rate 0 the normal jumps at the arc edges (two rows
    // at one time with different angles) and otherwise moves only with the Sun.
    use sailform_core::formation::{Strategy, simulate_all};
    use sailform_core::maintain::MaintainSettings;
    use sailform_core::scenario::{ObliquityChoice, Scenario, SunFile};
    let mut sc = Scenario::paper();
    sc.sun = SunFile::MeanMotion {
        longitude0_deg: None,
        from_13a: Some(0),
        rate_deg_per_day: None,
        obliquity: ObliquityChoice::Paper,
        obliquity_deg: None,
    };
    sc.shadow.model = ShadowModel::Cylindrical;
    sc.simulation.duration_periods = Some(3.0);
    sc.simulation.samples_per_rev = 24;
    sc.sail.area_to_mass = Some(30.0);
    sc.sail.reflectivity = 1.0;
    let f = sc.resolve().unwrap().formation;
    let limit = 0.05f64.to_radians();
    let slow = MaintainSettings {
        max_slew_rate: limit,
        ..MaintainSettings::default()
    };
    let runs = simulate_all(
        &f,
        &[
            Strategy::Maintain(MaintainSettings::default()),
            Strategy::Maintain(slow),
        ],
        true,
        &mut |_| true,
    )
    .unwrap();
    let instant = runs[0].attitude.as_ref().unwrap();
    let flown = runs[1].attitude.as_ref().unwrap();
    assert!(flown.max_slew_rate() <= limit, "{}", flown.max_slew_rate());
    assert!(
        flown.max_slew_rate() > 0.9 * limit,
        "{}",
        flown.max_slew_rate()
    );
    // The mean solar rate, 2e-7 rad/s, bounds a held normal's motion.
    assert!(
        instant.max_slew_rate() < 1e-6,
        "{}",
        instant.max_slew_rate()
    );
    let jumps = (1..instant.t.len())
        .filter(|&j| {
            instant.t[j] == instant.t[j - 1]
                && (instant.sun_angle[j] - instant.sun_angle[j - 1]).abs() > 1e-3
        })
        .count();
    assert!(jumps > 0);
}
