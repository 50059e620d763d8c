//! Conversions between Python values and core types. Shapes are checked here and reported as
//! `ValueError`s naming the expected shape; values are checked by the core.

use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use sailform_core::body::Body;
use sailform_core::elements::{KeplerElements, OrbitElements, State};
use sailform_core::formation::{COLUMNS, Trajectory};

use crate::error::to_py_err;

fn fixed<const N: usize>(what: &str, expected: &str, v: &[f64]) -> PyResult<[f64; N]> {
    <[f64; N]>::try_from(v).map_err(|_| {
        PyValueError::new_err(format!(
            "{what} must have {N} components ({expected}), got {}",
            v.len()
        ))
    })
}

/// The paper's elements (Omega [rad], i [rad], p [m], q, k, u [rad]), checked.
pub fn elements_from_py(v: &[f64]) -> PyResult<OrbitElements> {
    let [raan, inc, p, q, k, u] = fixed::<6>(
        "orbit elements",
        "raan [rad], inc [rad], p [m], q, k, u [rad]",
        v,
    )?;
    OrbitElements::new(raan, inc, p, q, k, u).map_err(to_py_err)
}

/// Classical elements (a [m], e, i [rad], Omega [rad], omega [rad], nu [rad]), checked.
pub fn kepler_from_py(v: &[f64]) -> PyResult<KeplerElements> {
    let [a, e, inc, raan, argp, true_anomaly] = fixed::<6>(
        "Kepler elements",
        "a [m], e, inc [rad], raan [rad], argp [rad], true_anomaly [rad]",
        v,
    )?;
    let kep = KeplerElements {
        a,
        e,
        inc,
        raan,
        argp,
        true_anomaly,
    };
    kep.validate().map_err(to_py_err)?;
    Ok(kep)
}

/// A Cartesian ECI state (x, y, z [m], vx, vy, vz [m/s]); values are checked by the core.
pub fn state_from_py(v: &[f64]) -> PyResult<State> {
    let s = fixed::<6>("state", "x, y, z [m], vx, vy, vz [m/s]", v)?;
    Ok(State::from_column_slice(&s))
}

/// A 3-vector, e.g. a Sun direction.
pub fn vector3_from_py(what: &str, v: &[f64]) -> PyResult<Vector3<f64>> {
    let [x, y, z] = fixed::<3>(what, "x, y, z", v)?;
    Ok(Vector3::new(x, y, z))
}

/// A central body from its constants, checked.
pub fn body_from_py(mu: f64, radius: f64, j2: f64) -> PyResult<Body> {
    Body::new(mu, radius, j2).map_err(to_py_err)
}

/// Checks a gravitational parameter mu [m³/s²] as [`Body::new`] does (finite and > 0).
pub fn check_mu(mu: f64) -> PyResult<()> {
    body_from_py(mu, Body::EARTH.radius, Body::EARTH.j2).map(drop)
}

/// Elements as a Python tuple in the order of [`elements_from_py`].
pub fn elements_to_py(el: &OrbitElements) -> (f64, f64, f64, f64, f64, f64) {
    (el.raan, el.inc, el.p, el.q, el.k, el.u)
}

/// Kepler elements as a Python tuple in the order of [`kepler_from_py`].
pub fn kepler_to_py(k: &KeplerElements) -> (f64, f64, f64, f64, f64, f64) {
    (k.a, k.e, k.inc, k.raan, k.argp, k.true_anomaly)
}

/// A trajectory as an (n_rows, COLUMNS.len()) float64 array; the buffer is moved, not copied.
pub fn trajectory_to_py<'py>(
    py: Python<'py>,
    traj: Trajectory,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let array = Array2::from_shape_vec((traj.n_rows, COLUMNS.len()), traj.data)
        .map_err(|e| PyRuntimeError::new_err(format!("trajectory buffer has a bad shape: {e}")))?;
    Ok(array.into_pyarray(py))
}
