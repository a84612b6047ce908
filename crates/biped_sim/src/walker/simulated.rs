//! [`Walker`]: the simulated trial, one call per Poincaré section.

use super::config::{ActionKind, PatternSource, WalkerConfig};
use super::initial_step::{pattern_start_state, standing_start_state, InitialNoise};
use super::push::PushSchedule;
use super::result::SectionResult;
use super::reward::{OptionReturn, RewardFunction, RewardTerms};
use super::trace::Trace;
use crate::controller::{ControllerParams, WalkingController};
use crate::gait::{Leg, Section};
use crate::interrupt::{requested, Interrupt};
use crate::oscillator::OscillatorParams;
use crate::pattern::{JointKind, NominalPattern};
use crate::pd::PdGains;
use crate::plant::{BipedPlant, Coordinates};
use crate::state_machine::{record_gait, RecordingOptions, StateMachineController};
use crate::{Action, Error, Result, SensorReading};

mod tick_level;

pub use tick_level::{TickCommand, TickResult};
/// Largest accepted magnitude of an action's offsets, rad: a quarter turn, 2.6 times the
/// presets' ±0.6 rad action clip. A larger offset would put the joint targets far beyond the
/// joint stops (hip ±1.6 rad, knee −0.4…2.4 rad) and drive the servo against them.
pub const MAX_ACTION_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// Where the walker is in its trial.
#[derive(Debug, Clone, PartialEq)]
enum Status {
    /// Constructed, never reset.
    NotReset,
    /// At a section, waiting for the next action.
    AtSection,
    /// In a tick-level trial (see [`tick_level`]), waiting for the next command.
    Ticking,
    /// The trial is over (why).
    Over(String),
}

/// How an option run ends, besides reaching a section.
struct Limits {
    time_ticks: u64,
    steps: u32,
}

/// The simulated walker: the Rapier plant, the walking controller and the reward, stepped at
/// 1 kHz in Rust from one Poincaré section to the next.
///
/// ```
/// use biped_sim::walker::{Walker, WalkerConfig};
/// let mut walker = Walker::new(WalkerConfig::default())?;
/// let first = walker.reset(0)?;
/// assert_eq!(first.section.map(|s| s.index()), Some(0));
/// let next = walker.run_option(&[0.0, 0.0], false)?;
/// assert!(next.ticks > 0 && next.discount < 1.0);
/// # Ok::<(), biped_sim::Error>(())
/// ```
pub struct Walker {
    config: WalkerConfig,
    plant: BipedPlant,
    controller: WalkingController,
    reward: RewardFunction,
    limits: Limits,
    /// The configured pushes by tick.
    pushes: PushSchedule,
    /// Torques computed at the last tick, applied by the next plant step.
    pending_torques: [f64; 4],
    /// Ticks since reset.
    ticks: u64,
    /// Touchdowns since reset.
    touchdowns: u32,
    status: Status,
    /// The section of the last result, if at one.
    section: Option<Section>,
}

impl Walker {
    /// Builds the plant and the controller of `config` (validated). With the `"state_machine"`
    /// pattern this records the state machine's gait first (a few simulated seconds).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad setting, or a pattern whose modulated
    /// via-points are missing for the configured action; [`Error::GaitFailed`] if the state
    /// machine cannot record its gait.
    pub fn new(config: WalkerConfig) -> Result<Self> {
        config.validate()?;
        let pattern = nominal_pattern(&config)?;
        check_selection(&pattern, config.action)?;
        let params = ControllerParams {
            oscillator: OscillatorParams::from_period(config.period_s, config.phase_reset_rad),
            pd: pd_gains(&config),
            initial_phase_rad: config.initial_phase_rad,
            initial_stance: Leg::Left,
            min_swing_s: config.min_swing_s,
        };
        let controller = WalkingController::new(pattern, params)?;
        let plant = BipedPlant::new(config.plant, false)?;
        let dt = config.plant.timestep_s;
        Ok(Self {
            reward: RewardFunction::new(&config),
            limits: Limits {
                time_ticks: (config.time_limit_s / dt).round() as u64,
                steps: config.step_limit,
            },
            pushes: config.pushes.schedule(dt),
            config,
            plant,
            controller,
            pending_torques: [0.0; 4],
            ticks: 0,
            touchdowns: 0,
            status: Status::NotReset,
            section: None,
        })
    }

    /// The configuration in use.
    pub fn config(&self) -> &WalkerConfig {
        &self.config
    }

