//! Bindings for `biped_sim::controller`: `WalkingController`, fast enough to call per tick
//! from a 1 kHz Python loop (fixed-size inputs are read straight from sequences, no numpy
//! conversion on the fast path).

use biped_sim::walker::ControllerSettings;
use biped_sim::{
    Action, ControllerParams, Leg, OscillatorParams, PdGains, SensorReading,
    WalkingController as CoreController,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::to_array;
use crate::convert::{derivative_order, Real};
use crate::errors::{invalid, py_err};
use crate::pattern::{desired_array, NominalPattern};
use crate::renamed;

/// The plant-agnostic walking controller: phase oscillator with touchdown reset, the
/// (modulated) nominal pattern and the PD servo of eq. 11, τ = k (θ_d − θ) − b θ̇.
///
/// The arguments are named as the walker's keys: ``period_s`` T (ω = 2π/T), ``phase_reset_rad``
/// φ_reset (set at left touchdown, π + φ_reset at right touchdown), gains in N·m/rad
/// (``stance_knee_position_gain`` for the stance leg's knee) and N·m·s/rad, ``torque_limit_n_m``
/// or None for none, the state after ``reset()``: ``initial_phase_rad`` (default φ_reset) and
/// ``initial_stance``; ``min_swing_s`` in [0, T/2): the touchdown debounce (a swing-foot
/// contact earlier than this after the last touchdown is a bounce or scuff and is ignored; 0
/// counts every rising edge). An argument left None takes the walker's default
/// (``Walker.default_config()``); ``pattern`` defaults to ``NominalPattern.human()``. The old
/// names (``period``, ``reset_phase``, ``torque_limit``, ``initial_phase``, ``min_swing``) raise
/// ValueError naming the new one.
///
/// Per control tick call ``tick(...)``; when ``section_crossed`` is not None after it, observe
/// the state and call ``set_action(hip, knee)`` before the next tick.
#[pyclass(module = "pmrl._core")]
pub(crate) struct WalkingController {
    inner: CoreController,
}

/// Parses a leg name, "left" or "right", for the argument `argument`.
pub(crate) fn leg(name: &str, argument: &str) -> PyResult<Leg> {
    match name {
        "left" => Ok(Leg::Left),
        "right" => Ok(Leg::Right),
        other => Err(invalid(
            argument,
            format!("{other:?}"),
            "\"left\" or \"right\"",
        )),
    }
}

/// The Python name of a leg.
pub(crate) fn leg_name(leg: Leg) -> &'static str {
    match leg {
        Leg::Left => "left",
        Leg::Right => "right",
    }
}

/// `N` floats from a sequence (fast path) or any array-like of shape (N,).
fn fixed<const N: usize>(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; N]> {
    if let Ok(values) = obj.extract::<[f64; N]>() {
        return Ok(values);
    }
    let array = to_array(py, obj, name)?;
    <[f64; N]>::try_from(array.data.as_slice())
        .ok()
        .filter(|_| array.shape == [N])
        .ok_or_else(|| {
            invalid(
                name,
                format!("shape {:?}", array.shape),
                &format!("{N} values"),
            )
        })
}

/// The two foot-contact switches `[left, right]` from a sequence of booleans.
fn contacts(obj: &Bound<'_, PyAny>) -> PyResult<[bool; 2]> {
    obj.extract::<[bool; 2]>().map_err(|_| {
        invalid(
            "foot_contact",
            obj.repr()
                .map_or_else(|_| "?".to_owned(), |r| r.to_string()),
            "two booleans [left, right]",
        )
    })
}

/// Four joint values as a numpy array, shape (4,).
pub(crate) fn to_numpy<'py>(py: Python<'py>, values: [f64; 4]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, &values)
}

