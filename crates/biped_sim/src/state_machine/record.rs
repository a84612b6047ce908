//! Recording the state machine's gait as an observed pattern: the joint trajectories of one leg
//! over its strides (touchdown to touchdown), averaged on a uniform phase grid.

use std::f64::consts::TAU;

use super::controller::{StateMachineController, StateMachineParams};
use crate::gait::Leg;
use crate::pattern::NominalPattern;
use crate::plant::{BipedParams, BipedPlant, STANDING_KNEE_RAD, STANDING_SPREAD_RAD};
use crate::{Error, Result};

/// The forward push on the hip that starts a standing robot walking, m/s: about the mean speed
/// of the pattern's gait (the walker's `initial_hip_velocity_m_s` default, for both starts).
pub const DEFAULT_INITIAL_HIP_VELOCITY_M_S: f64 = 0.35;

/// How [`record_gait`] records.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingOptions {
    /// Forward hip velocity of the standing start, m/s (the state machine needs a push to
    /// start; from rest it falls back).
    pub initial_hip_velocity_m_s: f64,
    /// Left strides skipped before recording (the start-up transient), ≥ 0.
    pub skip_strides: usize,
    /// Left strides averaged, ≥ 1.
    pub strides: usize,
    /// Samples per stride, on the phases `2π·i / samples`, ≥ 8.
    pub samples: usize,
}

impl Default for RecordingOptions {
    /// Push 0.35 m/s (the walker's default), skip 3 strides, average 4, 100 samples (as the
    /// human data).
    fn default() -> Self {
        Self {
            initial_hip_velocity_m_s: DEFAULT_INITIAL_HIP_VELOCITY_M_S,
            skip_strides: 3,
            strides: 4,
            samples: 100,
        }
    }
}

/// One leg's averaged stride, as recorded by [`record_gait`].
#[derive(Debug, Clone, PartialEq)]
pub struct GaitRecording {
    /// Leg phases of the samples, rad: `2π·i / n`, 0 at the left touchdown.
    pub phases: Vec<f64>,
    /// Left hip angle at each phase, rad, averaged over the strides.
    pub hip: Vec<f64>,
    /// Left knee angle at each phase, rad, averaged over the strides.
    pub knee: Vec<f64>,
    /// Mean stride time (left touchdown to left touchdown), s.
    pub stride_time_s: f64,
}

impl GaitRecording {
    /// The nominal pattern through via-points detected within `tolerance_rad` on the recording
    /// (default selection of modulated via-points).
    ///
    /// # Errors
    /// Those of [`NominalPattern::from_samples`].
    pub fn pattern(&self, tolerance_rad: f64) -> Result<NominalPattern> {
        NominalPattern::from_samples(&self.phases, &self.hip, &self.knee, tolerance_rad)
    }
}

/// Most strides (skipped and averaged) a recording may ask for: 60 simulated seconds hold
/// about 80.
pub const MAX_RECORDED_STRIDES: usize = 1_000;

/// Most samples per averaged stride.
pub const MAX_RECORDED_SAMPLES: usize = 100_000;

