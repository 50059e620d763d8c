//! The closed loop's mechanisms (docs/method.md, sec. 8.2): re-planned every revolution, it holds the node
//! drift that J2 would open, with the Sun moving, and its disturbance observer gives the
//! along-track loop the integral action that keeps the equal-time separation near its
//! designed relative orbit. (The long runs are in `maintain_scenarios.rs`.)

use sailform_core::control::ControlError;
use sailform_core::formation::{FormationError, Strategy, simulate_all};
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
    // The planner's first-order error in the change of a (some 0.02 m per revolution,
    // measured open loop) is integrated twice by the along-track dynamics. With the planner's
    // corrections on the exact arcs converged (to 0.1 mm, see planner.rs) what is left is
    // small enough that the loop holds within metres with or without the observer, which
    // must not make it worse. Four days, the Sun moving 11.5 deg off the normal.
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
    assert!(
        with < 1.1 * bare + 1.0,
        "observer {with} m vs none {bare} m"
    );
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
    assert!(
        matches!(
            err,
            FormationError::Control(ControlError::Invalid {
                field: "sail.area_to_mass",
                ..
            })
        ),
        "{err}"
    );
}

/// The open-loop checks' common start: the paper's deputy after the along-track fix (its
/// osculating elements `d0` and mean elements), the Sun turned `sun_turn_deg` [deg] about
/// the polar axis from the (13a) direction and held fixed, the target of one revolution (the
/// differential J2 node drift cancelled, a raised by 0.5 m), and the environment and
/// integrator settings (DOP853 at 1e-13) for the integrated Gauss equations.
struct PaperRevolution {
    body: sailform_core::Body,
    d0: sailform_core::OrbitElements,
    d_mean: sailform_core::OrbitElements,
    /// Solar radiation pressure [N/m²].
    pressure: f64,
    /// The fixed Sun direction (unit vector, inertial).
    s: nalgebra::Vector3<f64>,
    target: [f64; 5],
    env: sailform_core::dynamics::Environment,
    settings: sailform_core::integrators::Settings,
}

fn paper_revolution(sun_turn_deg: f64) -> PaperRevolution {
    use nalgebra::{Rotation3, Vector3};
    use sailform_core::maintain::j2_mean_drift;
    use sailform_core::mean::{EccentricityTarget, match_along_track_rate, osculating_to_mean};
    use sailform_core::sun::SunModel;

    let f = Scenario::paper().resolve().unwrap().formation;
    let body = f.env.body;
    let d0 = match_along_track_rate(&body, &f.chief, &f.deputy, EccentricityTarget::MatchChief)
        .unwrap()
        .deputy;
    let c_mean = osculating_to_mean(&body, &f.chief).unwrap();
    let d_mean = osculating_to_mean(&body, &d0).unwrap();
    let inp = f.design_input(0.0, &f.chief, &d0);
    let s = Rotation3::from_axis_angle(&Vector3::z_axis(), sun_turn_deg.to_radians()) * inp.sun_dir;
    let j2 = j2_mean_drift(&body, &c_mean, &d_mean, body.period(c_mean.a()));
    let mut env = f.env;
    env.sun = SunModel::Direction {
        direction: s,
        obliquity: 0.409,
    };
    let mut settings = f.integrator;
    settings.rtol = 1e-13;
    settings.atol = 1e-13;
    PaperRevolution {
        body,
        d0,
        d_mean,
        pressure: inp.pressure,
        s,
        target: [-j2[0], 0.0, 0.5, 0.0, 0.0],
        env,
        settings,
    }
}

