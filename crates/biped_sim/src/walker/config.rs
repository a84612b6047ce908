//! [`WalkerConfig`]: every setting of a simulated trial, each a named parameter with its unit
//! and the reason for its value, enumerable and settable by key (so that Python passes a dict).
//!
//! Keys: the walker's own (below), `plant.<key>` for every [`BipedParams`] value and
//! `state_machine.<key>` for every [`StateMachineParams`] value.

use std::f64::consts::{FRAC_PI_2, PI};

use super::push::{HipPushes, MAX_PUSHES};
use crate::plant::BipedParams;
use crate::state_machine::StateMachineParams;
use crate::{Error, Result};

/// Longest accepted gait period, s: ten times the paper's 0.9 s. A slower oscillator would not
/// reach its next Poincaré section within any sane trial.
pub const MAX_PERIOD_S: f64 = 10.0;

/// Most time steps a trial may last (`time_limit_s / plant.timestep_s`): one simulated hour at
/// 1 ms, about half a minute of computing. Longer trials would make a call that seems hung.
pub const MAX_TRIAL_TICKS: f64 = 3.6e6;

/// Largest accepted `step_limit` and `state_machine_steps`: far more steps than a one-hour
/// trial can walk.
pub const MAX_TRIAL_STEPS: u32 = 100_000;

/// Where the nominal pattern comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PatternSource {
    /// `"human"`: the bundled human gait, amplitude × [`WalkerConfig::human_scale`] (§III).
    Human,
    /// `"state_machine"`: the gait recorded from the state-machine controller (§IV).
    StateMachine,
}

/// What the action `u` moves (eq. 1-2, eq. 20).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ActionKind {
    /// `"hip_knee"`: `u = (θ_hip^act, θ_knee^act)` (§III).
    HipKnee,
    /// `"knee"`: `u = (θ_knee^act,)` (eq. 20, §IV).
    Knee,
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

/// Which reward the trial pays (§II-D, §IV).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum RewardKind {
    /// `"velocity_cost"`: eq. 12 per 1 ms step, `r = −w_τ·Σ τ_j² Δt + w_v·v Δt`.
    VelocityCost,
    /// `"survival"`: [`WalkerConfig::survival_reward`] per completed half cycle with the body
    /// above the fall height (§IV).
    Survival,
}

/// A configuration value: a number or a name (for the kinds).
#[derive(Debug, Clone, PartialEq)]
pub enum ConfigValue {
    /// A number in the entry's unit.
    Number(f64),
    /// A name, for [`PatternSource`], [`ActionKind`] and [`RewardKind`].
    Text(String),
}

impl std::fmt::Display for ConfigValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ConfigValue::Number(value) => write!(f, "{value}"),
            ConfigValue::Text(name) => write!(f, "{name:?}"),
        }
    }
}

/// One documented setting, as listed by [`WalkerConfig::entries`].
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigEntry {
    /// The key (`"period_s"`, `"plant.foot_radius_m"`, ...).
    pub key: String,
    /// The value in use.
    pub value: ConfigValue,
    /// SI unit, `"1"` for counts and ratios, `""` for names.
    pub unit: &'static str,
    /// What it means and why it has its default.
    pub doc: &'static str,
}

