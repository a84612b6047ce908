//! A state-machine walking controller for the five-link biped (the kind of pre-designed
//! controller whose pattern is the nominal of the paper's §IV, and which drives the robot's
//! first steps there).
//!
//! Each leg is in one of three states, switched on contacts and joint angles:
//! - **stance**: the hip is driven toward extension ([`StateMachineParams::stance_hip_rad`]),
//!   which with the trunk held upright by the boom rolls the body forward over the foot; the knee
//!   holds a slight flexion;
//! - **swing**: right after the other leg's touchdown the leg lifts: hip toward flexion, knee
//!   strongly flexed so that the round foot clears the ground;
//! - **extend**: once the swinging hip has flexed past a threshold, the knee extends to reach
//!   forward for the touchdown.
//!
//! A touchdown (the extending foot's contact closed, after a minimum swing time) makes
//! that leg the stance leg and starts the other leg's swing. Torques are the PD servo of eq. 11
//! toward each state's target angles, with the paper's gains (stance knee 9 N·m/rad).
//!
//! Its recorded joint trajectories are an observed gait like the human one: [`record_gait`]
//! turns them into a [`crate::NominalPattern`] by via-point detection, showing that the nominal need
//! not be human.

mod controller;
mod record;

pub use controller::{LegState, StateMachineController, StateMachineParams};
pub use record::{record_gait, GaitRecording, RecordingOptions, DEFAULT_INITIAL_HIP_VELOCITY_M_S};
