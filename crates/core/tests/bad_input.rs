//! Every constructor or validator that takes user numbers refuses NaN, infinities, e >= 1,
//! p <= 0 and equatorial orbits, with a message that names the field and the value
//! (each message says what to change).
//!
//! One table: each row is a label, the result of the call rendered with `to_string()`, and
//! the substrings the message must contain. The expected substrings are the field names of the
//! documented API and Rust's `Display` of the offending value (`NaN`, `inf`, `-7000000`).

use nalgebra::Vector3;
use sailform_core::control::{Arc, ArcSchedule, Attitude};
use sailform_core::dynamics::{Dynamics, Environment, propagate_cowell, propagate_gauss_u};
use sailform_core::integrators::{Method, Settings, Solver, Vector};
use sailform_core::perturbations::{Force, J2};
use sailform_core::sun::SunModel;
use sailform_core::{Body, KeplerElements, OrbitElements, State};
use std::f64::consts::{PI, TAU};

const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

/// One row: what was called, the error message it gave (or `None` if it was accepted), and
/// what the message must contain.
struct Row {
    label: String,
    message: Option<String>,
    needles: Vec<&'static str>,
}

fn row<T, E: std::fmt::Display>(
    label: &str,
    result: Result<T, E>,
    needles: &[&'static str],
) -> Row {
    Row {
        label: label.to_string(),
        message: result.err().map(|e| e.to_string()),
        needles: needles.to_vec(),
    }
}

fn good_elements() -> OrbitElements {
    OrbitElements::new(0.3, 1.2, 7.4e6, 1e-3, -2e-3, 0.5).expect("valid elements")
}

fn elements_rows() -> Vec<Row> {
    let new = |raan, inc, p, q, k, u| OrbitElements::new(raan, inc, p, q, k, u);
    vec![
        row(
            "raan NaN",
            new(NAN, 1.0, 7e6, 0.0, 0.0, 0.0),
            &["`raan`", "NaN"],
        ),
        row(
            "raan inf",
            new(INF, 1.0, 7e6, 0.0, 0.0, 0.0),
            &["`raan` = inf"],
        ),
        row("i NaN", new(0.0, NAN, 7e6, 0.0, 0.0, 0.0), &["`i` = NaN"]),
        row("p NaN", new(0.0, 1.0, NAN, 0.0, 0.0, 0.0), &["`p` = NaN"]),
        row("p inf", new(0.0, 1.0, INF, 0.0, 0.0, 0.0), &["`p` = inf"]),
        row(
            "q -inf",
            new(0.0, 1.0, 7e6, -INF, 0.0, 0.0),
            &["`q` = -inf"],
        ),
        row("k NaN", new(0.0, 1.0, 7e6, 0.0, NAN, 0.0), &["`k` = NaN"]),
        row("u inf", new(0.0, 1.0, 7e6, 0.0, 0.0, INF), &["`u` = inf"]),
        row(
            "p < 0",
            new(0.0, 1.0, -7e6, 0.0, 0.0, 0.0),
            &["`p` = -7000000", "> 0"],
        ),
        row(
            "p = 0",
            new(0.0, 1.0, 0.0, 0.0, 0.0, 0.0),
            &["`p` = 0", "> 0"],
        ),
        row(
            "e = 1",
            new(0.0, 1.0, 7e6, 1.0, 0.0, 0.0),
            &["`q, k` = 1", "[0, 1)"],
        ),
        row(
            "e > 1",
            new(0.0, 1.0, 7e6, 0.0, -1.5, 0.0),
            &["`q, k` = 1.5", "elliptic"],
        ),
        row(
            "i = 0",
            new(0.0, 0.0, 7e6, 0.0, 0.0, 0.0),
            &["`i` = 0", "equatorial"],
        ),
        row(
            "i = pi",
            new(0.0, PI, 7e6, 0.0, 0.0, 0.0),
            &["`i` = 3.14159", "equatorial"],
        ),
        row(
            "i = -pi",
            new(0.0, -PI, 7e6, 0.0, 0.0, 0.0),
            &["`i` = -3.14159", "equatorial"],
        ),
        row(
            "circular p < 0",
            OrbitElements::circular(0.0, 1.0, -1.0, 0.0),
            &["`p` = -1"],
        ),
        // The propagators re-validate elements built as struct literals.
        {
            let env = Environment::paper(0.0);
            let forces = [Force::J2(J2 { body: env.body })];
            let d = Dynamics {
                env: &env,
                forces: &forces,
                control: &sailform_core::control::NoSail,
            };
            let bad = OrbitElements {
                p: -1.0,
                ..good_elements()
            };
            row(
                "propagate_gauss_u p < 0",
                propagate_gauss_u(&d, &bad, 0.0, 1.0, &Settings::default(), |_| {}),
                &["`p` = -1"],
            )
        },
        {
            let env = Environment::paper(0.0);
            let forces = [Force::J2(J2 { body: env.body })];
            let d = Dynamics {
                env: &env,
                forces: &forces,
                control: &sailform_core::control::NoSail,
            };
            let bad = OrbitElements {
                inc: 0.0,
                ..good_elements()
            };
            row(
                "propagate_cowell i = 0",
                propagate_cowell(&d, &bad, 0.0, 1.0, &Settings::default(), |_| {}),
                &["`i` = 0", "equatorial"],
            )
        },
    ]
}

fn state_rows() -> Vec<Row> {
    let mu = Body::EARTH.mu;
    let good = good_elements().to_state(mu);
    let mut nan_vx = good;
    nan_vx[3] = NAN;
    let mut inf_z = good;
    inf_z[2] = INF;
    vec![
        row(
            "state vx NaN",
            OrbitElements::from_state(&nan_vx, mu),
            &["`vx` = NaN"],
        ),
        row(
            "state z inf",
            OrbitElements::from_state(&inf_z, mu),
            &["`z` = inf"],
        ),
        row(
            "state r = 0",
            OrbitElements::from_state(&State::new(0.0, 0.0, 0.0, 1.0, 0.0, 0.0), mu),
            &["position"],
        ),
        row(
            "state h = 0",
            OrbitElements::from_state(&State::new(7e6, 0.0, 0.0, 1e3, 0.0, 0.0), mu),
            &["angular momentum"],
        ),
        // Faster than escape speed sqrt(2 mu / r) ~ 10.7 km/s at 7000 km: e > 1.
        row(
            "state hyperbolic",
            OrbitElements::from_state(&State::new(7e6, 0.0, 0.0, 0.0, 8e3, 9e3), mu),
            &["eccentricity", "elliptic"],
        ),
        row(
            "state equatorial",
            OrbitElements::from_state(&State::new(7e6, 0.0, 0.0, 0.0, 7.5e3, 0.0), mu),
            &["`i` = 0", "equatorial"],
        ),
        row(
            "Kepler from_state NaN",
            KeplerElements::from_state(&nan_vx, mu),
            &["`vx` = NaN"],
        ),
    ]
}

fn kepler_rows() -> Vec<Row> {
    let good = KeplerElements {
        a: 7.4e6,
        e: 0.01,
        inc: 1.2,
        raan: 0.3,
        argp: 0.4,
        true_anomaly: 0.5,
    };
    let v = |k: KeplerElements| k.validate();
    vec![
        row(
            "a NaN",
            v(KeplerElements { a: NAN, ..good }),
            &["`a` = NaN"],
        ),
        row(
            "e NaN",
            v(KeplerElements { e: NAN, ..good }),
            &["`e` = NaN"],
        ),
        row(
            "i inf",
            v(KeplerElements { inc: INF, ..good }),
            &["`i` = inf"],
        ),
        row(
            "raan NaN",
            v(KeplerElements { raan: NAN, ..good }),
            &["`raan` = NaN"],
        ),
        row(
            "argp -inf",
            v(KeplerElements { argp: -INF, ..good }),
            &["`argp` = -inf"],
        ),
        row(
            "nu NaN",
            v(KeplerElements {
                true_anomaly: NAN,
                ..good
            }),
            &["`true_anomaly` = NaN"],
        ),
        row(
            "a < 0",
            v(KeplerElements { a: -7e6, ..good }),
            &["`a` = -7000000", "> 0"],
        ),
        row("a = 0", v(KeplerElements { a: 0.0, ..good }), &["`a` = 0"]),
        row(
            "e = 1",
            v(KeplerElements { e: 1.0, ..good }),
            &["`e` = 1", "[0, 1)"],
        ),
        row(
            "e > 1",
            v(KeplerElements { e: 2.5, ..good }),
            &["`e` = 2.5"],
        ),
        row(
            "e < 0",
            v(KeplerElements { e: -0.1, ..good }),
            &["`e` = -0.1"],
        ),
        row(
            "i = 0",
            v(KeplerElements { inc: 0.0, ..good }),
            &["`i` = 0", "equatorial"],
        ),
        row(
            "i = pi",
            v(KeplerElements { inc: PI, ..good }),
            &["`i` = 3.14159", "equatorial"],
        ),
        row(
            "to_state e = 1",
            KeplerElements { e: 1.0, ..good }.to_state(Body::EARTH.mu),
            &["`e` = 1"],
        ),
        row(
            "from_kepler a NaN",
            OrbitElements::from_kepler(&KeplerElements { a: NAN, ..good }),
            &["`a` = NaN"],
        ),
    ]
}

fn body_rows() -> Vec<Row> {
    let (mu, re, j2) = (Body::EARTH.mu, Body::EARTH.radius, Body::EARTH.j2);
    vec![
        row("mu NaN", Body::new(NAN, re, j2), &["`mu` = NaN"]),
        row("mu inf", Body::new(INF, re, j2), &["`mu` = inf"]),
        row("mu = 0", Body::new(0.0, re, j2), &["`mu` = 0", "> 0"]),
        row("mu < 0", Body::new(-1.0, re, j2), &["`mu` = -1", "> 0"]),
        row("radius NaN", Body::new(mu, NAN, j2), &["`radius` = NaN"]),
        row("radius -inf", Body::new(mu, -INF, j2), &["`radius` = -inf"]),
        row("radius = 0", Body::new(mu, 0.0, j2), &["`radius` = 0"]),
        row("j2 NaN", Body::new(mu, re, NAN), &["`j2` = NaN"]),
        row("j2 -inf", Body::new(mu, re, -INF), &["`j2` = -inf"]),
        row(
            "validate literal",
            Body {
                mu: -3.0,
                ..Body::EARTH
            }
            .validate(),
            &["`mu` = -3"],
        ),
    ]
}

fn arc_rows() -> Vec<Row> {
    let good = Arc {
        u_start: 0.5,
        u_end: 2.0,
        area_to_mass: 3.0,
        attitude: Attitude::SunTilt { cos_beta: 1.0 },
    };
    let one = |a: Arc| ArcSchedule::new(vec![a]);
    vec![
        row(
            "u_start NaN",
            one(Arc {
                u_start: NAN,
                ..good
            }),
            &["sail arc 0", "`u_start` = NaN"],
        ),
        row(
            "u_start inf",
            one(Arc {
                u_start: INF,
                ..good
            }),
            &["`u_start` = inf"],
        ),
        row(
            "u_start < 0",
            one(Arc {
                u_start: -0.1,
                ..good
            }),
            &["`u_start` = -0.1", "[0, 2 pi)"],
        ),
        row(
            "u_start = 2 pi",
            one(Arc {
                u_start: TAU,
                u_end: TAU + 1.0,
                ..good
            }),
            &["`u_start` = 6.28318"],
        ),
        row(
            "u_end NaN",
            one(Arc { u_end: NAN, ..good }),
            &["`u_end` = NaN"],
        ),
        row(
            "u_end inf",
            one(Arc { u_end: INF, ..good }),
            &["`u_end` = inf"],
        ),
        row(
            "u_end = u_start",
            one(Arc { u_end: 0.5, ..good }),
            &["`u_end` = 0.5", "u_start < u_end"],
        ),
        row(
            "arc longer than 2 pi",
            one(Arc {
                u_end: 0.5 + TAU + 0.1,
                ..good
            }),
            &["`u_end` = 6.88318"],
        ),
        row(
            "area NaN",
            one(Arc {
                area_to_mass: NAN,
                ..good
            }),
            &["`area_to_mass` = NaN"],
        ),
        row(
            "area inf",
            one(Arc {
                area_to_mass: INF,
                ..good
            }),
            &["`area_to_mass` = inf"],
        ),
        row(
            "area < 0",
            one(Arc {
                area_to_mass: -1.0,
                ..good
            }),
            &["`area_to_mass` = -1", ">= 0"],
        ),
        row(
            "cos_beta NaN",
            one(Arc {
                attitude: Attitude::SunTilt { cos_beta: NAN },
                ..good
            }),
            &["`cos_beta` = NaN"],
        ),
        row(
            "cos_beta > 1",
            one(Arc {
                attitude: Attitude::SunTilt { cos_beta: 1.5 },
                ..good
            }),
            &["`cos_beta` = 1.5", "[0, 1]"],
        ),
        row(
            "cos_beta < 0",
            one(Arc {
                attitude: Attitude::SunTilt { cos_beta: -0.1 },
                ..good
            }),
            &["`cos_beta` = -0.1"],
        ),
        row(
            "normal NaN",
            one(Arc {
                attitude: Attitude::Osc {
                    normal: Vector3::new(NAN, 0.0, 1.0),
                },
                ..good
            }),
            &["`normal` = NaN"],
        ),
        row(
            "normal inf",
            one(Arc {
                attitude: Attitude::Osc {
                    normal: Vector3::new(0.0, INF, 1.0),
                },
                ..good
            }),
            &["`normal` = inf"],
        ),
        row(
            "normal zero",
            one(Arc {
                attitude: Attitude::Osc {
                    normal: Vector3::zeros(),
                },
                ..good
            }),
            &["`normal` = 0", "non-zero"],
        ),
        row(
            "second arc bad",
            ArcSchedule::new(vec![
                good,
                Arc {
                    u_start: 3.0,
                    u_end: 4.0,
                    area_to_mass: NAN,
                    ..good
                },
            ]),
            &["sail arc 1", "`area_to_mass` = NaN"],
        ),
        row(
            "arcs overlap",
            ArcSchedule::new(vec![
                good,
                Arc {
                    u_start: 1.5,
                    u_end: 3.0,
                    ..good
                },
            ]),
            &["sail arcs 0 and 1 overlap"],
        ),
        row(
            "half_orbit u_start NaN",
            ArcSchedule::half_orbit(NAN, 1.0),
            &["`u_start` = NaN"],
        ),
        row(
            "half_orbit area < 0",
            ArcSchedule::half_orbit(0.0, -2.0),
            &["`area_to_mass` = -2"],
        ),
    ]
}

fn settings_rows() -> Vec<Row> {
    let good = Settings::default();
    let y0 = Vector::<6>::repeat(1.0);
    let v = |s: Settings| s.validate();
    let new = |s: Settings| Solver::new(s, 0.0, y0);
    let mut rows = vec![];
    for (name, bad) in [
        ("rtol NaN", Settings { rtol: NAN, ..good }),
        ("rtol inf", Settings { rtol: INF, ..good }),
        ("rtol = 0", Settings { rtol: 0.0, ..good }),
        (
            "rtol < 0",
            Settings {
                rtol: -1e-9,
                ..good
            },
        ),
        ("atol NaN", Settings { atol: NAN, ..good }),
        ("atol inf", Settings { atol: INF, ..good }),
        ("atol = 0", Settings { atol: 0.0, ..good }),
        ("h_max NaN", Settings { h_max: NAN, ..good }),
        (
            "h_max < 0",
            Settings {
                h_max: -1.0,
                ..good
            },
        ),
        (
            "h_init NaN",
            Settings {
                h_init: NAN,
                ..good
            },
        ),
        (
            "h_init inf",
            Settings {
                h_init: INF,
                ..good
            },
        ),
        (
            "h_init < 0",
            Settings {
                h_init: -1.0,
                ..good
            },
        ),
        (
            "rk4 without step",
            Settings {
                method: Method::Rk4,
                h_init: 0.0,
                ..good
            },
        ),
    ] {
        let field = name.split(' ').next().expect("a name");
        let needle: &'static str = match field {
            "rtol" => "`rtol` = ",
            "atol" => "`atol` = ",
            "h_max" => "`h_max` = ",
            _ => "`h_init` = ",
        };
        let value: &'static str = match name {
            n if n.ends_with("NaN") => "NaN",
            n if n.ends_with("inf") => "= inf",
            "rtol < 0" => "-0.000000001",
            "h_max < 0" | "h_init < 0" => "= -1",
            _ => "= 0",
        };
        rows.push(row(&format!("validate {name}"), v(bad), &[needle, value]));
        rows.push(row(
            &format!("Solver::new {name}"),
            new(bad),
            &[needle, value],
        ));
    }
    let mut y_nan = y0;
    y_nan[2] = NAN;
    rows.push(row(
        "Solver::new y0 NaN",
        Solver::new(good, 0.0, y_nan),
        &["non-finite", "x = 0"],
    ));
    rows.push(row(
        "Solver::new x0 inf",
        Solver::new(good, INF, y0),
        &["non-finite", "x = inf"],
    ));
    let mut solver = Solver::new(good, 0.0, y0).expect("valid");
    let mut f = |_x: f64, y: &Vector<6>| -y;
    rows.push(row(
        "step to x_stop NaN",
        solver.step(&mut f, NAN),
        &["`x_stop` = NaN"],
    ));
    rows
}

