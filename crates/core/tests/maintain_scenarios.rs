//! The closed loop in scenario files: the `[maintain]` table, the `maintain` strategy flown
//! with several sails, and the shipped `scenarios/maintain-*.toml`.

use sailform_core::Body;
use sailform_core::formation::Strategy;
use sailform_core::maintain::MaintainSettings;
use sailform_core::scenario::{PAPER_2009_TOML, Scenario};
use sailform_core::sun::{SunModel, julian_date};

const PAPER: &str = include_str!("../../../scenarios/maintain-paper.toml");
const SSO: &str = include_str!("../../../scenarios/maintain-sso.toml");

/// The paper's scenario with a sail, the maintain strategy and `extra` appended.
fn with_maintain(extra: &str) -> String {
    let base = PAPER_2009_TOML
        .replacen(
            "# area_to_mass = 10.0",
            "area_to_mass = 15.0\n# (was: area_to_mass = 10.0)",
            1,
        )
        .replacen(
            "strategies = [\"no_sail\", \"kept\"]",
            "strategies = [\"no_sail\", \"maintain\"]",
            1,
        );
    format!("{base}\n{extra}")
}

fn err_of(text: &str) -> String {
    match Scenario::from_toml_str(text).and_then(|s| s.resolve().map(|_| ())) {
        Ok(()) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_shipped_scenarios_resolve_with_both_sails() {
    for (text, days) in [(PAPER, 30.0), (SSO, 365.0)] {
        let r = Scenario::from_toml_str(text).unwrap().resolve().unwrap();
        let labels: Vec<&str> = r.runs.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "no_sail",
                "kept",
                "retargeted",
                "maintain_black",
                "maintain_reflective"
            ]
        );
        assert_eq!(r.runs[3].sail.reflectivity, 0.0);
        assert_eq!(r.runs[4].sail.reflectivity, 1.0);
        assert!(r.runs.iter().all(|s| s.sail.area_to_mass.is_some()));
        assert!((r.formation.duration - days * 86_400.0).abs() < 1e-6);
        assert_eq!(r.formation.samples_per_rev, 24);
    }
}

#[test]
fn the_sso_scenario_numbers_are_what_the_file_says_they_are() {
    let s = Scenario::from_toml_str(SSO).unwrap();
    let inc = Body::EARTH
        .sun_synchronous_inclination(7.4e6, 0.0)
        .unwrap()
        .to_degrees();
    let jd = julian_date(2027, 3, 20, 12, 0, 0.0);
    let sun = SunModel::Analytic { epoch_jd: jd }.direction(0.0);
    let node = sun.y.atan2(sun.x).to_degrees() + 90.0;
    // Written with six decimals.
    assert!((s.chief.inc_deg - inc).abs() < 1e-6, "{inc}");
    assert!((s.chief.raan_deg - node).abs() < 1e-6, "{node}");
    assert!((s.deputy.inc_deg - (inc + 0.1)).abs() < 1e-6);
    assert_eq!(s.deputy.raan_deg, s.chief.raan_deg);
    let r = s.resolve().unwrap();
    assert!(matches!(r.formation.env.sun, SunModel::Analytic { epoch_jd } if epoch_jd == jd));
}

