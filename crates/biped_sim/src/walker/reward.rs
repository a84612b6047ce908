//! The trial's reward (paper §II-D, §IV) and its discounting over one option (eq. 15).

use super::config::{RewardKind, WalkerConfig};

/// The reward function of a trial, from the [`WalkerConfig`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RewardFunction {
    kind: RewardKind,
    torque_cost_weight: f64,
    velocity_weight: f64,
    survival_reward: f64,
    fall_penalty: f64,
    timestep_s: f64,
}

impl RewardFunction {
    /// The reward function of `config`.
    pub fn new(config: &WalkerConfig) -> Self {
        Self {
            kind: config.reward,
            torque_cost_weight: config.torque_cost_weight,
            velocity_weight: config.velocity_weight,
            survival_reward: config.survival_reward,
            fall_penalty: config.fall_penalty,
            timestep_s: config.plant.timestep_s,
        }
    }

    /// Reward of one time step that applied `torques_n_m` and ended with forward hip velocity
    /// `forward_velocity_m_s`: for `"velocity_cost"` eq. 12,
    /// `−w_τ·Σ_j τ_j²·Δt + w_v·v·Δt`; for `"survival"` 0 (it pays per half cycle).
    #[inline]
    pub fn step(&self, torques_n_m: &[f64; 4], forward_velocity_m_s: f64) -> f64 {
        match self.kind {
            RewardKind::VelocityCost => {
                let effort: f64 = torques_n_m.iter().map(|t| t * t).sum();
                (-self.torque_cost_weight * effort + self.velocity_weight * forward_velocity_m_s)
                    * self.timestep_s
            }
            RewardKind::Survival => 0.0,
        }
    }

    /// Extra reward of the step that completes a half cycle (reaches the next section) without a
    /// fall: the survival reward for `"survival"`, else 0.
    pub fn half_cycle(&self) -> f64 {
        match self.kind {
            RewardKind::VelocityCost => 0.0,
            RewardKind::Survival => self.survival_reward,
        }
    }

    /// Extra reward of the step that falls (negative: a punishment).
    pub fn fall(&self) -> f64 {
        self.fall_penalty
    }
}

/// The return of one option as eq. 15 needs it: `Σ_{i<n} γ^i r_i` (the reward of the i-th step
/// after the section weighted by γ^i, i.e. γ^(k−t−1) r(k)) and `γ^n` after n steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OptionReturn {
    gamma: f64,
    /// Σ γ^i r_i so far.
    pub discounted: f64,
    /// γ^n after n steps (the weight of the next step's reward, and of V at the end).
    pub discount: f64,
    /// Σ r_i so far.
    pub undiscounted: f64,
}

impl OptionReturn {
    /// An empty return with discount `gamma` per step.
    pub fn new(gamma: f64) -> Self {
        Self {
            gamma,
            discounted: 0.0,
            discount: 1.0,
            undiscounted: 0.0,
        }
    }

    /// Adds the reward of the next step.
    #[inline]
    pub fn push(&mut self, reward: f64) {
        self.discounted += self.discount * reward;
        self.undiscounted += reward;
        self.discount *= self.gamma;
    }
}
