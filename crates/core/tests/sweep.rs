//! Sweeps: order, bit-identical results across thread counts, and failures kept as rows.

use sailform_core::scenario::{Scenario, SunFile};
use sailform_core::sweep::{Axis, Grid, SweepOptions, sweep};
use std::sync::atomic::{AtomicBool, AtomicUsize};

fn grid() -> Vec<Scenario> {
    Grid {
        base: Scenario::paper(),
        axes: vec![
            Axis {
                field: "radius_m".into(),
                values: vec![7.0e6, 7.4e6, 8.0e6],
            },
            Axis {
                field: "dinc_deg".into(),
                values: vec![0.02, 0.05, 0.1, 0.2],
            },
        ],
    }
    .scenarios()
    .unwrap()
}

#[test]
fn rows_are_in_input_order_and_identical_for_any_thread_count() {
    let scenarios = grid();
    let run = |threads| {
        let opts = SweepOptions {
            threads,
            ..SweepOptions::default()
        };
        sweep(
            &scenarios,
            &opts,
            &AtomicUsize::new(0),
            &AtomicBool::new(false),
        )
        .unwrap()
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one.rows.len(), scenarios.len());
    for (k, (a, b)) in one.rows.iter().zip(&two.rows).enumerate() {
        assert_eq!(a.index, k);
        assert_eq!(b.index, k);
        assert!(a.error.is_none(), "{:?}", a.error);
        // Bit-identical: compare the bit patterns (NaN-safe).
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.values), bits(&b.values), "row {k}");
    }
    // Order check against physics: the required A cos(beta)/m0 grows with the inclination
    // difference (eq. 5 is linear in cos i2 - cos i1) at fixed radius.
    let col = one
        .columns
        .iter()
        .position(|c| c == "required_area_to_mass")
        .unwrap();
    for r in 0..3 {
        let a: Vec<f64> = (0..4).map(|j| one.rows[r * 4 + j].values[col]).collect();
        assert!(a.windows(2).all(|w| w[1] > w[0]), "{a:?}");
    }
}

