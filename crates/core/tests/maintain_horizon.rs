//! The horizon LP (docs/method.md, sec. 8.6): the smallest box any sail profile on the
//! closed loop's columns can hold over many revolutions. Its pieces are checked against
//! closed-form theory and the planner's in-revolution quadrature, and its bound against the
//! closed loop flown in the full simulation, which is one such profile and so must not hold
//! longer. The same LP over every flat-sail normal (column generation) is checked against the
//! loop's columns. The tables in docs/validation.md are printed by the ignored test at the
//! end (with the LPs over every normal, 10-40 minutes in release on the default span):
//!
//!   cargo test --release -p sailform-core --test maintain_horizon -- --ignored --nocapture

use std::f64::consts::{PI, TAU};

use sailform_core::control::horizon::{
    Generation, Horizon, held_until, held_until_every_normal, required_every_normal, revolutions,
    smallest_box, smallest_box_every_normal,
};
use sailform_core::control::policy::{Setup, Strategy};
use sailform_core::forces::attitude::{Arc, ArcSchedule, Attitude};
use sailform_core::formation::{Formation, simulate_all};
use sailform_core::maintain::{MaintainSettings, along_track_in_revolution};
use sailform_core::mean::MeanRates;
use sailform_core::planner::{OrbitPath, SunPath};
use sailform_core::scenario::Scenario;
use sailform_core::sun::SunModel;

const PAPER: &str = include_str!("../../../scenarios/maintain-paper.toml");
const DAY: f64 = 86_400.0;

/// The shipped paper scenario with the reflective loop alone, a sail of `am` [m²/kg] and the
/// planner grid given (bins, tilt limit [deg], tilts, azimuths).
fn paper(am: f64, grid: (usize, f64, usize, usize)) -> (Formation, MaintainSettings, Setup) {
    let (bins, tilt, tilts, azimuths) = grid;
    let text = PAPER
        .replacen("area_to_mass = 15.0", &format!("area_to_mass = {am:?}"), 1)
        .replacen(
            "sails = [\"black\", \"reflective\"]",
            "sails = [\"reflective\"]",
            1,
        )
        .replacen("bins = 24", &format!("bins = {bins}"), 1)
        .replacen("max_tilt_deg = 80", &format!("max_tilt_deg = {tilt:?}"), 1)
        .replacen(
            "tilts = 8 ",
            &format!("tilts = {tilts}\nazimuths = {azimuths} "),
            1,
        );
    let r = Scenario::from_toml_str(&text).unwrap().resolve().unwrap();
    let run = r
        .runs
        .iter()
        .find(|s| s.label == "maintain_reflective")
        .unwrap();
    let Strategy::Maintain(ms) = run.strategy else {
        panic!("not the loop")
    };
    let mut f = r.formation;
    f.sail = run.sail;
    let setup = Setup {
        env: f.env,
        sail: f.sail,
        chief: f.chief,
        deputy: f.deputy,
    };
    (f, ms, setup)
}

/// The same formation started `day` days later: both nodes regressed at the chief's mean
/// node rate and the Sun advanced at its own, so that t = 0 has the geometry of that day
/// with the formation on its design.
fn later(f: &Formation, day: f64) -> (Formation, Setup) {
    let body = f.env.body;
    let c = sailform_core::mean::osculating_to_mean(&body, &f.chief).unwrap();
    let turn = MeanRates::of(&body, &c).raan * day * DAY;
    let mut g = f.clone();
    g.chief.raan += turn;
    g.deputy.raan += turn;
    if let SunModel::MeanMotion {
        longitude0, rate, ..
    } = &mut g.env.sun
    {
        *longitude0 += *rate * day * DAY;
    } else {
        panic!("the paper scenario's Sun moves at its mean rate");
    }
    let setup = Setup {
        env: g.env,
        sail: g.sail,
        chief: g.chief,
        deputy: g.deputy,
    };
    (g, setup)
}

