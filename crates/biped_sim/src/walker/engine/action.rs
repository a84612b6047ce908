//! The action `u` of an option, checked and mapped onto the controller's via-point offsets.

use crate::walker::config::ActionKind;
use crate::{Action, Error, Result};

/// Largest accepted magnitude of an action's offsets, rad: a quarter turn, 2.6 times the
/// presets' ±0.6 rad action clip. A larger offset would put the joint targets far beyond the
/// joint stops (hip ±1.6 rad, knee −0.4…2.4 rad) and drive the servo against them.
pub const MAX_ACTION_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// `u` (`[θ_hip, θ_knee]` for `"hip_knee"`, `[θ_knee]` for `"knee"`, rad) as the offsets of
/// the selected via-points (eq. 1-2 / 20).
///
/// # Errors
/// [`Error::InvalidParameter`] for a `u` of the wrong length, with a non-finite value or one
/// beyond [`MAX_ACTION_RAD`].
pub(crate) fn parse(kind: ActionKind, u: &[f64]) -> Result<Action> {
    let expected = kind.len();
    if u.len() != expected {
        return Err(Error::invalid(
            "u",
            format!("{} values", u.len()),
            &format!("{expected} value(s) for action {:?}", kind.name()),
        ));
    }
    if u.iter().any(|v| !v.is_finite() || v.abs() > MAX_ACTION_RAD) {
        return Err(Error::invalid(
            "u",
            format!("{u:?}"),
            &format!("finite offsets of at most {MAX_ACTION_RAD} rad in magnitude"),
        ));
    }
    Ok(match kind {
        ActionKind::HipKnee => Action {
            hip_rad: u[0],
            knee_rad: u[1],
        },
        ActionKind::Knee => Action {
            hip_rad: 0.0,
            knee_rad: u[0],
        },
    })
}
