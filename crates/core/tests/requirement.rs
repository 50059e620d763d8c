//! The required sail (docs/method.md, sec. 8.4): the LP's A/m0 against the paper's closed
//! form, its scaling with the inclination difference, the black sail's failure off the orbit
//! normal and its leakage against the averaged closed forms, and the dawn-dusk
//! Sun-synchronous family against spherical geometry.

use sailform_core::OrbitElements;
use sailform_core::averaged::{SunGeometry, sail_drift_circular_black};
use sailform_core::body::{Body, OBLIQUITY_J2000, SOLAR_PRESSURE};
use sailform_core::io::maps::{
    MAP_COLUMNS, MapError, MapSpec, map, requirement_for_scenario, scenario_input, sun_angle_curve,
};
use sailform_core::planner::SunPath;
use sailform_core::requirement::{
    Infeasibility, RequirementError, RequirementInput, RequirementSettings, dawn_dusk_formation,
    requirement, sun_at_normal_angle, sun_on_day,
};
use sailform_core::scenario::Scenario;
use sailform_core::shadow::ShadowModel;
use sailform_core::sun::direction_from_longitude;
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;
/// The paper's A cos(beta)/m0 for its case, from design.rs's closed form (after 13c) with the
/// Sun from (13a): 9.303 m²/kg (the paper rounds it to "about 10").
const PAPER_AREA_TO_MASS: f64 = 9.303;

fn paper_input(reflectivity: f64) -> RequirementInput {
    scenario_input(&Scenario::paper(), reflectivity).unwrap()
}

fn with_dinc(dinc_deg: f64) -> Scenario {
    let mut s = Scenario::paper();
    s.deputy.inc_deg = s.chief.inc_deg + dinc_deg;
    s
}

#[test]
fn the_papers_design_instant_needs_the_papers_sail() {
    let settings = RequirementSettings::default();
    let design = Scenario::paper()
        .resolve()
        .unwrap()
        .formation
        .design()
        .unwrap();
    assert!((design.required_area_to_mass - PAPER_AREA_TO_MASS).abs() < 1e-3);
    let black = requirement_for_scenario(&Scenario::paper(), 0.0, &settings).unwrap();
    assert!(black.feasible(), "{:?}", black.infeasible);
    // The node alone needs exactly the paper's size.
    let node = black.node_only.unwrap();
    assert!(
        (node.area_to_mass / design.required_area_to_mass - 1.0).abs() < 1e-3,
        "{}",
        node.area_to_mass
    );
    // Holding p too, with the node regressing 0.15 deg within the revolution (which gives S
    // in-plane components the frozen design ignores), costs a few % more.
    let r = black.area_to_mass / PAPER_AREA_TO_MASS;
    assert!((1.0..1.06).contains(&r), "{}", black.area_to_mass);
    // With the plane frozen, as the paper's design assumes, it is the paper's value.
    let frozen = RequirementInput {
        raan_rate: 0.0,
        ..paper_input(0.0)
    };
    let f = requirement(&frozen, &settings).unwrap();
    assert!((f.area_to_mass / design.required_area_to_mass - 1.0).abs() < 2e-3);
    // A perfect mirror facing the Sun pushes twice as hard (eq. 6 with eps' = 1, beta = 0:
    // F = -2 P (A/m0) S): half the black sail's area.
    let mirror = requirement(
        &RequirementInput {
            reflectivity: 1.0,
            ..frozen
        },
        &settings,
    )
    .unwrap();
    assert!(
        (mirror.area_to_mass / (0.5 * design.required_area_to_mass) - 1.0).abs() < 2e-3,
        "{}",
        mirror.area_to_mass
    );
}

#[test]
fn the_requirement_scales_with_the_inclination_difference() {
    // Eq. (5): the node drift is proportional to cos(i2) - cos(i1), linear in a small
    // difference, and the sail's effect is linear in A/m0: half the difference, half the sail.
    let settings = RequirementSettings::default();
    for refl in [0.0, 0.9] {
        let full = requirement_for_scenario(&with_dinc(0.1), refl, &settings).unwrap();
        let half = requirement_for_scenario(&with_dinc(0.05), refl, &settings).unwrap();
        let ratio = half.area_to_mass / full.area_to_mass;
        assert!((ratio - 0.5).abs() < 0.01, "eps' = {refl}: {ratio}");
    }
}