#[test]
fn the_drift_without_a_sail_is_the_differential_j2_node_drift() {
    // Closed form (Vallado eq. 9-41 differentiated in i): the node of a circular orbit
    // regresses at -3/2 n J2 (R/p)² cos i, so an inclination difference di opens
    // 3/2 n J2 (R/p)² sin(i) di per second, r sin(i) times that cross-track; with the
    // paper's 0.1 deg at 7400 km and 69.8 deg about 86 m per revolution.
    let (_, ms, setup) = paper(30.0, (24, 80.0, 8, 8));
    let h = revolutions(&setup, &ms, 0.0, 1).unwrap();
    let body = setup.env.body;
    let (p, inc) = (7.4e6_f64, 69.8_f64.to_radians());
    let n = (body.mu / p.powi(3)).sqrt();
    let rate = 1.5 * n * body.j2 * (body.radius / p).powi(2) * inc.sin() * 0.1_f64.to_radians();
    let per_rev = p * inc.sin() * rate * TAU / n;
    let lp = h.drift[0].abs() * h.bins as f64;
    assert!((lp - per_rev).abs() < 0.01 * per_rev, "{lp} vs {per_rev} m");
    // The along-track drift of the design is matched at t = 0 (no drift), and a metre of
    // mean a drifts the deputy -3 pi m per revolution (Kepler's third law), to O(J2).
    let s_per_rev = h.drift[5] * h.bins as f64;
    assert!(s_per_rev.abs() < 0.05, "{s_per_rev} m per revolution");
    let s_per_a = h.step[5][2] * h.bins as f64;
    assert!((s_per_a + 3.0 * PI).abs() < 0.01 * 3.0 * PI, "{s_per_a}");
}

#[test]
fn the_columns_move_the_deputy_along_track_as_the_in_revolution_kernel_says() {
    // The LP's along-track change of a column, seen at the next node (its mean s, the drift
    // of its da over the bins after it, and the osculating -2 r dk at the node), against the
    // planner's in-revolution quadrature for the same arc alone (docs/method.md, sec. 8.2,
    // itself checked against the integrated Gauss equations in maintain.rs), at the day-20
    // geometry, for several bins and normals of a 30 m²/kg mirror.
    let (f, ms, _) = paper(30.0, (24, 80.0, 8, 8));
    let (_, setup) = later(&f, 20.0);
    let h = revolutions(&setup, &ms, 0.0, 1).unwrap();
    let rev = &h.revolutions[0];
    let body = setup.env.body;
    let orbit = OrbitPath {
        mean: rev.deputy,
        raan_rate: h.raan_rate,
        body: Some(&body),
        along_track_weight: 0.0,
        short_period: None,
    };
    let du = TAU / h.bins as f64;
    let mut checked = 0;
    for col in rev.cols.iter().step_by(97) {
        let (l1, l2) = rev.lit_parts[col.bin].unwrap();
        let end = (col.bin + 1) as f64 * du;
        let at_node = col.change[5] - 1.5 * (TAU - end) * col.change[2] - 2.0 * col.change[4];
        let arc = Arc {
            u_start: l1,
            u_end: l2,
            attitude: col.attitude,
            area_to_mass: setup.sail.area_to_mass.unwrap(),
        };
        let d = along_track_in_revolution(
            body.mu,
            &orbit,
            &SunPath { ..rev.sun },
            rev.pressure,
            setup.sail.reflectivity,
            &ArcSchedule::new(vec![arc]).unwrap(),
        );
        assert!(
            (at_node - d).abs() < 0.03 * d.abs() + 1e-3,
            "bin {}: {at_node} vs {d} m",
            col.bin
        );
        checked += 1;
    }
    assert!(checked >= 10, "{checked}");
}

