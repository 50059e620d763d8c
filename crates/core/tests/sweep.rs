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

/// A sweep that samples only the node passages gives, in every column that reports the same
/// quantity, the same bits as the full grid: the per-period columns come from the same
/// integration steps and the same dense-output evaluations at the same grid points (the
/// expected values are the grid run's own, the reference implementation of these columns),
/// while the columns that need every sample are NaN in the node run.
#[test]
fn node_sampling_gives_the_grid_rows_bit_for_bit_in_the_per_period_columns() {
    use sailform_core::formation::{Sampling, Strategy};
    let mut scenarios = grid();
    // A longer run and a start off the node, so that partial revolutions and the stop at the
    // duration are exercised.
    scenarios[5].simulation.duration_periods = Some(13.7);
    scenarios[6].deputy.u_deg = 37.0;
    scenarios[6].chief.u_deg = 37.0;
    let run = |sampling| {
        let opts = SweepOptions {
            threads: 2,
            strategies: vec![Strategy::NoSail, Strategy::Kept, Strategy::Retargeted],
            time_limit: None,
            sampling,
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
