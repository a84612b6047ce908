//! [`LimitSettings`]: when a trial ends: a fall, the time limit or the step limit (§II-D, §III,
//! §IV).

use crate::settings::{settings, Range};

/// The fall height of the paper (§II-D), m: the trial ends when the hip drops below it. The one
/// declaration of 0.38 m; Python reads it as the walker's `fall_height_m` default.
pub const FALL_HEIGHT_M: f64 = 0.38;

/// Most time steps a trial may last (`time_limit_s / plant.timestep_s`): one simulated hour at
/// 1 ms, about half a minute of computing. Longer trials would make a call that seems hung.
pub const MAX_TRIAL_TICKS: f64 = 3.6e6;

/// Largest accepted `step_limit` and `state_machine_steps`: far more steps than a one-hour
/// trial can walk.
pub const MAX_TRIAL_STEPS: u32 = 100_000;

settings! {
    /// The fall test and the trial's limits. Defaults: the paper's simulation (§III).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct LimitSettings {
        /// The trial ends with a fall when the hip drops below this height (§II-D: 0.38 m).
        fall_height_m: f64 = FALL_HEIGHT_M, unit "m", range Range::Above(0.0);
        /// Trial time limit, simulated seconds from reset, initial step included (§III: 15 s,
        /// about 30 steps).
        time_limit_s: f64 = 15.0, unit "s", range Range::Above(0.0);
        /// Trial step limit, touchdowns since reset; 0 for none (§IV: 30 steps on the robot).
        step_limit: u32 = 0, unit "1", range Range::Closed(0.0, MAX_TRIAL_STEPS as f64);
    }
}