#[test]
fn the_flown_loop_holds_no_longer_than_the_bound() {
    // The closed loop is one profile on these columns (re-planned each revolution), flown in
    // the full simulation (Cowell, J2, the conical shadow). The LP, started from any state
    // at the same instant, must not say that the 50 m box cannot be held while the loop held
    // it; and it says that using the box perfectly buys less than a day over the loop. A
    // coarse grid (12 bins, normals to 80 deg in 4 tilts of 4 azimuths) and the day-19.5
    // geometry with the formation on its design, 2.5 days.
    let grid = (12, 80.0, 4, 4);
    let (f, ms, _) = paper(30.0, grid);
    let (mut g, setup) = later(&f, 19.5);
    g.duration = 2.5 * DAY;
    let runs = simulate_all(&g, &[Strategy::Maintain(ms)], false, &mut |_| true).unwrap();
    let run = &runs[0];
    let period = revolutions(&setup, &ms, 0.0, 1).unwrap().period;
    // The loop's first revolution beyond 50 m (its deviation envelope, per revolution): it
    // held the revolutions before it.
    let failed_rev = run
        .metrics
        .equal_time
        .deviation_envelope
        .iter()
        .position(|e| e.iter().any(|x| *x > 50.0))
        .expect("the loop leaves 50 m within 2.5 days of day 19.5");
    let loop_held = failed_rev as f64 * period;
    let revs = (2.5 * DAY / period) as usize;
    let bound = held_until(&setup, &ms, 0.0, revs, 50.0)
        .unwrap()
        .expect("no profile holds 50 m for 2.5 days from day 19.5");
    assert!(
        bound >= loop_held,
        "the LP says {:.2} days, the loop held {:.2}",
        bound / DAY,
        loop_held / DAY
    );
    assert!(
        bound - loop_held < DAY,
        "the LP says {:.2} days, the loop held {:.2}",
        bound / DAY,
        loop_held / DAY
    );
}

