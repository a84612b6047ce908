//! The walking controller a [`WalkerConfig`] describes: its nominal pattern (the human gait or
//! the state machine's recorded one), oscillator, PD gains and debounce. The one place that
//! turns the configuration into a controller, for the simulated walker and every other plant.

use crate::controller::{ControllerParams, WalkingController};
use crate::gait::Leg;
use crate::oscillator::OscillatorParams;
use crate::pattern::{JointKind, NominalPattern};
use crate::pd::PdGains;
use crate::state_machine::{record_gait, RecordingOptions};
use crate::walker::config::{ActionKind, PatternSource, WalkerConfig};
use crate::{Error, Result};

/// The walking controller of `config` (taken as validated), at `initial_phase_rad` on the left
/// foot. With the `"state_machine"` pattern this records the state machine's gait first (a few
/// simulated seconds).
///
/// # Errors
/// [`Error::InvalidParameter`] for a pattern whose modulated via-points are missing for the
/// configured action; [`Error::GaitFailed`] if the state machine cannot record its gait.
pub(crate) fn walking_controller(config: &WalkerConfig) -> Result<WalkingController> {
    let pattern = nominal_pattern(config)?;
    check_selection(&pattern, config.action)?;
    let params = ControllerParams {
        oscillator: OscillatorParams::from_period(config.period_s, config.phase_reset_rad),
        pd: pd_gains(config),
        initial_phase_rad: config.initial_phase_rad,
        initial_stance: Leg::Left,
        min_swing_s: config.min_swing_s,
    };
    WalkingController::new(pattern, params)
}

/// The configured PD gains.
fn pd_gains(config: &WalkerConfig) -> PdGains {
    PdGains {
        position_gain_n_m_per_rad: config.position_gain,
        stance_knee_position_gain_n_m_per_rad: config.stance_knee_position_gain,
        velocity_gain_n_m_s_per_rad: config.velocity_gain,
        torque_limit_n_m: (config.torque_limit_n_m > 0.0).then_some(config.torque_limit_n_m),
    }
}

/// The nominal pattern of `config`.
fn nominal_pattern(config: &WalkerConfig) -> Result<NominalPattern> {
    match config.pattern {
        PatternSource::Human => {
            let options = crate::pattern::CsvOptions {
                tolerance_rad: config.via_point_tolerance_rad,
                ..crate::pattern::CsvOptions::human(config.human_scale)
            };
            NominalPattern::from_csv_str(crate::pattern::HUMAN_GAIT_CSV, &options)
        }
        PatternSource::StateMachine => {
            let options = RecordingOptions {
                initial_hip_velocity_m_s: config.initial_hip_velocity_m_s,
                ..RecordingOptions::default()
            };
            record_gait(
                &config.plant,
                &config.state_machine,
                &options,
                config.fall_height_m,
            )?
            .pattern(config.via_point_tolerance_rad)
        }
    }
}

/// Every joint the action moves must have selected via-points.
fn check_selection(pattern: &NominalPattern, action: ActionKind) -> Result<()> {
    let kinds: &[JointKind] = match action {
        ActionKind::HipKnee => &[JointKind::Hip, JointKind::Knee],
        ActionKind::Knee => &[JointKind::Knee],
    };
    for &kind in kinds {
        if pattern.joint(kind).selected().is_empty() {
            return Err(Error::invalid(
                "pattern",
                format!("no selected {kind:?} via-point"),
                "a pattern with via-points in the late swing of every joint the action moves",
            ));
        }
    }
    Ok(())
}