#[test]
fn a_black_sail_fails_off_the_normal_and_a_reflective_one_does_not() {
    let settings = RequirementSettings::default();
    let base = RequirementInput {
        raan_rate: 0.0,
        ..paper_input(0.0)
    };
    let d = base.deputy;
    for (angle, azimuth) in [(20.0, 0.0), (20.0, 90.0), (45.0, 30.0)] {
        let s = sun_at_normal_angle(d.raan, d.inc, angle * DEG, azimuth * DEG);
        let g = SunGeometry::new(&s, d.raan, d.inc);
        assert!((g.normal_angle() - angle * DEG).abs() < 1e-12);
        let inp = RequirementInput {
            sun: SunPath::fixed(s),
            ..base
        };
        let black = requirement(&inp, &settings).unwrap();
        let Some(Infeasibility::BlackSailOffNormal {
            a,
            b,
            p_per_rev,
            e_per_rev,
            ..
        }) = black.infeasible
        else {
            panic!("{angle} deg: {:?}", black.infeasible);
        };
        assert!((a - g.a).abs() < 1e-12 && (b - g.b).abs() < 1e-12);
        // The node-only sail is the paper's half orbit with D times the normal force: its
        // size is the on-normal one over D, and its leakage is the closed form of the
        // averaged Gauss equations for a black sail on that half orbit.
        let node = black.node_only.unwrap();
        assert!(
            (node.area_to_mass * g.d / PAPER_AREA_TO_MASS - 1.0).abs() < 2e-3,
            "{}",
            node.area_to_mass
        );
        let on_arc = if black.target[0] * g.d / d.inc.sin() < 0.0 {
            (0.0, PI)
        } else {
            (PI, 2.0 * PI)
        };
        let closed = sail_drift_circular_black(
            base.body.mu,
            &d,
            &s,
            base.pressure,
            &[(on_arc.0, on_arc.1, node.area_to_mass)],
        );
        assert!(
            (p_per_rev - closed.p).abs() < 2e-3 * closed.p.abs().max(1e-3),
            "dp {p_per_rev} vs {}",
            closed.p
        );
        let e = closed.q.hypot(closed.k);
        assert!((e_per_rev / e - 1.0).abs() < 2e-3, "de {e_per_rev} vs {e}");
        let text = black.infeasible.unwrap().to_string();
        assert!(
            text.contains("black sail cannot hold") && text.contains("A = "),
            "{text}"
        );
        // The reflective sail holds it.
        let mirror = requirement(
            &RequirementInput {
                reflectivity: 0.9,
                ..inp
            },
            &settings,
        )
        .unwrap();
        assert!(mirror.feasible(), "{angle} deg: {:?}", mirror.infeasible);
    }
    // The Sun in the orbit plane: no normal force at all for a black sail (condition 8c).
    let s = sun_at_normal_angle(d.raan, d.inc, 90.0 * DEG, 0.0);
    let black = requirement(
        &RequirementInput {
            sun: SunPath::fixed(s),
            ..base
        },
        &settings,
    )
    .unwrap();
    assert!(
        matches!(
            black.infeasible,
            Some(Infeasibility::SunInOrbitPlane { .. })
        ),
        "{:?}",
        black.infeasible
    );
}

#[test]
fn reflective_needs_no_more_than_black_where_black_holds() {
    let settings = RequirementSettings::default();
    let base = paper_input(0.0);
    let curve = |refl: f64| {
        sun_angle_curve(
            &base,
            &[0.0, 0.02 * DEG, 0.05 * DEG, 0.1 * DEG, 1.0 * DEG],
            90.0 * DEG,
            &[refl],
            &settings,
            1,
        )
        .unwrap()
    };
    let (black, mirror) = (curve(0.0), curve(0.9));
    let col = |name: &str| MAP_COLUMNS.iter().position(|c| *c == name).unwrap();
    let w = MAP_COLUMNS.len();
    let mut held = 0;
    for (b, m) in black.values.chunks(w).zip(mirror.values.chunks(w)) {
        if b[col("feasible")] == 1.0 {
            held += 1;
            assert!(m[col("area_to_mass")] <= b[col("area_to_mass")]);
        }
    }
    assert!(held >= 3, "black held at {held} angles");
    // 1 deg off the normal the black sail no longer holds (leakage above 1%).
    let last = black.values.chunks(w).last().unwrap();
    assert_eq!(last[col("reason")], 1.0);
}

