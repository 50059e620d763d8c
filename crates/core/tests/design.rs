//! The controller's sign rule and orbit conditions under the symmetries docs/method.md, secs. 6.3-6.4,
//! describe: (13a-b) are unchanged under th -> th + pi and (13b) under i2 -> i2 + pi, each
//! flipping S . X2; and the negative-inclination representation shifts u by pi.

use sailform_core::OrbitElements;
use sailform_core::body::{Body, OBLIQUITY_PAPER, SOLAR_PRESSURE};
use sailform_core::design::{
    DesignInput, WarningCode, design, inc_from_13b, longitudes_from_13a, raan_from_13a,
};
use sailform_core::sun::direction_from_longitude;
use std::f64::consts::PI;

const DEG: f64 = PI / 180.0;

fn input(chief: OrbitElements, deputy: OrbitElements, th: f64) -> DesignInput {
    DesignInput {
        body: Body::EARTH,
        chief,
        deputy,
        sun_dir: direction_from_longitude(th, OBLIQUITY_PAPER),
        obliquity: OBLIQUITY_PAPER,
        pressure: SOLAR_PRESSURE,
        sail_area_to_mass: None,
    }
}

fn paper_pair() -> (OrbitElements, OrbitElements) {
    (
        OrbitElements::circular(-32.2 * DEG, -69.9 * DEG, 7.4e6, 0.0).unwrap(),
        OrbitElements::circular(-32.2 * DEG, -69.8 * DEG, 7.4e6, 0.0).unwrap(),
    )
}

#[test]
fn the_sun_half_a_year_later_moves_the_arc_by_pi() {
    let (c, d) = paper_pair();
    let th = longitudes_from_13a(d.raan, OBLIQUITY_PAPER);
    assert!((th[1] - th[0] - PI).abs() < 1e-12);
    let a = design(&input(c, d, th[0])).unwrap();
    let b = design(&input(c, d, th[1])).unwrap();
    // S . X2 flips sign, so the sign rule flips and the sail moves to the other half-orbit,
    // with the same area.
    assert!(a.conditions.s_dot_x2 * b.conditions.s_dot_x2 < 0.0);
    assert_eq!(a.on_arc, [0.0, PI]);
    assert_eq!(b.on_arc, [PI, 2.0 * PI]);
    assert!(
        (a.required_area_to_mass - b.required_area_to_mass).abs() < 1e-9 * a.required_area_to_mass
    );
}

#[test]
fn the_canonical_representation_shifts_the_arc_by_pi() {
    // The paper's deputy is the ordinary orbit Omega = 147.8 deg, i = 69.8 deg, with u + pi
    // (docs/method.md, sec. 6.4): the design must give the same physical arc, i.e. u in [pi, 2 pi]
    // in that representation.
    let (c, d) = paper_pair();
    let th = longitudes_from_13a(d.raan, OBLIQUITY_PAPER)[0];
    let neg = design(&input(c, d, th)).unwrap();
    let pos = design(&input(c.canonical(), d.canonical(), th)).unwrap();
    assert!((d.canonical().raan / DEG - 147.8).abs() < 1e-9);
    assert_eq!(neg.on_arc, [0.0, PI]);
    assert_eq!(pos.on_arc, [PI, 2.0 * PI]);
    assert!(
        (neg.required_area_to_mass - pos.required_area_to_mass).abs()
            < 1e-9 * neg.required_area_to_mass
    );
    assert!((neg.drift_with_sail.raan - pos.drift_with_sail.raan).abs() < 1e-18);
}

#[test]
fn orbit_conditions_13a_13b_put_the_sun_on_the_normal() {
    // For any th, the plane from (13a-b) has S along its normal: A = B = 0.
    for th_deg in [10.0, 60.0, 100.0, 200.0, 300.0] {
        let th: f64 = th_deg * DEG;
        for raan in raan_from_13a(th, OBLIQUITY_PAPER) {
            let inc = inc_from_13b(th, OBLIQUITY_PAPER, raan);
            for inc in [inc, inc + PI] {
                let s = direction_from_longitude(th, OBLIQUITY_PAPER);
                let n = [raan.sin() * inc.sin(), -raan.cos() * inc.sin(), inc.cos()];
                let dot = s.x * n[0] + s.y * n[1] + s.z * n[2];
                assert!(
                    (dot.abs() - 1.0).abs() < 1e-12,
                    "th {th_deg}: S . X2 = {dot}"
                );
            }
        }
    }
}

#[test]
fn infeasible_designs_say_why() {
    let (c, d) = paper_pair();
    // The Sun in the orbit plane: S . X2 = 0 (condition 8c).
    let n = [
        d.raan.sin() * d.inc.sin(),
        -d.raan.cos() * d.inc.sin(),
        d.inc.cos(),
    ];
    let mut inp = input(c, d, 0.0);
    // A unit vector perpendicular to the normal: the node direction.
    inp.sun_dir = nalgebra::Vector3::new(d.raan.cos(), d.raan.sin(), 0.0);
    assert!((inp.sun_dir.x * n[0] + inp.sun_dir.y * n[1]).abs() < 1e-15);
    let r = design(&inp).unwrap();
    assert!(!r.feasible);
    assert!(
        r.warnings[0].code == WarningCode::SunInOrbitPlane,
        "{:?}",
        r.warnings
    );
    // A sail too small.
    let th = longitudes_from_13a(d.raan, OBLIQUITY_PAPER)[0];
    let mut inp = input(c, d, th);
    inp.sail_area_to_mass = Some(1.0);
    let r = design(&inp).unwrap();
    assert!(!r.feasible && r.sail_suffices == Some(false));
    assert!(r.warnings[0].message.contains("m^2/kg"));
    // A sail big enough: cos(beta) realises the design.
    inp.sail_area_to_mass = Some(20.0);
    let r = design(&inp).unwrap();
    assert!(r.feasible && r.sail_suffices == Some(true));
    assert!((r.cos_beta.unwrap() * 20.0 - r.required_area_to_mass).abs() < 1e-12);
    // Nearly equatorial.
    let c0 = OrbitElements::circular(0.0, 0.5 * DEG, 7.4e6, 0.0).unwrap();
    let d0 = OrbitElements::circular(0.0, 0.6 * DEG, 7.4e6, 0.0).unwrap();
    let r = design(&input(c0, d0, th)).unwrap();
    assert!(!r.feasible && r.warnings[0].code == WarningCode::NearEquatorial);
}
