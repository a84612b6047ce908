//! Many plant steps under the paper's PD servo (eq. 11, [`crate::pd::pd_torque`]) in one call,
//! so that benchmarks and the Python bindings run the 1 kHz loop in Rust. Unlike the walking
//! controller, which switches the stance knee's gain with the stance leg, this rollout tracks a
//! given sequence of joint targets with fixed per-joint gains.

use super::biped_plant::BipedPlant;
use super::kinematics::COORDINATE_COUNT;
use crate::error::{Error, Result};
use crate::interrupt::{requested, Interrupt};
use crate::pd::{check_gain, pd_torque};
use crate::sensors::JOINT_COUNT;

/// Steps `plant` once per row of `targets_rad` (joint targets, rad) with the torques of eq. 11,
/// `τ_j = k_j (target_j − θ_j) − b_j θ̇_j`, computed from the state before each step with fixed
/// per-joint gains `position_gains` (k, N·m/rad) and `velocity_gains` (b, N·m·s/rad), both in
/// `[hip_L, knee_L, hip_R, knee_R]` order; returns the state after each step as `[q..., qd...]`
/// rows.
///
/// `interrupt` is polled every [`crate::interrupt::POLL_TICKS`] steps.
///
/// # Errors
/// [`Error::InvalidParameter`] for non-finite targets or negative or non-finite gains (checked
/// before any step, naming `kp` or `kd`); any error of [`BipedPlant::step`] and
/// [`Error::Interrupted`], which stop the rollout there and put the plant back at its state
/// before the call (as [`BipedPlant::set_state`] does: contacts start afresh).
pub fn pd_rollout(
    plant: &mut BipedPlant,
    targets_rad: &[[f64; JOINT_COUNT]],
    position_gains: &[f64; JOINT_COUNT],
    velocity_gains: &[f64; JOINT_COUNT],
    interrupt: &mut Interrupt<'_>,
) -> Result<Vec<[f64; 2 * COORDINATE_COUNT]>> {
    for (name, gains) in [("kp", position_gains), ("kd", velocity_gains)] {
        for &gain in gains {
            check_gain(name, gain)?;
        }
    }
    if let Some(bad) = targets_rad.iter().flatten().find(|v| !v.is_finite()) {
        return Err(Error::invalid("targets", bad, "finite joint angles"));
    }
    let before = (plant.state(), plant.step_count());
    let result = rollout(
        plant,
        targets_rad,
        position_gains,
        velocity_gains,
        interrupt,
    );
    if result.is_err() {
        let ((q, qd), steps) = before;
        plant.restore(&q, &qd, steps)?;
    }
    result
}

/// The rollout of [`pd_rollout`] after validation.
fn rollout(
    plant: &mut BipedPlant,
    targets_rad: &[[f64; JOINT_COUNT]],
    position_gains: &[f64; JOINT_COUNT],
    velocity_gains: &[f64; JOINT_COUNT],
    interrupt: &mut Interrupt<'_>,
) -> Result<Vec<[f64; 2 * COORDINATE_COUNT]>> {
    let mut states = Vec::with_capacity(targets_rad.len());
    for (index, target) in targets_rad.iter().enumerate() {
        if requested(interrupt, index as u64 + 1) {
            return Err(Error::Interrupted);
        }
        let reading = plant.sense();
        let torques: [f64; JOINT_COUNT] = std::array::from_fn(|j| {
            pd_torque(
                position_gains[j],
                velocity_gains[j],
                target[j],
                reading.joint_angles_rad[j],
                reading.joint_velocities_rad_s[j],
            )
        });
        plant.step(&torques).map_err(|err| match err {
            Error::InvalidParameter { value, .. } => Error::invalid(
                "targets",
                format!("row {index}, whose PD torque {value} N·m"),
                "targets and gains whose torques stay within 1000 N·m",
            ),
            other => other,
        })?;
        let (q, qd) = plant.state();
        let mut row = [0.0; 2 * COORDINATE_COUNT];
        row[..COORDINATE_COUNT].copy_from_slice(&q);
        row[COORDINATE_COUNT..].copy_from_slice(&qd);
        states.push(row);
    }
    Ok(states)
}
