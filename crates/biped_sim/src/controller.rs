//! The plant-agnostic walking controller: one call per control tick, sensor reading in, joint
//! torques out. The simulated walker (Rust, with the Rapier plant) and the hardware walker
//! (Python, 1 kHz, real sensors) both drive it the same way:
//!
//! 1. `tick(reading, dt)` every control period → torques to apply until the next tick;
//! 2. after each tick, `section_crossed()`: `Some(section)` ends the current option; the walker
//!    observes the state, then calls `set_action(u)` before the next tick to start the next one.
//!
//! Per tick: a touchdown (rising edge of the swing foot's contact at least
//! [`ControllerParams::min_swing_s`] after the last touchdown, see [`StanceTracker`]) makes that
//! leg the stance leg and resets the phase; otherwise the phase advances by ω·dt. The
//! desired angles are the (modulated) pattern at the new phase and the torques eq. 11 with the
//! stance knee's gain. `tick` does not allocate.

use std::f64::consts::PI;

use crate::gait::{leg_phase, wrap_phase, Leg, Section};
use crate::modulation::{Action, Modulation};
use crate::oscillator::{check_phase, OscillatorParams, PhaseOscillator};
use crate::pattern::{JointKind, NominalPattern};
use crate::pd::PdGains;
use crate::stance::{StanceTracker, DEFAULT_MIN_SWING_S};
use crate::{Error, Result, SensorReading};

/// Parameters of the [`WalkingController`], validated by [`WalkingController::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerParams {
    /// Phase oscillator: ω and φ_reset.
    pub oscillator: OscillatorParams,
    /// PD servo gains and torque limit.
    pub pd: PdGains,
    /// Phase after [`WalkingController::reset`], rad, in [0, 2π). Default φ_reset: the phase
    /// just after a left touchdown.
    pub initial_phase_rad: f64,
    /// Stance leg after [`WalkingController::reset`]. Default left, matching the initial phase.
    pub initial_stance: Leg,
    /// Touchdown debounce, s, in [0, T/2): a rising edge of the swing foot's contact earlier
    /// than this after the last touchdown is a bounce or a scuff, not a touchdown (no phase
    /// reset, no stance switch). Default [`DEFAULT_MIN_SWING_S`] (0.15 s); 0 counts every
    /// rising edge. See [`StanceTracker`] for why it is timed from the last touchdown.
    pub min_swing_s: f64,
}

impl ControllerParams {
    /// The paper's simulation setting: T = 0.9 s, φ_reset = 0.7 rad, paper gains, starting just
    /// after a left touchdown.
    pub fn simulation() -> Self {
        Self::with_oscillator(OscillatorParams::simulation())
    }

    /// The paper's real-robot setting: T = 0.84 s, φ_reset = 0.3 rad, paper gains.
    pub fn robot() -> Self {
        Self::with_oscillator(OscillatorParams::robot())
    }

    fn with_oscillator(oscillator: OscillatorParams) -> Self {
        Self {
            oscillator,
            pd: PdGains::paper(),
            initial_phase_rad: oscillator.phase_reset_rad,
            initial_stance: Leg::Left,
            min_swing_s: DEFAULT_MIN_SWING_S,
        }
    }

    /// Checks every parameter, naming the first bad one.
    pub fn validate(&self) -> Result<()> {
        self.oscillator.validate()?;
        self.pd.validate()?;
        check_phase(self.initial_phase_rad).map_err(|_| {
            Error::invalid("initial_phase_rad", self.initial_phase_rad, "[0, 2π) rad")
        })?;
        let half_period_s = PI / self.oscillator.frequency_rad_s;
        if !(0.0..half_period_s).contains(&self.min_swing_s) {
            return Err(Error::invalid(
                "min_swing_s",
                self.min_swing_s,
                &format!("a time in [0, {half_period_s}) s (shorter than half the gait period)"),
            ));
        }
        Ok(())
    }
}

impl Default for ControllerParams {
    fn default() -> Self {
        Self::simulation()
    }
}

/// A section crossing: which section and the reading's time of the tick that crossed it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SectionCrossing {
    /// The section crossed.
    pub section: Section,
    /// `time_s` of the reading of the crossing tick, s.
    pub time_s: f64,
}

