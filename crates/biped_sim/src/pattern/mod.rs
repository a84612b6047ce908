//! The nominal walking pattern: one periodic minimum-jerk trajectory per joint kind (hip, knee)
//! over the leg's phase [0, 2π), through via-points detected on an observed gait, plus the
//! via-points the learner's action moves.
//!
//! Both legs share the pattern: the left leg follows it at φ, the right leg at φ + π. Leg phase 0
//! is that leg's touchdown (heel strike).

mod csv;
pub mod selection;

use std::f64::consts::TAU;

use crate::gait::{leg_phase, Leg};
use crate::minjerk::{detect_via_points, MinJerk, ViaPoints};
use crate::{Error, Result};

/// The bundled human walking pattern: mean sagittal hip and knee flexion, degrees, 101 samples
/// from heel strike to the next heel strike. Derived from UCI Machine Learning Repository dataset
/// 760 "Multivariate Gait Data" (Helwig, Shorter et al.), CC BY 4.0; the attribution is in the
/// file's header.
pub const HUMAN_GAIT_CSV: &str = include_str!("../../data/human_gait_hip_knee.csv");

/// Amplitude scale of the human pattern for the small robot (paper, Fig. 3).
pub const HUMAN_AMPLITUDE_SCALE: f64 = 0.7;

/// Default via-point detection tolerance, rad (1°, on the scaled pattern). On the bundled human
/// gait scaled by 0.7 it gives 8 hip and 10 knee via-points, a count close to the crosses of the
/// paper's Fig. 3, and a curve within 1° of every sample.
pub const DEFAULT_DETECTION_TOLERANCE_RAD: f64 = std::f64::consts::PI / 180.0;

/// A joint kind: both legs' hips follow one trajectory, both knees another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum JointKind {
    /// Hip flexion (thigh relative to trunk, foot forward positive).
    Hip,
    /// Knee flexion (positive bent).
    Knee,
}

impl JointKind {
    /// Index into `[hip, knee]` arrays (actions, offsets).
    pub fn index(self) -> usize {
        match self {
            JointKind::Hip => 0,
            JointKind::Knee => 1,
        }
    }
}

/// The nominal trajectory of one joint kind over the leg phase.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPattern {
    trajectory: MinJerk,
    via_points: ViaPoints,
    selected: Vec<usize>,
}

impl JointPattern {
    /// The periodic (period 2π) minimum-jerk trajectory: angle (rad) as a function of leg phase
    /// (rad); its derivatives are per rad of phase.
    pub fn trajectory(&self) -> &MinJerk {
        &self.trajectory
    }

    /// The via-points: leg phases in [0, 2π), rad, increasing, and angles, rad.
    pub fn via_points(&self) -> &ViaPoints {
        &self.via_points
    }

    /// Indices into [`JointPattern::via_points`] of the via-points the action moves.
    pub fn selected(&self) -> &[usize] {
        &self.selected
    }
}

/// Options for [`NominalPattern::from_csv_str`].
#[derive(Debug, Clone, PartialEq)]
pub struct CsvOptions {
    /// Name of the hip angle column.
    pub hip_column: String,
    /// Name of the knee angle column.
    pub knee_column: String,
    /// Whether the angles are in degrees (else rad).
    pub degrees: bool,
    /// Amplitude scale applied to the angles (> 0), e.g. [`HUMAN_AMPLITUDE_SCALE`].
    pub scale: f64,
    /// Via-point detection tolerance on the scaled angles, rad (≥ 0).
    pub tolerance_rad: f64,
}

impl CsvOptions {
    /// The options for the bundled human CSV: columns `hip_mean` and `knee_mean` in degrees,
    /// scaled by `scale`, default tolerance.
    pub fn human(scale: f64) -> Self {
        Self {
            hip_column: "hip_mean".to_owned(),
            knee_column: "knee_mean".to_owned(),
            degrees: true,
            scale,
            tolerance_rad: DEFAULT_DETECTION_TOLERANCE_RAD,
        }
    }
}

/// The nominal pattern: hip and knee trajectories over the leg phase, and the selected
/// via-points the learner modulates (see [`crate::modulation`] for which and why).
#[derive(Debug, Clone, PartialEq)]
pub struct NominalPattern {
    hip: JointPattern,
    knee: JointPattern,
}

impl NominalPattern {
    /// The bundled human pattern with angles scaled by `scale` (the paper uses
    /// [`HUMAN_AMPLITUDE_SCALE`]), via-points detected with
    /// [`DEFAULT_DETECTION_TOLERANCE_RAD`] and the default selection.
    pub fn human(scale: f64) -> Result<Self> {
        Self::from_csv_str(HUMAN_GAIT_CSV, &CsvOptions::human(scale))
    }

