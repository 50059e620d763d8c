//! Python bindings of `sailform-core`: the private module `sailform._native`.
//!
//! The layer is thin: each function converts its inputs, calls the core
//! (with the GIL released around every integration) and converts the result. Scenarios travel
//! in as JSON text validated by the core's serde types; results come back as Python dicts and
//! lists built by the core's serde types ([`pyser`]) plus float64 arrays moved out of the core's
//! buffers. The pure-Python package `sailform` wraps these into typed objects.
//!
//! Units are the core's: SI and radians everywhere; only scenario files use degrees.

mod convert;
mod error;
mod guard;
mod pyser;
mod sweep;

/// The native module behind the `sailform` package.
#[pyo3::pymodule]
mod _native {
    use numpy::ndarray::Array2;
    use numpy::{IntoPyArray, PyArray1, PyArray2};
    use pyo3::exceptions::PyValueError;
    use pyo3::prelude::*;
    use pyo3::types::PyDict;
    use sailform_core::averaged;
    use sailform_core::body::ASTRONOMICAL_UNIT;
    use sailform_core::design::{inc_from_13b, longitudes_from_13a, raan_from_13a};
    use sailform_core::dynamics::batch::{Batch, Form, FormError, HalfOrbitSail, propagate_many};
    use sailform_core::elements::{KeplerElements, OrbitElements};
    use sailform_core::formation::{self, COLUMN_UNITS, COLUMNS, FormationError};
    use sailform_core::io::maps::{self, MAP_COLUMNS, MAP_UNITS, MapSpec, MapTable};
    use sailform_core::planner::PlannerSettings;
    use sailform_core::requirement::RequirementSettings;
    use sailform_core::scenario::{PAPER_2009_TOML, Resolved, Scenario};
    use sailform_core::shadow::ShadowModel;
    use sailform_core::sun::direction_from_longitude;
    use sailform_core::sweep::{DEFAULT_LIMIT_M, Grid, SweepOptions};
    use sailform_core::{Body, OBLIQUITY_J2000, OBLIQUITY_PAPER, SOLAR_PRESSURE};

    use crate::convert::{
        body_from_py, check_mu, elements_from_py, elements_to_py, kepler_from_py, kepler_to_py,
        state_from_py, trajectory_to_py, vector3_from_py,
    };
    use crate::error::to_py_err;
    use crate::pyser::to_py;
    use crate::sweep::{run_sweep, scenarios_from_py, strategies_from_py};

    #[pymodule_export]
    use crate::error::{
        BodyError, ControlError, DesignError, ElementsError, InfeasibleError, IntegrationError,
        InternalError, ScenarioError,
    };
    use crate::guard::{guarded, interruptible};

