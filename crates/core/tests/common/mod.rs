//! What the closed-loop tests at a finite slew rate share: the shipped dawn-dusk SSO with a
//! reflective sail whose normal turns at most at a given rate (0.05 deg/s in most), flown by
//! the full simulation.

use sailform_core::formation::{Formation, Run, simulate_runs};
use sailform_core::scenario::Scenario;

/// The shipped dawn-dusk SSO scenario file's text.
pub const SSO: &str = include_str!("../../../../scenarios/maintain-sso.toml");

/// The SSO's closed loop with a reflective sail and the normal turning at most at
/// `rate_deg_s` [deg/s] (`maintain.max_slew_rate_deg_s`), after `edit` has changed the file's text
/// (its span, epoch or node), flown by the full simulation with the attitude history kept:
/// the formation as resolved from the file and its `maintain_reflective` run.
pub fn fly_slewed_sso_at(rate_deg_s: f64, edit: impl FnOnce(&str) -> String) -> (Formation, Run) {
    let text = edit(SSO).replacen(
        "sails = [\"black\", \"reflective\"]",
        &format!("sails = [\"reflective\"]\nmax_slew_rate_deg_s = {rate_deg_s:?}"),
        1,
    );
    let r = Scenario::from_toml_str(&text).unwrap().resolve().unwrap();
    let specs: Vec<_> = r
        .runs
        .iter()
        .filter(|s| s.label == "maintain_reflective")
        .cloned()
        .collect();
    assert_eq!(specs.len(), 1);
    let mut runs = simulate_runs(&r.formation, &specs, true, &mut |_| true).unwrap();
    (r.formation, runs.remove(0))
}
