//! Which leg is in stance, from foot contacts: touchdown detection.

use crate::gait::Leg;

/// Tracks the stance leg. A **touchdown** is a rising edge of the swing leg's foot contact
/// (false in the previous reading, true in this one); it makes that leg the stance leg. The
/// stance foot's contact is ignored (bouncing or lifting does not change the stance leg), so
/// touchdowns alternate between the legs. Before the first reading both feet count as in
/// contact, so a foot that starts on the ground must lift off before its touchdown counts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StanceTracker {
    stance: Leg,
    previous_contact: [bool; 2],
}

impl StanceTracker {
    /// A tracker with `stance` as the stance leg and no reading seen yet.
    pub fn new(stance: Leg) -> Self {
        Self {
            stance,
            previous_contact: [true, true],
        }
    }

    /// The current stance leg.
    pub fn stance(&self) -> Leg {
        self.stance
    }

    /// Takes the foot contacts `[left, right]` of a new reading; returns the leg that touched
    /// down, if any (it is now the stance leg).
    pub fn update(&mut self, foot_contact: [bool; 2]) -> Option<Leg> {
        let swing = self.stance.other();
        let touchdown = foot_contact[swing.index()] && !self.previous_contact[swing.index()];
        self.previous_contact = foot_contact;
        if touchdown {
            self.stance = swing;
            Some(swing)
        } else {
            None
        }
    }
}
