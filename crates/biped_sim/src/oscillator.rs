//! The phase oscillator with phase resetting at touchdown (paper §II-C, after [13], [20]).

use std::f64::consts::{PI, TAU};

use crate::gait::{wrap_phase, Leg, Section};
use crate::{Error, Result};

/// The paper's gait period in simulation (§III), s.
pub const SIMULATION_PERIOD_S: f64 = 0.9;
/// The paper's φ_reset in simulation (§II-C), rad.
pub const SIMULATION_PHASE_RESET_RAD: f64 = 0.7;
/// The paper's gait period on its robot (§IV), s.
pub const ROBOT_PERIOD_S: f64 = 0.84;
/// The paper's φ_reset on its robot (§IV), rad.
pub const ROBOT_PHASE_RESET_RAD: f64 = 0.3;

/// Parameters of the [`PhaseOscillator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OscillatorParams {
    /// ω = 2π / T, rad/s: the phase velocity between resets.
    pub frequency_rad_s: f64,
    /// φ_reset, rad, in [0, π): the phase set at left touchdown; right touchdown sets π + φ_reset.
    pub phase_reset_rad: f64,
}

impl OscillatorParams {
    /// The simulation values of the paper (§III, §II-C): T = 0.9 s (ω = 2π/0.9 ≈ 6.98 rad/s),
    /// φ_reset = 0.7 rad.
    pub fn simulation() -> Self {
        Self::from_period(SIMULATION_PERIOD_S, SIMULATION_PHASE_RESET_RAD)
    }

    /// The real-robot values of the paper (§IV): T = 0.84 s (ω ≈ 7.48 rad/s), φ_reset = 0.3 rad.
    pub fn robot() -> Self {
        Self::from_period(ROBOT_PERIOD_S, ROBOT_PHASE_RESET_RAD)
    }

    /// ω = 2π / `period_s` and the given φ_reset (rad). Not validated until used.
    pub fn from_period(period_s: f64, phase_reset_rad: f64) -> Self {
        Self {
            frequency_rad_s: TAU / period_s,
            phase_reset_rad,
        }
    }

    /// ω = 2π / `period_s` and the given φ_reset (rad), validated.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a period that is not finite and > 0 (named `period_s`)
    /// or a φ_reset outside [0, π).
    pub fn checked_from_period(period_s: f64, phase_reset_rad: f64) -> Result<Self> {
        if !(period_s.is_finite() && period_s > 0.0) {
            return Err(Error::invalid(
                "period_s",
                period_s,
                "a finite gait period > 0 s",
            ));
        }
        let params = Self::from_period(period_s, phase_reset_rad);
        params.validate()?;
        Ok(params)
    }

    /// Checks ω > 0 and φ_reset ∈ [0, π), both finite.
    pub fn validate(&self) -> Result<()> {
        if !(self.frequency_rad_s.is_finite() && self.frequency_rad_s > 0.0) {
            return Err(Error::invalid(
                "frequency_rad_s",
                self.frequency_rad_s,
                "a finite phase velocity > 0 rad/s (period > 0)",
            ));
        }
        if !(0.0..PI).contains(&self.phase_reset_rad) {
            return Err(Error::invalid(
                "phase_reset_rad",
                self.phase_reset_rad,
                "a reset phase in [0, π) rad",
            ));
        }
        Ok(())
    }
}

/// The gait phase φ ∈ [0, 2π): φ̇ = ω between touchdowns; reset to φ_reset at left touchdown
/// and to π + φ_reset at right touchdown. Also tracks Poincaré-section crossings.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseOscillator {
    params: OscillatorParams,
    phase_rad: f64,
    last_section: Option<Section>,
}

impl PhaseOscillator {
    /// An oscillator at `phase_rad` ∈ [0, 2π) that has crossed no section yet.
    pub fn new(params: OscillatorParams, phase_rad: f64) -> Result<Self> {
        params.validate()?;
        check_phase(phase_rad)?;
        Ok(Self {
            params,
            phase_rad,
            last_section: None,
        })
    }

    /// Sets the phase (already checked to lie in [0, 2π)) and forgets the sections crossed.
    pub(crate) fn restart(&mut self, phase_rad: f64) {
        self.phase_rad = phase_rad;
        self.last_section = None;
    }

    /// The phase φ, rad, in [0, 2π).
    pub fn phase_rad(&self) -> f64 {
        self.phase_rad
    }

    /// The parameters.
    pub fn params(&self) -> OscillatorParams {
        self.params
    }

    /// The largest accepted time step, s (exclusive): half a period, so that one step crosses at
    /// most one section.
    pub fn max_step_s(&self) -> f64 {
        PI / self.params.frequency_rad_s
    }

    /// Advances by `dt_s` (validated by the caller: finite, in [0, [`Self::max_step_s`])) or, on
    /// a `touchdown`, sets the reset phase of that leg instead (the reset is the phase at
    /// touchdown, so the tick's advance is dropped). Without touchdown the phase becomes
    /// `φ + ω·dt`, minus 2π if that reaches 2π.
    ///
    /// Returns the Poincaré section crossed by this step, if any. A section is crossed when the
    /// phase moves forward onto or past it: by the advance, or by a reset that jumps forward
    /// (the shorter way round, i.e. by less than π). A reset that jumps back crosses nothing.
    /// Sections alternate: re-crossing the section crossed last (after a backward reset) is not
    /// reported again.
    pub fn step(&mut self, dt_s: f64, touchdown: Option<Leg>) -> Option<Section> {
        let before = self.phase_rad;
        let (after, travel) = match touchdown {
            None => {
                let advance = self.params.frequency_rad_s * dt_s;
                (wrap_phase(before + advance), advance)
            }
            Some(leg) => {
                let target = self.params.phase_reset_rad + leg.phase_offset_rad();
                let jump = wrap_phase(target - before);
                (target, if jump <= PI { jump } else { 0.0 })
            }
        };
        self.phase_rad = after;
        let crossed = [Section::HalfPi, Section::ThreeHalvesPi]
            .into_iter()
            .find(|section| {
                let ahead = wrap_phase(section.phase_rad() - before);
                ahead > 0.0 && ahead <= travel
            })?;
        if self.last_section == Some(crossed) {
            return None;
        }
        self.last_section = Some(crossed);
        Some(crossed)
    }
}

/// Checks a gait phase lies in [0, 2π) rad.
///
/// # Errors
/// [`Error::InvalidParameter`] naming `phase` otherwise.
pub fn check_phase(phase_rad: f64) -> Result<()> {
    if (0.0..TAU).contains(&phase_rad) {
        Ok(())
    } else {
        Err(Error::invalid("phase", phase_rad, "a phase in [0, 2π) rad"))
    }
}
