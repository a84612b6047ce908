//! Ctrl-C in long Rust calls. They run with the interpreter released (so that other Python
//! threads keep running) and poll a hook every `biped_sim::interrupt::POLL_TICKS` ticks; the
//! hook re-attaches to the interpreter and runs its signal handlers. If one raises (Ctrl-C's
//! `KeyboardInterrupt`, or any handler's exception), the call stops with
//! `biped_sim::Error::Interrupted` and that exception is raised in its place.

use biped_sim::Interrupt;
use pyo3::prelude::*;

use crate::errors::py_err;

/// Runs `work` with the interpreter released and a signal-checking interrupt hook; returns its
/// result, with an interrupt turned into the exception the signal handler raised.
pub(crate) fn detach_interruptible<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&mut Interrupt<'_>) -> biped_sim::Result<T> + Send,
{
    let mut pending: Option<PyErr> = None;
    let result = py.detach(|| {
        let mut hook = || match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(err) => {
                pending = Some(err);
                true
            }
        };
        work(&mut hook)
    });
    match (result, pending) {
        (Err(biped_sim::Error::Interrupted), Some(err)) => Err(err),
        (result, _) => result.map_err(py_err),
    }
}