/// The integrated Gauss equations (in u) over one revolution from `d0`, with `forces` and
/// the sail flying `schedule`.
fn one_revolution<C: sailform_core::perturbations::SailControl + ?Sized>(
    env: &sailform_core::dynamics::Environment,
    forces: &[sailform_core::perturbations::Force],
    schedule: &C,
    d0: &sailform_core::OrbitElements,
    settings: &sailform_core::integrators::Settings,
) -> sailform_core::dynamics::PropagationEnd {
    let dynamics = sailform_core::dynamics::Dynamics {
        env,
        forces,
        control: schedule,
    };
    sailform_core::dynamics::propagate_gauss_u(
        &dynamics,
        d0,
        0.0,
        d0.u + std::f64::consts::TAU,
        settings,
        |_| {},
    )
    .unwrap()
}

#[test]
fn one_planned_revolution_does_what_the_plan_says() {
    // Open loop, one revolution of the paper's deputy (after the along-track fix) with a
    // mirror of 15 m²/kg and the Sun 20 deg off the (13a) direction: the plan cancels the
    // node drift and raises a by 0.5 m. The independent model is the integrated Gauss
    // equations (J2 + sail, DOP853 at 1e-13) with and without the sail from the same start,
    // both mapped to mean elements at the next node. (The 0.02 m allowed on a is what one
    // bin's second-order terms and the J2 x sail coupling leave; the closed loop's observer
    // learns what remains.)
    use sailform_core::maintain::osculating_schedule;
    use sailform_core::mean::{MeanRates, osculating_to_mean};
    use sailform_core::perturbations::{Force, J2, Sail};
    use sailform_core::planner::{OrbitPath, PlannerSettings, SailLimits, SunPath, plan_on};
    use std::f64::consts::TAU;

    let PaperRevolution {
        body,
        d0,
        d_mean,
        pressure,
        s,
        target,
        env,
        settings,
    } = paper_revolution(20.0);
    let rates = MeanRates::of(&body, &d_mean);
    let sail = SailLimits {
        area_to_mass: 15.0,
        reflectivity: 1.0,
    };
    let path = OrbitPath {
        mean: d_mean,
        raan_rate: rates.raan / rates.arg_lat,
        body: Some(&body),
        along_track_weight: 0.0,
        short_period: None,
    };
    let p = plan_on(
        body.mu,
        body.radius,
        &path,
        &SunPath::fixed(s),
        pressure,
        ShadowModel::None,
        &sail,
        &target,
        &PlannerSettings::default(),
    )
    .unwrap();
    let schedule = osculating_schedule(&body, &d_mean, &p.schedule);
    // The edges moved to osculating u (a valid schedule, not the fallback to mean u).
    assert_ne!(schedule.arcs(), p.schedule.arcs());
    let end_mean = |forces: &[Force]| {
        let end = one_revolution(&env, forces, &schedule, &d0, &settings);
        let mut e = end.elements;
        e.u -= TAU;
        osculating_to_mean(&body, &e).unwrap()
    };
    let without = end_mean(&[Force::J2(J2 { body })]);
    let with = end_mean(&[
        Force::J2(J2 { body }),
        Force::Sail(Sail { reflectivity: 1.0 }),
    ]);
    let d_raan = with.raan - without.raan;
    let d_a = with.a() - without.a();
    assert!(
        (p.achieved[0] - target[0]).abs() < 1e-3 * target[0] && (p.achieved[2] - 0.5).abs() < 1e-3,
        "{:?}",
        p.achieved
    );
    assert!(
        (d_raan / p.achieved[0] - 1.0).abs() < 2e-3,
        "{d_raan} vs {}",
        p.achieved[0]
    );
    assert!(
        (d_a - p.achieved[2]).abs() < 0.02,
        "{d_a} m vs {} m",
        p.achieved[2]
    );
}

