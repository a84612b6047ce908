//! The one place where core-crate errors become Python exceptions.
//!
//! Invalid input becomes `ValueError` (the message names the argument, the value and what was
//! expected); a failure of a computation that was given valid input becomes `RuntimeError`.

use pyo3::exceptions::PyValueError;
use pyo3::PyErr;

/// Converts a `biped_sim` error into the matching Python exception.
#[allow(dead_code)] // used as soon as the first biped_sim binding lands
pub(crate) fn sim_error(err: biped_sim::Error) -> PyErr {
    match err {
        biped_sim::Error::InvalidParameter { .. } => PyValueError::new_err(err.to_string()),
        other => pyo3::exceptions::PyRuntimeError::new_err(other.to_string()),
    }
}

/// Converts an `rfwr` error into the matching Python exception: invalid input and unreadable
/// model bytes become `ValueError`, a failed file operation `OSError`.
pub(crate) fn rfwr_error(err: ::rfwr::Error) -> PyErr {
    match err {
        ::rfwr::Error::InvalidParameter { .. }
        | ::rfwr::Error::Format { .. }
        | ::rfwr::Error::UnsupportedVersion { .. } => PyValueError::new_err(err.to_string()),
        ::rfwr::Error::Io { .. } => pyo3::exceptions::PyOSError::new_err(err.to_string()),
        other => pyo3::exceptions::PyRuntimeError::new_err(other.to_string()),
    }
}

/// Builds a `ValueError` in the project's message format for a value rejected at the boundary.
pub(crate) fn invalid(name: &str, value: impl std::fmt::Display, expected: &str) -> PyErr {
    PyValueError::new_err(format!("invalid {name}: got {value}, expected {expected}"))
}
