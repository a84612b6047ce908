//! [`PatternSettings`]: the nominal pattern and what the action moves (§III, §IV, eq. 1-2, 20).

use crate::pattern::{DEFAULT_DETECTION_TOLERANCE_RAD, HUMAN_AMPLITUDE_SCALE};
use crate::settings::{named_kind, settings, Range};

/// Via-point tolerance of the robot preset, rad (≈ 2.9°): the state machine's gait switches
/// targets abruptly, so at 1° it yields 25 hip and 39 knee via-points; at 0.05 rad a handful
/// per joint, as in the paper's Fig. 8, and the last knee via-points are the late-swing knee
/// extension that places the foot.
pub const ROBOT_VIA_POINT_TOLERANCE_RAD: f64 = 0.05;

named_kind! {
    /// Where the nominal pattern comes from.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum PatternSource {
        /// `"human"`: the bundled human gait, amplitude × [`PatternSettings::human_scale`]
        /// (§III).
        Human = "human",
        /// `"state_machine"`: the gait recorded from the state-machine controller (§IV).
        StateMachine = "state_machine",
    }
}

named_kind! {
    /// What the action `u` moves (eq. 1-2, eq. 20).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum ActionKind {
        /// `"hip_knee"`: `u = (θ_hip^act, θ_knee^act)` (§III).
        HipKnee = "hip_knee",
        /// `"knee"`: `u = (θ_knee^act,)` (eq. 20, §IV).
        Knee = "knee",
    }
}

impl ActionKind {
    /// Number of values in `u`.
    pub fn len(self) -> usize {
        match self {
            ActionKind::HipKnee => 2,
            ActionKind::Knee => 1,
        }
    }

    /// Never true: every action has at least one value (for clippy's `len_without_is_empty`).
    pub fn is_empty(self) -> bool {
        false
    }
}

settings! {
    /// The nominal pattern the controller follows and the via-points the action moves.
    /// Defaults: the paper's simulation (§III).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct PatternSettings {
        /// Nominal pattern: "human" (the bundled human gait × human_scale, §III) or
        /// "state_machine" (via-points detected on the state-machine controller's recorded
        /// gait, §IV).
        pattern: PatternSource = PatternSource::Human, unit "", range Range::Finite;
        /// Amplitude scale of the human pattern for the small robot (paper Fig. 3: 0.7).
        human_scale: f64 = HUMAN_AMPLITUDE_SCALE, unit "1", range Range::Above(0.0);
        /// Via-point detection tolerance on the observed pattern (1°: 8 hip and 10 knee
        /// via-points on the human gait, close to Fig. 3).
        via_point_tolerance_rad: f64 = DEFAULT_DETECTION_TOLERANCE_RAD, unit "rad", range Range::Above(0.0);
        /// What u moves: "hip_knee" (u = (θ_hip, θ_knee), eq. 1-2, §III) or "knee"
        /// (u = (θ_knee,), eq. 20, §IV).
        action: ActionKind = ActionKind::HipKnee, unit "", range Range::Finite;
    }
}