    /// The walking controller (its pattern, phase, stance leg, desired motion).
    pub fn controller(&self) -> &WalkingController {
        &self.controller
    }

    /// The plant (read-only: moving it would desynchronise the controller).
    pub fn plant(&self) -> &BipedPlant {
        &self.plant
    }

    /// The plant state `(q, q̇)`.
    pub fn state(&self) -> (Coordinates, Coordinates) {
        self.plant.state()
    }

    /// Whether the trial is over (or never started, or a tick-level trial runs): `run_option`
    /// needs a `reset` first.
    pub fn done(&self) -> bool {
        self.status != Status::AtSection
    }

    /// Number of values `run_option` takes: 2 for `"hip_knee"`, 1 for `"knee"`.
    pub fn action_len(&self) -> usize {
        self.config.action.len()
    }

    /// Places the plant at the initial state of a trial reset with `seed` and returns it,
    /// `(q, q̇)` (see [`super::initial_step`]): the pattern's posture at `initial_phase_rad`, or
    /// with `state_machine_steps > 0` the pushed standing state the state machine starts from.
    /// This is where [`Walker::reset`] starts, and what a robot (or the simulated robot of the
    /// hardware driver) must be placed at to run the same trial. The walking controller is
    /// reset to `initial_phase_rad` on the left foot; the walker needs a `reset` before options.
    ///
    /// # Errors
    /// Plant errors; an initial posture that puts the swing foot below the ground.
    pub fn start_state(&mut self, seed: u64) -> Result<(Coordinates, Coordinates)> {
        self.status = Status::NotReset;
        self.ticks = 0;
        self.touchdowns = 0;
        self.section = None;
        self.plant.reset()?;
        self.controller
            .reset_to(self.config.initial_phase_rad, Leg::Left)?;
        let noise = InitialNoise::draw(&self.config, seed);
        if self.config.state_machine_steps == 0 {
            pattern_start_state(&mut self.plant, &self.controller, &self.config, &noise)
        } else {
            standing_start_state(&mut self.plant, &self.config, &noise)
        }
    }

    /// Starts a trial: the initial state (with noise drawn from `seed`, see
    /// [`Walker::start_state`]), then the initial step (see [`super::initial_step`]) up to the
    /// first section, whose state it returns. The result's rewards are those of the initial step
    /// (no action was taken). Identical seeds give bit-identical trials, whatever ran before.
    ///
    /// # Errors
    /// Plant or controller errors (a diverged simulation, an initial posture below the ground).
    /// If the state machine falls during its steps, the result has `fell` and the trial is over.
    pub fn reset(&mut self, seed: u64) -> Result<SectionResult> {
        self.reset_interruptible(seed, &mut || false)
    }

    /// [`Walker::reset`], polling `interrupt` every [`crate::interrupt::POLL_TICKS`] ticks.
    ///
    /// # Errors
    /// Those of [`Walker::reset`]; [`Error::Interrupted`] when `interrupt` asked to stop (the
    /// trial is then over).
    pub fn reset_interruptible(
        &mut self,
        seed: u64,
        interrupt: &mut Interrupt<'_>,
    ) -> Result<SectionResult> {
        self.start_state(seed)?;
        self.status = Status::Over("reset failed".to_owned());
        let mut ret = OptionReturn::new(self.config.discount_per_step);
        if self.config.state_machine_steps == 0 {
            self.pending_torques = self.controller.tick(&self.plant.sense(), 0.0)?;
        } else if let Some(result) = self.run_state_machine(&mut ret, interrupt)? {
            return Ok(result);
        }
        self.run(ret, false, 0.0, interrupt)
    }

    /// The state machine's initial steps: until `state_machine_steps` touchdowns, then the
    /// walking controller takes over at the phase reset of the last touchdown. Returns the
    /// result if the trial ended during them.
    fn run_state_machine(
        &mut self,
        ret: &mut OptionReturn,
        interrupt: &mut Interrupt<'_>,
    ) -> Result<Option<SectionResult>> {
        let mut machine = StateMachineController::new(self.config.state_machine, Leg::Left, 0.0)?;
        loop {
            self.check_interrupt(interrupt)?;
            let reading = self.plant.sense();
            let (torques, touchdown) = machine.tick(&reading)?;
            if touchdown {
                self.touchdowns += 1;
                if self.touchdowns == self.config.state_machine_steps {
                    let stance = machine.stance();
                    let phase = self.config.phase_reset_rad + stance.phase_offset_rad();
                    self.controller.reset_to(phase, stance)?;
                    self.pending_torques = self.controller.tick(&reading, 0.0)?;
                    return Ok(None);
                }
            }
            let step = self.step_plant(&torques)?;
            ret.push(step.reward, &step.terms);
            let timed_out = self.ticks >= self.limits.time_ticks;
            if step.fell || timed_out {
                return Ok(Some(self.finish(*ret, None, step.fell, timed_out, None, 0)));
            }
        }
    }