    /// Loads NumPy's C API once at import (a Ctrl-C during its first, lazy load would be a
    /// panic) and installs the quiet panic hook of [`crate::guard`].
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        crate::guard::install_panic_hook();
        crate::error::init_scenario_error(m.py())?;
        let _ = PyArray1::<f64>::zeros(m.py(), 0, false);
        Ok(())
    }

    type Tuple5 = (f64, f64, f64, f64, f64);
    /// What `sweep` returns: columns, values, index, errors, wall times, cancelled, text
    /// columns, texts.
    type SweepOut<'py> = (
        Vec<String>,
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<i64>>,
        Vec<Option<String>>,
        Bound<'py, PyArray1<f64>>,
        bool,
        Vec<String>,
        Vec<Vec<String>>,
    );
    /// What `propagate` returns: final states, times, evaluations, accepted steps.
    type PropagateOut<'py> = (
        Bound<'py, PyArray2<f64>>,
        Bound<'py, PyArray1<f64>>,
        Bound<'py, PyArray1<i64>>,
        Bound<'py, PyArray1<i64>>,
    );
    type Tuple6 = (f64, f64, f64, f64, f64, f64);
    /// What `simulate` returns: the result dict and one trajectory array per run.
    type SimulateOut<'py> = (Bound<'py, PyAny>, Vec<Bound<'py, PyArray2<f64>>>);
    /// What the requirement tables return: column names and an (n_rows, n_columns) array.
    type TableOut<'py> = (Vec<&'static str>, Bound<'py, PyArray2<f64>>);

    fn table_to_py(py: Python<'_>, t: MapTable) -> PyResult<TableOut<'_>> {
        let array =
            Array2::from_shape_vec((t.n_rows, MAP_COLUMNS.len()), t.values).map_err(|e| {
                pyo3::exceptions::PyRuntimeError::new_err(format!("map table shape: {e}"))
            })?;
        Ok((MAP_COLUMNS.to_vec(), array.into_pyarray(py)))
    }

    /// The LP's settings: `tolerance`, `bins` u-bins, and the reflective sail's candidate
    /// normals, `tilts` tilts up to `max_tilt` [rad] in `azimuths` directions; each omitted one
    /// is [`RequirementSettings::default`]'s.
    fn requirement_settings(
        tolerance: Option<f64>,
        bins: Option<usize>,
        tilts: Option<usize>,
        azimuths: Option<usize>,
        max_tilt: Option<f64>,
    ) -> RequirementSettings {
        let d = RequirementSettings::default();
        RequirementSettings {
            planner: PlannerSettings {
                bins: bins.unwrap_or(d.planner.bins),
                tilts: tilts.unwrap_or(d.planner.tilts),
                azimuths: azimuths.unwrap_or(d.planner.azimuths),
                max_tilt: max_tilt.unwrap_or(d.planner.max_tilt),
                ..d.planner
            },
            tolerance: tolerance.unwrap_or(d.tolerance),
        }
    }

    /// The requirement LP's default settings (`RequirementSettings::default()`): `tolerance`
    /// [-], `bins`, `tilts`, `azimuths` [-] and `max_tilt` [rad], the values the requirement
    /// functions take for an omitted (None) argument.
    #[pyfunction]
    fn requirement_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = RequirementSettings::default();
        let out = PyDict::new(py);
        out.set_item("tolerance", d.tolerance)?;
        out.set_item("bins", d.planner.bins)?;
        out.set_item("tilts", d.planner.tilts)?;
        out.set_item("azimuths", d.planner.azimuths)?;
        out.set_item("max_tilt", d.planner.max_tilt)?;
        Ok(out)
    }

    fn shadow_from_py(shadow: &str) -> PyResult<ShadowModel> {
        shadow
            .parse()
            .map_err(|e: sailform_core::shadow::ShadowModelError| {
                PyValueError::new_err(e.to_string())
            })
    }

    fn drift_to_py(d: &averaged::ElementDrift) -> Tuple5 {
        (d.raan, d.inc, d.p, d.q, d.k)
    }

    fn resolved(scenario_json: &str) -> PyResult<Resolved> {
        Scenario::from_json_str(scenario_json)
            .and_then(|s| s.resolve())
            .map_err(to_py_err)
    }

    /// The default bounds of `sailform_core::limits::Limits` as a dict (the fields of a
    /// scenario's `[limits]` table).
    #[pyfunction]
    fn default_limits(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
        to_py(py, &sailform_core::limits::Limits::default())
    }

    /// Version of the native core.
    #[pyfunction]
    fn version() -> &'static str {
        env!("CARGO_PKG_VERSION")
    }

    /// The paper's scenario, `scenarios/paper-2009.toml`, as embedded in the core (TOML text).
    #[pyfunction]
    fn paper_scenario_toml() -> &'static str {
        PAPER_2009_TOML
    }

    /// Parses a scenario (`fmt` = "toml" or "json"), checks every value by resolving it, and
    /// returns it as normalised JSON text (degrees, as in files).
    #[pyfunction]
    fn parse_scenario(text: &str, fmt: &str) -> PyResult<String> {
        guarded(
            || "parsing a scenario".into(),
            || parse_scenario_inner(text, fmt),
        )
    }

    fn parse_scenario_inner(text: &str, fmt: &str) -> PyResult<String> {
        let scenario = match fmt {
            "toml" => Scenario::from_toml_str(text),
            "json" => Scenario::from_json_str(text),
            other => {
                return Err(PyValueError::new_err(format!(
                    "scenario format {other:?} is unknown: use \"toml\" or \"json\""
                )));
            }
        }
        .map_err(to_py_err)?;
        scenario.resolve().map_err(to_py_err)?;
        Ok(scenario.to_json())
    }

    /// The resolved scenario (SI units and radians) as a dict: name, formation, strategies,
    /// runs and the chief's period [s].
    #[pyfunction]
    fn resolve_scenario<'py>(py: Python<'py>, scenario_json: &str) -> PyResult<Bound<'py, PyAny>> {
        guarded(
            || "resolving a scenario".into(),
            || to_py(py, &resolved(scenario_json)?),
        )
    }

    /// The design report at t = 0 for a scenario (JSON text in, a dict of the core's
    /// `DesignReport` out).
    #[pyfunction]
    fn design<'py>(py: Python<'py>, scenario_json: &str) -> PyResult<Bound<'py, PyAny>> {
        let r = resolved(scenario_json)?;
        guarded(
            || format!("designing scenario {:?}", r.name),
            || to_py(py, &r.formation.design().map_err(to_py_err)?),
        )
    }

    /// A scenario resolved once by the core (SI units and radians), from its JSON text: pass it
    /// to `simulate` in place of the text to skip reading and resolving the scenario again.
    #[pyclass(frozen, module = "sailform._native")]
    struct ResolvedScenario {
        inner: Resolved,
    }

    #[pymethods]
    impl ResolvedScenario {
        /// The scenario's name.
        #[getter]
        fn name(&self) -> &str {
            &self.inner.name
        }

        /// Keplerian period of the chief's osculating orbit at t = 0 [s].
        #[getter]
        fn period(&self) -> f64 {
            self.inner.period
        }
    }

    /// Reads and resolves a scenario (JSON text) once; see `ResolvedScenario`.
    #[pyfunction]
    fn resolve(scenario_json: &str) -> PyResult<ResolvedScenario> {
        guarded(
            || "resolving a scenario".into(),
            || {
                Ok(ResolvedScenario {
                    inner: resolved(scenario_json)?,
                })
            },
        )
    }

    /// Simulates every strategy of a scenario, given as JSON text or as a `ResolvedScenario`.
    ///
    /// Returns the dict `{"name", "period", "formation", "runs", "comparison"}` (runs without
    /// their trajectories; the chief's period [s]) and, in the order of `runs`, one (n_rows, len(columns())) float64 array per
    /// run (columns as in `columns()`), or an empty list when `keep_trajectory` is false.
    ///
    /// The GIL is released while integrating. About once per revolution the loop re-attaches
    /// to call `progress(fraction)` (if given) and to check for signals; an exception there
    /// (KeyboardInterrupt included) stops the run and is re-raised.
    #[pyfunction]
    #[pyo3(signature = (scenario, keep_trajectory = true, progress = None))]
    fn simulate<'py>(
        py: Python<'py>,
        scenario: &Bound<'py, PyAny>,
        keep_trajectory: bool,
        progress: Option<Py<PyAny>>,
    ) -> PyResult<SimulateOut<'py>> {
        let handle;
        let r = match scenario.cast::<ResolvedScenario>() {
            Ok(h) => {
                handle = h.clone();
                &handle.get().inner
            }
            Err(_) => {
                let text: String = scenario.extract().map_err(|_| {
                    PyValueError::new_err(format!(
                        "scenario must be JSON text or a ResolvedScenario, got {}",
                        scenario.get_type()
                    ))
                })?;
                let fresh = resolve(&text)?;
                handle = Bound::new(py, fresh)?;
                &handle.get().inner
            }
        };
        let mut stashed: Option<PyErr> = None;
        let name = r.name.clone();
        let outcome = guarded(
            || format!("simulating scenario {name:?}"),
            || {
                Ok(py.detach(|| {
                    let mut callback = |fraction: f64| -> bool {
                        Python::attach(|py| {
                            let result = py.check_signals().and_then(|()| match &progress {
                                Some(cb) => cb.call1(py, (fraction,)).map(drop),
                                None => Ok(()),
                            });
                            match result {
                                Ok(()) => true,
                                Err(e) => {
                                    stashed = Some(e);
                                    false
                                }
                            }
                        })
                    };
                    // Trajectories are always kept here: the comparison needs them, and the core
                    // fills the buffer either way.
                    formation::simulate_runs(&r.formation, &r.runs, true, &mut callback).map(
                        |runs| {
                            let comparison = formation::compare(&runs, r.formation.samples_per_rev);
                            (runs, comparison)
                        },
                    )
                }))
            },
        )?;
        let (mut runs, comparison) = match outcome {
            Ok(x) => x,
            Err(FormationError::Interrupted { .. }) if stashed.is_some() => {
                return Err(stashed.expect("checked just above"));
            }
            Err(e) => return Err(to_py_err(e)),
        };
        let mut arrays = Vec::with_capacity(runs.len());
        for run in &mut runs {
            if let Some(traj) = run.trajectory.take()
                && keep_trajectory
            {
                arrays.push(trajectory_to_py(py, traj)?);
            }
        }
        let out = PyDict::new(py);
        out.set_item("name", &r.name)?;
        out.set_item("period", r.period)?;
        out.set_item("formation", to_py(py, &r.formation)?)?;
        out.set_item("runs", to_py(py, &runs)?)?;
        out.set_item("comparison", to_py(py, &comparison)?)?;
        Ok((out.into_any(), arrays))
    }

    /// Names of the trajectory columns.
    #[pyfunction]
    fn columns() -> Vec<&'static str> {
        COLUMNS.to_vec()
    }

    /// Units of the trajectory columns ("-" for dimensionless).
    #[pyfunction]
    fn column_units() -> Vec<&'static str> {
        COLUMN_UNITS.to_vec()
    }

    /// The core's constants: Earth's mu [m^3/s^2], radius [m] and J2; the paper's solar
    /// pressure [N/m^2]; the paper's and the J2000 obliquity [rad]; the astronomical unit [m].
    #[pyfunction]
    fn constants(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("earth_mu", Body::EARTH.mu)?;
        d.set_item("earth_radius", Body::EARTH.radius)?;
        d.set_item("earth_j2", Body::EARTH.j2)?;
        d.set_item("solar_pressure", SOLAR_PRESSURE)?;
        d.set_item("obliquity_paper", OBLIQUITY_PAPER)?;
        d.set_item("obliquity_j2000", OBLIQUITY_J2000)?;
        d.set_item("astronomical_unit", ASTRONOMICAL_UNIT)?;
        Ok(d)
    }

    /// Cartesian ECI state (x, y, z [m], vx, vy, vz [m/s]) of the paper's elements
    /// (raan, inc, p, q, k, u) for `mu` [m^3/s^2].
    #[pyfunction]
    fn elements_to_state<'py>(
        py: Python<'py>,
        elements: Vec<f64>,
        mu: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let el = elements_from_py(&elements)?;
        check_mu(mu)?;
        Ok(PyArray1::from_slice(py, el.to_state(mu).as_slice()))
    }

    /// The paper's elements (raan, inc, p, q, k, u), canonical (i in (0, pi)), of a Cartesian
    /// ECI state for `mu` [m^3/s^2].
    #[pyfunction]
    fn state_to_elements(state: Vec<f64>, mu: f64) -> PyResult<Tuple6> {
        check_mu(mu)?;
        let s = state_from_py(&state)?;
        let el = OrbitElements::from_state(&s, mu).map_err(to_py_err)?;
        Ok(elements_to_py(&el))
    }

    /// Classical elements (a, e, inc, raan, argp, true_anomaly) of the paper's elements.
    #[pyfunction]
    fn elements_to_kepler(elements: Vec<f64>) -> PyResult<Tuple6> {
        Ok(kepler_to_py(&elements_from_py(&elements)?.to_kepler()))
    }

    /// The paper's elements (raan, inc, p, q, k, u) of classical ones
    /// (a, e, inc, raan, argp, true_anomaly).
    #[pyfunction]
    fn kepler_to_elements(kepler: Vec<f64>) -> PyResult<Tuple6> {
        let el = OrbitElements::from_kepler(&kepler_from_py(&kepler)?).map_err(to_py_err)?;
        Ok(elements_to_py(&el))
    }

    /// Classical elements (a, e, inc, raan, argp, true_anomaly) of a Cartesian ECI state.
    #[pyfunction]
    fn state_to_kepler(state: Vec<f64>, mu: f64) -> PyResult<Tuple6> {
        check_mu(mu)?;
        let s = state_from_py(&state)?;
        let k = KeplerElements::from_state(&s, mu).map_err(to_py_err)?;
        Ok(kepler_to_py(&k))
    }

    /// The same orbit and point in the other representation (raan + pi, -i, -q, -k, u + pi).
    #[pyfunction]
    fn flipped_elements(elements: Vec<f64>) -> PyResult<Tuple6> {
        Ok(elements_to_py(&elements_from_py(&elements)?.flipped()))
    }

    /// The representative with i in (0, pi), raan and u in [0, 2 pi).
    #[pyfunction]
    fn canonical_elements(elements: Vec<f64>) -> PyResult<Tuple6> {
        Ok(elements_to_py(&elements_from_py(&elements)?.canonical()))
    }

    /// J2 drift per revolution (raan [rad], inc [rad], p [m], q, k), eq. (4), for a body
    /// (mu [m^3/s^2], radius [m], j2).
    #[pyfunction]
    fn j2_drift(elements: Vec<f64>, mu: f64, radius: f64, j2: f64) -> PyResult<Tuple5> {
        let body = body_from_py(mu, radius, j2)?;
        let el = elements_from_py(&elements)?;
        Ok(drift_to_py(&averaged::j2_drift(&body, &el)))
    }

    /// Inclination [rad] of a Sun-synchronous orbit of mean semi-major axis `a` [m] and
    /// eccentricity `e` about a body (mu [m^3/s^2], radius [m], j2).
    #[pyfunction]
    fn sun_synchronous_inclination(a: f64, e: f64, mu: f64, radius: f64, j2: f64) -> PyResult<f64> {
        body_from_py(mu, radius, j2)?
            .sun_synchronous_inclination(a, e)
            .map_err(to_py_err)
    }

    /// Differential J2 drift per revolution, deputy minus chief, eqs. (4)-(5).
    #[pyfunction]
    fn differential_j2_drift(
        chief: Vec<f64>,
        deputy: Vec<f64>,
        mu: f64,
        radius: f64,
        j2: f64,
    ) -> PyResult<Tuple5> {
        let body = body_from_py(mu, radius, j2)?;
        let c = elements_from_py(&chief)?;
        let d = elements_from_py(&deputy)?;
        Ok(drift_to_py(&averaged::differential_j2_drift(&body, &c, &d)))
    }

    /// Per-revolution drift of a circular orbit from a black sail facing the Sun on `arcs`
    /// [(u1 [rad], u2 [rad], A cos(beta)/m0 [m^2/kg]), ...], for the unit Sun direction
    /// `sun_dir` (ECI), pressure [N/m^2] and mu [m^3/s^2] (the paper's sec. 4).
    #[pyfunction]
    fn sail_drift_circular_black(
        elements: Vec<f64>,
        sun_dir: Vec<f64>,
        arcs: Vec<(f64, f64, f64)>,
        pressure: f64,
        mu: f64,
    ) -> PyResult<Tuple5> {
        check_mu(mu)?;
        let el = elements_from_py(&elements)?;
        let s = vector3_from_py("sun_dir", &sun_dir)?;
        let n = s.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(PyValueError::new_err(format!(
                "sun_dir must be a finite non-zero vector, got norm {n}"
            )));
        }
        for (j, &(u1, u2, c)) in arcs.iter().enumerate() {
            if !(u1.is_finite() && u2.is_finite() && u1 < u2 && c.is_finite() && c >= 0.0) {
                return Err(PyValueError::new_err(format!(
                    "arcs[{j}] = ({u1}, {u2}, {c}) is invalid: need finite u1 < u2 [rad] and \
                     A cos(beta)/m0 >= 0 [m^2/kg]"
                )));
            }
        }
        if !(pressure.is_finite() && pressure > 0.0) {
            return Err(PyValueError::new_err(format!(
                "pressure = {pressure} must be finite and > 0 N/m^2"
            )));
        }
        Ok(drift_to_py(&averaged::sail_drift_circular_black(
            mu,
            &el,
            &(s / n),
            pressure,
            &arcs,
        )))
    }

    /// Unit Sun direction (ECI) for ecliptic longitude `longitude` and obliquity [rad].
    #[pyfunction]
    fn sun_direction<'py>(
        py: Python<'py>,
        longitude: f64,
        obliquity: f64,
    ) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(
            py,
            direction_from_longitude(longitude, obliquity).as_slice(),
        )
    }

    /// Omega2 from (13a) for Sun longitude and obliquity [rad]: both branches, in [0, 2 pi).
    #[pyfunction(name = "raan_from_13a")]
    fn raan_from_13a_py(longitude: f64, obliquity: f64) -> (f64, f64) {
        let [a, b] = raan_from_13a(longitude, obliquity);
        (a, b)
    }

    /// i2 from (13b) [rad], principal branch in (-pi/2, pi/2), for Sun longitude, obliquity
    /// and node [rad].
    #[pyfunction(name = "inc_from_13b")]
    fn inc_from_13b_py(longitude: f64, obliquity: f64, raan: f64) -> f64 {
        inc_from_13b(longitude, obliquity, raan)
    }

    /// The Sun longitudes [rad] at which (13a) holds for a node and an obliquity [rad].
    #[pyfunction(name = "longitudes_from_13a")]
    fn longitudes_from_13a_py(raan: f64, obliquity: f64) -> (f64, f64) {
        let [a, b] = longitudes_from_13a(raan, obliquity);
        (a, b)
    }
    /// Runs many scenarios (JSON texts) in parallel on `threads` threads (0: one per core),
    /// each with every strategy of `strategies`, with the GIL released.
    ///
    /// Returns `(columns, values, index, errors, wall_time, cancelled, text_columns,
    /// texts)`: the column names, an (n_rows, n_columns) float64 array, the input position of
    /// each row (int64), each row's error (None if it succeeded; its values are then NaN where
    /// not computed), each row's wall time [s], whether the sweep stopped early, the names of
    /// the text columns (a closed loop's `reason_code`) and each row's texts. Rows are in
    /// input order and bit-identical for any thread count.
    ///
    /// `time_limit` [s] bounds each scenario's wall time: one that takes longer is a row with
    /// the error. `limit_m` [m] is the limit a closed loop's `held_days` is judged against
    /// (None: the core's default, 50 m).
    ///
    /// About every 50 ms the calling thread calls `progress(done, total)` (if given) and
    /// checks for signals. Ctrl-C, or a `KeyboardInterrupt` raised by `progress`, stops the
    /// sweep promptly (running scenarios stop at their next revolution) and returns the rows
    /// finished so far with `cancelled = True`; any other exception raised by `progress`
    /// stops it too and is re-raised.
    ///
    /// `sampling` is `"grid"` (every sample of `samples_per_rev`) or `"nodes"` (only the
    /// node passages: the same per-period columns, bit for bit, with NaN in the columns that
    /// need every sample; `sailform_core::formation::Sampling`).
    #[pyfunction]
    #[pyo3(signature = (scenarios_json, threads, strategies, progress = None, time_limit = None, limit_m = None, sampling = "grid"))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the sweep's inputs as Python passes them"
    )]
    fn sweep<'py>(
        py: Python<'py>,
        scenarios_json: Vec<String>,
        threads: usize,
        strategies: Vec<String>,
        progress: Option<Py<PyAny>>,
        time_limit: Option<f64>,
        limit_m: Option<f64>,
        sampling: &str,
    ) -> PyResult<SweepOut<'py>> {
        let scenarios = scenarios_from_py(&scenarios_json)?;
        let sampling = match sampling {
            "grid" => sailform_core::formation::Sampling::Grid,
            "nodes" => sailform_core::formation::Sampling::Nodes,
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "sampling = {other:?} is invalid: use \"grid\" or \"nodes\""
                )));
            }
        };
        let opts = SweepOptions {
            threads,
            strategies: strategies_from_py(&strategies)?,
            time_limit,
            limit_m: limit_m.unwrap_or(DEFAULT_LIMIT_M),
            sampling,
        };
        let result = guarded(
            || format!("sweeping {} scenarios", scenarios.len()),
            || run_sweep(py, &scenarios, &opts, progress.as_ref()),
        )?;
        let n_cols = result.columns.len();
        let n_rows = result.rows.len();
        let mut values = Vec::with_capacity(n_rows * n_cols);
        let mut index = Vec::with_capacity(n_rows);
        let mut errors = Vec::with_capacity(n_rows);
        let mut wall = Vec::with_capacity(n_rows);
        let mut texts = Vec::with_capacity(n_rows);
        for row in result.rows {
            values.extend_from_slice(&row.values);
            index.push(row.index as i64);
            errors.push(row.error);
            wall.push(row.wall_time);
            texts.push(row.reason_codes);
        }
        let values = Array2::from_shape_vec((n_rows, n_cols), values).map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("sweep table shape: {e}"))
        })?;
        Ok((
            result.columns,
            values.into_pyarray(py),
            index.into_pyarray(py),
            errors,
            wall.into_pyarray(py),
            result.cancelled,
            result.text_columns,
            texts,
        ))
    }

    /// The unit of a sweep column (`sailform_core::sweep::column_unit`): a design column, a
    /// `<strategy>.<column>`, `wall_time` or a grid axis; "-" when dimensionless or unknown.
    #[pyfunction]
    fn sweep_column_unit(name: &str) -> &'static str {
        sailform_core::sweep::column_unit(name)
    }

    /// The scenarios (JSON texts, last axis fastest) of a grid given as the JSON text of
    /// `{"base": scenario, "axes": [{"field": "deputy.inc_deg", "values": [...]}, ...]}`.
    #[pyfunction]
    fn expand_grid(grid_json: &str) -> PyResult<Vec<String>> {
        guarded(
            || "expanding a grid".into(),
            || {
                let grid = grid_from_json(grid_json)?;
                let scenarios = grid.scenarios().map_err(to_py_err)?;
                Ok(scenarios.iter().map(Scenario::to_json).collect())
            },
        )
    }

    /// A grid from JSON text, its size and parse errors as `ScenarioError`s with the path.
    fn grid_from_json(grid_json: &str) -> PyResult<Grid> {
        sailform_core::scenario::parse_json::<Grid>("grid", grid_json).map_err(to_py_err)
    }

    /// Propagates single satellites from the paper's elements (raan, inc, p, q, k, u), one
    /// row each, under J2 (body mu [m^3/s^2], radius [m], j2) and optionally the paper's
    /// black sail, on for u in [u_on, u_on + pi) of each orbit: `sail = (u_on [rad],
    /// A cos(beta)/m0 [m^2/kg], Sun longitude [rad], obliquity [rad], pressure [N/m^2])`
    /// with a fixed Sun. `form` is "gauss_u" (`end` is an argument of latitude [rad]),
    /// "gauss_t" or "cowell" (`end` is a time [s]); DOP853 at `rtol`, `atol`, restarting at
    /// every sail switch. The rows are split over `threads` threads with the GIL released.
    ///
    /// Returns the final ECI states (n, 6) [m, m/s], the final times [s], the right-hand-side
    /// evaluations and the accepted steps.
    #[pyfunction]
    #[pyo3(signature = (elements, end, form, rtol, atol, mu, radius, j2, sail = None, threads = 1))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Python function's keyword arguments, each documented in the stub"
    )]
    fn propagate<'py>(
        py: Python<'py>,
        elements: Vec<Vec<f64>>,
        end: f64,
        form: &str,
        rtol: f64,
        atol: f64,
        mu: f64,
        radius: f64,
        j2: f64,
        sail: Option<Tuple5>,
        threads: usize,
    ) -> PyResult<PropagateOut<'py>> {
        let form: Form = form
            .parse()
            .map_err(|e: FormError| PyValueError::new_err(e.to_string()))?;
        let body = body_from_py(mu, radius, j2)?;
        let els = elements
            .iter()
            .map(|e| elements_from_py(e))
            .collect::<PyResult<Vec<_>>>()?;
        if !end.is_finite() {
            return Err(PyValueError::new_err(format!("end = {end} must be finite")));
        }
        let settings = sailform_core::integrators::Settings {
            rtol,
            atol,
            dense: false,
            ..Default::default()
        };
        settings
            .validate()
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let sail =
            sail.map(
                |(u_on, area_to_mass, sun_longitude, obliquity, pressure)| HalfOrbitSail {
                    u_on,
                    area_to_mass,
                    sun_longitude,
                    obliquity,
                    pressure,
                },
            );
        let batch = Batch {
            form,
            end,
            settings,
            body,
            sail,
            threads: threads.max(1),
        };
        let ends = guarded(
            || format!("propagating {} orbits", els.len()),
            || {
                py.detach(|| propagate_many(&els, &batch))
                    .map_err(to_py_err)
            },
        )?;
        let n = ends.len();
        let mut states = Vec::with_capacity(6 * n);
        let (mut t, mut evals, mut steps) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for e in ends {
            states.extend_from_slice(&e.state);
            t.push(e.t);
            evals.push(e.n_evals as i64);
            steps.push(e.n_accepted as i64);
        }
        let states = Array2::from_shape_vec((n, 6), states).map_err(|e| {
            pyo3::exceptions::PyRuntimeError::new_err(format!("state table shape: {e}"))
        })?;
        Ok((
            states.into_pyarray(py),
            t.into_pyarray(py),
            evals.into_pyarray(py),
            steps.into_pyarray(py),
        ))
    }

    /// Units of the requirement tables' columns (see `requirement_map`).
    #[pyfunction]
    fn requirement_units() -> Vec<&'static str> {
        MAP_UNITS.to_vec()
    }

    /// The smallest A/m0 that cancels the per-revolution differential J2 drift for a scenario
    /// at t = 0 (its elements taken as mean elements) with a sail of `reflectivity`, as a
    /// dict of the core's `Requirement` (SI, radians; `area_to_mass` [m^2/kg] is NaN,
    /// written null, when infeasible). `tolerance` is the residual allowed on i, a, q, k as a
    /// fraction of the largest weighted target element; `bins` the u-bins per revolution;
    /// `tilts`, `azimuths` and `max_tilt` [rad] the reflective sail's candidate normals (the
    /// planner's: tilts of max_tilt k / tilts from S, k = 1..tilts, in `azimuths` directions).
    #[pyfunction(name = "requirement")]
    #[pyo3(signature = (scenario_json, reflectivity, tolerance = None, bins = None, tilts = None, azimuths = None, max_tilt = None))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Python function's keyword arguments, each documented in the stub"
    )]
    fn requirement_py<'py>(
        py: Python<'py>,
        scenario_json: &str,
        reflectivity: f64,
        tolerance: Option<f64>,
        bins: Option<usize>,
        tilts: Option<usize>,
        azimuths: Option<usize>,
        max_tilt: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let scenario = Scenario::from_json_str(scenario_json).map_err(to_py_err)?;
        let settings = requirement_settings(tolerance, bins, tilts, azimuths, max_tilt);
        let r = interruptible(py, "computing a requirement", |_| {
            maps::requirement_for_scenario(&scenario, reflectivity, &settings)
        })?
        .map_err(to_py_err)?;
        to_py(py, &r)
    }

    /// The requirement over dawn-dusk Sun-synchronous formations: for every day of the year
    /// `days` of `year` (the analytic Sun; the node at RA_sun + 90 deg), radius `radii` [m],
    /// inclination difference `dincs` [rad] and sail reflectivity `reflectivities`, one LP
    /// each, in parallel on `threads` threads (0: one per core) with the GIL released.
    /// `shadow` is "none", "cylindrical" or "conical"; `pressure` [N/m^2] at 1 AU.
    ///
    /// Returns `(columns, values)`: the column names and an (n_rows, n_columns) float64
    /// array, one row per (day, radius, dinc, reflectivity), the last varying fastest.
    #[pyfunction]
    #[pyo3(signature = (days, radii, dincs, reflectivities, year = 2026, shadow = "cylindrical", pressure = SOLAR_PRESSURE, tolerance = None, bins = None, tilts = None, azimuths = None, max_tilt = None, threads = 0))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Python function's keyword arguments, each documented in the stub"
    )]
    fn requirement_map<'py>(
        py: Python<'py>,
        days: Vec<f64>,
        radii: Vec<f64>,
        dincs: Vec<f64>,
        reflectivities: Vec<f64>,
        year: i32,
        shadow: &str,
        pressure: f64,
        tolerance: Option<f64>,
        bins: Option<usize>,
        tilts: Option<usize>,
        azimuths: Option<usize>,
        max_tilt: Option<f64>,
        threads: usize,
    ) -> PyResult<TableOut<'py>> {
        if !(pressure.is_finite() && pressure > 0.0) {
            return Err(PyValueError::new_err(format!(
                "pressure = {pressure} is invalid: must be finite and > 0 N/m^2"
            )));
        }
        let spec = MapSpec {
            body: Body::EARTH,
            year,
            days,
            radii,
            dincs,
            reflectivities,
            pressure,
            shadow: shadow_from_py(shadow)?,
            settings: requirement_settings(tolerance, bins, tilts, azimuths, max_tilt),
            threads,
        };
        let t = interruptible(py, "computing a requirement map", |cancel| {
            maps::map_cancellable(&spec, cancel)
        })?
        .map_err(to_py_err)?;
        table_to_py(py, t)
    }

    /// The requirement of a scenario's formation (at t = 0, elements taken as mean elements)
    /// with a fixed Sun at each angle of `angles` [rad] from the deputy's orbit normal, tilted
    /// towards the in-plane direction at `azimuth` [rad] from the node (azimuth 0: the
    /// in-plane Sun component along the node line), for each reflectivity: `(columns,
    /// values)` as `requirement_map`, angle slowest.
    #[pyfunction]
    #[pyo3(signature = (scenario_json, angles, azimuth, reflectivities, tolerance = None, bins = None, tilts = None, azimuths = None, max_tilt = None, threads = 0))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Python function's keyword arguments, each documented in the stub"
    )]
    fn requirement_curve<'py>(
        py: Python<'py>,
        scenario_json: &str,
        angles: Vec<f64>,
        azimuth: f64,
        reflectivities: Vec<f64>,
        tolerance: Option<f64>,
        bins: Option<usize>,
        tilts: Option<usize>,
        azimuths: Option<usize>,
        max_tilt: Option<f64>,
        threads: usize,
    ) -> PyResult<TableOut<'py>> {
        let scenario = Scenario::from_json_str(scenario_json).map_err(to_py_err)?;
        let settings = requirement_settings(tolerance, bins, tilts, azimuths, max_tilt);
        let t = interruptible(py, "computing a Sun-angle curve", |cancel| {
            let base = maps::scenario_input(&scenario, 0.0)?;
            maps::sun_angle_curve_cancellable(
                &base,
                &angles,
                azimuth,
                &reflectivities,
                &settings,
                threads,
                cancel,
            )
        })?
        .map_err(to_py_err)?;
        table_to_py(py, t)
    }

    /// The requirement of every scenario of a sweep grid (JSON text, as `expand_grid`) for
    /// each reflectivity: `(columns, values)` as `requirement_map`, scenario slowest.
    #[pyfunction]
    #[pyo3(signature = (grid_json, reflectivities, tolerance = None, bins = None, tilts = None, azimuths = None, max_tilt = None, threads = 0))]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Python function's keyword arguments, each documented in the stub"
    )]
    fn requirement_grid<'py>(
        py: Python<'py>,
        grid_json: &str,
        reflectivities: Vec<f64>,
        tolerance: Option<f64>,
        bins: Option<usize>,
        tilts: Option<usize>,
        azimuths: Option<usize>,
        max_tilt: Option<f64>,
        threads: usize,
    ) -> PyResult<TableOut<'py>> {
        let grid = grid_from_json(grid_json)?;
        let settings = requirement_settings(tolerance, bins, tilts, azimuths, max_tilt);
        let t = interruptible(py, "computing a requirement grid", |cancel| {
            maps::grid_cancellable(&grid, &reflectivities, &settings, threads, cancel)
        })?
        .map_err(to_py_err)?;
        table_to_py(py, t)
    }
}
