//! The GIL-free driver behind `_native.sweep`: plain functions that
//! the `#[pyfunction]` wrappers in `lib.rs` call.
//!
//! - [`run_sweep`] runs the core's [`sweep`] on a scoped thread while the calling thread,
//!   detached from Python, wakes every [`POLL`] to report progress and check for signals.
//!   Ctrl-C (or any exception in the progress callback) sets the core's `cancel` flag; the
//!   rows finished so far are kept.
//!
//! The batch propagator behind `_native.propagate` is the core's
//! [`sailform_core::dynamics::batch::propagate_many`].

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError};
use pyo3::prelude::*;
use sailform_core::scenario::Scenario;
use sailform_core::sweep::{SweepOptions, SweepResult, SweepStrategy, UnknownStrategy, sweep};

use crate::error::to_py_err;

/// How often the calling thread reports progress and checks for signals during a sweep.
pub const POLL: Duration = Duration::from_millis(50);

/// Strategy labels as the core's sweep strategies; each may appear once.
pub fn strategies_from_py(labels: &[String]) -> PyResult<Vec<SweepStrategy>> {
    let mut out = Vec::with_capacity(labels.len());
    for (k, label) in labels.iter().enumerate() {
        let s: SweepStrategy = label
            .parse()
            .map_err(|e: UnknownStrategy| crate::error::ScenarioError::new_err(e.to_string()))?;
        if labels[..k].contains(label) {
            return Err(crate::error::ScenarioError::new_err(format!(
                "sweep strategy {label:?} is repeated: each strategy may appear once"
            )));
        }
        out.push(s);
    }
    if out.is_empty() {
        return Err(crate::error::ScenarioError::new_err(
            "sweep strategies are empty: name at least one of \"no_sail\", \"kept\", \
             \"retargeted\", \"maintain\", \"maintain_black\", \"maintain_reflective\"",
        ));
    }
    Ok(out)
}

/// Scenario JSON texts as core scenarios; a bad one is a `ScenarioError` naming its position.
pub fn scenarios_from_py(texts: &[String]) -> PyResult<Vec<Scenario>> {
    texts
        .iter()
        .enumerate()
        .map(|(i, text)| {
            Scenario::from_json_str(text).map_err(|e| {
                crate::error::ScenarioError::new_err(format!("scenarios_json[{i}]: {e}"))
            })
        })
        .collect()
}

/// Runs the core sweep with the GIL released, reporting `progress(done, total)` about every
/// [`POLL`] and once at the end. Returns the result (partial and `cancelled` after Ctrl-C or
/// a `KeyboardInterrupt` from `progress`); any other exception from `progress` cancels the
/// sweep and is raised once the running scenarios have stopped.
pub fn run_sweep(
    py: Python<'_>,
    scenarios: &[Scenario],
    opts: &SweepOptions,
    progress: Option<&Py<PyAny>>,
) -> PyResult<SweepResult> {
    let done = AtomicUsize::new(0);
    let cancel = AtomicBool::new(false);
    let total = scenarios.len();
    let mut stashed: Option<PyErr> = None;
    let report = |py: Python<'_>, n: usize| -> PyResult<()> {
        py.check_signals()?;
        match progress {
            Some(cb) => cb.call1(py, (n, total)).map(drop),
            None => Ok(()),
        }
    };
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel::<()>();
            let (done, cancel) = (&done, &cancel);
            let worker = scope.spawn(move || {
                let result = sweep(scenarios, opts, done, cancel);
                // The receiver may be gone only if the loop below ended, which it does not
                // before this message or the sender's drop.
                let _ = tx.send(());
                result
            });
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(()) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
                    Err(mpsc::RecvTimeoutError::Timeout) => {}
                }
                if cancel.load(Ordering::Relaxed) {
                    continue;
                }
                Python::attach(|py| {
                    if let Err(e) = report(py, done.load(Ordering::Relaxed)) {
                        stashed = Some(e);
                        cancel.store(true, Ordering::Relaxed);
                    }
                });
            }
            worker.join()
        })
    });
    let result = match outcome {
        Ok(Ok(result)) => result,
        Ok(Err(e)) => return Err(to_py_err(e)),
        Err(_) => {
            return Err(PyRuntimeError::new_err(
                "a sweep thread panicked (a bug in sailform-core: please report the scenario)",
            ));
        }
    };
    if stashed.is_none() && !result.cancelled {
        // The final report makes a bar reach 100%; a Ctrl-C now changes nothing, as every
        // row is done.
        if let Err(e) = report(py, result.rows.len()) {
            stashed = Some(e);
        }
    }
    match stashed {
        Some(e) if !e.is_instance_of::<PyKeyboardInterrupt>(py) => Err(e),
        _ => Ok(result),
    }
}
