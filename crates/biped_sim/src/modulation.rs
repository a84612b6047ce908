//! Online modulation of the nominal pattern by the learner's action (paper eq. 1-2 and 20).
//!
//! # Which via-points an action moves, for which leg, and why
//! An action chosen at the Poincaré section φ = π/2 acts on the **right** leg, one chosen at
//! φ = 3π/2 on the **left** leg: the leg that is in swing at the section and touches down in the
//! coming half cycle (near φ = π, respectively 2π). Its foot placement is what shapes the coming
//! step and hence the state at the next section, the quantity the learned Poincaré map predicts.
//! In that leg's own phase ψ (0 = its touchdown) a half cycle from the section spans the
//! **modulation window** ψ ∈ [3π/2, 5π/2] (75 % of its cycle to 25 % of the next), the same for
//! both legs by symmetry.
//!
//! The action `u = (θ_hip^act, θ_knee^act)` shifts the selected via-points of that leg by the
//! same offset per joint (eq. 1-2; eq. 20 for the robot is `θ_hip^act = 0`). The default
//! selection ([`crate::pattern::selection::default_selection`], beside the window constants, so
//! that the pattern can hold its selection without depending on this module) takes, in the late
//! swing ψ ∈ (3π/2, 2π) before touchdown:
//! - hip (n_hip = 1): the via-point of maximum hip flexion, where the swing foot is placed;
//! - knee (n_knee = 2): the last two via-points, the knee extension that sets the leg length
//!   at touchdown (the paper's "via-points that correspond to foot placement", §IV).
//!
//! On the bundled human pattern (scale 0.7, 1° tolerance) these are the hip via-point at 90 % of
//! the cycle (19.4°) and the knee via-points at 83 % (41.2°) and 89 % (27.5°).
//!
//! # Continuity
//! The modulated trajectory of the swing leg is `nominal(ψ) + correction(ψ)`, where the
//! correction is the minimum-jerk trajectory on [ψ_now, 5π/2] that starts from the previous
//! correction's position, velocity and acceleration at ψ_now (zero at a section, where the
//! previous half cycle's correction has ended), passes through the offset at every selected
//! via-point and through zero at every other via-point in the window, and ends at zero with zero
//! velocity and acceleration. Because the interpolant is linear in its data, nominal plus
//! correction is exactly the minimum-jerk trajectory through the shifted via-points that joins the
//! previous desired motion continuously in position, velocity and acceleration and rejoins the
//! nominal at the window end. With all offsets zero there is no correction and the desired
//! trajectory is the nominal one bit for bit. Via-points already passed when the action arrives,
//! or closer than [`MIN_KNOT_GAP_RAD`] to the current phase or to the window end, are not moved.

use crate::gait::{leg_phase, Leg};
use crate::minjerk::{Boundary, MinJerk};
use crate::pattern::selection::window_phase;
pub use crate::pattern::selection::{WINDOW_END_RAD, WINDOW_START_RAD};
use crate::pattern::{JointKind, NominalPattern};
use crate::{Error, Result};

/// Minimum phase distance (rad) between the current phase or the window end and a via-point
/// of the correction: closer via-points would need an unbounded jerk and are left unmoved.
pub const MIN_KNOT_GAP_RAD: f64 = 1e-3;

/// The learner's action: offsets added to the selected via-points, rad (eq. 1-2). Positive is
/// more flexion.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Action {
    /// θ_hip^act: offset of the selected hip via-points, rad.
    pub hip_rad: f64,
    /// θ_knee^act: offset of the selected knee via-points, rad.
    pub knee_rad: f64,
}

impl Action {
    /// The offset for `kind`, rad.
    pub fn offset(&self, kind: JointKind) -> f64 {
        match kind {
            JointKind::Hip => self.hip_rad,
            JointKind::Knee => self.knee_rad,
        }
    }
}

/// An active modulation: the corrections added to one leg's nominal hip and knee trajectories
/// during the current half cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Modulation {
    leg: Leg,
    action: Action,
    /// Start of the corrections, in window coordinates of the leg's phase, rad.
    start_rad: f64,
    /// Corrections over window-coordinate leg phase, `[hip, knee]`; `None` is zero.
    corrections: [Option<MinJerk>; 2],
}