#[test]
fn dawn_dusk_sun_synchronous_geometry_is_spherical_trigonometry() {
    // The 2026 June solstice is June 21, 08:24 UTC (day 172.35): the Sun's declination is the
    // obliquity, and for a node at RA_sun + 90 deg the angle between S and the normal
    // (sin i cos Omega', ...) is (i - 90 deg) + declination.
    let body = Body::EARTH;
    let (th, _) = sun_on_day(2026, 172.35);
    let s = direction_from_longitude(th, OBLIQUITY_J2000);
    let radius = 7.0e6;
    let (chief, deputy) = dawn_dusk_formation(&body, radius, 0.1 * DEG, &s).unwrap();
    let inc = body.sun_synchronous_inclination(radius, 0.0).unwrap();
    assert_eq!(chief.inc, inc);
    assert!((deputy.inc - inc - 0.1 * DEG).abs() < 1e-15);
    let ra = s.y.atan2(s.x);
    assert!(((chief.raan - ra).rem_euclid(2.0 * PI) - 0.5 * PI).abs() < 1e-12);
    let g = SunGeometry::new(&s, chief.raan, chief.inc);
    let expect = inc - 0.5 * PI + OBLIQUITY_J2000;
    assert!(
        (g.normal_angle() - expect).abs() < 0.01 * DEG,
        "{} vs {}",
        g.normal_angle().to_degrees(),
        expect.to_degrees()
    );
    // Cylindrical shadow: a circular orbit with the Sun at elevation beta above its plane is
    // in shadow for the fraction acos(sqrt(r² - R²) / (r cos beta)) / pi of a revolution.
    let spec = MapSpec {
        body,
        year: 2026,
        days: vec![172.35],
        radii: vec![radius],
        dincs: vec![0.1 * DEG],
        reflectivities: vec![0.9],
        pressure: SOLAR_PRESSURE,
        shadow: ShadowModel::Cylindrical,
        settings: RequirementSettings::default(),
        threads: 1,
    };
    let t = map(&spec).unwrap();
    let col = |name: &str| MAP_COLUMNS.iter().position(|c| *c == name).unwrap();
    let beta = 0.5 * PI - g.normal_angle();
    let r_e = body.radius;
    let frac = ((radius * radius - r_e * r_e).sqrt() / (radius * beta.cos())).acos() / PI;
    let bins = spec.settings.planner.bins as f64;
    assert!(
        (t.values[col("shadow_fraction")] - frac).abs() <= 1.0 / bins,
        "{} vs {frac}",
        t.values[col("shadow_fraction")]
    );
    assert_eq!(t.values[col("feasible")], 1.0);
}

#[test]
fn the_sso_map_is_ordered_monotonic_and_black_never_holds() {
    let spec = MapSpec {
        body: Body::EARTH,
        year: 2026,
        days: vec![80.0, 172.0],
        radii: vec![7.0e6, 7.5e6, 8.0e6],
        dincs: vec![0.01 * DEG, 0.05 * DEG, 0.1 * DEG],
        reflectivities: vec![0.0, 0.9],
        pressure: SOLAR_PRESSURE,
        shadow: ShadowModel::Cylindrical,
        settings: RequirementSettings::default(),
        threads: 2,
    };
    let t = map(&spec).unwrap();
    assert_eq!(t.n_rows, 2 * 3 * 3 * 2);
    let w = MAP_COLUMNS.len();
    assert_eq!(t.values.len(), t.n_rows * w);
    let col = |name: &str| MAP_COLUMNS.iter().position(|c| *c == name).unwrap();
    let rows: Vec<&[f64]> = t.values.chunks(w).collect();
    // Last axis fastest.
    assert_eq!(
        (rows[0][col("day")], rows[0][col("reflectivity")]),
        (80.0, 0.0)
    );
    assert_eq!(rows[1][col("reflectivity")], 0.9);
    assert_eq!(rows[2][col("dinc")], 0.05 * DEG);
    assert_eq!(rows[6][col("radius")], 7.5e6);
    assert_eq!(rows[18][col("day")], 172.0);
    for r in &rows {
        if r[col("reflectivity")] == 0.0 {
            // The Sun is at least (i - 90 deg) ~ 8 deg off a dawn-dusk orbit's normal at these
            // dates: the black sail cannot hold, and its node-only size is given.
            assert_eq!(r[col("reason")], 1.0);
            assert!(r[col("node_only_area_to_mass")] > 0.0);
        } else {
            assert_eq!(r[col("feasible")], 1.0);
        }
    }
    // Monotonic (and linear) in the inclination difference.
    for chunk in rows.chunks(6) {
        let am: Vec<f64> = (0..3)
            .map(|k| chunk[2 * k + 1][col("area_to_mass")])
            .collect();
        assert!(am[0] < am[1] && am[1] < am[2], "{am:?}");
        assert!((am[2] / am[1] - 2.0).abs() < 0.02, "{am:?}");
    }
    // Bit-identical for any thread count (NaN included: compare the bits).
    let one = map(&MapSpec {
        threads: 1,
        ..spec.clone()
    })
    .unwrap();
    let bits = |m: &sailform_core::io::maps::MapTable| -> Vec<u64> {
        m.values.iter().map(|v| v.to_bits()).collect()
    };
    assert_eq!(bits(&one), bits(&t));
}

