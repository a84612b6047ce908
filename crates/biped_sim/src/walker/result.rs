//! [`SectionResult`]: what one option (section to section) returns to the learner.

use super::reward::RewardTerms;
use super::trace::Trace;
use crate::gait::Section;

/// The outcome of [`super::Walker::reset`] (the initial step) or [`super::Walker::run_option`]
/// (one option, from a Poincaré section to the next, a fall, or the end of the trial).
#[derive(Debug, Clone, PartialEq)]
pub struct SectionResult {
    /// The learner's state `x = (d, ḋ)` at the end: d = hip x minus the stance foot's contact
    /// point x, m (positive: hip ahead), and its rate, m/s (paper Fig. 1). At a section, the
    /// state on that section.
    pub x: [f64; 2],
    /// The section reached (0: φ = π/2, 1: φ = 3π/2 via [`Section::index`]), or `None` if the
    /// option ended otherwise (a fall, the time or step limit before the section).
    pub section: Option<Section>,
    /// `Σ_{k=t+1}^{t_T} γ^(k−t−1) r(k)` over the option's 1 ms steps (eq. 15), fall penalty and
    /// survival reward included.
    pub discounted_reward: f64,
    /// `γ^(t_T − t)`: γ to the power of the option's steps (multiplies V at the end in eq. 15).
    pub discount: f64,
    /// `Σ r(k)`, undiscounted.
    pub reward: f64,
    /// Plant steps (1 ms ticks) in the option; for the first result after the state machine's
    /// steps, those since its handover to the pattern (`discount` covers the whole start).
    pub ticks: u64,
    /// Whether the hip fell below the fall height (the trial is over; do not bootstrap).
    pub fell: bool,
    /// Whether the trial reached its time or step limit at the end of this option (truncated,
    /// not failed).
    pub timed_out: bool,
    /// Simulated time at the end, s since reset.
    pub time_s: f64,
    /// Touchdowns since reset (steps walked), initial steps included.
    pub steps: u32,
    /// Hip position `[x, y]` at the end, m.
    pub hip_position_m: [f64; 2],
    /// The terms of `reward` summed apart (velocity, torque cost, survival, fall penalty),
    /// undiscounted; `reward` is their sum up to rounding.
    pub reward_terms: RewardTerms,
    /// The per-tick trace, if requested.
    pub trace: Option<Trace>,
}

impl SectionResult {
    /// Whether the trial is over after this result (a fall or a limit).
    pub fn done(&self) -> bool {
        self.fell || self.timed_out
    }
}
