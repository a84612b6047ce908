//! [`RewardSettings`]: which reward a trial pays, its weights and the discount (§II-D, §IV).

use crate::settings::{named_kind, settings, Range};

named_kind! {
    /// Which reward the trial pays (§II-D, §IV).
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
    pub enum RewardKind {
        /// `"velocity_cost"`: eq. 12 per 1 ms step, `r = −w_τ·Σ τ_j² Δt + w_v·v Δt`.
        VelocityCost = "velocity_cost",
        /// `"survival"`: [`RewardSettings::survival_reward`] per completed half cycle with the
        /// body above the fall height (§IV).
        Survival = "survival",
    }
}

settings! {
    /// The reward and its discount. Defaults: eq. 12 of the paper's simulation (§II-D).
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct RewardSettings {
        /// "velocity_cost" (eq. 12 per 1 ms step, §II-D) or "survival" (survival_reward per
        /// completed half cycle above the fall height, §IV); a fall adds fall_penalty in both.
        reward: RewardKind = RewardKind::VelocityCost, unit "", range Range::Finite;
        /// w_τ in r = −w_τ Σ τ_j² Δt + w_v v Δt (eq. 12: 0.1; the paper prints the cost without
        /// its minus sign, but it is a cost).
        torque_cost_weight: f64 = 0.1, unit "1/(N^2*m^2*s)", range Range::AtLeast(0.0);
        /// w_v in eq. 12 (paper: 1): forward hip velocity v in m/s.
        velocity_weight: f64 = 1.0, unit "1/m", range Range::Finite;
        /// Reward per completed half cycle (section to section) without a fall, for reward =
        /// "survival" (§IV: 0.1).
        survival_reward: f64 = 0.1, unit "1", range Range::Finite;
        /// Reward of the step that falls (§II-D: −1), added to that step's reward.
        fall_penalty: f64 = -1.0, unit "1", range Range::Finite;
        /// γ per 1 ms step (the paper gives none). 0.9995 is a time constant of 2 s (≈ 4 steps):
        /// a half-cycle option (≈ 0.45 s) is discounted by ≈ 0.8, so that the −1 of a fall one or
        /// two steps ahead dominates the value while the reward of a 15 s walk stays bounded
        /// (V ≈ r_half/(1 − 0.8)). Each SectionResult carries γ^(ticks), so the learner needs no
        /// γ of its own.
        discount_per_step: f64 = 0.9995, unit "1", range Range::AboveUpTo(0.0, 1.0);
    }
}