/// The field and value of a map's refusal of its input.
fn invalid(err: MapError) -> (&'static str, f64) {
    match err {
        MapError::Requirement(RequirementError::Invalid { field, value, .. }) => (field, value),
        other => panic!("not an invalid input: {other}"),
    }
}

#[test]
fn bad_map_inputs_name_the_field_and_value() {
    let spec = MapSpec {
        body: Body::EARTH,
        year: 2026,
        days: vec![80.0],
        radii: vec![7.0e6],
        dincs: vec![0.1 * DEG],
        reflectivities: vec![0.0],
        pressure: SOLAR_PRESSURE,
        shadow: ShadowModel::None,
        settings: RequirementSettings::default(),
        threads: 1,
    };
    let err = map(&MapSpec {
        radii: vec![7.0e6, 2.0e7],
        ..spec.clone()
    })
    .unwrap_err();
    assert_eq!(invalid(err), ("radii", 2.0e7));
    let err = map(&MapSpec {
        reflectivities: vec![-0.5],
        ..spec.clone()
    })
    .unwrap_err();
    assert_eq!(invalid(err), ("reflectivities", -0.5));
    let err = map(&MapSpec {
        days: vec![f64::NAN],
        ..spec.clone()
    })
    .unwrap_err();
    let (field, value) = invalid(err);
    assert!(field == "days" && value.is_nan());
    let err = requirement(
        &RequirementInput {
            pressure: -1.0,
            ..paper_input(0.0)
        },
        &RequirementSettings::default(),
    )
    .unwrap_err();
    assert_eq!(invalid(MapError::from(err)), ("pressure", -1.0));
    let eq = OrbitElements {
        inc: 0.0,
        ..paper_input(0.0).deputy
    };
    let err = requirement(
        &RequirementInput {
            deputy: eq,
            ..paper_input(0.0)
        },
        &RequirementSettings::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            RequirementError::Elements {
                which: "deputy",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn a_sweep_grid_gives_the_same_requirements() {
    use sailform_core::sweep::{Axis, Grid};
    let g = Grid {
        base: Scenario::paper(),
        axes: vec![Axis {
            field: "dinc_deg".into(),
            values: vec![0.05, 0.1],
        }],
    };
    let settings = RequirementSettings::default();
    let t = sailform_core::io::maps::grid(&g, &[0.0, 0.9], &settings, 2).unwrap();
    assert_eq!(t.n_rows, 4);
    let w = MAP_COLUMNS.len();
    let col = MAP_COLUMNS
        .iter()
        .position(|c| *c == "area_to_mass")
        .unwrap();
    for (k, (dinc, refl)) in [(0.05, 0.0), (0.05, 0.9), (0.1, 0.0), (0.1, 0.9)]
        .into_iter()
        .enumerate()
    {
        let one = requirement_for_scenario(&with_dinc(dinc), refl, &settings).unwrap();
        assert_eq!(t.values[k * w + col], one.area_to_mass);
    }
}
