//! Scenario files: parsing, resolution, and bad input naming the field.

use sailform_core::scenario::{PAPER_2009_TOML, Scenario};

fn err_of(text: &str) -> String {
    match Scenario::from_toml_str(text).and_then(|s| s.resolve().map(|_| ())) {
        Ok(()) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn paper_with(find: &str, replace: &str) -> String {
    assert!(PAPER_2009_TOML.contains(find), "{find}");
    PAPER_2009_TOML.replacen(find, replace, 1)
}

#[test]
fn the_paper_scenario_resolves_to_si() {
    let r = Scenario::paper().resolve().unwrap();
    let f = r.formation;
    assert_eq!(r.name, "paper-2009");
    assert!((f.chief.inc.to_degrees() + 69.9).abs() < 1e-12);
    assert!((f.deputy.raan.to_degrees() + 32.2).abs() < 1e-12);
    assert_eq!(f.chief.p, 7.4e6);
    // 5 Keplerian periods of a 7400 km orbit: 2 pi sqrt(a³/mu), with mu of the default Earth.
    let t = 2.0 * std::f64::consts::PI * (7.4e6f64.powi(3) / 3.986_004_418e14).sqrt();
    assert!((f.duration - 5.0 * t).abs() < 1e-6);
}

#[test]
fn json_round_trip() {
    let s = Scenario::paper();
    let back = Scenario::from_json_str(&s.to_json()).unwrap();
    assert_eq!(s, back);
}

#[test]
fn bad_input_names_the_field() {
    let cases = [
        (
            paper_with("inc_deg = -69.9", "inc_deg = nan"),
            "chief.inc_deg",
        ),
        (
            paper_with("inc_deg = -69.9", "inc_deg = 0.0"),
            "chief.inc_deg",
        ),
        (paper_with("p_m = 7.4e6", "p_m = -7.4e6"), "chief.p_m"),
        (
            paper_with(
                "solar_pressure = 4.56e-6",
                "solar_pressure = 4.56e-6\narea_to_mass = -1.0",
            ),
            "sail.area_to_mass",
        ),
        (
            paper_with("reflectivity = 0.0", "reflectivity = 1.5"),
            "sail.reflectivity",
        ),
        (paper_with("model = \"fixed\"", "model = \"fixd\""), "fixd"),
        (paper_with("model = \"none\"", "model = \"umbra\""), "umbra"),
        (
            paper_with("samples_per_rev = 72", "samples_per_rev = 72\nwobble = 3"),
            "wobble",
        ),
        (
            paper_with(
                "strategies = [\"no_sail\", \"kept\"]",
                "strategies = [\"nosail\"]",
            ),
            "simulation.strategies",
        ),
        (paper_with("rtol = 1e-12", "rtol = -1.0"), "integrator.rtol"),
        (
            paper_with("duration_periods = 5", "duration_periods = inf"),
            "simulation.duration_periods",
        ),
        (paper_with("from_13a = 0", "from_13a = 3"), "sun.from_13a"),
        (
            paper_with(
                "k = 0.0\nu_deg = 0.0\n\n[deputy]",
                "k = 1.2\nu_deg = 0.0\n\n[deputy]",
            ),
            "chief.q, k",
        ),
    ];
    for (text, needle) in cases {
        let e = err_of(&text);
        assert!(e.contains(needle), "error {e:?} should name {needle:?}");
    }
}

#[test]
fn mixed_representations_are_refused() {
    let text = paper_with("inc_deg = -69.8", "inc_deg = 69.8");
    let e = err_of(&text);
    assert!(e.contains("deputy.inc_deg") && e.contains("sign"), "{e}");
}
