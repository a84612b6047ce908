//! The checks at the engine's boundary, run before anything changes: the torques a plant
//! applied must be finite, the time since the last reading sane (a reading's own values are
//! checked by `SensorReading::check_finite`).

use super::Elapsed;
use crate::{Error, Result, JOINT_COUNT};

/// The applied torques must be finite, and the time since the last reading at least one tick
/// of `timestep_s` and less than `max_step_s` (half a gait period, in which one reading crosses
/// at most one section).
pub(super) fn check_elapsed(
    applied_n_m: &[f64; JOINT_COUNT],
    elapsed: Elapsed,
    max_step_s: f64,
    timestep_s: f64,
) -> Result<()> {
    if let Some(bad) = applied_n_m.iter().find(|v| !v.is_finite()) {
        return Err(Error::invalid("applied_torques", bad, "finite values"));
    }
    let max_ticks = (max_step_s / timestep_s).ceil() as u64;
    if !(1..=max_ticks).contains(&elapsed.ticks) {
        return Err(Error::invalid(
            "ticks",
            elapsed.ticks,
            &format!("1 to {max_ticks} ticks since the last reading (half a gait period)"),
        ));
    }
    if !(elapsed.dt_s.is_finite() && (0.0..max_step_s).contains(&elapsed.dt_s)) {
        return Err(Error::invalid(
            "dt",
            elapsed.dt_s,
            &format!("a time step in [0, {max_step_s}) s (half a gait period)"),
        ));
    }
    Ok(())
}
