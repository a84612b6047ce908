//! The learner's state `x = (d, ḋ)` (paper Fig. 1) from one sensor reading: the hip's position
//! and velocity (the boom's encoders) and the stance leg's joint angles and rates, through the
//! leg's forward kinematics. No plant is needed, so any robot that reports a
//! [`SensorReading`] gets the same state the simulated walker computes.

use crate::gait::Leg;
use crate::plant::BipedParams;
use crate::SensorReading;

/// The link lengths the forward kinematics needs, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LegGeometry {
    /// Hip to knee, m (both legs).
    thigh_length_m: f64,
    /// Knee to foot centre, m, `[left, right]` (the boom's asymmetry lengthens the right one).
    shin_length_m: [f64; 2],
}

impl LegGeometry {
    /// The lengths of the plant `params` describes.
    pub(crate) fn of(params: &BipedParams) -> Self {
        Self {
            thigh_length_m: params.thigh_length_m,
            shin_length_m: [params.shin_length_m, params.right_shin_length_m()],
        }
    }

    /// `(d, ḋ)` with `stance` on the ground: d is the hip's x minus the stance foot's contact
    /// point's x, m (positive: hip ahead of the foot), ḋ its rate, m/s. The thigh hangs at the
    /// hip angle from straight down, the shin at hip − knee (the boom holds the trunk upright);
    /// the round foot's contact point moves with its centre. The arithmetic is the plant's own
    /// (`BipedPlant::stance_state`), operation for operation, so on the simulated robot both
    /// agree bit for bit.
    pub(crate) fn stance_state(&self, reading: &SensorReading, stance: Leg) -> (f64, f64) {
        let hip = stance.hip_joint();
        let thigh_angle = reading.joint_angles_rad[hip];
        let shin_angle = thigh_angle - reading.joint_angles_rad[hip + 1];
        let thigh_rate = reading.joint_velocities_rad_s[hip];
        let shin_rate = thigh_rate - reading.joint_velocities_rad_s[hip + 1];
        let (x, vx) = (reading.hip_position_m[0], reading.hip_velocity_m_s[0]);
        let (knee_x, knee_vx) = along_link(x, vx, self.thigh_length_m, thigh_angle, thigh_rate);
        let shin = self.shin_length_m[stance.index()];
        let (foot_x, foot_vx) = along_link(knee_x, knee_vx, shin, shin_angle, shin_rate);
        (x - foot_x, vx - foot_vx)
    }
}

/// Horizontal position and velocity of the point `length` m along a link hanging at absolute
/// angle `angle` (rad from straight down, counter-clockwise positive) turning at `rate` rad/s,
/// from a base at `x` m moving at `vx` m/s: `x + l·sin a` and `ẋ − l·ȧ·(−cos a)`.
fn along_link(x: f64, vx: f64, length: f64, angle: f64, rate: f64) -> (f64, f64) {
    let (ux, uy) = (libm::sin(angle), -libm::cos(angle));
    (x + length * ux, vx - length * rate * uy)
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::LegGeometry;
    use crate::gait::Leg;
    use crate::plant::{BipedParams, BipedPlant};

    /// On states all over the joint ranges, with the boom's asymmetry, the state from a reading
    /// equals the plant's own, bit for bit.
    #[test]
    fn equals_the_plants_stance_state_bit_for_bit() {
        let params = BipedParams {
            boom_right_shin_extra_length_m: 0.004,
            ..BipedParams::default()
        };
        let geometry = LegGeometry::of(&params);
        let mut plant = BipedPlant::new(params, false).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let q = [
                rng.random_range(-1.0..1.0),
                rng.random_range(0.45..0.6),
                rng.random_range(-1.0..1.0),
                rng.random_range(0.0..1.5),
                rng.random_range(-1.0..1.0),
                rng.random_range(0.0..1.5),
            ];
            let qd: [f64; 6] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            plant.set_state(&q, &qd).unwrap();
            let reading = plant.sense();
            for leg in Leg::BOTH {
                assert_eq!(
                    geometry.stance_state(&reading, leg),
                    plant.stance_state(leg)
                );
            }
        }
    }
}