#[test]
fn a_planned_revolution_moves_the_deputy_along_track_as_the_in_revolution_kernel_says() {
    // Where in the revolution the arcs change p, q and k moves the deputy along-track by the
    // next node, beyond the averaged model's -3 pi m per metre of a (which starts only with
    // the next revolution): docs/method.md, sec. 8.2. The independent model is the integrated
    // Gauss equations (J2 + sail, DOP853 at 1e-13) with and without the sail from the same
    // start over one revolution; the along-track displacement at the node is
    // -v (t_with - t_without) + p cos(i) (Omega_with - Omega_without). The plan is the one of
    // `one_planned_revolution_does_what_the_plan_says` with the paper orbit's failure in mind
    // (a mirror of 30 m²/kg, the Sun turned 50 deg about the polar axis from the (13a)
    // direction, the node drift cancelled and a raised by 0.5 m), and the same arcs mirrored
    // in u (u -> 2 pi - u), which puts the pushes at other places in the revolution.
    use sailform_core::maintain::along_track_in_revolution;
    use sailform_core::mean::MeanRates;
    use sailform_core::perturbations::{Force, J2, Sail};
    use sailform_core::planner::{OrbitPath, PlannerSettings, SailLimits, SunPath, plan_on};
    use std::f64::consts::TAU;

    let PaperRevolution {
        body,
        d0,
        d_mean,
        pressure,
        s,
        target,
        env,
        settings,
    } = paper_revolution(50.0);
    let sail = SailLimits {
        area_to_mass: 30.0,
        reflectivity: 1.0,
    };
    let rates = MeanRates::of(&body, &d_mean);
    // The schedule flown from the osculating node, and the kernel evaluated on the
    // osculating orbit it starts from (frozen, its node moving at the J2 rate).
    let path = OrbitPath::frozen(&d0, rates.raan / rates.arg_lat);
    let sun = SunPath::fixed(s);
    let p = plan_on(
        body.mu,
        body.radius,
        &OrbitPath {
            mean: d_mean,
            raan_rate: rates.raan / rates.arg_lat,
            body: Some(&body),
            along_track_weight: 0.0,
            short_period: None,
        },
        &sun,
        pressure,
        ShadowModel::None,
        &sail,
        &target,
        &PlannerSettings::default(),
    )
    .unwrap();
    let mut arcs: Vec<_> = p
        .schedule
        .arcs()
        .iter()
        .map(|a| sailform_core::perturbations::attitude::Arc {
            u_start: (TAU - a.u_end).rem_euclid(TAU),
            u_end: (TAU - a.u_end).rem_euclid(TAU) + (a.u_end - a.u_start),
            ..*a
        })
        .collect();
    // Arcs that touch keep touching: the mirrored end rounded past the next start is cut
    // there (a few ulps).
    arcs.sort_by(|a, b| a.u_start.total_cmp(&b.u_start));
    for j in 1..arcs.len() {
        let next = arcs[j].u_start;
        if arcs[j - 1].u_end > next {
            arcs[j - 1].u_end = next;
        }
    }
    let mirrored = sailform_core::perturbations::attitude::ArcSchedule::new(arcs).unwrap();
    let mut checked = Vec::new();
    for schedule in [&p.schedule, &mirrored] {
        let end = |forces: &[Force]| one_revolution(&env, forces, schedule, &d0, &settings);
        let without = end(&[Force::J2(J2 { body })]);
        let with = end(&[
            Force::J2(J2 { body }),
            Force::Sail(Sail { reflectivity: 1.0 }),
        ]);
        let v = (body.mu / d0.p).sqrt();
        let measured = -v * (with.t - without.t)
            + d0.p * d0.inc.cos() * (with.elements.raan - without.elements.raan);
        let kernel = along_track_in_revolution(body.mu, &path, &sun, pressure, 1.0, schedule);
        // First order in the sail, on the frozen orbit: J2's short-period terms, J2 x sail
        // and the sail's second order leave under a per cent here (0.3% and 0.8%).
        assert!(
            (measured - kernel).abs() < 0.015 * measured.abs().max(1.0),
            "measured {measured} m, kernel {kernel} m"
        );
        checked.push(measured);
    }
    // Metres: what the averaged model, which moves the deputy along-track only from the next
    // revolution on, misses in this one.
    assert!(
        checked.iter().all(|m| m.abs() > 1.0),
        "{checked:?} (the displacements should be metres)"
    );
}
