//! Many plant steps under the paper's PD servo (eq. 11) in one call, so that benchmarks and the
//! Python bindings run the 1 kHz loop in Rust. The walking controller has its own PD; this one
//! only tracks a given sequence of joint targets.

use super::biped_plant::BipedPlant;
use super::kinematics::COORDINATE_COUNT;
use crate::error::{Error, Result};
use crate::sensors::JOINT_COUNT;

/// Gains of the PD servo `τ = k (θ_d − θ) − b θ̇` (eq. 11), per joint in
/// `[hip_L, knee_L, hip_R, knee_R]` order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    /// Position gains k, N·m/rad (the paper: 4.0, and 9.0 for the stance knee).
    pub kp: [f64; JOINT_COUNT],
    /// Velocity gains b, N·m·s/rad (the paper: 0.1).
    pub kd: [f64; JOINT_COUNT],
}

impl PdGains {
    /// Checks that every gain is finite and non-negative.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `kp` or `kd`.
    pub fn validate(&self) -> Result<()> {
        for (name, gains) in [("kp", &self.kp), ("kd", &self.kd)] {
            if let Some(bad) = gains.iter().find(|g| !g.is_finite() || **g < 0.0) {
                return Err(Error::invalid(name, bad, "finite non-negative gains"));
            }
        }
        Ok(())
    }
}

/// Joint torques of eq. 11, N·m: `τ_j = kp_j (target_j − angle_j) − kd_j velocity_j`.
pub fn pd_torques(
    gains: &PdGains,
    target_rad: &[f64; JOINT_COUNT],
    angle_rad: &[f64; JOINT_COUNT],
    velocity_rad_s: &[f64; JOINT_COUNT],
) -> [f64; JOINT_COUNT] {
    std::array::from_fn(|j| {
        gains.kp[j] * (target_rad[j] - angle_rad[j]) - gains.kd[j] * velocity_rad_s[j]
    })
}

/// Steps `plant` once per row of `targets_rad` (joint targets, rad) with the torques of eq. 11
/// computed from the state before each step, and returns the state after each step as
/// `[q..., qd...]` rows.
///
/// # Errors
/// [`Error::InvalidParameter`] for non-finite targets or invalid gains (checked before any
/// step); any error of [`BipedPlant::step`], which stops the rollout there.
pub fn pd_rollout(
    plant: &mut BipedPlant,
    targets_rad: &[[f64; JOINT_COUNT]],
    gains: &PdGains,
) -> Result<Vec<[f64; 2 * COORDINATE_COUNT]>> {
    gains.validate()?;
    if let Some(bad) = targets_rad.iter().flatten().find(|v| !v.is_finite()) {
        return Err(Error::invalid("targets", bad, "finite joint angles"));
    }
    let mut states = Vec::with_capacity(targets_rad.len());
    for target in targets_rad {
        let reading = plant.sense();
        let torques = pd_torques(
            gains,
            target,
            &reading.joint_angles_rad,
            &reading.joint_velocities_rad_s,
        );
        plant.step(&torques)?;
        let (q, qd) = plant.state();
        let mut row = [0.0; 2 * COORDINATE_COUNT];
        row[..COORDINATE_COUNT].copy_from_slice(&q);
        row[COORDINATE_COUNT..].copy_from_slice(&qd);
        states.push(row);
    }
    Ok(states)
}