    /// A pattern from CSV text (format in the crate's `pattern::csv` module: comment lines with
    /// `#`, a header, the first column the progress through one cycle whose last row closes it).
    /// Via-points are detected on each scaled joint column; default selection.
    pub fn from_csv_str(text: &str, options: &CsvOptions) -> Result<Self> {
        if !(options.scale.is_finite() && options.scale > 0.0) {
            return Err(Error::invalid("scale", options.scale, "a finite scale > 0"));
        }
        let samples = csv::parse_cycle(text, &options.hip_column, &options.knee_column)?;
        let unit = if options.degrees {
            options.scale * std::f64::consts::PI / 180.0
        } else {
            options.scale
        };
        let to_rad = |angles: &[f64]| -> Vec<f64> { angles.iter().map(|a| a * unit).collect() };
        Self::from_samples(
            &samples.phases,
            &to_rad(&samples.hip),
            &to_rad(&samples.knee),
            options.tolerance_rad,
        )
    }

    /// A pattern from samples of one cycle: leg phases (rad, strictly increasing, in [0, 2π)) and
    /// hip and knee angles (rad). Via-points are detected with `tolerance_rad` (periodic).
    pub fn from_samples(
        phases: &[f64],
        hip: &[f64],
        knee: &[f64],
        tolerance_rad: f64,
    ) -> Result<Self> {
        check_phases(phases, "phases")?;
        let hip = detect_via_points(phases, hip, tolerance_rad, Some(TAU))?;
        let knee = detect_via_points(phases, knee, tolerance_rad, Some(TAU))?;
        Self::from_via_points(hip, knee)
    }

    /// A pattern through given via-points (leg phases in [0, 2π), rad; angles, rad), with the
    /// default selection ([`selection::default_selection`]).
    pub fn from_via_points(hip: ViaPoints, knee: ViaPoints) -> Result<Self> {
        check_phases(&hip.times, "hip phases")?;
        check_phases(&knee.times, "knee phases")?;
        let hip_selected = selection::default_selection(JointKind::Hip, &hip);
        let knee_selected = selection::default_selection(JointKind::Knee, &knee);
        Ok(Self {
            hip: JointPattern {
                trajectory: MinJerk::periodic(&hip.times, &hip.values, TAU)?,
                via_points: hip,
                selected: hip_selected,
            },
            knee: JointPattern {
                trajectory: MinJerk::periodic(&knee.times, &knee.values, TAU)?,
                via_points: knee,
                selected: knee_selected,
            },
        })
    }

    /// The same pattern with another choice of modulated via-points: indices into the hip and
    /// knee via-points, each inside the modulation window (see [`crate::modulation`]).
    pub fn with_selection(mut self, hip: &[usize], knee: &[usize]) -> Result<Self> {
        self.hip.selected = selection::validated_selection("hip", &self.hip.via_points, hip)?;
        self.knee.selected = selection::validated_selection("knee", &self.knee.via_points, knee)?;
        Ok(self)
    }

    /// The pattern of one joint kind.
    pub fn joint(&self, kind: JointKind) -> &JointPattern {
        match kind {
            JointKind::Hip => &self.hip,
            JointKind::Knee => &self.knee,
        }
    }

    /// Nominal angle (rad) of `kind` at leg phase `leg_phase_rad`, or its `order`-th derivative
    /// with respect to the phase (rad per rad^order).
    #[inline]
    pub fn evaluate(&self, kind: JointKind, leg_phase_rad: f64, order: usize) -> f64 {
        self.joint(kind).trajectory.derivative(leg_phase_rad, order)
    }

    /// Nominal desired angles (rad, or their `order`-th phase derivatives) of all four joints
    /// `[hip_L, knee_L, hip_R, knee_R]` at gait phase `phase_rad` ∈ [0, 2π): the left leg at φ,
    /// the right leg at φ + π.
    pub fn desired(&self, phase_rad: f64, order: usize) -> [f64; 4] {
        let left = leg_phase(phase_rad, Leg::Left);
        let right = leg_phase(phase_rad, Leg::Right);
        [
            self.evaluate(JointKind::Hip, left, order),
            self.evaluate(JointKind::Knee, left, order),
            self.evaluate(JointKind::Hip, right, order),
            self.evaluate(JointKind::Knee, right, order),
        ]
    }

    /// The via-points of `kind` with the selected ones shifted by `offset_rad` (eq. 1-2): what
    /// the trajectory of the swing leg passes through under that action.
    pub fn modulated_via_points(&self, kind: JointKind, offset_rad: f64) -> ViaPoints {
        let joint = self.joint(kind);
        let mut shifted = joint.via_points.clone();
        for &i in &joint.selected {
            shifted.values[i] += offset_rad;
        }
        shifted
    }
}

/// Checks that pattern phases lie in [0, 2π) (the other checks are the interpolant's).
fn check_phases(phases: &[f64], name: &str) -> Result<()> {
    match phases.iter().find(|p| !(0.0..TAU).contains(*p)) {
        Some(bad) => Err(Error::invalid(name, bad, "leg phases in [0, 2π) rad")),
        None => Ok(()),
    }
}
