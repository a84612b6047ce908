//! Bindings for `biped_sim::pattern`: `NominalPattern`.

use biped_sim::minjerk::ViaPoints;
use biped_sim::oscillator::check_phase;
use biped_sim::pattern::{
    CsvOptions, NominalPattern as CorePattern, DEFAULT_DETECTION_TOLERANCE_RAD,
};
use biped_sim::JointKind;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use crate::convert::to_array;
use crate::convert::{derivative_order, index, Real};
use crate::errors::{invalid, py_err};
use crate::minjerk::{vector, MinJerk, ViaArrays};

/// The nominal walking pattern: periodic minimum-jerk hip and knee trajectories (rad) over
/// the leg phase ψ ∈ [0, 2π) (ψ = 0 at that leg's touchdown), through via-points detected on
/// an observed gait, and the via-points an action moves (``selected``). The left leg follows
/// it at the gait phase φ, the right leg at φ + π.
///
/// Build it with ``NominalPattern.human()``, ``from_csv`` or ``from_samples``.
#[pyclass(module = "pmrl._core", frozen)]
pub(crate) struct NominalPattern {
    pub(crate) inner: CorePattern,
}

/// Parses a joint name: "hip" or "knee".
pub(crate) fn joint_kind(name: &str, argument: &str) -> PyResult<JointKind> {
    match name {
        "hip" => Ok(JointKind::Hip),
        "knee" => Ok(JointKind::Knee),
        other => Err(invalid(
            argument,
            format!("{other:?}"),
            "\"hip\" or \"knee\"",
        )),
    }
}

fn via_arrays<'py>(py: Python<'py>, via: &ViaPoints) -> ViaArrays<'py> {
    (
        PyArray1::from_slice(py, &via.times),
        PyArray1::from_slice(py, &via.values),
    )
}

#[pymethods]
impl NominalPattern {
    /// The bundled human gait (UCI dataset 760, Helwig, Shorter et al., CC BY 4.0), angles
    /// scaled by ``scale`` (paper: 0.7), via-points detected within ``tolerance`` rad
    /// (default 1°), default selection.
    #[staticmethod]
    #[pyo3(signature = (scale=Real(biped_sim::pattern::HUMAN_AMPLITUDE_SCALE), *, tolerance=Real(DEFAULT_DETECTION_TOLERANCE_RAD)))]
    fn human(py: Python<'_>, scale: Real, tolerance: Real) -> PyResult<Self> {
        let (scale, tolerance) = (scale.0, tolerance.0);
        let options = CsvOptions {
            tolerance_rad: tolerance,
            ..CsvOptions::human(scale)
        };
        let inner = py
            .detach(|| CorePattern::from_csv_str(biped_sim::pattern::HUMAN_GAIT_CSV, &options))
            .map_err(py_err)?;
        Ok(Self { inner })
    }

    /// A pattern from a CSV file: ``#`` comment lines, a header, the first column the progress
    /// through one cycle (phase, % or time; the last row closes the cycle and is not a sample),
    /// angle columns ``hip_column`` and ``knee_column`` in degrees (``degrees=True``) or rad,
    /// multiplied by ``scale``; via-points detected within ``tolerance`` rad.
    #[staticmethod]
    #[pyo3(signature = (path, *, hip_column="hip_mean", knee_column="knee_mean", degrees=true, scale=Real(1.0), tolerance=Real(DEFAULT_DETECTION_TOLERANCE_RAD)), text_signature = "(path, *, hip_column='hip_mean', knee_column='knee_mean', degrees=True, scale=1.0, tolerance=...)")]
    fn from_csv(
        py: Python<'_>,
        path: std::path::PathBuf,
        hip_column: &str,
        knee_column: &str,
        degrees: bool,
        scale: Real,
        tolerance: Real,
    ) -> PyResult<Self> {
        let scale = scale.0;
        let tolerance = tolerance.0;
        let text = std::fs::read_to_string(&path).map_err(|err| {
            invalid(
                "path",
                path.display(),
                &format!("a readable CSV file ({err})"),
            )
        })?;
        let options = CsvOptions {
            hip_column: hip_column.to_owned(),
            knee_column: knee_column.to_owned(),
            degrees,
            scale,
            tolerance_rad: tolerance,
        };
        let inner = py
            .detach(|| CorePattern::from_csv_str(&text, &options))
            .map_err(py_err)?;
        Ok(Self { inner })
    }

