//! Which leg is in stance, from foot contacts: debounced touchdown detection.

use crate::gait::Leg;

/// Default minimum swing time before a touchdown counts, s (see [`StanceTracker`]): 0.15 s,
/// about a third of the half period at both of the paper's settings (T/2 = 0.45 s in
/// simulation, 0.42 s on the robot). On the simulated robot the new swing foot scuffs the
/// ground up to 0.094 s after the other foot's touchdown (robot preset), and real steps take
/// at least 0.3 s, so 0.15 s rejects every scuff with margin on both sides. It is also the
/// state machine's [`crate::state_machine::StateMachineParams::min_swing_time_s`].
pub const DEFAULT_MIN_SWING_S: f64 = 0.15;

/// Tracks the stance leg. A **touchdown** is a rising edge of the swing leg's foot contact
/// (false in the previous reading, true in this one) at least `min_swing_s` after the last
/// touchdown; it makes that leg the stance leg. The stance foot's contact is ignored (bouncing
/// or lifting does not change the stance leg), so touchdowns alternate between the legs.
/// Before the first reading both feet count as in contact, so a foot that starts on the ground
/// must lift off before its touchdown counts.
///
/// # The debounce rule, and why this one
/// The swing time is measured from the **last accepted touchdown** (the start of this swing),
/// by summing the controllers' `dt`, and not from the swing foot's last lift-off:
/// - it depends only on events already accepted, never on the contact signal it filters, so
///   no pattern of bounces, scuffs or contact-switch chatter inside the window can restart or
///   shorten it (a lift-off timer is restarted by every bounce, and then rejects a real
///   touchdown that follows a graze by a few milliseconds);
/// - it needs no lift-off to be seen: a swing foot whose switch stays closed through lift-off
///   still gets its window;
/// - since only accepted touchdowns reset the phase, it is the same rule as "the phase has
///   advanced at least ω·`min_swing_s` since the last reset", written in seconds because a
///   bounce or a scuff lasts a physical time that does not scale with the period.
///
/// A contact that starts inside the window and persists past it is not a touchdown (there is
/// no later rising edge): the window must be shorter than the shortest real swing.
#[derive(Debug, Clone, PartialEq)]
pub struct StanceTracker {
    stance: Leg,
    previous_contact: [bool; 2],
    min_swing_s: f64,
    swing_time_s: f64,
}

impl StanceTracker {
    /// A tracker with `stance` as the stance leg, no reading seen yet, the other leg swinging
    /// for `swing_time_s` already (s, since the stance leg's touchdown), and touchdowns
    /// counting from `min_swing_s` (s) after the last one. Both times are taken as given
    /// (the controller validates them).
    pub fn new(stance: Leg, min_swing_s: f64, swing_time_s: f64) -> Self {
        Self {
            stance,
            previous_contact: [true, true],
            min_swing_s,
            swing_time_s,
        }
    }

    /// The current stance leg.
    pub fn stance(&self) -> Leg {
        self.stance
    }

    /// Time since the last touchdown (the swing leg's swing time), s.
    pub fn swing_time_s(&self) -> f64 {
        self.swing_time_s
    }

    /// Takes the foot contacts `[left, right]` of a new reading, `dt_s` (s) after the previous
    /// one; returns the leg that touched down, if any (it is now the stance leg).
    #[inline]
    pub fn update(&mut self, foot_contact: [bool; 2], dt_s: f64) -> Option<Leg> {
        let swing = self.stance.other();
        self.swing_time_s += dt_s;
        let rising = foot_contact[swing.index()] && !self.previous_contact[swing.index()];
        self.previous_contact = foot_contact;
        if rising && self.swing_time_s >= self.min_swing_s {
            self.stance = swing;
            self.swing_time_s = 0.0;
            Some(swing)
        } else {
            None
        }
    }
}
