//! The planner's correction passes (docs/method.md, sec. 8.3): the bins' linear model is
//! corrected by the exact change of the profile it flies until the two agree. Where the
//! exact change moves more than twice as fast as the corrected target (a new order of the
//! arcs in a bin), full corrections flip between two profiles and never meet the target.

use nalgebra::Vector3;
use sailform_core::planner::{OrbitPath, PlannerSettings, SailLimits, SunPath, plan_on};
use sailform_core::shadow::ShadowModel;
use sailform_core::{Body, OrbitElements};

/// One revolution of the closed loop on the dawn-dusk Sun-synchronous orbit of
/// `scenarios/maintain-sso.toml` (8 m²/kg mirror, 24 bins, normals up to 75 deg from the
/// Sun), 331 days after its epoch: the deputy's mean elements at the node, the Sun's
/// direction at the start and end of the revolution and the loop's target, as the loop
/// passed them to the planner. Full corrections there flipped between two profiles whose
/// exact changes of a missed by 3.3 m and 3.5 m (weighted) on either side of the target.
fn day_331() -> (OrbitElements, f64, SunPath, f64, [f64; 5]) {
    let mean = OrbitElements {
        raan: 7.269216462457684,
        inc: 1.7398258315676687,
        p: 7391328.180375526,
        q: 0.0002528610423397353,
        k: 0.00033894158457613207,
        u: 28356.015290624688,
    };
    let sun = SunPath {
        start: Vector3::new(0.814239588038372, -0.5326249230151053, -0.23092116545318087),
        end: Vector3::new(0.814988545062099, -0.5316598145418805, -0.23050273972093346),
    };
    let target = [
        -1.3079518274981364e-5,
        4.456728753326527e-14,
        0.01197034239968638,
        -1.0650651730126825e-9,
        -2.9746031930822747e-9,
    ];
    (
        mean,
        0.00020364379316633186,
        sun,
        4.677302847081537e-6,
        target,
    )
}

#[test]
fn the_corrections_meet_a_target_where_full_steps_flip_between_two_profiles() {
    // The target is the input; the plan's residual is the exact quadrature of the profile it
    // flies (the same quadrature the integrated Gauss equations check in tests/maintain.rs),
    // so a residual near zero says the profile delivers what was asked. The bound: 0.5 m
    // (weighted), a seventh of the 3.4 m the full corrections were left with, and about what
    // the loop's along-track error tolerates in one revolution (3 pi m per metre of a).
    let body = Body::EARTH;
    let (mean, raan_rate, sun, pressure, target) = day_331();
    let settings = PlannerSettings {
        bins: 24,
        max_tilt: 75f64.to_radians(),
        tilts: 8,
        ..PlannerSettings::default()
    };
    let plan = plan_on(
        body.mu,
        body.radius,
        &OrbitPath {
            mean,
            raan_rate,
            body: Some(&body),
            along_track_weight: 1.0,
        },
        &sun,
        pressure,
        ShadowModel::Conical,
        &SailLimits {
            area_to_mass: 8.0,
            reflectivity: 1.0,
        },
        &target,
        &settings,
    )
    .unwrap();
    let worst = plan.residual_m.iter().fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(worst < 0.5, "residual {:?} m", plan.residual_m);
}