    /// A pattern from one cycle of samples: ``phases`` (rad, strictly increasing in [0, 2π)),
    /// ``hip`` and ``knee`` angles (rad); via-points detected within ``tolerance`` rad.
    #[staticmethod]
    #[pyo3(signature = (phases, hip, knee, *, tolerance=Real(DEFAULT_DETECTION_TOLERANCE_RAD)))]
    fn from_samples(
        py: Python<'_>,
        phases: &Bound<'_, PyAny>,
        hip: &Bound<'_, PyAny>,
        knee: &Bound<'_, PyAny>,
        tolerance: Real,
    ) -> PyResult<Self> {
        let tolerance = tolerance.0;
        let phases = vector(py, phases, "phases")?;
        let hip = vector(py, hip, "hip")?;
        let knee = vector(py, knee, "knee")?;
        let inner = py
            .detach(|| CorePattern::from_samples(&phases, &hip, &knee, tolerance))
            .map_err(py_err)?;
        Ok(Self { inner })
    }

    /// The same pattern modulating other via-points: indices into ``via_points("hip")`` and
    /// ``via_points("knee")``, each in the swing window ψ ∈ (3π/2, 5π/2) (mod 2π).
    fn with_selection(
        &self,
        hip: Vec<Bound<'_, PyAny>>,
        knee: Vec<Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let indices = |values: Vec<Bound<'_, PyAny>>, name: &str| -> PyResult<Vec<usize>> {
            values
                .iter()
                .map(|v| index(v, name, u64::from(u32::MAX)).map(|i| i as usize))
                .collect()
        };
        let (hip, knee) = (indices(hip, "hip")?, indices(knee, "knee")?);
        let inner = self
            .inner
            .clone()
            .with_selection(&hip, &knee)
            .map_err(py_err)?;
        Ok(Self { inner })
    }

    /// The hip trajectory as a periodic ``MinJerk`` over leg phase (rad → rad).
    #[getter]
    fn hip(&self) -> MinJerk {
        MinJerk {
            inner: self.inner.joint(JointKind::Hip).trajectory().clone(),
        }
    }

    /// The knee trajectory as a periodic ``MinJerk`` over leg phase (rad → rad).
    #[getter]
    fn knee(&self) -> MinJerk {
        MinJerk {
            inner: self.inner.joint(JointKind::Knee).trajectory().clone(),
        }
    }

    /// Via-points of ``joint`` ("hip" or "knee"): ``(phases, angles)`` in rad.
    fn via_points<'py>(&self, py: Python<'py>, joint: &str) -> PyResult<ViaArrays<'py>> {
        let kind = joint_kind(joint, "joint")?;
        Ok(via_arrays(py, self.inner.joint(kind).via_points()))
    }

    /// Indices of the via-points of ``joint`` that an action moves.
    fn selected(&self, joint: &str) -> PyResult<Vec<usize>> {
        let kind = joint_kind(joint, "joint")?;
        Ok(self.inner.joint(kind).selected().to_vec())
    }

    /// Via-points of ``joint`` with the selected ones shifted by ``offset`` rad (eq. 1-2).
    fn modulated_via_points<'py>(
        &self,
        py: Python<'py>,
        joint: &str,
        offset: Real,
    ) -> PyResult<ViaArrays<'py>> {
        let offset = offset.0;
        let kind = joint_kind(joint, "joint")?;
        if !offset.is_finite() {
            return Err(invalid("offset", offset, "a finite offset in rad"));
        }
        Ok(via_arrays(
            py,
            &self.inner.modulated_via_points(kind, offset),
        ))
    }

    /// Nominal desired angles ``[hip_L, knee_L, hip_R, knee_R]`` (rad) at gait phase ``phase``
    /// (rad in [0, 2π), scalar or array → shape (4,) or (..., 4)); ``deriv`` > 0 gives phase
    /// derivatives (rad per rad^deriv).
    #[pyo3(signature = (phase, deriv=None), text_signature = "(self, phase, deriv=0)")]
    fn desired<'py>(
        &self,
        py: Python<'py>,
        phase: &Bound<'py, PyAny>,
        deriv: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let deriv = derivative_order(deriv)?;
        desired_array(py, phase, |p| self.inner.desired(p, deriv))
    }
}

/// Evaluates the four-joint function `f` at a phase (shape (4,)) or an array of phases
/// (shape (..., 4)), each phase checked to lie in [0, 2π).
pub(crate) fn desired_array<'py>(
    py: Python<'py>,
    phase: &Bound<'py, PyAny>,
    f: impl Fn(f64) -> [f64; 4],
) -> PyResult<Bound<'py, PyAny>> {
    let array = to_array(py, phase, "phase")?;
    for &phase in &array.data {
        check_phase(phase).map_err(py_err)?;
    }
    let rows: Vec<f64> = array.data.iter().flat_map(|&p| f(p)).collect();
    let mut shape = array.shape.clone();
    shape.push(4);
    let out = PyArray1::from_vec(py, rows).reshape(shape)?;
    Ok(out.into_any())
}

/// Adds `NominalPattern` to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<NominalPattern>()?;
    Ok(())
}
