//! The joint PD servo of the paper, eq. 11: the one implementation of the law, used by the
//! walking controller (with the stance knee's gain, [`PdGains`]) and by the plant's bulk
//! rollout (with fixed per-joint gains, [`pd_torque`]).

use crate::gait::Leg;
use crate::{Error, Result};

/// Gains of the PD servo τ_j = k_j (θ_j^d − θ_j) − b θ̇_j (eq. 11). Note that the damping acts on
/// the joint velocity itself, not on the velocity error, as in the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    /// k for every joint except the stance knee, N·m/rad (paper: 4.0).
    pub position_gain_n_m_per_rad: f64,
    /// k for the knee of the stance leg, N·m/rad (paper: 9.0).
    pub stance_knee_position_gain_n_m_per_rad: f64,
    /// b, N·m·s/rad (paper: 0.1).
    pub velocity_gain_n_m_s_per_rad: f64,
    /// Symmetric torque limit |τ| ≤ limit, N·m, or `None` for none (the paper states none).
    pub torque_limit_n_m: Option<f64>,
}

impl PdGains {
    /// The paper's gains: k = 4.0, stance knee 9.0, b = 0.1, no torque limit.
    pub fn paper() -> Self {
        Self {
            position_gain_n_m_per_rad: 4.0,
            stance_knee_position_gain_n_m_per_rad: 9.0,
            velocity_gain_n_m_s_per_rad: 0.1,
            torque_limit_n_m: None,
        }
    }

    /// Checks that the gains are finite and ≥ 0 and the limit, if any, finite and > 0.
    pub fn validate(&self) -> Result<()> {
        for (name, gain) in [
            ("position_gain", self.position_gain_n_m_per_rad),
            (
                "stance_knee_position_gain",
                self.stance_knee_position_gain_n_m_per_rad,
            ),
            ("velocity_gain", self.velocity_gain_n_m_s_per_rad),
        ] {
            check_gain(name, gain)?;
        }
        if let Some(limit) = self.torque_limit_n_m {
            if !(limit.is_finite() && limit > 0.0) {
                return Err(Error::invalid(
                    "torque_limit_n_m",
                    limit,
                    "a finite limit > 0 N·m, or none",
                ));
            }
        }
        Ok(())
    }

    /// The position gain of joint `joint` (index in `[hip_L, knee_L, hip_R, knee_R]`) when
    /// `stance` is the stance leg, N·m/rad.
    #[inline]
    pub fn position_gain(&self, joint: usize, stance: Leg) -> f64 {
        if joint == stance.hip_joint() + 1 {
            self.stance_knee_position_gain_n_m_per_rad
        } else {
            self.position_gain_n_m_per_rad
        }
    }

    /// Joint torques, N·m, for desired angles, measured angles (rad) and measured velocities
    /// (rad/s), all in `[hip_L, knee_L, hip_R, knee_R]` order: `k_j·(θ_d − θ) − b·θ̇`, then
    /// clamped to the torque limit.
    #[inline]
    pub fn torques(
        &self,
        desired_rad: &[f64; 4],
        angles_rad: &[f64; 4],
        velocities_rad_s: &[f64; 4],
        stance: Leg,
    ) -> [f64; 4] {
        std::array::from_fn(|j| {
            let torque = pd_torque(
                self.position_gain(j, stance),
                self.velocity_gain_n_m_s_per_rad,
                desired_rad[j],
                angles_rad[j],
                velocities_rad_s[j],
            );
            match self.torque_limit_n_m {
                Some(limit) if torque.is_nan() => saturated(
                    limit,
                    self.position_gain(j, stance),
                    self.velocity_gain_n_m_s_per_rad,
                    desired_rad[j],
                    angles_rad[j],
                    velocities_rad_s[j],
                ),
                Some(limit) => torque.clamp(-limit, limit),
                None => torque,
            }
        })
    }
}

/// The limited torque when eq. 11 overflowed to `∞ − ∞` for extreme (finite) inputs: the exact
/// torque is then beyond `limit` in magnitude, so it saturates at `±limit` with the sign of the
/// same expression evaluated on inputs scaled by 2⁻⁵¹² (exact in binary), or is 0 if even that
/// is undefined. Never reached for inputs below about 1e150.
#[cold]
fn saturated(
    limit: f64,
    position_gain: f64,
    velocity_gain: f64,
    desired_rad: f64,
    angle_rad: f64,
    velocity_rad_s: f64,
) -> f64 {
    /// 2⁻⁵¹², built from its exponent bits (biased exponent 1023 − 512).
    const SCALE: f64 = f64::from_bits((1023 - 512) << 52);
    let scaled = pd_torque(
        position_gain,
        velocity_gain,
        desired_rad * SCALE,
        angle_rad * SCALE,
        velocity_rad_s * SCALE,
    );
    if scaled > 0.0 {
        limit
    } else if scaled < 0.0 {
        -limit
    } else {
        0.0
    }
}

/// Eq. 11 for one joint, N·m: `k·(θ_d − θ) − b·θ̇` with position gain `k` (N·m/rad), velocity
/// gain `b` (N·m·s/rad), desired and measured angle (rad) and measured velocity (rad/s).
#[inline]
pub fn pd_torque(
    position_gain_n_m_per_rad: f64,
    velocity_gain_n_m_s_per_rad: f64,
    desired_rad: f64,
    angle_rad: f64,
    velocity_rad_s: f64,
) -> f64 {
    position_gain_n_m_per_rad * (desired_rad - angle_rad)
        - velocity_gain_n_m_s_per_rad * velocity_rad_s
}

/// Checks one gain: finite and ≥ 0, else an error naming `name`.
pub(crate) fn check_gain(name: &str, gain: f64) -> Result<()> {
    if gain.is_finite() && gain >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(name, gain, "a finite gain >= 0"))
    }
}
