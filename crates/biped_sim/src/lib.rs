//! `biped_sim`: the walking machine of Morimoto et al., "Poincaré-map-based reinforcement
//! learning for biped walking", in pure Rust.
//!
//! Conventions used throughout (SI units: m, s, rad, N·m):
//! - x forward, y up; the robot walks in the sagittal (x, y) plane.
//! - Joint order everywhere: `[hip_L, knee_L, hip_R, knee_R]` (see [`sensors::Joint`]).
//! - Hip angle: thigh relative to trunk, flexion (foot forward) positive.
//!   Knee angle: shin relative to thigh, flexion (foot backward, knee bent) positive.
//! - Phase φ ∈ [0, 2π): φ = 0 at left touchdown; the left leg follows the nominal pattern at φ,
//!   the right leg at φ + π.

pub mod controller;
pub mod error;
pub mod gait;
pub mod interrupt;
pub mod minjerk;
pub mod modulation;
pub mod oscillator;
pub mod pattern;
pub mod pd;
pub mod plant;
pub mod sensors;
pub mod settings;
pub mod stance;
pub mod state_machine;
pub mod walker;

pub use controller::{ControllerParams, ControllerSnapshot, SectionCrossing, WalkingController};
pub use error::{Error, Result};
pub use gait::{Leg, Section};
pub use interrupt::Interrupt;
pub use minjerk::{detect_via_points, Boundary, MinJerk, ViaPoints};
pub use modulation::Action;
pub use oscillator::OscillatorParams;
pub use pattern::{JointKind, NominalPattern};
pub use pd::PdGains;
pub use sensors::{Joint, SensorReading, JOINT_COUNT};