/// Every setting of a simulated trial. [`Default`] is the paper's simulation (§III);
/// [`WalkerConfig::robot`] its real-robot protocol (§IV) run against the simulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkerConfig {
    /// The simulated robot.
    pub plant: BipedParams,
    /// The state-machine controller (initial steps and the `"state_machine"` pattern).
    pub state_machine: StateMachineParams,
    /// Gait period T, s.
    pub period_s: f64,
    /// φ_reset, rad.
    pub phase_reset_rad: f64,
    /// Touchdown debounce of the walking controller, s.
    pub min_swing_s: f64,
    /// PD position gain k, N·m/rad.
    pub position_gain: f64,
    /// PD position gain of the stance knee, N·m/rad.
    pub stance_knee_position_gain: f64,
    /// PD velocity gain b, N·m·s/rad.
    pub velocity_gain: f64,
    /// Torque limit, N·m; 0 for none.
    pub torque_limit_n_m: f64,
    /// Nominal pattern source.
    pub pattern: PatternSource,
    /// Amplitude scale of the human pattern.
    pub human_scale: f64,
    /// Via-point detection tolerance, rad.
    pub via_point_tolerance_rad: f64,
    /// What `u` moves.
    pub action: ActionKind,
    /// Which reward.
    pub reward: RewardKind,
    /// w_τ of eq. 12.
    pub torque_cost_weight: f64,
    /// w_v of eq. 12.
    pub velocity_weight: f64,
    /// Reward per completed half cycle (survival reward).
    pub survival_reward: f64,
    /// Fall height, m.
    pub fall_height_m: f64,
    /// Reward on a fall.
    pub fall_penalty: f64,
    /// γ per 1 ms step.
    pub discount_per_step: f64,
    /// Trial time limit, s.
    pub time_limit_s: f64,
    /// Trial step (touchdown) limit; 0 for none.
    pub step_limit: u32,
    /// Touchdowns driven by the state machine before the pattern takes over.
    pub state_machine_steps: u32,
    /// Phase at which the pattern starts after the initial step, rad.
    pub initial_phase_rad: f64,
    /// Initial forward hip velocity, m/s.
    pub initial_hip_velocity_m_s: f64,
    /// Half-width of the uniform noise on the initial joint angles, rad.
    pub initial_angle_noise_rad: f64,
    /// Half-width of the uniform noise on the initial hip velocity, m/s.
    pub initial_velocity_noise_m_s: f64,
    /// Horizontal impulses on the hip during the trial (none by default).
    pub pushes: HipPushes,
}

impl Default for WalkerConfig {
    fn default() -> Self {
        Self::simulation()
    }
}

/// Walker keys: `(key, unit, doc)`, in the order of [`WalkerConfig::entries`].
const WALKER_KEYS: [(&str, &str, &str); 25] = [
    ("period_s", "s", "Gait period T of the phase oscillator (ω = 2π/T): 0.9 s in the paper's simulation (§III), 0.84 s on its robot (§IV)."),
    ("phase_reset_rad", "rad", "φ_reset: the phase set at left touchdown (π + φ_reset at right): 0.7 rad in simulation (§II-C), 0.3 on the robot (§IV)."),
    ("min_swing_s", "s", "Touchdown debounce, in [0, T/2): a rising edge of the swing foot's contact earlier than this after the last touchdown is a bounce or a scuff (no phase reset, no stance switch; the paper states no rule). 0.15 s: the simulated swing foot scuffs the ground up to 0.094 s after the other foot's touchdown, real steps take at least 0.3 s (see biped_sim::stance)."),
    ("position_gain", "N*m/rad", "PD position gain k of eq. 11 for every joint but the stance knee (paper: 4.0)."),
    ("stance_knee_position_gain", "N*m/rad", "PD position gain of the stance leg's knee (paper: 9.0)."),
    ("velocity_gain", "N*m*s/rad", "PD velocity gain b of eq. 11 (paper: 0.1)."),
    ("torque_limit_n_m", "N*m", "Symmetric joint torque limit; 0 for none (the paper states none)."),
    ("pattern", "", "Nominal pattern: \"human\" (the bundled human gait × human_scale, §III) or \"state_machine\" (via-points detected on the state-machine controller's recorded gait, §IV)."),
    ("human_scale", "1", "Amplitude scale of the human pattern for the small robot (paper Fig. 3: 0.7)."),
    ("via_point_tolerance_rad", "rad", "Via-point detection tolerance on the observed pattern (1°: 8 hip and 10 knee via-points on the human gait, close to Fig. 3)."),
    ("action", "", "What u moves: \"hip_knee\" (u = (θ_hip, θ_knee), eq. 1-2, §III) or \"knee\" (u = (θ_knee,), eq. 20, §IV)."),
    ("reward", "", "\"velocity_cost\" (eq. 12 per 1 ms step, §II-D) or \"survival\" (survival_reward per completed half cycle above the fall height, §IV); a fall adds fall_penalty in both."),
    ("torque_cost_weight", "1/(N^2*m^2*s)", "w_τ in r = −w_τ Σ τ_j² Δt + w_v v Δt (eq. 12: 0.1; the paper prints the cost without its minus sign, but it is a cost)."),
    ("velocity_weight", "1/m", "w_v in eq. 12 (paper: 1): forward hip velocity v in m/s."),
    ("survival_reward", "1", "Reward per completed half cycle (section to section) without a fall, for reward = \"survival\" (§IV: 0.1)."),
    ("fall_height_m", "m", "The trial ends with a fall when the hip drops below this height (§II-D: 0.38 m)."),
    ("fall_penalty", "1", "Reward of the step that falls (§II-D: −1), added to that step's reward."),
    ("discount_per_step", "1", "γ per 1 ms step (the paper gives none). 0.9995 is a time constant of 2 s (≈ 4 steps): a half-cycle option (≈ 0.45 s) is discounted by ≈ 0.8, so that the −1 of a fall one or two steps ahead dominates the value while the reward of a 15 s walk stays bounded (V ≈ r_half/(1 − 0.8)). Each SectionResult carries γ^(ticks), so the learner needs no γ of its own."),
    ("time_limit_s", "s", "Trial time limit, simulated seconds from reset, initial step included (§III: 15 s, about 30 steps)."),
    ("step_limit", "1", "Trial step limit, touchdowns since reset; 0 for none (§IV: 30 steps on the robot)."),
    ("state_machine_steps", "1", "Touchdowns driven by the state-machine controller before the pattern takes over (§IV: 6 on the robot; 0 in simulation, where the manually designed initial step starts the pattern)."),
    ("initial_phase_rad", "rad", "With state_machine_steps = 0: the phase, in [0, π/2), at which the robot starts in single support on its left foot in the pattern's posture; the pattern runs from there to the first section φ = π/2. Default φ_reset: the instant after a left touchdown (see walker::initial_step)."),
    ("initial_hip_velocity_m_s", "m/s", "Forward hip velocity of the initial state (the push that starts the gait): 0.35 m/s, about the mean speed of the pattern's gait, so that neither u = 0 nor a constant offset walks on its own (see the README)."),
    ("initial_angle_noise_rad", "rad", "Half-width of the uniform noise added to the four initial joint angles, drawn from the reset seed (0: deterministic start)."),
    ("initial_velocity_noise_m_s", "m/s", "Half-width of the uniform noise added to the initial hip velocity, drawn from the reset seed (0: none)."),
];

