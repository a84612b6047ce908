//! Gait vocabulary shared by the pattern, the oscillator and the controller: legs, Poincaré
//! sections and the phase of each leg.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// A leg of the biped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Leg {
    /// The left leg: joints `hip_L`, `knee_L`; it follows the pattern at φ.
    Left,
    /// The right leg: joints `hip_R`, `knee_R`; it follows the pattern at φ + π.
    Right,
}

impl Leg {
    /// Both legs, left first (the order of `[left, right]` arrays).
    pub const BOTH: [Leg; 2] = [Leg::Left, Leg::Right];

    /// The other leg.
    pub fn other(self) -> Leg {
        match self {
            Leg::Left => Leg::Right,
            Leg::Right => Leg::Left,
        }
    }

    /// Index into `[left, right]` arrays (foot contacts).
    pub fn index(self) -> usize {
        match self {
            Leg::Left => 0,
            Leg::Right => 1,
        }
    }

    /// Index of this leg's hip in joint arrays (`[hip_L, knee_L, hip_R, knee_R]`); the knee is
    /// the next one.
    pub fn hip_joint(self) -> usize {
        2 * self.index()
    }

    /// Offset of this leg's pattern phase from the gait phase φ, rad: 0 (left) or π (right).
    pub fn phase_offset_rad(self) -> f64 {
        match self {
            Leg::Left => 0.0,
            Leg::Right => PI,
        }
    }
}

/// The two Poincaré sections of the paper (Fig. 2), where the learner observes and acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Section {
    /// φ = π/2: mid single support on the left leg; the right leg swings.
    HalfPi,
    /// φ = 3π/2: mid single support on the right leg; the left leg swings.
    ThreeHalvesPi,
}

impl Section {
    /// The section's phase, rad: π/2 or 3π/2.
    pub fn phase_rad(self) -> f64 {
        match self {
            Section::HalfPi => FRAC_PI_2,
            Section::ThreeHalvesPi => 3.0 * FRAC_PI_2,
        }
    }

    /// 0 for φ = π/2 (the start of the paper's map f₁), 1 for φ = 3π/2 (map f₂).
    pub fn index(self) -> usize {
        match self {
            Section::HalfPi => 0,
            Section::ThreeHalvesPi => 1,
        }
    }

    /// The section that follows this one half a cycle later.
    pub fn next(self) -> Section {
        match self {
            Section::HalfPi => Section::ThreeHalvesPi,
            Section::ThreeHalvesPi => Section::HalfPi,
        }
    }

    /// The section that opened the half cycle containing `phase` (rad, in [0, 2π)): π/2 for
    /// φ ∈ [π/2, 3π/2), else 3π/2.
    pub fn containing(phase: f64) -> Section {
        if (FRAC_PI_2..3.0 * FRAC_PI_2).contains(&phase) {
            Section::HalfPi
        } else {
            Section::ThreeHalvesPi
        }
    }

    /// The leg that swings and touches down in the half cycle this section opens: the right leg
    /// after π/2 (it lands near φ = π), the left leg after 3π/2 (it lands near φ = 2π).
    pub fn swing_leg(self) -> Leg {
        match self {
            Section::HalfPi => Leg::Right,
            Section::ThreeHalvesPi => Leg::Left,
        }
    }
}

/// Wraps a phase (rad) into [0, 2π).
#[inline]
pub fn wrap_phase(phase: f64) -> f64 {
    // Fast paths for the per-tick cases (within one period of the range); x − 2π is exact
    // there, so they agree with the general path bit for bit.
    if (0.0..TAU).contains(&phase) {
        return phase;
    }
    if (TAU..2.0 * TAU).contains(&phase) {
        return phase - TAU;
    }
    let wrapped = phase.rem_euclid(TAU);
    // rem_euclid can round up to exactly 2π for tiny negative inputs.
    if wrapped >= TAU {
        0.0
    } else {
        wrapped
    }
}

/// The pattern phase of `leg` (rad, in [0, 2π)) at gait phase `phase` (rad, in [0, 2π)): φ for
/// the left leg, φ + π wrapped for the right leg.
#[inline]
pub fn leg_phase(phase: f64, leg: Leg) -> f64 {
    match leg {
        Leg::Left => phase,
        Leg::Right => {
            let shifted = phase + PI;
            if shifted >= TAU {
                shifted - TAU
            } else {
                shifted
            }
        }
    }
}