#[test]
fn the_priced_column_at_a_grid_normal_is_the_loops_column() {
    // The columns over every normal come from a map a -> change made of three single-arc
    // quadratures (the planner's arc_sensitivity_on, node by node, on the fitted
    // mean-to-osculating map); the loop's columns from its bin-wide Sun-cone quadratures on
    // the map itself. Two computations of the same integral: at every normal of the loop's
    // grid, in every lit bin, at the day-20 geometry, they must agree to the fit's
    // tolerance (1e-5 m in p: some 1e-12 relative), here within 1e-9 of the column.
    let (f, ms, _) = paper(30.0, (24, 80.0, 8, 8));
    let (_, setup) = later(&f, 20.0);
    let h = revolutions(&setup, &ms, 0.0, 1).unwrap();
    let rev = &h.revolutions[0];
    let mut checked = 0;
    for col in &rev.cols {
        let Attitude::SunCone { cos_beta, azimuth } = col.attitude else {
            panic!("the loop's candidates are Sun-cone normals");
        };
        let priced = rev.change_at(col.bin, &h.sail, cos_beta, azimuth).unwrap();
        let size = col.change.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (p, c) in priced.iter().zip(&col.change) {
            assert!(
                (p - c).abs() <= 1e-9 * size,
                "bin {} {:?}: {priced:?} vs {:?}",
                col.bin,
                col.attitude,
                col.change
            );
        }
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn every_normal_never_holds_a_larger_box_than_the_loops_columns() {
    // The LP over every normal contains the LP over the loop's normals, so its value can be
    // no larger. Column generation starts from the face-on normal alone (not from the loop's
    // columns), so both checks below fail if the pricing misses the columns that matter or
    // if its bound is wrong: the restricted box it ends on must be no larger than the
    // loop's-columns box, and its lower bound over every normal no larger still. A coarse
    // grid (12 bins, 4 tilts x 4 azimuths to 80 deg), 5 revolutions from the day-20.5
    // geometry, where the box is some tens of metres. The requirement LP over every normal
    // (Clarabel) against the loop's (the simplex method on its columns) likewise.
    let (f, ms, _) = paper(30.0, (12, 80.0, 4, 4));
    let (_, setup) = later(&f, 20.5);
    let h = revolutions(&setup, &ms, 0.0, 5).unwrap();
    let fixed = smallest_box(&h, [true; 3]).unwrap().box_m;
    let every = smallest_box_every_normal(&h, [true; 3], &[], &Generation::default()).unwrap();
    assert!(fixed > 5.0, "{fixed} m");
    assert!(
        every.upper.box_m <= fixed * (1.0 + 1e-6),
        "{every:?} vs {fixed} m"
    );
    assert!(every.lower_m <= every.upper.box_m + 1e-6, "{every:?}");
    assert!(
        every.upper.box_m - every.lower_m <= 1e-3,
        "{:?}",
        every.rounds
    );
    assert!(every.rounds.len() > 1, "{:?}", every.rounds);
    let loop_needs = h.revolutions[0].required_area_to_mass.unwrap();
    let (up, lo, _) = required_every_normal(&h, 0, &Generation::default()).unwrap();
    assert!(
        up <= loop_needs * (1.0 + 1e-6),
        "{up} vs {loop_needs} m^2/kg"
    );
    assert!(
        lo <= up * (1.0 + 1e-9) && up - lo <= 1e-5 * up,
        "{lo} - {up}"
    );
}

/// Whether the printing test also prices every normal (SAILFORM_HORIZON_EVERY, default 1).
fn every_normal() -> bool {
    std::env::var("SAILFORM_HORIZON_EVERY").map_or(true, |v| v != "0")
}

/// The column generation of the printing test: normals priced to the tilt
/// SAILFORM_HORIZON_TILT [deg] from the Sun (default 90, every normal).
fn generation() -> Generation {
    let tilt: f64 = std::env::var("SAILFORM_HORIZON_TILT").map_or(90.0, |v| v.parse().unwrap());
    Generation {
        max_tilt: tilt.to_radians(),
        ..Generation::default()
    }
}

/// One line of the table: the smallest box over [start, end] days, all axes held and with
/// one left free.
fn row(h: &Horizon, n: usize) -> String {
    let span = Horizon {
        revolutions: h.revolutions[..n].to_vec(),
        ..h.clone()
    };
    let last = &span.revolutions[n - 1];
    let l = |axes| smallest_box(&span, axes).map_or(f64::NAN, |b| b.box_m);
    let every = if every_normal() {
        smallest_box_every_normal(&span, [true; 3], &[], &generation()).map_or(
            " | none".to_string(),
            |r| {
                format!(
                    " | {:7.2} ({:7.2}, {} rounds)",
                    r.lower_m,
                    r.upper.box_m,
                    r.rounds.len()
                )
            },
        )
    } else {
        String::new()
    };
    format!(
        "{:7.2} | {:5.1} | {:4.1}% | {:>6} | {:7.1} | {:7.1} / {:7.1} / {:7.1}{every}",
        (last.t + h.period) / DAY,
        last.sun_normal_angle.to_degrees(),
        100.0 * last.shadow_fraction,
        last.required_area_to_mass
            .map_or("none".to_string(), |v| format!("{v:.2}")),
        l([true; 3]),
        l([false, true, true]),
        l([true, false, true]),
        l([true, true, false]),
    )
}

#[test]
#[ignore = "prints the bound of docs/validation.md (minutes in release)"]
fn print_the_paper_orbit_bound() {
    // The grid from SAILFORM_HORIZON_GRID="bins,tilt_deg,tilts,azimuths" (default the
    // shipped file's 24,80,8,8), A/m0 from SAILFORM_HORIZON_AM (default 30 m²/kg), the span
    // from SAILFORM_HORIZON_DAYS="start,end" (default 18,22); SAILFORM_HORIZON_TABLE=0 leaves
    // out the table of boxes, SAILFORM_HORIZON_HELD=0 the last day; SAILFORM_HORIZON_EVERY=0
    // leaves out the LPs over every normal, SAILFORM_HORIZON_TILT (deg, default 90) limits
    // the normals they price.
    let env = |k: &str, d: &str| std::env::var(k).unwrap_or_else(|_| d.to_string());
    let nums =
        |s: String| -> Vec<f64> { s.split(',').map(|x| x.trim().parse().unwrap()).collect() };
    let g = nums(env("SAILFORM_HORIZON_GRID", "24,80,8,8"));
    let am = nums(env("SAILFORM_HORIZON_AM", "30"))[0];
    let days = nums(env("SAILFORM_HORIZON_DAYS", "18,22"));
    let grid = (g[0] as usize, g[1], g[2] as usize, g[3] as usize);
    let (_, ms, setup) = paper(am, grid);
    let one = revolutions(&setup, &ms, days[0] * DAY, 1).unwrap();
    let per_day = DAY / one.period;
    let n = ((days[1] - days[0]) * per_day).ceil() as usize;
    let h = revolutions(&setup, &ms, days[0] * DAY, n).unwrap();
    println!(
        "paper orbit, reflective sail {am} m^2/kg, {} bins, normals to {} deg in {} tilts of {} azimuths; spans from day {:.2}",
        grid.0,
        grid.1,
        grid.2,
        grid.3,
        h.revolutions[0].t / DAY
    );
    println!(
        "end day | Sun-normal [deg] | shadow | A/m0 needed [m^2/kg] | smallest box [m] | without cross / radial / along [m]{}",
        if every_normal() {
            " | every normal: bound (restricted box) [m]"
        } else {
            ""
        }
    );
    let mut day = days[0] + 1.0;
    while env("SAILFORM_HORIZON_TABLE", "1") != "0" && day <= days[1] + 1e-9 {
        let k = (((day - days[0]) * per_day).round() as usize).clamp(1, n);
        println!("{}", row(&h, k));
        day += 1.0;
    }
    // The sail each revolution needs on the design orbit (the requirement LP of sec. 8.4 on
    // its own columns), at each whole day to day 30.
    {
        let to30 = revolutions(
            &setup,
            &ms,
            days[0] * DAY,
            ((30.0 - days[0]) * per_day) as usize,
        )
        .unwrap();
        let needed: Vec<String> = to30
            .revolutions
            .iter()
            .step_by(per_day.round() as usize)
            .enumerate()
            .map(|(j, r)| {
                let every = if every_normal() {
                    required_every_normal(&to30, j * per_day.round() as usize, &generation())
                        .map_or(" (every normal: none)".to_string(), |(up, lo, _)| {
                            format!(" (every normal: {lo:.1}-{up:.1})")
                        })
                } else {
                    String::new()
                };
                format!(
                    "day {:.1}: {}{every}",
                    r.t / DAY,
                    r.required_area_to_mass
                        .map_or("none".to_string(), |v| format!("{v:.1}"))
                )
            })
            .collect();
        println!(
            "A/m0 needed [m^2/kg] on the design orbit: {}",
            needed.join(", ")
        );
        // The revolution nearest day 25.
        let k = (((25.0 - days[0]) * per_day).round().max(0.0) as usize)
            .min(to30.revolutions.len() - 1);
        let r = &to30.revolutions[k];
        println!(
            "at day {:.2}: the loop's normals need {} m^2/kg{}",
            r.t / DAY,
            r.required_area_to_mass
                .map_or("none".to_string(), |v| format!("{v:.2}")),
            if every_normal() {
                required_every_normal(&to30, k, &generation()).map_or(
                    ", every normal none".to_string(),
                    |(up, lo, n)| {
                        format!(", every normal {lo:.2} (restricted {up:.2}, {n} rounds)")
                    },
                )
            } else {
                String::new()
            }
        );
    }
    if env("SAILFORM_HORIZON_HELD", "1") == "0" {
        return;
    }
    match held_until(&setup, &ms, days[0] * DAY, n, 50.0).unwrap() {
        Some(t) => println!(
            "no profile on these columns holds 50 m past day {:.2} (the state at day {:.2} free)",
            t / DAY,
            h.revolutions[0].t / DAY
        ),
        None => println!("50 m can be held to day {:.2}", days[1]),
    }
    if every_normal() {
        let (held, gap, rounds) =
            held_until_every_normal(&setup, &ms, days[0] * DAY, n, 50.0, &generation()).unwrap();
        match held {
            Some(t) => println!(
                "no profile over every normal holds 50 m past day {:.2} (largest gap {gap:.2e} m, at most {rounds} rounds)",
                t / DAY
            ),
            None => println!("over every normal 50 m may be held to day {:.2}", days[1]),
        }
    }
}
