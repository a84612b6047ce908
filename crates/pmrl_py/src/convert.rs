//! Conversion of Python inputs into validated Rust values.
//!
//! Every numeric input accepts anything numpy converts to float64 (lists, tuples, scalars,
//! arrays of any dtype). Values are checked for shape and finiteness here, at the boundary, so
//! that NaN and inf never reach the core crates.

use numpy::{PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use crate::errors::invalid;

/// A dense float64 array copied out of Python, row-major.
pub(crate) struct Array {
    /// The values, row-major.
    pub data: Vec<f64>,
    /// The shape, as numpy reports it.
    pub shape: Vec<usize>,
}

/// Converts `obj` to a float64 array (through `numpy.asarray` unless it already is one),
/// rejecting NaN and inf with a `ValueError` that names `name`.
pub(crate) fn to_array(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Array> {
    let array = match obj.extract::<PyReadonlyArrayDyn<'_, f64>>() {
        Ok(array) => array,
        Err(_) => {
            let converted = asarray_float64(py)?.call1((obj,)).map_err(|err| {
                invalid(
                    name,
                    err,
                    "a number or an array-like convertible to float64",
                )
            })?;
            converted.extract::<PyReadonlyArrayDyn<'_, f64>>()?
        }
    };
    let shape = array.shape().to_vec();
    let data: Vec<f64> = array.as_array().iter().copied().collect();
    if let Some(bad) = data.iter().find(|v| !v.is_finite()) {
        return Err(invalid(name, bad, "finite values (no NaN or inf)"));
    }
    Ok(Array { data, shape })
}

/// `functools.partial(numpy.asarray, dtype=numpy.float64)`, looked up once per interpreter.
fn asarray_float64(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    ASARRAY
        .get_or_try_init(py, || -> PyResult<Py<PyAny>> {
            let numpy = py.import("numpy")?;
            let partial = py.import("functools")?.getattr("partial")?;
            let kwargs = pyo3::types::PyDict::new(py);
            kwargs.set_item("dtype", numpy.getattr("float64")?)?;
            Ok(partial
                .call((numpy.getattr("asarray")?,), Some(&kwargs))?
                .unbind())
        })
        .map(|f| f.bind(py))
}
