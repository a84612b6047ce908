//! [`ControllerSettings`]: the walking controller's oscillator, debounce and PD servo (§II-C,
//! eq. 11).

use crate::oscillator::{SIMULATION_PERIOD_S, SIMULATION_PHASE_RESET_RAD};
use crate::pd::PdGains;
use crate::settings::{settings, Range};
use crate::stance::DEFAULT_MIN_SWING_S;

/// Longest accepted gait period, s: ten times the paper's 0.9 s. A slower oscillator would not
/// reach its next Poincaré section within any sane trial.
pub const MAX_PERIOD_S: f64 = 10.0;

settings! {
    /// The walking controller: phase oscillator, touchdown debounce and PD gains. Defaults: the
    /// paper's simulation (§III).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct ControllerSettings {
        /// Gait period T of the phase oscillator (ω = 2π/T): 0.9 s in the paper's simulation
        /// (§III), 0.84 s on its robot (§IV).
        period_s: f64 = SIMULATION_PERIOD_S, unit "s", range Range::AboveUpTo(0.0, MAX_PERIOD_S);
        /// φ_reset: the phase set at left touchdown (π + φ_reset at right): 0.7 rad in
        /// simulation (§II-C), 0.3 on the robot (§IV).
        phase_reset_rad: f64 = SIMULATION_PHASE_RESET_RAD, unit "rad", range Range::FromBelow(0.0, std::f64::consts::PI);
        /// Touchdown debounce, in [0, T/2): a rising edge of the swing foot's contact earlier
        /// than this after the last touchdown is a bounce or a scuff (no phase reset, no stance
        /// switch; the paper states no rule). 0.15 s: the simulated swing foot scuffs the ground
        /// up to 0.094 s after the other foot's touchdown, real steps take at least 0.3 s (see
        /// biped_sim::stance).
        min_swing_s: f64 = DEFAULT_MIN_SWING_S, unit "s", range Range::AtLeast(0.0);
        /// PD position gain k of eq. 11 for every joint but the stance knee (paper: 4.0).
        position_gain: f64 = PdGains::paper().position_gain_n_m_per_rad, unit "N*m/rad", range Range::AtLeast(0.0);
        /// PD position gain of the stance leg's knee (paper: 9.0).
        stance_knee_position_gain: f64 = PdGains::paper().stance_knee_position_gain_n_m_per_rad, unit "N*m/rad", range Range::AtLeast(0.0);
        /// PD velocity gain b of eq. 11 (paper: 0.1).
        velocity_gain: f64 = PdGains::paper().velocity_gain_n_m_s_per_rad, unit "N*m*s/rad", range Range::AtLeast(0.0);
        /// Symmetric joint torque limit; 0 for none (the paper states none).
        torque_limit_n_m: f64 = 0.0, unit "N*m", range Range::AtLeast(0.0);
    }
}

impl ControllerSettings {
    /// The PD gains these settings give (a torque limit of 0 is none).
    pub fn pd_gains(&self) -> PdGains {
        PdGains {
            position_gain_n_m_per_rad: self.position_gain,
            stance_knee_position_gain_n_m_per_rad: self.stance_knee_position_gain,
            velocity_gain_n_m_s_per_rad: self.velocity_gain,
            torque_limit_n_m: (self.torque_limit_n_m > 0.0).then_some(self.torque_limit_n_m),
        }
    }
}
