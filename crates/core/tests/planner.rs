//! The general sail planner: at the paper's design instant, for a black sail, it recovers the
//! paper's half-orbit design (consistency with the paper, sec. 5 of docs/method.md).

use sailform_core::OrbitElements;
use sailform_core::averaged::differential_j2_drift;
use sailform_core::body::{Body, OBLIQUITY_PAPER, SOLAR_PRESSURE};
use sailform_core::design::{DesignInput, design, inc_from_13b, longitudes_from_13a};
use sailform_core::planner::{PlanLimit, PlannerSettings, SailLimits, SunPath, plan};
use sailform_core::shadow::ShadowModel;
use sailform_core::sun::direction_from_longitude;
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;

/// A deputy plane that meets (13a-b) exactly for the Sun at ecliptic longitude 60 deg (so
/// that S lies along its normal), at 7400 km, and a chief 0.1 deg less inclined: (th, deputy,
/// chief).
fn design_plane() -> (f64, OrbitElements, OrbitElements) {
    let th = 60.0 * DEG;
    let raan = sailform_core::design::raan_from_13a(th, OBLIQUITY_PAPER)[0];
    let inc = inc_from_13b(th, OBLIQUITY_PAPER, raan);
    let deputy = OrbitElements::circular(raan, inc, 7.4e6, 0.0).unwrap();
    let chief = OrbitElements::circular(raan, inc - 0.1 * DEG, 7.4e6, 0.0).unwrap();
    (th, deputy, chief)
}

/// The paper's design (docs/method.md, sec. 5) for these orbits and the Sun along `sun_dir`,
/// with the paper's obliquity and solar pressure.
fn paper_design(
    body: Body,
    chief: OrbitElements,
    deputy: OrbitElements,
    sun_dir: nalgebra::Vector3<f64>,
) -> sailform_core::design::DesignReport {
    design(&DesignInput {
        body,
        chief,
        deputy,
        sun_dir,
        obliquity: OBLIQUITY_PAPER,
        pressure: SOLAR_PRESSURE,
        sail_area_to_mass: None,
    })
    .unwrap()
}

#[test]
fn black_sail_at_the_design_instant_recovers_the_half_orbit() {
    // A deputy plane that meets (13a-b) exactly, so that S lies along its normal.
    let (th, deputy, chief) = design_plane();
    assert!((longitudes_from_13a(deputy.raan, OBLIQUITY_PAPER)[0] - th).abs() < 1e-12);
    let s = direction_from_longitude(th, OBLIQUITY_PAPER);
    let body = Body::EARTH;
    let rep = paper_design(body, chief, deputy, s);
    assert!(
        rep.conditions
            .sun_normal_angle
            .min(PI - rep.conditions.sun_normal_angle)
            < 1e-9
    );
    // The sail is exactly the paper's size: the only profile that cancels the node drift with
    // fractions <= 1 is the full half-orbit where sin u has the right sign.
    let sail = SailLimits {
        area_to_mass: rep.required_area_to_mass,
        reflectivity: 0.0,
    };
    let d_omega = differential_j2_drift(&body, &chief, &deputy).raan;
    let target = [-d_omega, 0.0, 0.0, 0.0, 0.0];
    let p = plan(
        body.mu,
        body.radius,
        &deputy,
        0.0,
        &SunPath::fixed(s),
        SOLAR_PRESSURE,
        ShadowModel::None,
        &sail,
        &target,
        &PlannerSettings::default(),
    )
    .unwrap();
    let arcs = p.schedule.arcs();
    assert_eq!(arcs.len(), 1, "{arcs:?}");
    assert!(
        (arcs[0].u_start - rep.on_arc[0]).abs() < 1e-3,
        "{arcs:?} vs {:?}",
        rep.on_arc
    );
    assert!(
        (arcs[0].u_end - rep.on_arc[1]).abs() < 1e-3,
        "{arcs:?} vs {:?}",
        rep.on_arc
    );
    assert!(
        (p.achieved[0] - target[0]).abs() < 1e-3 * target[0].abs(),
        "{:?}",
        p.achieved
    );
    assert!((p.duty - 0.5).abs() < 1e-3);
    // A bigger sail needs less of the orbit, centred where |sin u| is largest.
    let big = SailLimits {
        area_to_mass: 2.0 * rep.required_area_to_mass,
        reflectivity: 0.0,
    };
    let p2 = plan(
        body.mu,
        body.radius,
        &deputy,
        0.0,
        &SunPath::fixed(s),
        SOLAR_PRESSURE,
        ShadowModel::None,
        &big,
        &target,
        &PlannerSettings::default(),
    )
    .unwrap();
    assert!(p2.duty < 0.5 && (p2.achieved[0] - target[0]).abs() < 1e-3 * target[0].abs());
}

