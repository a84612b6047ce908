//! Which via-points of a pattern the learner's action moves: the modulation window and the
//! selection of via-points inside it (the reasons are in [`crate::modulation`]'s docs).
//!
//! The pattern stores its selection and [`crate::modulation`] reads it; both use the window
//! declared here, so the dependency runs one way (modulation → pattern).

use std::f64::consts::{FRAC_PI_2, TAU};

use super::JointKind;
use crate::minjerk::ViaPoints;
use crate::{Error, Result};

/// Start of the modulation window in the swing leg's phase, rad (3π/2: the section).
pub const WINDOW_START_RAD: f64 = 3.0 * FRAC_PI_2;
/// End of the modulation window in the swing leg's phase, rad (5π/2: the next section).
pub const WINDOW_END_RAD: f64 = 5.0 * FRAC_PI_2;

/// A leg phase (rad, [0, 2π)) in window coordinates: [3π/2, 5π/2).
#[inline]
pub(crate) fn window_phase(leg_phase_rad: f64) -> f64 {
    if leg_phase_rad >= WINDOW_START_RAD {
        leg_phase_rad
    } else {
        leg_phase_rad + TAU
    }
}

/// The default selection for `kind` on `via_points` (see [`crate::modulation`]): hip, the maximum in
/// the late swing ψ ∈ (3π/2, 2π); knee, the last two there. Fewer if fewer exist.
pub fn default_selection(kind: JointKind, via_points: &ViaPoints) -> Vec<usize> {
    let late_swing: Vec<usize> = (0..via_points.times.len())
        .filter(|&i| via_points.times[i] > WINDOW_START_RAD)
        .collect();
    match kind {
        JointKind::Hip => late_swing
            .iter()
            .copied()
            .reduce(|best, i| {
                if via_points.values[i] > via_points.values[best] {
                    i
                } else {
                    best
                }
            })
            .into_iter()
            .collect(),
        JointKind::Knee => late_swing[late_swing.len().saturating_sub(2)..].to_vec(),
    }
}

/// Checks a selection: indices in range, no repeats, each via-point strictly inside the window.
/// Returns it sorted.
pub(crate) fn validated_selection(
    name: &str,
    via_points: &ViaPoints,
    indices: &[usize],
) -> Result<Vec<usize>> {
    let mut sorted = indices.to_vec();
    sorted.sort_unstable();
    for (position, &i) in sorted.iter().enumerate() {
        let Some(&phase) = via_points.times.get(i) else {
            return Err(Error::invalid(
                name,
                i,
                &format!("via-point indices below {}", via_points.times.len()),
            ));
        };
        if position > 0 && sorted[position - 1] == i {
            return Err(Error::invalid(name, i, "each via-point index at most once"));
        }
        let window = window_phase(phase);
        if !(window > WINDOW_START_RAD && window < WINDOW_END_RAD) {
            return Err(Error::invalid(
                name,
                format!("index {i} at leg phase {phase} rad"),
                "via-points inside the modulation window (3π/2, 5π/2) of the swing leg",
            ));
        }
    }
    Ok(sorted)
}