/// Runs the state machine on a plant built from `plant_params`, from the plant's standing
/// double-support state (left foot ahead, which becomes the stance foot) pushed forward at
/// `options.initial_hip_velocity_m_s`, and returns the left leg's averaged stride.
///
/// # Errors
/// [`Error::InvalidParameter`] for invalid parameters or options; [`Error::GaitFailed`] if the
/// robot falls (hip below `fall_height_m`) or does not complete the strides within 60 s; errors
/// of the plant.
pub fn record_gait(
    plant_params: &BipedParams,
    params: &StateMachineParams,
    options: &RecordingOptions,
    fall_height_m: f64,
) -> Result<GaitRecording> {
    let strides = options.skip_strides.saturating_add(options.strides);
    if options.strides == 0
        || strides > MAX_RECORDED_STRIDES
        || !(8..=MAX_RECORDED_SAMPLES).contains(&options.samples)
    {
        return Err(Error::invalid(
            "recording options",
            format!(
                "{} skipped + {} strides, {} samples",
                options.skip_strides, options.strides, options.samples
            ),
            &format!(
                "1 to {MAX_RECORDED_STRIDES} strides in all and 8 to {MAX_RECORDED_SAMPLES} \
                 samples"
            ),
        ));
    }
    if !(fall_height_m.is_finite() && fall_height_m > 0.0) {
        return Err(Error::invalid(
            "fall_height_m",
            fall_height_m,
            "a finite height > 0 m",
        ));
    }
    if !options.initial_hip_velocity_m_s.is_finite() {
        return Err(Error::invalid(
            "initial_hip_velocity_m_s",
            options.initial_hip_velocity_m_s,
            "a finite velocity in m/s",
        ));
    }
    let mut plant = BipedPlant::new(*plant_params, false)?;
    let (q, mut qd) =
        BipedPlant::standing_state(plant_params, STANDING_KNEE_RAD, STANDING_SPREAD_RAD);
    qd[0] = options.initial_hip_velocity_m_s;
    plant.set_state(&q, &qd)?;
    let mut controller = StateMachineController::new(*params, Leg::Left, 0.0)?;
    let needed = options.skip_strides + options.strides + 1;
    let mut left_touchdowns: Vec<usize> = Vec::with_capacity(needed);
    let mut samples: Vec<[f64; 3]> = Vec::new();
    let max_ticks = (60.0 / plant_params.timestep_s).ceil() as usize;
    for tick in 0..max_ticks {
        let reading = plant.sense();
        let (torques, touchdown) = controller.tick(&reading)?;
        samples.push([
            reading.time_s,
            reading.joint_angles_rad[0],
            reading.joint_angles_rad[1],
        ]);
        if touchdown && controller.stance() == Leg::Left {
            left_touchdowns.push(tick);
            if left_touchdowns.len() == needed {
                break;
            }
        }
        plant.step(&torques)?;
        if plant.hip_height_m() < fall_height_m {
            return Err(Error::GaitFailed(format!(
                "the robot fell at t = {:.3} s after {} touchdowns",
                plant.time_s(),
                controller.touchdowns()
            )));
        }
    }
    if left_touchdowns.len() < needed {
        return Err(Error::GaitFailed(format!(
            "only {} of {needed} left touchdowns in 60 s",
            left_touchdowns.len()
        )));
    }
    Ok(average_strides(
        &samples,
        &left_touchdowns[options.skip_strides..],
        options.samples,
    ))
}

/// Averages the strides between consecutive `bounds` (tick indices into `samples`, rows
/// `[time, hip, knee]`) on `n` uniform phases, by linear interpolation in normalised time.
fn average_strides(samples: &[[f64; 3]], bounds: &[usize], n: usize) -> GaitRecording {
    let strides = bounds.len() - 1;
    let mut hip = vec![0.0; n];
    let mut knee = vec![0.0; n];
    let mut total_time = 0.0;
    for pair in bounds.windows(2) {
        let (start, end) = (pair[0], pair[1]);
        let (t0, t1) = (samples[start][0], samples[end][0]);
        total_time += t1 - t0;
        let mut row = start;
        for i in 0..n {
            let t = t0 + (t1 - t0) * i as f64 / n as f64;
            while row + 1 < end && samples[row + 1][0] <= t {
                row += 1;
            }
            let (a, b) = (samples[row], samples[row + 1]);
            let w = (t - a[0]) / (b[0] - a[0]);
            hip[i] += (a[1] + w * (b[1] - a[1])) / strides as f64;
            knee[i] += (a[2] + w * (b[2] - a[2])) / strides as f64;
        }
    }
    GaitRecording {
        phases: (0..n).map(|i| TAU * i as f64 / n as f64).collect(),
        hip,
        knee,
        stride_time_s: total_time / strides as f64,
    }
}