fn sun_rows() -> Vec<Row> {
    let eps = sailform_core::OBLIQUITY_PAPER;
    let v = |s: SunModel| s.validate();
    vec![
        row(
            "fixed longitude NaN",
            v(SunModel::Fixed {
                longitude: NAN,
                obliquity: eps,
            }),
            &["`longitude` = NaN"],
        ),
        row(
            "fixed obliquity inf",
            v(SunModel::Fixed {
                longitude: 0.0,
                obliquity: INF,
            }),
            &["`obliquity` = inf"],
        ),
        row(
            "mean-motion longitude0 NaN",
            v(SunModel::MeanMotion {
                longitude0: NAN,
                rate: 1e-7,
                obliquity: eps,
            }),
            &["`longitude0` = NaN"],
        ),
        row(
            "mean-motion rate -inf",
            v(SunModel::MeanMotion {
                longitude0: 0.0,
                rate: -INF,
                obliquity: eps,
            }),
            &["`rate` = -inf"],
        ),
        row(
            "mean-motion obliquity NaN",
            v(SunModel::MeanMotion {
                longitude0: 0.0,
                rate: 1e-7,
                obliquity: NAN,
            }),
            &["`obliquity` = NaN"],
        ),
        row(
            "analytic epoch NaN",
            v(SunModel::Analytic { epoch_jd: NAN }),
            &["`epoch_jd` = NaN"],
        ),
        row(
            "paper longitude inf",
            v(SunModel::paper(INF)),
            &["`longitude` = inf"],
        ),
    ]
}