    /// One option: applies `u` (`[θ_hip, θ_knee]` for `"hip_knee"`, `[θ_knee]` for `"knee"`,
    /// rad, added to the selected via-points of the swing leg, eq. 1-2 / 20) at the current
    /// section and runs the 1 kHz loop — controller tick, plant step, reward, touchdown and
    /// phase reset, fall check — until the next section, a fall, or the trial's time or step
    /// limit. With `trace`, the result carries one row per tick.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a `u` of the wrong length, with a non-finite value or one
    /// beyond [`MAX_ACTION_RAD`] (nothing moves, the trial goes on); [`Error::TrialOver`] before a reset or after the trial ended;
    /// [`Error::SimulationDiverged`] if the physics fails (the trial is then over).
    pub fn run_option(&mut self, u: &[f64], trace: bool) -> Result<SectionResult> {
        self.run_option_interruptible(u, trace, &mut || false)
    }

    /// [`Walker::run_option`], polling `interrupt` every [`crate::interrupt::POLL_TICKS`] ticks.
    ///
    /// # Errors
    /// Those of [`Walker::run_option`]; [`Error::Interrupted`] when `interrupt` asked to stop
    /// (the trial is then over).
    pub fn run_option_interruptible(
        &mut self,
        u: &[f64],
        trace: bool,
        interrupt: &mut Interrupt<'_>,
    ) -> Result<SectionResult> {
        let action = self.action(u)?;
        match &self.status {
            Status::AtSection => {}
            Status::NotReset => return Err(Error::TrialOver("never reset".to_owned())),
            Status::Ticking => {
                return Err(Error::TrialOver(
                    "a tick-level trial is running: call reset for options".to_owned(),
                ))
            }
            Status::Over(why) => return Err(Error::TrialOver(why.clone())),
        }
        self.controller.set_action(action)?;
        self.status = Status::Over("the last option failed".to_owned());
        let ret = OptionReturn::new(self.config.discount_per_step);
        self.run(ret, trace, self.reward.half_cycle(), interrupt)
    }

    /// Ends the trial with [`Error::Interrupted`] if `interrupt`, polled at this tick, asks to.
    fn check_interrupt(&mut self, interrupt: &mut Interrupt<'_>) -> Result<()> {
        if requested(interrupt, self.ticks + 1) {
            self.status = Status::Over("it was interrupted".to_owned());
            return Err(Error::Interrupted);
        }
        Ok(())
    }