#[test]
fn black_sail_off_the_normal_reports_the_coupling() {
    let (th, deputy, chief) = design_plane();
    // The Sun 20 deg further along the ecliptic: far off the normal.
    let s = direction_from_longitude(th + 20.0 * DEG, OBLIQUITY_PAPER);
    let body = Body::EARTH;
    let d_omega = differential_j2_drift(&body, &chief, &deputy).raan;
    let target = [-d_omega, 0.0, 0.0, 0.0, 0.0];
    let black = SailLimits {
        area_to_mass: 30.0,
        reflectivity: 0.0,
    };
    let p = plan(
        body.mu,
        body.radius,
        &deputy,
        0.0,
        &SunPath::fixed(s),
        SOLAR_PRESSURE,
        ShadowModel::None,
        &black,
        &target,
        &PlannerSettings::default(),
    )
    .unwrap();
    assert!(
        p.limits
            .iter()
            .any(|l| matches!(l, PlanLimit::BlackSailOffNormal { .. })),
        "{:?}",
        p.limits
    );
    // A mirror can tilt its force off -S and does better on the same target.
    let mirror = SailLimits {
        area_to_mass: 30.0,
        reflectivity: 1.0,
    };
    let q = plan(
        body.mu,
        body.radius,
        &deputy,
        0.0,
        &SunPath::fixed(s),
        SOLAR_PRESSURE,
        ShadowModel::None,
        &mirror,
        &target,
        &PlannerSettings::default(),
    )
    .unwrap();
    let norm = |r: &[f64; 5]| r.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(
        norm(&q.residual_m) < 0.5 * norm(&p.residual_m),
        "mirror {:?} black {:?}",
        q.residual_m,
        p.residual_m
    );
}

#[test]
fn the_slew_limit_bounds_the_normal_s_travel_over_a_revolution() {
    // The mirror of the previous test, off the normal, turns its normal from arc to arc; with
    // a slew limit the plan keeps within it (a limit of 0 leaves a single normal).
    let (th, deputy, chief) = design_plane();
    let s = direction_from_longitude(th + 20.0 * DEG, OBLIQUITY_PAPER);
    let body = Body::EARTH;
    let d_omega = differential_j2_drift(&body, &chief, &deputy).raan;
    let target = [-d_omega, 0.0, 0.0, 0.0, 0.0];
    let mirror = SailLimits {
        area_to_mass: 30.0,
        reflectivity: 1.0,
    };
    let run = |max_slew: Option<f64>| {
        plan(
            body.mu,
            body.radius,
            &deputy,
            0.0,
            &SunPath::fixed(s),
            SOLAR_PRESSURE,
            ShadowModel::None,
            &mirror,
            &target,
            &PlannerSettings {
                max_slew,
                ..PlannerSettings::default()
            },
        )
        .unwrap()
    };
    let free = run(None);
    assert!(free.slew > 30.0 * DEG, "unlimited slew {}", free.slew);
    let norm = |r: &[f64; 5]| r.iter().map(|x| x * x).sum::<f64>().sqrt();
    // The node drift to cancel, in metres of cross-track motion per revolution.
    let wanted = target[0].abs() * deputy.p * deputy.inc.sin().abs();
    for limit in [40.0 * DEG, 10.0 * DEG, 0.0] {
        let p = run(Some(limit));
        assert!(p.slew <= limit + 1e-9, "limit {limit} slew {}", p.slew);
        eprintln!(
            "slew limit {:.0} deg: residual {:.3e} m of {wanted:.1} m",
            limit / DEG,
            norm(&p.residual_m)
        );
    }
    // A moderate limit keeps the node cancelled (the cone about the dominant normal shrinks
    // gently, keeping the normals the plan needs).
    assert!(norm(&run(Some(40.0 * DEG)).residual_m) < 0.01 * wanted);
    let single = run(Some(0.0));
    let first = single.schedule.arcs()[0].attitude;
    assert!(single.schedule.arcs().iter().all(|a| a.attitude == first));
}

#[test]
fn shadowed_parts_of_the_orbit_get_no_force() {
    // The Sun 80 deg from the deputy's normal, far past the eclipse onset at 7400 km
    // (acos(R/r) = 30.5 deg from the normal): about a third of the orbit is in the
    // cylindrical shadow. Asking for a change of a, which needs in-plane force all round the
    // orbit, the plan must still keep every arc in sunlight: checked at 21 points per arc
    // with the shadow model's own illumination function, independent of the planner's
    // closed-form shadow arc.
    let (th, deputy, _) = design_plane();
    let body = Body::EARTH;
    let s = direction_from_longitude(th + 80.0 * DEG, OBLIQUITY_PAPER);
    let mirror = SailLimits {
        area_to_mass: 30.0,
        reflectivity: 1.0,
    };
    // Ask for a change of a that needs in-plane force all round the orbit.
    let p = plan(
        body.mu,
        body.radius,
        &deputy,
        0.0,
        &SunPath::fixed(s),
        SOLAR_PRESSURE,
        ShadowModel::Cylindrical,
        &mirror,
        &[0.0, 0.0, 50.0, 0.0, 0.0],
        &PlannerSettings::default(),
    )
    .unwrap();
    assert!(
        p.shadow_fraction > 0.2 && p.shadow_fraction < 0.5,
        "{}",
        p.shadow_fraction
    );
    let r_sun = s * sailform_core::body::ASTRONOMICAL_UNIT;
    let mut on = 0.0;
    for a in p.schedule.arcs() {
        for k in 0..=20 {
            let u = a.u_start + (a.u_end - a.u_start) * k as f64 / 20.0;
            let st = OrbitElements { u, ..deputy }.to_state(body.mu);
            let r = nalgebra::Vector3::new(st[0], st[1], st[2]);
            let lit = ShadowModel::Cylindrical.illumination(&r, &r_sun, body.radius);
            assert!(lit > 0.5, "arc {a:?} is in shadow at u = {u}");
        }
        on += a.u_end - a.u_start;
    }
    assert!(on > 0.0);
}

