//! Keyword arguments renamed to the walker keys' names (one name per quantity across Rust,
//! Python and TOML): an old name raises a ValueError naming the new one instead of Python's
//! bare "unexpected keyword argument".

use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Refuses every keyword of `extra` (the `**kwargs` a signature catches): a ValueError naming
/// the new name of a renamed one (`renamed`: `(old, new)` pairs), else a TypeError as Python's.
pub(crate) fn refuse(
    function: &str,
    renamed: &[(&str, &str)],
    extra: Option<&Bound<'_, PyDict>>,
) -> PyResult<()> {
    let Some((key, _)) = extra.and_then(|kwargs| kwargs.iter().next()) else {
        return Ok(());
    };
    let key = key.str()?.to_string();
    match renamed.iter().find(|(old, _)| *old == key) {
        Some((old, new)) => Err(PyValueError::new_err(format!(
            "{function} argument '{old}' was renamed to '{new}' (the walker key's name)"
        ))),
        None => Err(PyTypeError::new_err(format!(
            "{function}() got an unexpected keyword argument '{key}'"
        ))),
    }
}