/// A readable copy of the controller's state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerSnapshot {
    /// Gait phase φ, rad, in [0, 2π).
    pub phase_rad: f64,
    /// The stance leg.
    pub stance: Leg,
    /// Desired angles at φ, rad, `[hip_L, knee_L, hip_R, knee_R]`.
    pub desired_angles_rad: [f64; 4],
    /// Desired angular velocities at φ, rad/s (phase derivative × ω).
    pub desired_velocities_rad_s: [f64; 4],
    /// Desired angular accelerations at φ, rad/s² (second phase derivative × ω²).
    pub desired_accelerations_rad_s2: [f64; 4],
    /// The leg and action of the active modulation, if any.
    pub modulation: Option<(Leg, Action)>,
    /// The section crossed in the last tick, if any.
    pub section_crossed: Option<Section>,
    /// The most recent section crossing since the last reset.
    pub last_section: Option<SectionCrossing>,
}

/// Time since `stance`'s touchdown implied by gait phase `phase_rad`, s: that leg's phase was
/// φ_reset at its touchdown and has advanced at ω since.
fn swing_time_at(params: &ControllerParams, phase_rad: f64, stance: Leg) -> f64 {
    let oscillator = &params.oscillator;
    wrap_phase(leg_phase(phase_rad, stance) - oscillator.phase_reset_rad)
        / oscillator.frequency_rad_s
}

/// The walking controller: phase oscillator, modulated nominal pattern, stance tracking and PD.
#[derive(Debug, Clone)]
pub struct WalkingController {
    pattern: NominalPattern,
    params: ControllerParams,
    oscillator: PhaseOscillator,
    stance: StanceTracker,
    modulation: Option<Modulation>,
    section_crossed: Option<Section>,
    last_section: Option<SectionCrossing>,
}

impl WalkingController {
    /// A controller following `pattern`, in the initial state of `params` (validated).
    pub fn new(pattern: NominalPattern, params: ControllerParams) -> Result<Self> {
        params.validate()?;
        let oscillator = PhaseOscillator::new(params.oscillator, params.initial_phase_rad)?;
        Ok(Self {
            pattern,
            params,
            oscillator,
            stance: StanceTracker::new(
                params.initial_stance,
                params.min_swing_s,
                swing_time_at(&params, params.initial_phase_rad, params.initial_stance),
            ),
            modulation: None,
            section_crossed: None,
            last_section: None,
        })
    }

    /// One control tick: takes the reading, updates stance and phase (advancing by `dt_s`, s,
    /// finite and in [0, T/2)), and returns the joint torques, N·m, `[hip_L, knee_L, hip_R,
    /// knee_R]`. A section crossed in this tick ends the active modulation (its half cycle is
    /// over) and is reported by [`Self::section_crossed`]. On an error (non-finite reading,
    /// bad `dt_s`, a reading so extreme that the PD torques overflow) the state is unchanged.
    pub fn tick(&mut self, reading: &SensorReading, dt_s: f64) -> Result<[f64; 4]> {
        self.check(reading, dt_s)?;
        let saved = (
            self.stance.clone(),
            self.oscillator.clone(),
            self.section_crossed,
            self.last_section,
        );
        let touchdown = self.stance.update(reading.foot_contact, dt_s);
        self.section_crossed = self.oscillator.step(dt_s, touchdown);
        let mut ended = None;
        if let Some(section) = self.section_crossed {
            ended = self.modulation.take();
            self.last_section = Some(SectionCrossing {
                section,
                time_s: reading.time_s,
            });
        }
        let desired = self.desired(self.oscillator.phase_rad(), 0);
        let torques = self.params.pd.torques(
            &desired,
            &reading.joint_angles_rad,
            &reading.joint_velocities_rad_s,
            self.stance.stance(),
        );
        if torques.iter().all(|t| t.is_finite()) {
            return Ok(torques);
        }
        // Extreme (finite) readings overflowed the PD law: refuse them, as nothing happened.
        (
            self.stance,
            self.oscillator,
            self.section_crossed,
            self.last_section,
        ) = saved;
        if ended.is_some() {
            self.modulation = ended;
        }
        Err(overflowing_reading(&torques))
    }

    fn check(&self, reading: &SensorReading, dt_s: f64) -> Result<()> {
        let max_step = self.oscillator.max_step_s();
        if !(dt_s.is_finite() && (0.0..max_step).contains(&dt_s)) {
            return Err(Error::invalid(
                "dt",
                dt_s,
                &format!("a time step in [0, {max_step}) s (half a gait period)"),
            ));
        }
        reading.check_finite()
    }

    /// The section crossed in the last tick, if any.
    pub fn section_crossed(&self) -> Option<Section> {
        self.section_crossed
    }

    /// The most recent section crossing since the last reset.
    pub fn last_section(&self) -> Option<SectionCrossing> {
        self.last_section
    }

