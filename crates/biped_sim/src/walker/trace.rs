//! The optional per-tick record of an option, for plots and tests.

use crate::controller::WalkingController;
use crate::gait::Leg;
use crate::plant::Coordinates;
use crate::SensorReading;

/// One row per control tick (1 ms), each column a vector of the same length. A row holds the
/// reading the controller ticked on (time, state, contacts), the torques it computed (applied
/// in the following plant step), and its phase, stance leg and desired motion after the tick.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Time of the reading, s since reset.
    pub time_s: Vec<f64>,
    /// `q = [x_hip, y_hip, hip_L, knee_L, hip_R, knee_R]`, m and rad.
    pub q: Vec<Coordinates>,
    /// `q̇`, m/s and rad/s.
    pub qd: Vec<Coordinates>,
    /// Torques computed at this tick, N·m, `[hip_L, knee_L, hip_R, knee_R]`.
    pub torques_n_m: Vec<[f64; 4]>,
    /// Gait phase φ after the tick, rad.
    pub phase_rad: Vec<f64>,
    /// Stance leg after the tick.
    pub stance: Vec<Leg>,
    /// Desired angles at φ, rad.
    pub desired_rad: Vec<[f64; 4]>,
    /// Desired angular velocities at φ, rad/s.
    pub desired_velocity_rad_s: Vec<[f64; 4]>,
    /// Desired angular accelerations at φ, rad/s².
    pub desired_acceleration_rad_s2: Vec<[f64; 4]>,
    /// Geometric foot contacts of the reading, `[left, right]`.
    pub foot_contact: Vec<[bool; 2]>,
}

impl Trace {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time_s.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.time_s.is_empty()
    }

    /// Appends the tick of `controller` on `reading` that computed `torques` (N·m); q and q̇
    /// are the reading's hip position and joint angles, and their rates.
    pub(crate) fn push_row(
        &mut self,
        controller: &WalkingController,
        reading: &SensorReading,
        torques: [f64; 4],
    ) {
        let omega = controller.params().oscillator.frequency_rad_s;
        let phase = controller.phase_rad();
        let [x, y] = reading.hip_position_m;
        let [vx, vy] = reading.hip_velocity_m_s;
        let [a0, a1, a2, a3] = reading.joint_angles_rad;
        let [r0, r1, r2, r3] = reading.joint_velocities_rad_s;
        self.time_s.push(reading.time_s);
        self.q.push([x, y, a0, a1, a2, a3]);
        self.qd.push([vx, vy, r0, r1, r2, r3]);
        self.torques_n_m.push(torques);
        self.phase_rad.push(phase);
        self.stance.push(controller.stance());
        self.desired_rad.push(controller.desired(phase, 0));
        self.desired_velocity_rad_s
            .push(controller.desired(phase, 1).map(|v| v * omega));
        self.desired_acceleration_rad_s2
            .push(controller.desired(phase, 2).map(|a| a * omega * omega));
        self.foot_contact.push(reading.foot_contact);
    }
}