#[test]
fn the_maintain_table_maps_to_settings_in_radians() {
    let text = with_maintain(
        "[maintain]\nbins = 36\nmax_tilt_deg = 45\ntilts = 2\nazimuths = 6\nusage_weight = 0.01\n\
         max_slew_deg_per_rev = 10\ntau_revs = 20\ntau_a_revs = 5\ntau_along_revs = 40\n\
         match_along_track = false\nmax_slew_rate_deg_s = 0.05\n",
    );
    let r = Scenario::from_toml_str(&text).unwrap().resolve().unwrap();
    let Strategy::Maintain(m) = &r.strategies[1] else {
        panic!("{:?}", r.strategies)
    };
    assert_eq!(m.planner.bins, 36);
    assert!((m.planner.max_tilt - 45f64.to_radians()).abs() < 1e-15);
    assert_eq!((m.planner.tilts, m.planner.azimuths), (2, 6));
    assert_eq!(m.planner.usage_weight, 0.01);
    assert!((m.planner.max_slew.unwrap() - 10f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (m.tau_revs, m.tau_a_revs, m.tau_along_revs),
        (20.0, 5.0, 40.0)
    );
    assert!(!m.match_along_track);
    assert!((m.max_slew_rate - 0.05f64.to_radians()).abs() < 1e-18);
    // Without sails, one run labelled `maintain` with the scenario's sail.
    assert_eq!(r.runs[1].label, "maintain");
    assert_eq!(r.runs[1].sail, r.formation.sail);
    // Omitted, the defaults.
    let r = Scenario::from_toml_str(&with_maintain(""))
        .unwrap()
        .resolve()
        .unwrap();
    assert_eq!(
        r.strategies[1],
        Strategy::Maintain(MaintainSettings::default())
    );
}

#[test]
fn a_reflective_sail_keeps_the_scenario_reflectivity_when_it_has_one() {
    let text = with_maintain("[maintain]\nsails = [\"reflective\", \"black\"]\n").replacen(
        "reflectivity = 0.0",
        "reflectivity = 0.8",
        1,
    );
    let r = Scenario::from_toml_str(&text).unwrap().resolve().unwrap();
    let got: Vec<(&str, f64)> = r
        .runs
        .iter()
        .map(|s| (s.label.as_str(), s.sail.reflectivity))
        .collect();
    assert_eq!(
        got,
        [
            ("no_sail", 0.8),
            ("maintain_reflective", 0.8),
            ("maintain_black", 0.0)
        ]
    );
}

#[test]
fn the_maintain_table_round_trips_through_json() {
    for text in [PAPER, SSO] {
        let s = Scenario::from_toml_str(text).unwrap();
        let back = Scenario::from_json_str(&s.to_json()).unwrap();
        assert_eq!(s, back);
        assert_eq!(s.resolve().unwrap(), back.resolve().unwrap());
    }
}

#[test]
fn bad_maintain_input_names_the_field_and_the_value() {
    let cases = [
        ("[maintain]\nbinz = 3\n", "unknown field `maintain.binz`"),
        ("[maintain]\nbins = 2\n", "`maintain.bins` = 2"),
        (
            "[maintain]\nmax_tilt_deg = 90\n",
            "`maintain.max_tilt_deg` = 90",
        ),
        ("[maintain]\nazimuths = 0\n", "`maintain.azimuths` = 0"),
        (
            "[maintain]\nusage_weight = -1\n",
            "`maintain.usage_weight` = -1",
        ),
        (
            "[maintain]\nmax_slew_deg_per_rev = -1\n",
            "`maintain.max_slew_deg_per_rev` = -1",
        ),
        (
            "[maintain]\nobserver_gain = 1.5\n",
            "`maintain.observer_gain` = 1.5",
        ),
        ("[maintain]\ntau_revs = 0\n", "`maintain.tau_revs` = 0"),
        (
            "[maintain]\nmax_slew_rate_deg_s = -0.01\n",
            "`maintain.max_slew_rate_deg_s` = -0.01",
        ),
        (
            "[maintain]\nmax_slew_rate_deg_s = 50\n",
            "`maintain.max_slew_rate_deg_s` = 50",
        ),
        (
            "[maintain]\nmax_slew_rate_deg_s = nan\n",
            "`maintain.max_slew_rate_deg_s` = NaN",
        ),
        (
            "[maintain]\ntau_a_revs = -3\n",
            "`maintain.tau_a_revs` = -3",
        ),
        (
            "[maintain]\ntau_along_revs = 0\n",
            "`maintain.tau_along_revs` = 0",
        ),
        (
            "[maintain]\nsails = [\"grey\"]\n",
            "`maintain.sails` = \"grey\"",
        ),
        (
            "[maintain]\nsails = [\"black\", \"black\"]\n",
            "`maintain.sails` = \"black\"",
        ),
        ("[maintain]\nsails = []\n", "`maintain.sails` = []"),
        (
            "[maintain]\nbins = \"many\"\n",
            "`maintain`: invalid type: string \"many\", expected usize, in `bins`",
        ),
    ];
    for (extra, needle) in cases {
        let e = err_of(&with_maintain(extra));
        assert!(e.contains(needle), "{extra:?}: {e}");
    }
    // The strategy needs the sail's actual A/m0, and names the field.
    let no_area = PAPER_2009_TOML.replacen(
        "strategies = [\"no_sail\", \"kept\"]",
        "strategies = [\"maintain\"]",
        1,
    );
    assert!(err_of(&no_area).contains("`sail.area_to_mass` = missing"));
    // Each strategy appears once, even with several sails.
    let twice = with_maintain("").replacen(
        "[\"no_sail\", \"maintain\"]",
        "[\"maintain\", \"maintain\"]",
        1,
    );
    assert!(err_of(&twice).contains("each strategy may appear once"));
    // JSON too names the dotted field.
    let mut v: serde_json::Value =
        serde_json::from_str(&Scenario::from_toml_str(PAPER).unwrap().to_json()).unwrap();
    v["maintain"]["speed"] = 3.into();
    let e = Scenario::from_json_str(&v.to_string())
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `maintain.speed`"), "{e}");
}

#[test]
fn simulate_runs_labels_each_sail_and_shares_the_chief() {
    let text = with_maintain("[maintain]\nsails = [\"black\", \"reflective\"]\n")
        .replacen("duration_periods = 5", "duration_periods = 2", 1)
        .replacen("samples_per_rev = 72", "samples_per_rev = 12", 1);
    let r = Scenario::from_toml_str(&text).unwrap().resolve().unwrap();
    let mut progress = |_: f64| true;
    let runs = sailform_core::formation::simulate_runs(&r.formation, &r.runs, true, &mut progress)
        .unwrap();
    let labels: Vec<&str> = runs.iter().map(|x| x.strategy.as_str()).collect();
    assert_eq!(labels, ["no_sail", "maintain_black", "maintain_reflective"]);
    // The same no-sail run as simulate_all gives, and two different closed loops.
    let all = sailform_core::formation::simulate_all(
        &r.formation,
        &r.strategies[..1],
        true,
        &mut progress,
    )
    .unwrap();
    // Bit for bit (the Julian-date column is NaN without a dated Sun, and NaN != NaN).
    let bits = |run: &sailform_core::formation::Run| -> Vec<u64> {
        let t = run.trajectory.as_ref().expect("kept");
        t.data.iter().map(|x| x.to_bits()).collect()
    };
    assert_eq!(bits(&all[0]), bits(&runs[0]));
    assert!(!runs[1].plan_events.is_empty());
    assert_ne!(bits(&runs[1]), bits(&runs[2]));
}