/// Via-point tolerance of the robot preset, rad (≈ 2.9°): the state machine's gait switches
/// targets abruptly, so at 1° it yields 25 hip and 39 knee via-points; at 0.05 rad a handful
/// per joint, as in the paper's Fig. 8, and the last knee via-points are the late-swing knee
/// extension that places the foot.
pub const ROBOT_VIA_POINT_TOLERANCE_RAD: f64 = 0.05;

/// Prefix of the plant's keys.
const PLANT_PREFIX: &str = "plant.";
/// Prefix of the state machine's keys.
const STATE_MACHINE_PREFIX: &str = "state_machine.";

impl WalkerConfig {
    /// The paper's simulation (§III): human pattern × 0.7, T = 0.9 s, φ_reset = 0.7 rad,
    /// u = (θ_hip, θ_knee), eq. 12 reward, 15 s trials started by the manually designed initial
    /// step.
    pub fn simulation() -> Self {
        Self {
            plant: BipedParams::default(),
            state_machine: StateMachineParams::default(),
            period_s: 0.9,
            phase_reset_rad: 0.7,
            min_swing_s: crate::stance::DEFAULT_MIN_SWING_S,
            position_gain: 4.0,
            stance_knee_position_gain: 9.0,
            velocity_gain: 0.1,
            torque_limit_n_m: 0.0,
            pattern: PatternSource::Human,
            human_scale: crate::pattern::HUMAN_AMPLITUDE_SCALE,
            via_point_tolerance_rad: crate::pattern::DEFAULT_DETECTION_TOLERANCE_RAD,
            action: ActionKind::HipKnee,
            reward: RewardKind::VelocityCost,
            torque_cost_weight: 0.1,
            velocity_weight: 1.0,
            survival_reward: 0.1,
            fall_height_m: 0.38,
            fall_penalty: -1.0,
            discount_per_step: 0.9995,
            time_limit_s: 15.0,
            step_limit: 0,
            state_machine_steps: 0,
            initial_phase_rad: 0.7,
            initial_hip_velocity_m_s: 0.35,
            initial_angle_noise_rad: 0.0,
            initial_velocity_noise_m_s: 0.0,
            pushes: HipPushes::default(),
        }
    }