    /// Checks `u` and turns it into the controller's action.
    fn action(&self, u: &[f64]) -> Result<Action> {
        let expected = self.config.action.len();
        if u.len() != expected {
            return Err(Error::invalid(
                "u",
                format!("{} values", u.len()),
                &format!(
                    "{expected} value(s) for action {:?}",
                    super::config::action_name(self.config.action)
                ),
            ));
        }
        if u.iter().any(|v| !v.is_finite() || v.abs() > MAX_ACTION_RAD) {
            return Err(Error::invalid(
                "u",
                format!("{u:?}"),
                &format!("finite offsets of at most {MAX_ACTION_RAD} rad in magnitude"),
            ));
        }
        Ok(match self.config.action {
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

    /// The pattern loop from the current state to the next section or the end of the trial;
    /// `section_reward` is paid on reaching the section.
    fn run(
        &mut self,
        mut ret: OptionReturn,
        trace: bool,
        section_reward: f64,
        interrupt: &mut Interrupt<'_>,
    ) -> Result<SectionResult> {
        let dt = self.config.plant.timestep_s;
        let omega = self.controller.params().oscillator.frequency_rad_s;
        let mut rows = trace.then(Trace::default);
        let start_ticks = self.ticks;
        loop {
            self.check_interrupt(interrupt)?;
            let torques = self.pending_torques;
            let PlantStep {
                reading,
                mut reward,
                mut terms,
                fell,
            } = self.step_plant(&torques)?;
            if fell {
                ret.push(reward, &terms);
                return Ok(self.finish(ret, rows, true, false, None, start_ticks));
            }
            let stance = self.controller.stance();
            self.pending_torques = self.controller.tick(&reading, dt)?;
            if self.controller.stance() != stance {
                self.touchdowns += 1;
            }
            if let Some(rows) = rows.as_mut() {
                let state = self.plant.state();
                record(
                    rows,
                    &self.controller,
                    &reading,
                    state,
                    self.pending_torques,
                    omega,
                );
            }
            let section = self.controller.section_crossed();
            if section.is_some() {
                reward += section_reward;
                terms.survival += section_reward;
            }
            ret.push(reward, &terms);
            let timed_out = self.ticks >= self.limits.time_ticks
                || (self.limits.steps > 0 && self.touchdowns >= self.limits.steps);
            if section.is_some() || timed_out {
                return Ok(self.finish(ret, rows, false, timed_out, section, start_ticks));
            }
        }
    }

    /// One 1 ms physics step under `torques` (N·m), pushed if a push is due at this tick: steps
    /// the plant, counts the tick, and
    /// returns the new sensor reading, the step's reward (eq. 12 or zero, plus the fall penalty
    /// when the hip dropped below the fall height) with its terms, and whether the robot fell.
    fn step_plant(&mut self, torques: &[f64; 4]) -> Result<PlantStep> {
        let stepped = match self.pushes.impulse_at(self.ticks) {
            Some(impulse) => self.plant.step_with_hip_impulse(torques, impulse),
            None => self.plant.step(torques),
        };
        stepped.map_err(|err| match err {
            Error::InvalidParameter { value, .. } => Error::PhysicalBoundExceeded {
                time_s: self.plant.time_s(),
                quantity: "a commanded torque".to_owned(),
                value: format!("{value} N·m"),
                bound: format!(
                    "{} N·m (lower the gains or set torque_limit_n_m)",
                    crate::plant::MAX_TORQUE_N_M
                ),
            },
            other => other,
        })?;
        self.ticks += 1;
        let reading = self.plant.sense();
        let fell = self.plant.hip_height_m() < self.config.fall_height_m;
        let forward = reading.hip_velocity_m_s[0];
        let mut reward = self.reward.step(torques, forward);
        let mut terms = self.reward.terms(torques, forward);
        if fell {
            reward += self.reward.fall();
            terms.fall += self.reward.fall();
        }
        Ok(PlantStep {
            reading,
            reward,
            terms,
            fell,
        })
    }

    /// The result at the current state of the option that started at tick `start_ticks`;
    /// updates the status.
    fn finish(
        &mut self,
        ret: OptionReturn,
        trace: Option<Trace>,
        fell: bool,
        timed_out: bool,
        section: Option<Section>,
        start_ticks: u64,
    ) -> SectionResult {
        let (d, d_dot) = self.plant.stance_state(self.controller.stance());
        self.section = section;
        self.status = if fell {
            Status::Over("the robot fell".to_owned())
        } else if timed_out {
            Status::Over("the time or step limit was reached".to_owned())
        } else {
            Status::AtSection
        };
        SectionResult {
            x: [d, d_dot],
            section,
            discounted_reward: ret.discounted,
            discount: ret.discount,
            reward: ret.undiscounted,
            ticks: self.ticks - start_ticks,
            fell,
            timed_out,
            time_s: self.plant.time_s(),
            steps: self.touchdowns,
            hip_position_m: self.plant.hip_position_m(),
            reward_terms: ret.terms,
            trace,
        }
    }
}

/// What one 1 ms plant step of [`Walker::step_plant`] produced.
struct PlantStep {
    reading: SensorReading,
    /// The step's reward, fall penalty included (the one sum the learner sees).
    reward: f64,
    /// The same reward's terms.
    terms: RewardTerms,
    fell: bool,
}

/// Appends one tick to the trace.
fn record(
    rows: &mut Trace,
    controller: &WalkingController,
    reading: &SensorReading,
    (q, qd): (Coordinates, Coordinates),
    torques: [f64; 4],
    omega: f64,
) {
    let phase = controller.phase_rad();
    rows.time_s.push(reading.time_s);
    rows.q.push(q);
    rows.qd.push(qd);
    rows.torques_n_m.push(torques);
    rows.phase_rad.push(phase);
    rows.stance.push(controller.stance());
    rows.desired_rad.push(controller.desired(phase, 0));
    rows.desired_velocity_rad_s
        .push(controller.desired(phase, 1).map(|v| v * omega));
    rows.desired_acceleration_rad_s2
        .push(controller.desired(phase, 2).map(|a| a * omega * omega));
    rows.foot_contact.push(reading.foot_contact);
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
