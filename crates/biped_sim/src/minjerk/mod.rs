//! Minimum-jerk trajectories through via-points: the interpolant ([`MinJerk`]) and via-point
//! detection from an observed trajectory ([`detect_via_points`]).

mod detect;
mod interpolant;

pub use detect::{detect_via_points, ViaPoints};
pub use interpolant::{Boundary, MinJerk};