    /// The paper's real-robot protocol (§IV) against the simulator: the state-machine pattern,
    /// T = 0.84 s, φ_reset = 0.3 rad, knee-only action, survival reward, the state machine for
    /// the first 6 steps, trials of 30 steps. The time limit is raised to 60 s so that the step
    /// limit ends a successful trial (30 steps take about 13 s at T = 0.84 s).
    pub fn robot() -> Self {
        Self {
            period_s: 0.84,
            phase_reset_rad: 0.3,
            pattern: PatternSource::StateMachine,
            action: ActionKind::Knee,
            reward: RewardKind::Survival,
            time_limit_s: 60.0,
            step_limit: 30,
            state_machine_steps: 6,
            initial_phase_rad: 0.3,
            via_point_tolerance_rad: ROBOT_VIA_POINT_TOLERANCE_RAD,
            ..Self::simulation()
        }
    }

    /// A named preset: `"simulation"` ([`Self::simulation`]) or `"robot"` ([`Self::robot`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for another name.
    pub fn preset(name: &str) -> Result<Self> {
        match name {
            "simulation" | "sim" => Ok(Self::simulation()),
            "robot" => Ok(Self::robot()),
            other => Err(Error::invalid(
                "preset",
                format!("{other:?}"),
                "\"simulation\" (or \"sim\") or \"robot\"",
            )),
        }
    }

    /// Every setting, walker keys first (the push slots `push<i>_*` last among them), then
    /// `plant.*` and `state_machine.*`.
    pub fn entries(&self) -> Vec<ConfigEntry> {
        let mut entries: Vec<ConfigEntry> = WALKER_KEYS
            .iter()
            .filter_map(|&(key, unit, doc)| {
                Some(ConfigEntry {
                    key: key.to_owned(),
                    value: self.walker_value(key)?,
                    unit,
                    doc,
                })
            })
            .collect();
        entries.extend(
            HipPushes::keys().map(|(key, unit, doc, slot, field)| ConfigEntry {
                key,
                value: ConfigValue::Number(self.pushes.get(slot, field)),
                unit,
                doc,
            }),
        );
        entries.extend(self.plant.entries().into_iter().map(|e| ConfigEntry {
            key: format!("{PLANT_PREFIX}{}", e.key),
            value: ConfigValue::Number(e.value),
            unit: e.unit,
            doc: e.doc,
        }));
        entries.extend(
            self.state_machine
                .entries()
                .into_iter()
                .map(|(key, value, unit, doc)| ConfigEntry {
                    key: format!("{STATE_MACHINE_PREFIX}{key}"),
                    value: ConfigValue::Number(value),
                    unit,
                    doc,
                }),
        );
        entries
    }

    /// The value of a walker key (`None` only for a key missing from this match, which a test
    /// rules out).
    fn walker_value(&self, key: &str) -> Option<ConfigValue> {
        let number = ConfigValue::Number;
        Some(match key {
            "period_s" => number(self.period_s),
            "phase_reset_rad" => number(self.phase_reset_rad),
            "min_swing_s" => number(self.min_swing_s),
            "position_gain" => number(self.position_gain),
            "stance_knee_position_gain" => number(self.stance_knee_position_gain),
            "velocity_gain" => number(self.velocity_gain),
            "torque_limit_n_m" => number(self.torque_limit_n_m),
            "pattern" => ConfigValue::Text(pattern_name(self.pattern).to_owned()),
            "human_scale" => number(self.human_scale),
            "via_point_tolerance_rad" => number(self.via_point_tolerance_rad),
            "action" => ConfigValue::Text(action_name(self.action).to_owned()),
            "reward" => ConfigValue::Text(reward_name(self.reward).to_owned()),
            "torque_cost_weight" => number(self.torque_cost_weight),
            "velocity_weight" => number(self.velocity_weight),
            "survival_reward" => number(self.survival_reward),
            "fall_height_m" => number(self.fall_height_m),
            "fall_penalty" => number(self.fall_penalty),
            "discount_per_step" => number(self.discount_per_step),
            "time_limit_s" => number(self.time_limit_s),
            "step_limit" => number(f64::from(self.step_limit)),
            "state_machine_steps" => number(f64::from(self.state_machine_steps)),
            "initial_phase_rad" => number(self.initial_phase_rad),
            "initial_hip_velocity_m_s" => number(self.initial_hip_velocity_m_s),
            "initial_angle_noise_rad" => number(self.initial_angle_noise_rad),
            "initial_velocity_noise_m_s" => number(self.initial_velocity_noise_m_s),
            _ => return None,
        })
    }