/// Every row is refused, and its message contains each needle.
#[test]
fn bad_numbers_are_refused_naming_field_and_value() {
    let rows: Vec<Row> = [
        elements_rows(),
        state_rows(),
        kepler_rows(),
        body_rows(),
        arc_rows(),
        settings_rows(),
        sun_rows(),
    ]
    .into_iter()
    .flatten()
    .collect();
    let mut failures = vec![];
    for r in &rows {
        match &r.message {
            None => failures.push(format!("{}: accepted", r.label)),
            Some(m) => {
                for n in &r.needles {
                    if !m.contains(n) {
                        failures.push(format!("{}: message {m:?} lacks {n:?}", r.label));
                    }
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} rows failed:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
}

/// The good values used as the base of each row are accepted (so each row fails only for the
/// field it changes).
#[test]
fn the_base_values_of_the_table_are_accepted() {
    assert!(good_elements().validate().is_ok());
    let kep = KeplerElements {
        a: 7.4e6,
        e: 0.01,
        inc: 1.2,
        raan: 0.3,
        argp: 0.4,
        true_anomaly: 0.5,
    };
    assert!(kep.validate().is_ok());
    assert!(Body::new(Body::EARTH.mu, Body::EARTH.radius, Body::EARTH.j2).is_ok());
    let arc = Arc {
        u_start: 0.5,
        u_end: 2.0,
        area_to_mass: 3.0,
        attitude: Attitude::SunTilt { cos_beta: 1.0 },
    };
    assert!(
        ArcSchedule::new(vec![
            arc,
            Arc {
                u_start: 3.0,
                u_end: 4.0,
                ..arc
            }
        ])
        .is_ok()
    );
    assert!(
        ArcSchedule::new(vec![Arc {
            attitude: Attitude::Osc {
                normal: Vector3::new(0.0, 2.0, 0.0)
            },
            ..arc
        }])
        .is_ok()
    );
    assert!(Settings::default().validate().is_ok());
    assert!(
        Settings {
            method: Method::Rk4,
            h_init: 1.0,
            ..Settings::default()
        }
        .validate()
        .is_ok()
    );
    assert!(SunModel::paper(0.3).validate().is_ok());
    assert!(
        SunModel::Analytic {
            epoch_jd: 2_451_545.0
        }
        .validate()
        .is_ok()
    );
}
