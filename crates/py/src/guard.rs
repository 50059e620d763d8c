//! The last line of defence at the binding boundary: no Rust panic reaches Python as a
//! `PanicException` (a `BaseException` that `except Exception` misses), and long native work
//! honours Ctrl-C.
//!
//! - [`guarded`] runs a closure under `catch_unwind` and turns a panic into an
//!   [`InternalError`](crate::error::InternalError) naming what was being done (the scenario).
//! - [`interruptible`] runs cancellable work on a scoped thread while the calling thread,
//!   detached from Python, checks for signals every [`POLL`]; a pending signal sets the
//!   work's cancel flag and its exception is raised once the work has stopped.
//! - [`install_panic_hook`] replaces the default hook, which would print a multi-line report
//!   on stderr, by one that keeps the panic's location for the error message.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

use crate::error::InternalError;

/// How often [`interruptible`] checks for signals.
pub const POLL: Duration = Duration::from_millis(50);

/// Where the last panic happened (set by the hook of [`install_panic_hook`]).
static LAST_PANIC: Mutex<Option<String>> = Mutex::new(None);

/// Installs a panic hook that records the location instead of printing to stderr.
pub fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let at = info
            .location()
            .map(|l| format!("{}:{}", l.file(), l.line()))
            .unwrap_or_default();
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = Some(at);
        }
    }));
}

/// The exception for a caught panic while doing `what`.
pub fn internal_error(what: &str, payload: Box<dyn Any + Send>) -> PyErr {
    let msg = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    let at = LAST_PANIC
        .lock()
        .ok()
        .and_then(|mut l| l.take())
        .unwrap_or_default();
    let msg = msg.replace('\n', " ");
    InternalError::new_err(format!(
        "internal error in sailform-core while {what}: {msg} (at {at}; please report this input)"
    ))
}

/// Runs `f`, turning a panic into an [`InternalError`] naming `what`.
///
/// # Errors
/// `f`'s error, or the [`InternalError`].
pub fn guarded<T>(what: impl FnOnce() -> String, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(internal_error(&what(), payload)),
    }
}

/// Runs `work(cancel)` on a scoped thread with the GIL released, checking for signals every
/// [`POLL`] on the calling thread. A pending signal's exception (`KeyboardInterrupt` for
/// Ctrl-C) sets `cancel` and is raised once `work` has returned; a panic in `work` is an
/// [`InternalError`] naming `what`.
///
/// # Errors
/// The signal's exception or the [`InternalError`].
pub fn interruptible<T, W>(py: Python<'_>, what: &str, work: W) -> PyResult<T>
where
    T: Send,
    W: FnOnce(&AtomicBool) -> T + Send,
{
    let cancel = AtomicBool::new(false);
    let mut stashed: Option<PyErr> = None;
    let outcome = py.detach(|| {
        std::thread::scope(|scope| {
            let (tx, rx) = mpsc::channel::<()>();
            let cancel = &cancel;
            let worker = scope.spawn(move || {
                let result = catch_unwind(AssertUnwindSafe(|| work(cancel)));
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
                    if let Err(e) = py.check_signals() {
                        stashed = Some(e);
                        cancel.store(true, Ordering::Relaxed);
                    }
                });
            }
            worker.join()
        })
    });
    if let Some(e) = stashed {
        return Err(e);
    }
    match outcome {
        Ok(Ok(value)) => Ok(value),
        Ok(Err(payload)) | Err(payload) => Err(internal_error(what, payload)),
    }
}