    /// Number of walker keys, the push slots' included (without `plant.*` and
    /// `state_machine.*`).
    pub const WALKER_KEY_COUNT: usize = WALKER_KEYS.len() + 2 * MAX_PUSHES;

    /// Whether `key` names a setting.
    pub fn has_key(&self, key: &str) -> bool {
        self.entries().iter().any(|e| e.key == key)
    }

    /// Sets the setting named `key` without validating the whole configuration (call
    /// [`Self::validate`] after the last change).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming `key` if it is unknown, or if the value has the wrong
    /// type (a name for a number or the reverse), an unknown name, or a count that is not a
    /// whole number in range.
    pub fn set(&mut self, key: &str, value: ConfigValue) -> Result<()> {
        if let Some(plant_key) = key.strip_prefix(PLANT_PREFIX) {
            return self.plant.set(plant_key, number(key, &value)?);
        }
        if let Some(machine_key) = key.strip_prefix(STATE_MACHINE_PREFIX) {
            return self.state_machine.set(machine_key, number(key, &value)?);
        }
        if let Some((slot, field)) = HipPushes::parse_key(key) {
            self.pushes.set(slot, field, number(key, &value)?);
            return Ok(());
        }
        match key {
            "pattern" => self.pattern = parse_pattern(&text(key, &value)?)?,
            "action" => self.action = parse_action(&text(key, &value)?)?,
            "reward" => self.reward = parse_reward(&text(key, &value)?)?,
            "step_limit" => self.step_limit = count(key, number(key, &value)?)?,
            "state_machine_steps" => self.state_machine_steps = count(key, number(key, &value)?)?,
            _ => {
                let slot = match key {
                    "period_s" => &mut self.period_s,
                    "phase_reset_rad" => &mut self.phase_reset_rad,
                    "min_swing_s" => &mut self.min_swing_s,
                    "position_gain" => &mut self.position_gain,
                    "stance_knee_position_gain" => &mut self.stance_knee_position_gain,
                    "velocity_gain" => &mut self.velocity_gain,
                    "torque_limit_n_m" => &mut self.torque_limit_n_m,
                    "human_scale" => &mut self.human_scale,
                    "via_point_tolerance_rad" => &mut self.via_point_tolerance_rad,
                    "torque_cost_weight" => &mut self.torque_cost_weight,
                    "velocity_weight" => &mut self.velocity_weight,
                    "survival_reward" => &mut self.survival_reward,
                    "fall_height_m" => &mut self.fall_height_m,
                    "fall_penalty" => &mut self.fall_penalty,
                    "discount_per_step" => &mut self.discount_per_step,
                    "time_limit_s" => &mut self.time_limit_s,
                    "initial_phase_rad" => &mut self.initial_phase_rad,
                    "initial_hip_velocity_m_s" => &mut self.initial_hip_velocity_m_s,
                    "initial_angle_noise_rad" => &mut self.initial_angle_noise_rad,
                    "initial_velocity_noise_m_s" => &mut self.initial_velocity_noise_m_s,
                    _ => {
                        return Err(Error::invalid(
                            "config",
                            format!("unknown key {key:?}"),
                            "a key listed by WalkerConfig::entries",
                        ))
                    }
                };
                *slot = number(key, &value)?;
            }
        }
        Ok(())
    }

