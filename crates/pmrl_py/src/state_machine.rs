//! Bindings for `biped_sim::state_machine::StateMachineController`, per tick like the
//! `WalkingController` binding: the controller that walks a robot's first steps (§IV) in the
//! hardware walker, the same Rust code the simulated walker runs.

use std::collections::HashMap;

use biped_sim::state_machine::{StateMachineController as CoreMachine, StateMachineParams};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controller::{leg, leg_name, sensor_reading, to_numpy};
use crate::convert::{settings_dict, Real};
use crate::errors::{invalid, py_err};

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<StateMachineController>()
}

/// The state-machine walking controller (the paper's §IV start): per leg stance → swing →
/// extend, switched on the swing hip angle and the swing foot's touchdown, each state holding
/// joint targets by the PD law of eq. 11.
///
/// ``params`` overrides the defaults by key (``StateMachineController.default_params()``:
/// targets in rad, ``min_swing_time_s`` in s, the same keys as the walker's ``state_machine.*``);
/// ``stance`` ("left" or "right") is the stance leg, the other one starting its swing at robot
/// time ``time`` (s). Per control tick call ``tick(...)``.
#[pyclass(module = "pmrl._core")]
pub(crate) struct StateMachineController {
    inner: CoreMachine,
}

#[pymethods]
impl StateMachineController {
    #[new]
    #[pyo3(signature = (params=None, *, stance="left", time=Real(0.0)), text_signature = "(params=None, *, stance='left', time=0.0)")]
    fn new(params: Option<HashMap<String, Real>>, stance: &str, time: Real) -> PyResult<Self> {
        let time = time.0;
        let params = params.unwrap_or_default();
        let values = StateMachineParams::default()
            .with_values(params.iter().map(|(key, value)| (key.as_str(), value.0)))
            .map_err(py_err)?;
        if !time.is_finite() {
            return Err(invalid("time", time, "a finite time in s"));
        }
        let inner = CoreMachine::new(values, leg(stance, "stance")?, time).map_err(py_err)?;
        Ok(Self { inner })
    }

    /// The default parameters, ``{key: value}`` (rad, s).
    #[staticmethod]
    fn default_params(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        settings_dict(py, StateMachineParams::default().entries())
    }

    /// One control tick on a sensor reading (the arguments of ``WalkingController.tick``
    /// without ``dt``: ``time`` s, joint angles rad and velocities rad/s in ``[hip_L, knee_L,
    /// hip_R, knee_R]`` order, ``foot_contact`` ``[left, right]``, hip position m and velocity
    /// m/s). Returns ``(torques, touchdown)``: the PD torques (N·m, shape (4,)) and whether the
    /// swing foot touched down in this tick (the stance leg then switched). On error the state
    /// is unchanged.
    #[allow(clippy::too_many_arguments)] // one argument per sensor field
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        time: Real,
        joint_angles: &Bound<'py, PyAny>,
        joint_velocities: &Bound<'py, PyAny>,
        foot_contact: &Bound<'py, PyAny>,
        hip_position: &Bound<'py, PyAny>,
        hip_velocity: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, bool)> {
        let time = time.0;
        let reading = sensor_reading(
            py,
            time,
            [joint_angles, joint_velocities, hip_position, hip_velocity],
            foot_contact,
        )?;
        let (torques, touchdown) = self.inner.tick(&reading).map_err(py_err)?;
        Ok((to_numpy(py, torques), touchdown))
    }

    /// The stance leg, "left" or "right".
    #[getter]
    fn stance(&self) -> &'static str {
        leg_name(self.inner.stance())
    }

    /// Touchdowns since construction.
    #[getter]
    fn touchdowns(&self) -> u32 {
        self.inner.touchdowns()
    }

    /// The joint targets of both legs in their current states, rad, shape (4,).
    #[getter]
    fn targets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy(py, self.inner.targets())
    }

    /// The parameters in use, ``{key: value}`` (rad, s).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        settings_dict(py, self.inner.params().entries())
    }
}