#[test]
fn a_failing_scenario_is_a_row_and_the_others_survive() {
    let mut scenarios = grid();
    scenarios.truncate(3);
    // Bad numbers.
    scenarios[0].chief.inc_deg = f64::NAN;
    // An integrator step limit.
    scenarios[1].integrator.max_steps = 10;
    // An infeasible design: a sail far too small.
    scenarios[2].sail.area_to_mass = Some(0.01);
    let mut ok = grid()[5].clone();
    ok.name = "fine".into();
    scenarios.push(ok);
    let res = sweep(
        &scenarios,
        &SweepOptions::default(),
        &AtomicUsize::new(0),
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(res.rows.len(), 4);
    let e = |k: usize| res.rows[k].error.clone().unwrap_or_default();
    assert!(e(0).contains("chief.inc_deg"), "{}", e(0));
    assert!(e(1).contains("max_steps"), "{}", e(1));
    assert!(e(2).contains("sail_too_small"), "{}", e(2));
    assert!(res.rows[3].error.is_none());
    let feasible = res.columns.iter().position(|c| c == "feasible").unwrap();
    let area = res
        .columns
        .iter()
        .position(|c| c == "required_area_to_mass")
        .unwrap();
    assert!(res.rows[3].values[area] > 0.0 && res.rows[3].values[feasible] == 1.0);
    assert_eq!(
        res.rows[2].values[feasible], 0.0,
        "the design numbers of a failed run are kept"
    );
}

#[test]
fn cancel_keeps_finished_rows() {
    let scenarios = grid();
    let cancel = AtomicBool::new(true);
    let res = sweep(
        &scenarios,
        &SweepOptions::default(),
        &AtomicUsize::new(0),
        &cancel,
    )
    .unwrap();
    assert!(res.cancelled);
    assert!(res.rows.is_empty());
}

#[test]
fn an_axis_over_the_sun_longitude_replaces_the_base_s_13a_longitude() {
    // The paper's base takes th from (13a); an axis over th means "this th, not (13a)'s", so
    // the grid clears `from_13a` (the two are exclusive in a scenario).
    let fixed = |s: &Scenario| match s.sun {
        SunFile::Fixed {
            longitude_deg,
            from_13a,
            ..
        } => (longitude_deg, from_13a),
        _ => panic!("the paper's Sun is fixed"),
    };
    assert_eq!(fixed(&Scenario::paper()), (None, Some(0)));
    let scenarios = Grid {
        base: Scenario::paper(),
        axes: vec![Axis {
            field: "sun.longitude_deg".into(),
            values: vec![10.0, 100.0],
        }],
    }
    .scenarios()
    .unwrap();
    assert_eq!(scenarios.len(), 2);
    for (s, th) in scenarios.iter().zip([10.0, 100.0]) {
        assert_eq!(fixed(s), (Some(th), None));
        assert!(s.resolve().is_ok());
    }
}

/// The shipped paper-orbit maintain scenario, shortened to `days`.
fn maintain_paper(days: f64) -> Scenario {
    let mut s =
        Scenario::from_toml_str(include_str!("../../../scenarios/maintain-paper.toml")).unwrap();
    s.simulation.duration_periods = None;
    s.simulation.duration_days = Some(days);
    s
}

#[test]
fn closed_loop_rows_equal_single_runs_bit_for_bit() {
    use sailform_core::formation::{RunSpec, Strategy, col, simulate_runs};
    use sailform_core::sweep::{LOOP_COLUMNS, STRATEGY_COLUMNS, SweepStrategy};
    // A 2 x 2 grid of closed-loop runs: sail size x inclination difference, 1.5 days each,
    // judged against a 10 m limit so that some rows hold and some do not.
    let scenarios = Grid {
        base: maintain_paper(1.5),
        axes: vec![
            Axis {
                field: "sail.area_to_mass".into(),
                values: vec![4.0, 15.0],
            },
            Axis {
                field: "dinc_deg".into(),
                values: vec![0.1, 0.2],
            },
        ],
    }
    .scenarios()
    .unwrap();
    let opts = SweepOptions {
        threads: 2,
        strategies: vec![SweepStrategy::NoSail, SweepStrategy::MaintainReflective],
        time_limit: None,
        limit_m: 10.0,
        ..SweepOptions::default()
    };
    let res = sweep(
        &scenarios,
        &opts,
        &AtomicUsize::new(0),
        &AtomicBool::new(false),
    )
    .unwrap();
    assert_eq!(res.rows.len(), 4);
    assert_eq!(
        res.text_columns,
        vec!["maintain_reflective.reason_code".to_string()]
    );
    let at = |name: &str| res.columns.iter().position(|c| c == name).unwrap();
    let block = at("maintain_reflective.et_along_per_rev");
    assert_eq!(
        res.columns.len(),
        block + STRATEGY_COLUMNS.len() + LOOP_COLUMNS.len()
    );
    let mut held = 0;
    for (k, (row, s)) in res.rows.iter().zip(&scenarios).enumerate() {
        assert!(row.error.is_none(), "{:?}", row.error);
        // The same scenario run alone: the closed loop with the scenario's [maintain]
        // settings and the reflective sail (reflectivity 1, as `maintain.sails`).
        let r = s.resolve().unwrap();
        let f = &r.formation;
        let spec = |label: &str, strategy, reflectivity| RunSpec {
            label: label.into(),
            strategy,
            sail: sailform_core::formation::SailSpec {
                reflectivity,
                ..f.sail
            },
        };
        let specs = [
            spec("no_sail", Strategy::NoSail, f.sail.reflectivity),
            spec(
                "maintain_reflective",
                Strategy::Maintain(s.maintain.settings().unwrap()),
                1.0,
            ),
        ];
        let runs = simulate_runs(f, &specs, true, &mut |_| true).unwrap();
        let lp = &runs[1];
        let m = &lp.metrics;
        let v = |name: &str| row.values[at(name)];
        let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
        assert!(same(
            v("maintain_reflective.et_max_deviation"),
            m.equal_time.max_deviation
        ));
        assert!(same(
            v("maintain_reflective.et_along_per_rev"),
            m.equal_time.mean_change_per_period[0]
        ));
        assert!(same(
            v("maintain_reflective.n_evals"),
            (m.chief_stats.n_evals + m.deputy_stats.n_evals) as f64
        ));
        // The hold, from the single run's samples: the first sample at which a component of
        // the equal-time position minus the same sample of the first revolution exceeds 10 m.
        let traj = lp.trajectory.as_ref().unwrap();
        let spr = f.samples_per_rev;
        let mut first = None;
        let mut max_dev = 0.0_f64;
        for row_j in spr..traj.n_rows {
            for c in 0..3 {
                let d = (traj.get(row_j, col::REL_ET + c) - traj.get(row_j % spr, col::REL_ET + c))
                    .abs();
                if d.is_finite() {
                    max_dev = max_dev.max(d);
                }
                if d > 10.0 && first.is_none() {
                    first = Some(traj.get(row_j, col::T));
                }
            }
        }
        let day = 86_400.0;
        match first {
            Some(t) => {
                assert!(same(v("maintain_reflective.first_exceeded_days"), t / day));
                assert!(same(v("maintain_reflective.held_days"), t / day));
                assert_ne!(row.reason_codes[0], "held");
            }
            None => {
                held += 1;
                assert!(v("maintain_reflective.first_exceeded_days").is_nan());
                assert!(same(v("maintain_reflective.held_days"), f.duration / day));
                assert_eq!(row.reason_codes[0], "held");
            }
        }
        assert!(
            same(v("maintain_reflective.max_deviation_m"), max_dev),
            "row {k}"
        );
        // The sail's use, from the single run's plans.
        let ev = &lp.plan_events;
        assert!(!ev.is_empty());
        let duty = ev.iter().map(|e| e.duty).sum::<f64>() / ev.len() as f64;
        assert!(same(v("maintain_reflective.duty"), duty));
        assert!(same(v("maintain_reflective.plans"), ev.len() as f64));
        let mean_am = ev
            .iter()
            .map(|e| e.mean_effective_area_to_mass)
            .sum::<f64>()
            / ev.len() as f64;
        assert!(same(v("maintain_reflective.mean_area_to_mass"), mean_am));
        // The largest effective A cos(beta) / m0 cannot exceed the sail's A/m0.
        let peak = v("maintain_reflective.max_area_to_mass");
        assert!(peak > 0.0 && peak <= f.sail.area_to_mass.unwrap(), "{peak}");
        assert!(duty > 0.0 && duty <= 1.0);
    }
    // The 4 m^2/kg sail cannot hold 0.2 deg against J2 within 10 m while 15 m^2/kg at
    // 0.1 deg does better: not all rows hold, and the larger sail holds longer.
    let hd = |k: usize| res.rows[k].values[at("maintain_reflective.held_days")];
    assert!(held < 4, "every row held");
    assert!(hd(2) >= hd(1), "{} {}", hd(2), hd(1));
}

/// A sweep that samples only the node passages gives, in every column that reports the same
/// quantity, the same bits as the full grid: the per-period columns come from the same
/// integration steps and the same dense-output evaluations at the same grid points (the
/// expected values are the grid run's own, the reference implementation of these columns),
/// while the columns that need every sample are NaN in the node run.
#[test]
fn node_sampling_gives_the_grid_rows_bit_for_bit_in_the_per_period_columns() {
    use sailform_core::formation::Sampling;
    use sailform_core::sweep::SweepStrategy;
    let mut scenarios = grid();
    // A longer run and a start off the node, so that partial revolutions and the stop at the
    // duration are exercised.
    scenarios[5].simulation.duration_periods = Some(13.7);
    scenarios[6].deputy.u_deg = 37.0;
    scenarios[6].chief.u_deg = 37.0;
    let run = |sampling| {
        let opts = SweepOptions {
            threads: 2,
            strategies: vec![
                SweepStrategy::NoSail,
                SweepStrategy::Kept,
                SweepStrategy::Retargeted,
            ],
            sampling,
            ..SweepOptions::default()
        };
        sweep(
            &scenarios,
            &opts,
            &AtomicUsize::new(0),
            &AtomicBool::new(false),
        )
        .unwrap()
    };
    let grid_rows = run(Sampling::Grid);
    let node_rows = run(Sampling::Nodes);
    assert_eq!(grid_rows.columns, node_rows.columns);
    let same = [
        "et_along_per_rev",
        "et_cross_per_rev",
        "et_radial_per_rev",
        "eu_along_per_rev",
        "eu_cross_per_rev",
        "eu_radial_per_rev",
        "raan_drift_per_rev",
        "p_drift_per_rev",
        "raan_ratio",
    ];
    let not_computed = [
        "et_max_deviation",
        "eu_max_deviation",
        "first_eclipse",
        "first_worse_than_no_sail",
    ];
    let mut compared = 0;
    for (a, b) in grid_rows.rows.iter().zip(&node_rows.rows) {
        assert!(
            a.error.is_none() && b.error.is_none(),
            "{:?} {:?}",
            a.error,
            b.error
        );
        for (c, name) in grid_rows.columns.iter().enumerate() {
            let short = name.rsplit('.').next().unwrap_or(name);
            if !name.contains('.') || same.contains(&short) {
                assert_eq!(
                    a.values[c].to_bits(),
                    b.values[c].to_bits(),
                    "row {} column {name}: grid {} vs nodes {}",
                    a.index,
                    a.values[c],
                    b.values[c]
                );
                compared += 1;
            } else if not_computed.contains(&short) {
                assert!(b.values[c].is_nan(), "row {} column {name}", a.index);
            } else {
                assert_eq!(short, "n_evals");
                assert!(
                    b.values[c] <= a.values[c],
                    "row {}: fewer evaluations",
                    a.index
                );
            }
        }
    }
    assert!(compared > 12 * 30, "{compared} values compared");
}