    /// Applies several settings; all unknown keys are reported together (sorted), and nothing
    /// changes unless every setting is accepted and the result validates.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the unknown keys, or the first bad value.
    pub fn with_overrides<'a>(
        &self,
        overrides: impl IntoIterator<Item = (&'a str, ConfigValue)>,
    ) -> Result<Self> {
        let overrides: Vec<(&str, ConfigValue)> = overrides.into_iter().collect();
        let known: Vec<String> = self.entries().into_iter().map(|e| e.key).collect();
        let mut unknown: Vec<&str> = overrides
            .iter()
            .map(|(key, _)| *key)
            .filter(|key| !known.iter().any(|k| k == key))
            .collect();
        if !unknown.is_empty() {
            unknown.sort_unstable();
            return Err(Error::invalid(
                "config",
                format!("unknown keys {unknown:?}"),
                "keys listed by WalkerConfig::entries (walker keys, plant.*, state_machine.*)",
            ));
        }
        let mut config = *self;
        for (key, value) in overrides {
            config.set(key, value)?;
        }
        config.validate()?;
        Ok(config)
    }

    /// Checks every setting, naming the first bad one.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] with the key, the value and the accepted range.
    pub fn validate(&self) -> Result<()> {
        self.plant.validate()?;
        self.state_machine.validate()?;
        self.pushes.validate()?;
        for entry in self.entries() {
            if let ConfigValue::Number(value) = entry.value {
                if !value.is_finite() {
                    return Err(Error::invalid(&entry.key, value, "a finite number"));
                }
            }
        }
        let checks: [(&str, f64, bool, &str); 17] = [
            (
                "period_s",
                self.period_s,
                self.period_s > 0.0,
                "a period > 0 s",
            ),
            (
                "phase_reset_rad",
                self.phase_reset_rad,
                (0.0..PI).contains(&self.phase_reset_rad),
                "a phase in [0, π) rad",
            ),
            (
                "min_swing_s",
                self.min_swing_s,
                (0.0..self.period_s / 2.0).contains(&self.min_swing_s),
                "a time in [0, period_s / 2) s",
            ),
            (
                "position_gain",
                self.position_gain,
                self.position_gain >= 0.0,
                "a gain >= 0",
            ),
            (
                "stance_knee_position_gain",
                self.stance_knee_position_gain,
                self.stance_knee_position_gain >= 0.0,
                "a gain >= 0",
            ),
            (
                "velocity_gain",
                self.velocity_gain,
                self.velocity_gain >= 0.0,
                "a gain >= 0",
            ),
            (
                "torque_limit_n_m",
                self.torque_limit_n_m,
                self.torque_limit_n_m >= 0.0,
                "a limit > 0 N·m, or 0 for none",
            ),
            (
                "human_scale",
                self.human_scale,
                self.human_scale > 0.0,
                "a scale > 0",
            ),
            (
                "via_point_tolerance_rad",
                self.via_point_tolerance_rad,
                self.via_point_tolerance_rad > 0.0,
                "a tolerance > 0 rad",
            ),
            (
                "torque_cost_weight",
                self.torque_cost_weight,
                self.torque_cost_weight >= 0.0,
                "a weight >= 0 (the cost is subtracted)",
            ),
            (
                "fall_height_m",
                self.fall_height_m,
                self.fall_height_m > 0.0,
                "a height > 0 m",
            ),
            (
                "discount_per_step",
                self.discount_per_step,
                self.discount_per_step > 0.0 && self.discount_per_step <= 1.0,
                "a discount in (0, 1]",
            ),
            (
                "time_limit_s",
                self.time_limit_s,
                self.time_limit_s > 0.0,
                "a time limit > 0 s",
            ),
            (
                "initial_phase_rad",
                self.initial_phase_rad,
                (0.0..FRAC_PI_2).contains(&self.initial_phase_rad),
                "a phase in [0, π/2) rad (before the first section)",
            ),
            (
                "initial_angle_noise_rad",
                self.initial_angle_noise_rad,
                self.initial_angle_noise_rad >= 0.0,
                "a half-width >= 0 rad",
            ),
            (
                "initial_velocity_noise_m_s",
                self.initial_velocity_noise_m_s,
                self.initial_velocity_noise_m_s >= 0.0,
                "a half-width >= 0 m/s",
            ),
            (
                "period_s",
                self.period_s,
                self.period_s / 2.0 > self.plant.timestep_s,
                "a half period longer than one time step",
            ),
        ];
        for (key, value, ok, expected) in checks {
            if !ok {
                return Err(Error::invalid(key, value, expected));
            }
        }
        self.validate_duration()
    }