    /// Sets the action for the rest of the current half cycle: the selected via-points of its
    /// swing leg (right in φ ∈ [π/2, 3π/2), left otherwise) are shifted by the offsets, and the
    /// desired trajectory stays continuous in position, velocity and acceleration (see
    /// [`crate::modulation`]). Call it right after the tick that crossed a section. An action
    /// of zeros at a section leaves the nominal pattern. On error (non-finite offsets) the
    /// state is unchanged.
    pub fn set_action(&mut self, action: Action) -> Result<()> {
        let phase = self.oscillator.phase_rad();
        let leg = Section::containing(phase).swing_leg();
        let previous = self.modulation.as_ref().filter(|m| m.leg() == leg);
        let modulation = Modulation::new(&self.pattern, leg, phase, action, previous)?;
        self.modulation = Some(modulation);
        Ok(())
    }

    /// Back to the initial state of the parameters: phase, stance leg, no modulation, no
    /// section crossed, both feet counted as in contact, and the swing time that the phase
    /// implies (0 at the default φ_reset: the stance leg has just touched down).
    pub fn reset(&mut self) {
        self.reset_with(self.params.initial_phase_rad, self.params.initial_stance);
    }

    /// Like [`Self::reset`] but at phase `phase_rad` ∈ [0, 2π) with `stance` as the stance leg.
    /// The swing time (for the touchdown debounce) is the one the phase implies: the time the
    /// stance leg's phase took from φ_reset, its value at that leg's touchdown, to here. On
    /// error the state is unchanged.
    pub fn reset_to(&mut self, phase_rad: f64, stance: Leg) -> Result<()> {
        check_phase(phase_rad)?;
        self.reset_with(phase_rad, stance);
        Ok(())
    }

    fn reset_with(&mut self, phase_rad: f64, stance: Leg) {
        self.oscillator.restart(phase_rad);
        self.stance = StanceTracker::new(
            stance,
            self.params.min_swing_s,
            swing_time_at(&self.params, phase_rad, stance),
        );
        self.modulation = None;
        self.section_crossed = None;
        self.last_section = None;
    }

    /// The gait phase φ, rad, in [0, 2π).
    pub fn phase_rad(&self) -> f64 {
        self.oscillator.phase_rad()
    }

    /// The stance leg.
    pub fn stance(&self) -> Leg {
        self.stance.stance()
    }

    /// The active modulation, if any.
    pub fn modulation(&self) -> Option<&Modulation> {
        self.modulation.as_ref()
    }

    /// The nominal pattern.
    pub fn pattern(&self) -> &NominalPattern {
        &self.pattern
    }

    /// The parameters.
    pub fn params(&self) -> &ControllerParams {
        &self.params
    }

    /// The desired trajectory of all four joints at gait phase `phase_rad` ∈ [0, 2π) under the
    /// active modulation: angles (rad) for `order` 0, else the `order`-th derivative per rad of
    /// phase (multiply by ω^order for time derivatives). Where no correction applies this is
    /// the nominal pattern bit for bit.
    #[inline]
    pub fn desired(&self, phase_rad: f64, order: usize) -> [f64; 4] {
        let mut desired = [0.0; 4];
        for leg in [Leg::Left, Leg::Right] {
            let psi = leg_phase(phase_rad, leg);
            for kind in [JointKind::Hip, JointKind::Knee] {
                let nominal = self.pattern.evaluate(kind, psi, order);
                desired[leg.hip_joint() + kind.index()] = match &self.modulation {
                    Some(m) if m.affects(kind, leg) => {
                        nominal + m.correction(kind, leg, phase_rad, order)
                    }
                    _ => nominal,
                };
            }
        }
        desired
    }

    /// A readable copy of the state, with the desired motion at the current phase.
    pub fn snapshot(&self) -> ControllerSnapshot {
        let phase = self.phase_rad();
        let omega = self.params.oscillator.frequency_rad_s;
        ControllerSnapshot {
            phase_rad: phase,
            stance: self.stance(),
            desired_angles_rad: self.desired(phase, 0),
            desired_velocities_rad_s: self.desired(phase, 1).map(|v| v * omega),
            desired_accelerations_rad_s2: self.desired(phase, 2).map(|a| a * omega * omega),
            modulation: self.modulation.as_ref().map(|m| (m.leg(), m.action())),
            section_crossed: self.section_crossed,
            last_section: self.last_section,
        }
    }
}

/// The error for a reading whose PD torques (`torques`, N·m) overflowed to a non-finite value.
pub(crate) fn overflowing_reading(torques: &[f64; 4]) -> Error {
    Error::invalid(
        "reading",
        format!("joint angles and velocities giving PD torques {torques:?} N·m"),
        "readings whose PD torques are finite (physical joint angles and velocities)",
    )
}
