//! [`HipPushes`]: horizontal impulses on the hip at given times of a trial, the disturbance of a
//! robustness test (a hand pushing the boom forward or back).
//!
//! A trial has [`MAX_PUSHES`] push slots, each two walker keys: `push<i>_time_s` (simulated time
//! since reset, s) and `push<i>_impulse_n_s` (N·s, positive forward; 0 for no push). A push at
//! time t acts during the 1 ms step that starts at tick `round(t / Δt)` (the plant's
//! [`BipedPlant::step_with_hip_impulse`](crate::plant::BipedPlant::step_with_hip_impulse)).
//! With every impulse 0 (the default) the walker steps the plant exactly as without this
//! feature, so trials are bit-identical to those before it.

use crate::plant::MAX_HIP_IMPULSE_N_S;
use crate::settings::Range;
use crate::{Error, Result};

/// Number of push slots of a trial.
pub const MAX_PUSHES: usize = 4;

/// One push: when, and how hard.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HipPush {
    /// Simulated time since reset at which the push acts, s.
    pub time_s: f64,
    /// Horizontal impulse on the hip, N·s, positive forward; 0 for no push.
    pub impulse_n_s: f64,
}

/// The push slots of a trial (all zero: no push).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HipPushes(pub [HipPush; MAX_PUSHES]);

/// Doc of every `push<i>_time_s` key.
pub(crate) const TIME_DOC: &str = "Time of push i since reset (simulated s, initial step included): a horizontal impulse on the hip during the 1 ms step starting at round(t / Δt); with push<i>_impulse_n_s = 0 (the default) there is no push.";
/// Doc of every `push<i>_impulse_n_s` key.
pub(crate) const IMPULSE_DOC: &str = "Horizontal impulse of push i on the hip, N·s, positive forward, |J| ≤ 10 (0: no push; 0.3 N·s changes the 3.6 kg robot's speed by about 0.08 m/s).";

/// Which value of a push slot a key names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PushField {
    Time,
    Impulse,
}

impl PushField {
    /// The accepted values: a time >= 0 s, an impulse of at most [`MAX_HIP_IMPULSE_N_S`].
    pub(crate) fn range(self) -> Range {
        match self {
            PushField::Time => Range::AtLeast(0.0),
            PushField::Impulse => Range::Closed(-MAX_HIP_IMPULSE_N_S, MAX_HIP_IMPULSE_N_S),
        }
    }
}

impl HipPushes {
    /// The keys of every slot, `(key, unit, doc, slot, field)`, in order.
    pub(crate) fn keys(
    ) -> impl Iterator<Item = (String, &'static str, &'static str, usize, PushField)> {
        (0..MAX_PUSHES).flat_map(|slot| {
            [
                (
                    format!("push{}_time_s", slot + 1),
                    "s",
                    TIME_DOC,
                    slot,
                    PushField::Time,
                ),
                (
                    format!("push{}_impulse_n_s", slot + 1),
                    "N*s",
                    IMPULSE_DOC,
                    slot,
                    PushField::Impulse,
                ),
            ]
        })
    }

    /// The slot and field a key names, if it is a push key.
    pub(crate) fn parse_key(key: &str) -> Option<(usize, PushField)> {
        Self::keys()
            .find(|(name, ..)| name == key)
            .map(|(_, _, _, slot, field)| (slot, field))
    }

    /// The value of a slot's field.
    pub(crate) fn get(&self, slot: usize, field: PushField) -> f64 {
        let push = &self.0[slot];
        match field {
            PushField::Time => push.time_s,
            PushField::Impulse => push.impulse_n_s,
        }
    }

    /// Sets a slot's field (validated by [`HipPushes::validate`]).
    pub(crate) fn set(&mut self, slot: usize, field: PushField, value: f64) {
        let push = &mut self.0[slot];
        match field {
            PushField::Time => push.time_s = value,
            PushField::Impulse => push.impulse_n_s = value,
        }
    }

    /// Checks every slot's values against their ranges ([`PushField::range`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad key.
    pub(crate) fn validate(&self) -> Result<()> {
        for (key, unit, _, slot, field) in Self::keys() {
            let value = self.get(slot, field);
            if !field.range().contains(value) {
                return Err(Error::invalid(&key, value, &field.range().expected(unit)));
            }
        }
        Ok(())
    }

    /// The pushes as `(tick, impulse)` for a time step `dt_s`, the ticks at which a step is
    /// pushed (pushes of zero impulse left out; two pushes at one tick add up).
    pub(crate) fn schedule(&self, dt_s: f64) -> PushSchedule {
        let mut ticks = [(0_u64, 0.0); MAX_PUSHES];
        let mut len = 0;
        for push in self.0.iter().filter(|p| p.impulse_n_s != 0.0) {
            // Validated: finite and >= 0, and a trial is far shorter than u64 ticks.
            let tick = (push.time_s / dt_s).round() as u64;
            match ticks[..len].iter_mut().find(|(t, _)| *t == tick) {
                Some(slot) => slot.1 += push.impulse_n_s,
                None => {
                    ticks[len] = (tick, push.impulse_n_s);
                    len += 1;
                }
            }
        }
        PushSchedule { ticks, len }
    }
}

/// The pushes of a trial by tick, as the walker's loop looks them up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PushSchedule {
    ticks: [(u64, f64); MAX_PUSHES],
    len: usize,
}

impl PushSchedule {
    /// The impulse of the step starting at `tick`, N·s, if that step is pushed.
    pub(crate) fn impulse_at(&self, tick: u64) -> Option<f64> {
        self.ticks[..self.len]
            .iter()
            .find(|(t, _)| *t == tick)
            .map(|(_, impulse)| *impulse)
    }
}
