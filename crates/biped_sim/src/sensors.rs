//! The sensor reading: the one input the walking controller sees, whether a Rapier plant or a
//! real robot produced it.

/// Number of actuated joints.
pub const JOINT_COUNT: usize = 4;

/// Actuated joints, in the order used by every array of joint values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(usize)]
pub enum Joint {
    /// Left hip: left thigh relative to the trunk, flexion (foot forward) positive.
    HipLeft = 0,
    /// Left knee: left shin relative to the left thigh, flexion positive.
    KneeLeft = 1,
    /// Right hip.
    HipRight = 2,
    /// Right knee.
    KneeRight = 3,
}

/// One sample of everything the controller may use, in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SensorReading {
    /// Time since the start of the trial, s.
    pub time_s: f64,
    /// Joint angles, rad, in [`Joint`] order.
    pub joint_angles_rad: [f64; JOINT_COUNT],
    /// Joint angular velocities, rad/s, in [`Joint`] order.
    pub joint_velocities_rad_s: [f64; JOINT_COUNT],
    /// Foot contact with the ground, `[left, right]`.
    pub foot_contact: [bool; 2],
    /// Hip position `[x, y]`, m (the boom's encoders on a real robot): x forward, y up from the
    /// ground.
    pub hip_position_m: [f64; 2],
    /// Hip velocity `[ẋ, ẏ]`, m/s.
    pub hip_velocity_m_s: [f64; 2],
}

impl SensorReading {
    /// Every value of the reading must be finite; the error names the first field that is not.
    pub fn check_finite(&self) -> crate::Result<()> {
        let fields: [(&str, &[f64]); 5] = [
            ("time", std::slice::from_ref(&self.time_s)),
            ("joint_angles", &self.joint_angles_rad),
            ("joint_velocities", &self.joint_velocities_rad_s),
            ("hip_position", &self.hip_position_m),
            ("hip_velocity", &self.hip_velocity_m_s),
        ];
        for (name, values) in fields {
            if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
                return Err(crate::Error::invalid(name, bad, "finite values"));
            }
        }
        Ok(())
    }
}
