//! Bindings for `biped_sim::minjerk`: `MinJerk` and `detect_via_points`.

use biped_sim::minjerk::{detect_via_points as detect, MinJerk as CoreMinJerk};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyFloat;

use crate::convert::to_array;
use crate::convert::{derivative_order, Real};
use crate::errors::{invalid, py_err};

/// Via-points as two float arrays: `(times or phases, values)`.
pub(crate) type ViaArrays<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// A minimum-jerk trajectory through via-points: the piecewise quintic that minimises the
/// jerk integral, continuous up to the 4th derivative at interior via-points.
///
/// ``MinJerk(times, values, *, period=None)``: ``times`` strictly increasing (any unit, e.g.
/// s or rad of phase), ``values`` the via-point values. ``period=None`` is rest-to-rest (zero
/// velocity and acceleration at the first and last via-point; the end values hold outside);
/// a float makes it periodic with that period (all times within one period).
///
/// Call it as ``traj(t, deriv=0)`` on a float (returns a float) or an array (returns an array
/// of the same shape): ``deriv`` 0 position, 1 velocity, 2 acceleration, 3 jerk (up to 5),
/// in value units per time unit to the power ``deriv``.
#[pyclass(module = "pmrl._core", frozen)]
pub(crate) struct MinJerk {
    pub(crate) inner: CoreMinJerk,
}

#[pymethods]
impl MinJerk {
    #[new]
    #[pyo3(signature = (times, values, *, period=None))]
    fn new(
        py: Python<'_>,
        times: &Bound<'_, PyAny>,
        values: &Bound<'_, PyAny>,
        period: Option<Real>,
    ) -> PyResult<Self> {
        let period = period.map(|v| v.0);
        let times = vector(py, times, "times")?;
        let values = vector(py, values, "values")?;
        let inner = match period {
            Some(period) => CoreMinJerk::periodic(&times, &values, period),
            None => CoreMinJerk::rest_to_rest(&times, &values),
        }
        .map_err(py_err)?;
        Ok(Self { inner })
    }

    #[pyo3(signature = (t, deriv=None))]
    fn __call__<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        deriv: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let deriv = derivative_order(deriv)?;
        evaluate(py, t, |time| self.inner.derivative(time, deriv))
    }

    /// Via-point times, as given.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.times())
    }

    /// Via-point values, as given.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.inner.values())
    }

    /// The period, or None for rest-to-rest.
    #[getter]
    fn period(&self) -> Option<f64> {
        self.inner.period()
    }

    /// The jerk integral ∫ (d³x/dt³)² dt over the via-point span (one period if periodic),
    /// in value² per time⁵: the cost the trajectory minimises.
    fn jerk_integral(&self) -> f64 {
        self.inner.jerk_integral()
    }

    fn __repr__(&self) -> String {
        let boundary = match self.inner.period() {
            Some(period) => format!("period={period}"),
            None => "rest-to-rest".to_owned(),
        };
        format!(
            "MinJerk({} via-points, {boundary})",
            self.inner.times().len()
        )
    }
}

/// Evaluates `f` at a scalar (returning a float) or at every element of an array-like
/// (returning an array of the same shape).
pub(crate) fn evaluate<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    f: impl Fn(f64) -> f64,
) -> PyResult<Bound<'py, PyAny>> {
    if let Ok(scalar) = t.extract::<f64>() {
        if !scalar.is_finite() {
            return Err(invalid("t", scalar, "finite values (no NaN or inf)"));
        }
        return Ok(PyFloat::new(py, f(scalar)).into_any());
    }
    let array = to_array(py, t, "t")?;
    let out: Vec<f64> = array.data.iter().map(|&x| f(x)).collect();
    Ok(PyArray1::from_vec(py, out).reshape(array.shape)?.into_any())
}

/// A one-dimensional float64 vector from an array-like, named `name` in errors.
pub(crate) fn vector(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let array = to_array(py, obj, name)?;
    if array.shape.len() != 1 {
        return Err(invalid(
            name,
            format!("an array of shape {:?}", array.shape),
            "a one-dimensional sequence",
        ));
    }
    Ok(array.data)
}

/// Detects via-points on samples ``(t, y)`` greedily (Wada & Kawato): start from the first
/// and last sample (rest-to-rest, ``period=None``) or the first sample (periodic, all samples
/// within one ``period``), then repeatedly add the sample of largest error of the
/// minimum-jerk fit until every sample is within ``tol`` (in the unit of ``y``).
/// Deterministic. Returns ``(times, values)`` of the via-points, which are samples.
#[pyfunction]
#[pyo3(signature = (t, y, *, tol, period=None))]
fn detect_via_points<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    tol: Real,
    period: Option<Real>,
) -> PyResult<ViaArrays<'py>> {
    let tol = tol.0;
    let period = period.map(|v| v.0);
    let t = vector(py, t, "t")?;
    let y = vector(py, y, "y")?;
    let via = py.detach(|| detect(&t, &y, tol, period)).map_err(py_err)?;
    Ok((
        PyArray1::from_vec(py, via.times),
        PyArray1::from_vec(py, via.values),
    ))
}

/// Adds `MinJerk` and `detect_via_points` to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<MinJerk>()?;
    m.add_function(wrap_pyfunction!(detect_via_points, m)?)?;
    Ok(())
}
