//! [`StateMachineController`] and its parameters.

use crate::gait::Leg;
use crate::pd::PdGains;
use crate::settings::{settings, Range};
use crate::{Error, Result, SensorReading};

settings! {
    /// Targets, switching thresholds and gains of the [`StateMachineController`].
    ///
    /// Defaults were tuned by hand on the simulated robot (a grid over the four targets and the
    /// threshold): pushed at 0.35 m/s from the plant's standing state, the robot walks 15 s
    /// forward (41 steps, 7.5 m; stride ≈ 0.7 s), and the pattern recorded from it, run by the
    /// walking controller at the paper's robot settings (T = 0.84 s, φ_reset = 0.3 rad), falls
    /// with u = 0 while some constant knee offsets reach the 30-step limit.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct StateMachineParams {
        /// Stance hip target (negative: extension, pushing the body forward).
        stance_hip_rad: f64 = -0.1, unit "rad", range Range::Finite;
        /// Stance knee target (slightly flexed, the paper's stance-knee gain holds it).
        stance_knee_rad: f64 = 0.1, unit "rad", range Range::Finite;
        /// Swing hip target (flexion: where the foot will be placed).
        swing_hip_rad: f64 = 0.4, unit "rad", range Range::Finite;
        /// Swing knee target while lifting (strong flexion clears the 3 cm round foot).
        swing_knee_rad: f64 = 0.6, unit "rad", range Range::Finite;
        /// Swing hip angle past which the knee extends for touchdown.
        extend_hip_threshold_rad: f64 = 0.35, unit "rad", range Range::Finite;
        /// Knee target while extending for touchdown.
        extend_knee_rad: f64 = 0.1, unit "rad", range Range::Finite;
        /// Contacts of the swing foot earlier than this after the touchdown that started its
        /// swing are ignored (a toe scuff or a bounce at liftoff is not a touchdown). Timed from
        /// that touchdown, not from the foot's last liftoff, for the reasons given in
        /// `biped_sim::stance::StanceTracker`, whose default debounce is the same.
        min_swing_time_s: f64 = crate::stance::DEFAULT_MIN_SWING_S, unit "s", range Range::AtLeast(0.0);
    }
    fixed {
        /// PD gains (eq. 11): the paper's, not a key.
        pd: PdGains = PdGains::paper();
    }
}

impl StateMachineParams {
    /// Checks every value against its declared range and the gains.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad value.
    pub fn validate(&self) -> Result<()> {
        self.check_ranges()?;
        self.pd.validate()
    }
}

/// The state of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum LegState {
    /// Supporting the body, pushing it forward.
    Stance,
    /// Lifting: hip flexing, knee flexed.
    Swing,
    /// Reaching for the ground: knee extending.
    Extend,
}

/// The state-machine walking controller: sensors in, torques out, like
/// [`crate::WalkingController`].
#[derive(Debug, Clone, PartialEq)]
pub struct StateMachineController {
    params: StateMachineParams,
    stance: Leg,
    swing_state: LegState,
    swing_start_s: f64,
    touchdowns: u32,
}

impl StateMachineController {
    /// A controller with `stance` as the stance leg and the other leg starting its swing at
    /// time `time_s` (s).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for invalid parameters.
    pub fn new(params: StateMachineParams, stance: Leg, time_s: f64) -> Result<Self> {
        params.validate()?;
        Ok(Self {
            params,
            stance,
            swing_state: LegState::Swing,
            swing_start_s: time_s,
            touchdowns: 0,
        })
    }

    /// The stance leg.
    pub fn stance(&self) -> Leg {
        self.stance
    }

    /// The state of `leg`.
    pub fn leg_state(&self, leg: Leg) -> LegState {
        if leg == self.stance {
            LegState::Stance
        } else {
            self.swing_state
        }
    }

    /// Touchdowns since construction.
    pub fn touchdowns(&self) -> u32 {
        self.touchdowns
    }

    /// The parameters.
    pub fn params(&self) -> &StateMachineParams {
        &self.params
    }

    /// Target angles of both legs in their current states, rad, `[hip_L, knee_L, hip_R,
    /// knee_R]`.
    pub fn targets(&self) -> [f64; 4] {
        let p = &self.params;
        let mut targets = [0.0; 4];
        for leg in Leg::BOTH {
            let (hip, knee) = match self.leg_state(leg) {
                LegState::Stance => (p.stance_hip_rad, p.stance_knee_rad),
                LegState::Swing => (p.swing_hip_rad, p.swing_knee_rad),
                LegState::Extend => (p.swing_hip_rad, p.extend_knee_rad),
            };
            targets[leg.hip_joint()] = hip;
            targets[leg.hip_joint() + 1] = knee;
        }
        targets
    }

    /// One control tick: switches states on the reading, returns the PD torques (N·m,
    /// `[hip_L, knee_L, hip_R, knee_R]`) and whether a touchdown happened in this tick.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite reading, or one so extreme that the PD
    /// torques overflow (the state is then unchanged).
    pub fn tick(&mut self, reading: &SensorReading) -> Result<([f64; 4], bool)> {
        if let Some(bad) = reading
            .joint_angles_rad
            .iter()
            .chain(&reading.joint_velocities_rad_s)
            .chain(std::iter::once(&reading.time_s))
            .find(|v| !v.is_finite())
        {
            return Err(Error::invalid("reading", bad, "finite values"));
        }
        let saved = self.clone();
        let swing = self.stance.other();
        let contact = reading.foot_contact[swing.index()];
        let swung_long_enough = reading.time_s - self.swing_start_s >= self.params.min_swing_time_s;
        let mut touchdown = false;
        match self.swing_state {
            LegState::Swing => {
                if reading.joint_angles_rad[swing.hip_joint()]
                    >= self.params.extend_hip_threshold_rad
                {
                    self.swing_state = LegState::Extend;
                }
            }
            LegState::Extend | LegState::Stance => {}
        }
        // The extending foot on the ground is a touchdown, whether its contact rose in this tick
        // or was already closed when the knee began to extend or the minimum swing time ran out
        // (a foot that lands early, or a lost frame that hides the rising edge, must not leave
        // the machine waiting in double support for an edge that never comes).
        if self.swing_state == LegState::Extend && contact && swung_long_enough {
            self.stance = swing;
            self.swing_state = LegState::Swing;
            self.swing_start_s = reading.time_s;
            self.touchdowns += 1;
            touchdown = true;
        }
        let torques = self.params.pd.torques(
            &self.targets(),
            &reading.joint_angles_rad,
            &reading.joint_velocities_rad_s,
            self.stance,
        );
        if torques.iter().any(|t| !t.is_finite()) {
            *self = saved;
            return Err(crate::controller::overflowing_reading(&torques));
        }
        Ok((torques, touchdown))
    }
}
