//! [`StartSettings`]: how a trial starts: the manually designed initial step (§III) or the
//! state machine's first steps (§IV), and the start noise.

use crate::oscillator::SIMULATION_PHASE_RESET_RAD;
use crate::settings::{settings, Range};
use crate::state_machine::DEFAULT_INITIAL_HIP_VELOCITY_M_S;

use super::limits::MAX_TRIAL_STEPS;

settings! {
    /// The start of a trial. Defaults: the paper's simulation (§III), without noise.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct StartSettings {
        /// Touchdowns driven by the state-machine controller before the pattern takes over
        /// (§IV: 6 on the robot; 0 in simulation, where the manually designed initial step
        /// starts the pattern).
        state_machine_steps: u32 = 0, unit "1", range Range::Closed(0.0, MAX_TRIAL_STEPS as f64);
        /// With state_machine_steps = 0: the phase, in [0, π/2), at which the robot starts in
        /// single support on its left foot in the pattern's posture; the pattern runs from there
        /// to the first section φ = π/2. Default φ_reset: the instant after a left touchdown (see
        /// walker::initial_step).
        initial_phase_rad: f64 = SIMULATION_PHASE_RESET_RAD, unit "rad", range Range::FromBelow(0.0, std::f64::consts::FRAC_PI_2);
        /// Forward hip velocity of the initial state (the push that starts the gait): 0.35 m/s,
        /// about the mean speed of the pattern's gait, so that neither u = 0 nor a constant
        /// offset walks on its own (see docs/simulation.md).
        initial_hip_velocity_m_s: f64 = DEFAULT_INITIAL_HIP_VELOCITY_M_S, unit "m/s", range Range::Finite;
        /// Half-width of the uniform noise added to the four initial joint angles, drawn from the
        /// reset seed (0: deterministic start).
        initial_angle_noise_rad: f64 = 0.0, unit "rad", range Range::AtLeast(0.0);
        /// Half-width of the uniform noise added to the initial hip velocity, drawn from the
        /// reset seed (0: none).
        initial_velocity_noise_m_s: f64 = 0.0, unit "m/s", range Range::AtLeast(0.0);
    }
}