/// A [`SensorReading`] from the per-tick arguments of a controller's `tick`: `time` s and
/// `[joint_angles, joint_velocities, hip_position, hip_velocity]` (4, 4, 2 and 2 values).
pub(crate) fn sensor_reading(
    py: Python<'_>,
    time: f64,
    [angles, velocities, hip_position, hip_velocity]: [&Bound<'_, PyAny>; 4],
    foot_contact: &Bound<'_, PyAny>,
) -> PyResult<SensorReading> {
    Ok(SensorReading {
        time_s: time,
        joint_angles_rad: fixed::<4>(py, angles, "joint_angles")?,
        joint_velocities_rad_s: fixed::<4>(py, velocities, "joint_velocities")?,
        foot_contact: contacts(foot_contact)?,
        hip_position_m: fixed::<2>(py, hip_position, "hip_position")?,
        hip_velocity_m_s: fixed::<2>(py, hip_velocity, "hip_velocity")?,
    })
}

/// The keyword arguments of `WalkingController` renamed to the walker keys' names, `(old, new)`.
const RENAMED_ARGUMENTS: [(&str, &str); 5] = [
    ("period", "period_s"),
    ("reset_phase", "phase_reset_rad"),
    ("torque_limit", "torque_limit_n_m"),
    ("initial_phase", "initial_phase_rad"),
    ("min_swing", "min_swing_s"),
];

#[pymethods]
impl WalkingController {
    #[new]
    #[pyo3(signature = (pattern=None, *, period_s=None, phase_reset_rad=None, position_gain=None, stance_knee_position_gain=None, velocity_gain=None, torque_limit_n_m=None, initial_phase_rad=None, initial_stance="left", min_swing_s=None, **renamed), text_signature = "(pattern=None, *, period_s=None, phase_reset_rad=None, position_gain=None, stance_knee_position_gain=None, velocity_gain=None, torque_limit_n_m=None, initial_phase_rad=None, initial_stance='left', min_swing_s=None)")]
    #[allow(clippy::too_many_arguments)] // mirrors the Python keyword arguments
    fn new(
        pattern: Option<&NominalPattern>,
        period_s: Option<Real>,
        phase_reset_rad: Option<Real>,
        position_gain: Option<Real>,
        stance_knee_position_gain: Option<Real>,
        velocity_gain: Option<Real>,
        torque_limit_n_m: Option<Real>,
        initial_phase_rad: Option<Real>,
        initial_stance: &str,
        min_swing_s: Option<Real>,
        renamed: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        renamed::refuse("WalkingController", &RENAMED_ARGUMENTS, renamed)?;
        let defaults = ControllerSettings::default();
        let or = |value: Option<Real>, default: f64| value.map_or(default, |v| v.0);
        let phase_reset_rad = or(phase_reset_rad, defaults.phase_reset_rad);
        let params = ControllerParams {
            oscillator: OscillatorParams::checked_from_period(
                or(period_s, defaults.period_s),
                phase_reset_rad,
            )
            .map_err(py_err)?,
            pd: PdGains {
                torque_limit_n_m: torque_limit_n_m.map(|v| v.0),
                position_gain_n_m_per_rad: or(position_gain, defaults.position_gain),
                stance_knee_position_gain_n_m_per_rad: or(
                    stance_knee_position_gain,
                    defaults.stance_knee_position_gain,
                ),
                velocity_gain_n_m_s_per_rad: or(velocity_gain, defaults.velocity_gain),
            },
            initial_phase_rad: or(initial_phase_rad, phase_reset_rad),
            initial_stance: leg(initial_stance, "initial_stance")?,
            min_swing_s: or(min_swing_s, defaults.min_swing_s),
        };
        let pattern = match pattern {
            Some(p) => p.inner.clone(),
            None => biped_sim::NominalPattern::human(biped_sim::pattern::HUMAN_AMPLITUDE_SCALE)
                .map_err(py_err)?,
        };
        let inner = CoreController::new(pattern, params).map_err(py_err)?;
        Ok(Self { inner })
    }

    /// One control tick. ``time`` s; ``joint_angles`` rad and ``joint_velocities`` rad/s,
    /// 4 each in ``[hip_L, knee_L, hip_R, knee_R]`` order; ``foot_contact`` two booleans
    /// ``[left, right]``; ``hip_position`` [x, y] m and ``hip_velocity`` [ẋ, ẏ] m/s (carried
    /// for the walker, not used by the control law); ``dt`` s in [0, T/2): the phase advance.
    /// A rising edge of the swing foot's contact at least ``min_swing`` s after the last
    /// touchdown is a touchdown: stance switches and the phase resets. Returns the torques (N·m, shape (4,)). On error the state is unchanged.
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
        dt: Real,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let time = time.0;
        let dt = dt.0;
        let reading = sensor_reading(
            py,
            time,
            [joint_angles, joint_velocities, hip_position, hip_velocity],
            foot_contact,
        )?;
        let torques = self.inner.tick(&reading, dt).map_err(py_err)?;
        Ok(to_numpy(py, torques))
    }

    /// Shifts the selected via-points of the current half cycle's swing leg by ``hip`` and
    /// ``knee`` rad (eq. 1-2; right leg in φ ∈ [π/2, 3π/2), left otherwise) until the next
    /// section, continuously in position, velocity and acceleration.
    fn set_action(&mut self, hip: Real, knee: f64) -> PyResult<()> {
        let hip = hip.0;
        self.inner
            .set_action(Action {
                hip_rad: hip,
                knee_rad: knee,
            })
            .map_err(py_err)
    }

    /// Back to the initial state, or to ``phase`` (rad, [0, 2π)) with ``stance`` ("left" or
    /// "right") as the stance leg: no action, no section crossed, both feet counted in contact.
    #[pyo3(signature = (phase=None, stance=None))]
    fn reset(&mut self, phase: Option<Real>, stance: Option<&str>) -> PyResult<()> {
        let phase = phase.map(|v| v.0);
        let params = *self.inner.params();
        let stance = match stance {
            Some(name) => leg(name, "stance")?,
            None => params.initial_stance,
        };
        self.inner
            .reset_to(phase.unwrap_or(params.initial_phase_rad), stance)
            .map_err(py_err)
    }

    /// Desired angles (rad, ``[hip_L, knee_L, hip_R, knee_R]``) at gait phase ``phase`` (rad)
    /// under the current action; ``deriv`` > 0 gives phase derivatives (× ω^deriv for time).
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

    /// Gait phase φ, rad, in [0, 2π).
    #[getter]
    fn phase(&self) -> f64 {
        self.inner.phase_rad()
    }

    /// Phase velocity ω = 2π/T, rad/s.
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.params().oscillator.frequency_rad_s
    }

    /// φ_reset, rad: the phase set at a left touchdown (π + φ_reset at a right one).
    #[getter]
    fn phase_reset_rad(&self) -> f64 {
        self.inner.params().oscillator.phase_reset_rad
    }

    /// The stance leg, "left" or "right".
    #[getter]
    fn stance(&self) -> &'static str {
        leg_name(self.inner.stance())
    }

    /// The section crossed in the last tick: 0 for φ = π/2, 1 for φ = 3π/2, else None.
    #[getter]
    fn section_crossed(&self) -> Option<usize> {
        self.inner.section_crossed().map(|s| s.index())
    }

    /// ``(section, time)`` of the most recent crossing since reset (time in s), or None.
    #[getter]
    fn last_section(&self) -> Option<(usize, f64)> {
        self.inner
            .last_section()
            .map(|c| (c.section.index(), c.time_s))
    }

    /// The active action ``(hip, knee)`` in rad, or None.
    #[getter]
    fn action(&self) -> Option<(f64, f64)> {
        self.inner
            .modulation()
            .map(|m| (m.action().hip_rad, m.action().knee_rad))
    }

    /// The leg the active action modulates, or None.
    #[getter]
    fn modulated_leg(&self) -> Option<&'static str> {
        self.inner.modulation().map(|m| leg_name(m.leg()))
    }

    /// Desired joint angles at the current phase, rad, shape (4,).
    #[getter]
    fn desired_angles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy(py, self.inner.snapshot().desired_angles_rad)
    }

    /// Desired joint velocities at the current phase, rad/s, shape (4,).
    #[getter]
    fn desired_velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy(py, self.inner.snapshot().desired_velocities_rad_s)
    }

    /// Desired joint accelerations at the current phase, rad/s², shape (4,).
    #[getter]
    fn desired_accelerations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        to_numpy(py, self.inner.snapshot().desired_accelerations_rad_s2)
    }

    /// A copy of the nominal pattern.
    #[getter]
    fn pattern(&self) -> NominalPattern {
        NominalPattern {
            inner: self.inner.pattern().clone(),
        }
    }
}

/// Adds `WalkingController` to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<WalkingController>()?;
    Ok(())
}