#[test]
fn a_black_sail_cannot_move_the_node_without_moving_p() {
    // The identity behind "a black sail cannot hold off the normal": for a black sail the
    // force is -P (A/m) cos(beta) S whatever the profile, so to first order (eq. 1 averaged
    // with frozen elements, circular orbit) every on-profile gives
    // dp = (2 p / D) (B di - A sin(i) dOmega), with A = S.P, B = S.Q the Sun's components
    // along the radial directions at u = 0 and u = pi/2 and D = S.X2 (derived by hand: the
    // in-plane force along X1 is -F(-A sin u + B cos u), the normal one -F D, and
    // dp/du = 2 r³/mu F1, di/du = r³/(mu p) F2 cos u, dOmega/du = r³/(mu p) F2 sin u / sin i).
    // Checked here on arbitrary arcs with the planner's sensitivities.
    let deputy = OrbitElements::circular(0.7, 1.2, 7.4e6, 0.0).unwrap();
    let body = Body::EARTH;
    let s = nalgebra::Vector3::new(0.3, -0.5, 0.8).normalize();
    let g = sailform_core::averaged::SunGeometry::new(&s, deputy.raan, deputy.inc);
    let black = SailLimits {
        area_to_mass: 10.0,
        reflectivity: 0.0,
    };
    let orbit = sailform_core::planner::OrbitPath::frozen(&deputy, 0.0);
    let att = sailform_core::control::Attitude::SunCone {
        cos_beta: 1.0,
        azimuth: 0.0,
    };
    for (u1, u2) in [(0.0, PI), (0.3, 1.9), (2.0, 5.5), (4.0, 6.2)] {
        let d = sailform_core::planner::arc_sensitivity_on(
            body.mu,
            &orbit,
            &SunPath::fixed(s),
            SOLAR_PRESSURE,
            &black,
            &att,
            u1,
            u2,
        );
        let identity = 2.0 * deputy.p / g.d * (g.b * d[1] - g.a * deputy.inc.sin() * d[0]);
        assert!(
            (d[2] - identity).abs() < 1e-9 * d[2].abs().max(1e-6),
            "arc [{u1}, {u2}]: da {} vs {identity}",
            d[2]
        );
    }
}

#[test]
fn a_half_size_black_sail_is_too_small_and_the_plan_says_by_how_much() {
    // At the paper's design instant the sail the node drift needs is the design's
    // A cos(beta)/m0 (sec. 5 of docs/method.md, eqs. 8-13). A sail of half that size falls
    // short, and the requirement LP on the plan's own columns (every force scales with A/m0,
    // eq. 7) names the design's size, within the LP's 0.05 m tolerance on a target of about
    // 95 m per revolution and the planner's bins.
    let (th, deputy, chief) = design_plane();
    let s = direction_from_longitude(th, OBLIQUITY_PAPER);
    let body = Body::EARTH;
    let rep = paper_design(body, chief, deputy, s);
    let need = rep.required_area_to_mass;
    let d_omega = differential_j2_drift(&body, &chief, &deputy).raan;
    let target = [-d_omega, 0.0, 0.0, 0.0, 0.0];
    let run = |area_to_mass: f64| {
        plan(
            body.mu,
            body.radius,
            &deputy,
            0.0,
            &SunPath::fixed(s),
            SOLAR_PRESSURE,
            ShadowModel::None,
            &SailLimits {
                area_to_mass,
                reflectivity: 0.0,
            },
            &target,
            &PlannerSettings::default(),
        )
        .unwrap()
    };
    let half = run(0.5 * need);
    let required = half.required_area_to_mass.expect("a larger sail meets it");
    assert!((required / need - 1.0).abs() < 0.01, "{required} vs {need}");
    let cause = half.limits.iter().find_map(|l| match l {
        PlanLimit::Shortfall {
            cause,
            required_area_to_mass,
            ..
        } => Some((*cause, *required_area_to_mass)),
        _ => None,
    });
    assert_eq!(
        cause,
        Some((
            sailform_core::planner::ShortfallCause::SailTooSmall,
            Some(required)
        ))
    );
    // The same target with twice the design's sail: the same requirement (a property of the
    // target and the geometry, not of the sail flown), and no shortfall.
    let double = run(2.0 * need);
    let again = double.required_area_to_mass.unwrap();
    assert!(
        (again / required - 1.0).abs() < 1e-6,
        "{again} vs {required}"
    );
    assert!(
        !double
            .limits
            .iter()
            .any(|l| matches!(l, PlanLimit::Shortfall { .. }))
    );
}