impl Modulation {
    /// The modulation for `action` applied at gait phase `phase_rad` ∈ [0, 2π) to `leg` (the
    /// swing leg of the current half cycle), continuing `previous` (the modulation active now, if
    /// any) continuously. Errors if the action is not finite.
    pub fn new(
        pattern: &NominalPattern,
        leg: Leg,
        phase_rad: f64,
        action: Action,
        previous: Option<&Modulation>,
    ) -> Result<Self> {
        for (name, value) in [
            ("hip action", action.hip_rad),
            ("knee action", action.knee_rad),
        ] {
            if !value.is_finite() {
                return Err(Error::invalid(name, value, "a finite offset in rad"));
            }
        }
        let start_rad = window_phase(leg_phase(phase_rad, leg));
        let mut corrections = [None, None];
        for kind in [JointKind::Hip, JointKind::Knee] {
            let initial: [f64; 3] = std::array::from_fn(|order| {
                previous.map_or(0.0, |m| m.correction(kind, leg, phase_rad, order))
            });
            corrections[kind.index()] =
                build_correction(pattern, kind, start_rad, initial, action.offset(kind))?;
        }
        Ok(Self {
            leg,
            action,
            start_rad,
            corrections,
        })
    }

    /// The modulated leg.
    pub fn leg(&self) -> Leg {
        self.leg
    }

    /// The action this modulation applies.
    pub fn action(&self) -> Action {
        self.action
    }

    /// The correction (rad, or its `order`-th derivative per rad of phase) added to the nominal
    /// trajectory of `kind` on `leg` at gait phase `phase_rad`: zero for the other leg and
    /// outside the window.
    #[inline]
    pub fn correction(&self, kind: JointKind, leg: Leg, phase_rad: f64, order: usize) -> f64 {
        if leg != self.leg {
            return 0.0;
        }
        match &self.corrections[kind.index()] {
            None => 0.0,
            Some(correction) => {
                let u = window_phase(leg_phase(phase_rad, leg));
                if u < self.start_rad || u > WINDOW_END_RAD {
                    0.0
                } else {
                    correction.derivative(u, order)
                }
            }
        }
    }

    /// Whether this modulation changes `kind` on `leg` at all.
    #[inline]
    pub fn affects(&self, kind: JointKind, leg: Leg) -> bool {
        leg == self.leg && self.corrections[kind.index()].is_some()
    }
}

/// The correction of one joint kind over window-coordinate leg phase [start, 5π/2], or `None`
/// when all its data are zero.
fn build_correction(
    pattern: &NominalPattern,
    kind: JointKind,
    start_rad: f64,
    initial: [f64; 3],
    offset_rad: f64,
) -> Result<Option<MinJerk>> {
    if start_rad > WINDOW_END_RAD - MIN_KNOT_GAP_RAD {
        // Too late in the half cycle to move anything; the previous correction is within
        // O(gap³) of zero here.
        return Ok(None);
    }
    let joint = pattern.joint(kind);
    let mut knots: Vec<(f64, f64)> = joint
        .via_points()
        .times
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let value = if joint.selected().contains(&i) {
                offset_rad
            } else {
                0.0
            };
            (window_phase(p), value)
        })
        .filter(|&(u, _)| u > start_rad + MIN_KNOT_GAP_RAD && u < WINDOW_END_RAD - MIN_KNOT_GAP_RAD)
        .collect();
    if initial.iter().all(|&v| v == 0.0) && knots.iter().all(|&(_, v)| v == 0.0) {
        return Ok(None);
    }
    knots.sort_by(|a, b| a.0.total_cmp(&b.0));
    let times: Vec<f64> = std::iter::once(start_rad)
        .chain(knots.iter().map(|k| k.0))
        .chain(std::iter::once(WINDOW_END_RAD))
        .collect();
    let values: Vec<f64> = std::iter::once(initial[0])
        .chain(knots.iter().map(|k| k.1))
        .chain(std::iter::once(0.0))
        .collect();
    let boundary = Boundary::Clamped {
        start: [initial[1], initial[2]],
        end: [0.0, 0.0],
    };
    MinJerk::new(&times, &values, boundary).map(Some)
}