    /// A trial must end in a sane time: bounded simulated time, gait period and step counts.
    fn validate_duration(&self) -> Result<()> {
        if self.period_s > MAX_PERIOD_S {
            return Err(Error::invalid(
                "period_s",
                self.period_s,
                &format!("a period of at most {MAX_PERIOD_S} s"),
            ));
        }
        let ticks = self.time_limit_s / self.plant.timestep_s;
        if ticks > MAX_TRIAL_TICKS {
            return Err(Error::invalid(
                "time_limit_s",
                self.time_limit_s,
                &format!(
                    "at most {MAX_TRIAL_TICKS} time steps of plant.timestep_s = {} s ({} s)",
                    self.plant.timestep_s,
                    MAX_TRIAL_TICKS * self.plant.timestep_s
                ),
            ));
        }
        for (key, value) in [
            ("step_limit", self.step_limit),
            ("state_machine_steps", self.state_machine_steps),
        ] {
            if value > MAX_TRIAL_STEPS {
                return Err(Error::invalid(
                    key,
                    value,
                    &format!("at most {MAX_TRIAL_STEPS} steps"),
                ));
            }
        }
        Ok(())
    }
}

/// The name of a pattern source.
pub fn pattern_name(pattern: PatternSource) -> &'static str {
    match pattern {
        PatternSource::Human => "human",
        PatternSource::StateMachine => "state_machine",
    }
}

/// The name of an action kind.
pub fn action_name(action: ActionKind) -> &'static str {
    match action {
        ActionKind::HipKnee => "hip_knee",
        ActionKind::Knee => "knee",
    }
}

/// The name of a reward kind.
pub fn reward_name(reward: RewardKind) -> &'static str {
    match reward {
        RewardKind::VelocityCost => "velocity_cost",
        RewardKind::Survival => "survival",
    }
}

fn parse_pattern(name: &str) -> Result<PatternSource> {
    match name {
        "human" => Ok(PatternSource::Human),
        "state_machine" => Ok(PatternSource::StateMachine),
        other => Err(Error::invalid(
            "pattern",
            format!("{other:?}"),
            "\"human\" or \"state_machine\"",
        )),
    }
}

fn parse_action(name: &str) -> Result<ActionKind> {
    match name {
        "hip_knee" => Ok(ActionKind::HipKnee),
        "knee" => Ok(ActionKind::Knee),
        other => Err(Error::invalid(
            "action",
            format!("{other:?}"),
            "\"hip_knee\" or \"knee\"",
        )),
    }
}

fn parse_reward(name: &str) -> Result<RewardKind> {
    match name {
        "velocity_cost" => Ok(RewardKind::VelocityCost),
        "survival" => Ok(RewardKind::Survival),
        other => Err(Error::invalid(
            "reward",
            format!("{other:?}"),
            "\"velocity_cost\" or \"survival\"",
        )),
    }
}

fn number(key: &str, value: &ConfigValue) -> Result<f64> {
    match value {
        ConfigValue::Number(number) => Ok(*number),
        ConfigValue::Text(_) => Err(Error::invalid(key, value, "a number")),
    }
}

fn text(key: &str, value: &ConfigValue) -> Result<String> {
    match value {
        ConfigValue::Text(name) => Ok(name.clone()),
        ConfigValue::Number(_) => Err(Error::invalid(key, value, "a name (a string)")),
    }
}

/// A count: a whole number in [0, 10⁶].
fn count(key: &str, value: f64) -> Result<u32> {
    if value.fract() == 0.0 && (0.0..=1.0e6).contains(&value) {
        // Whole and in range, so the conversion is exact.
        Ok(value as u32)
    } else {
        Err(Error::invalid(
            key,
            value,
            "a whole number from 0 to 1000000",
        ))
    }
}
