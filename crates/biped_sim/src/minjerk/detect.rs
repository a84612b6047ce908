//! Via-point detection from an observed trajectory, after Wada & Kawato (1995): the fewest
//! via-points whose minimum-jerk interpolant reproduces the observation within a tolerance.

use super::{Boundary, MinJerk};
use crate::{Error, Result};

/// Via-points: times (strictly increasing) and the values the trajectory passes through.
#[derive(Debug, Clone, PartialEq)]
pub struct ViaPoints {
    /// Via-point times, in the unit of the observation's times.
    pub times: Vec<f64>,
    /// Via-point values, in the unit of the observation's values.
    pub values: Vec<f64>,
}

/// Detects via-points on the samples `(times[k], values[k])` greedily, as Wada & Kawato.
///
/// Starts from the minimal set (rest-to-rest: the first and last sample; periodic: the first
/// sample alone), fits the minimum-jerk interpolant with the given boundary (`period = None`:
/// rest-to-rest, so the observation should start and end at rest; `Some(T)`: periodic with
/// period `T`, all samples within one period), then repeatedly adds the sample with the largest
/// absolute error (the earliest on ties) as a via-point with its observed value, until the
/// largest error over all samples is at most `tolerance`. Deterministic: it uses no randomness
/// and no hashing, so the same samples give the same via-points bit for bit. It terminates
/// because every sample can become a via-point, which makes the error zero.
///
/// Errors name the bad argument: `times`, `values`, `tolerance` or `period`.
pub fn detect_via_points(
    times: &[f64],
    values: &[f64],
    tolerance: f64,
    period: Option<f64>,
) -> Result<ViaPoints> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(Error::invalid(
            "tolerance",
            tolerance,
            "a finite tolerance >= 0",
        ));
    }
    let boundary = match period {
        Some(period) => Boundary::Periodic { period },
        None => Boundary::Clamped {
            start: [0.0, 0.0],
            end: [0.0, 0.0],
        },
    };
    // Validates lengths, finiteness, ordering and the period once, on the full sample set.
    MinJerk::new(times, values, boundary)?;
    let mut chosen = vec![false; times.len()];
    chosen[0] = true;
    if period.is_none() {
        chosen[times.len() - 1] = true;
    }
    loop {
        let via_points = collect(&chosen, times, values);
        let fit = MinJerk::new(&via_points.times, &via_points.values, boundary)?;
        let mut worst: Option<(usize, f64)> = None;
        for (k, (&t, &y)) in times.iter().zip(values).enumerate() {
            if chosen[k] {
                continue;
            }
            let error = (fit.position(t) - y).abs();
            if worst.is_none_or(|(_, largest)| error > largest) {
                worst = Some((k, error));
            }
        }
        match worst {
            Some((k, error)) if error > tolerance => chosen[k] = true,
            _ => return Ok(via_points),
        }
    }
}

/// The chosen samples as via-points, in time order.
fn collect(chosen: &[bool], times: &[f64], values: &[f64]) -> ViaPoints {
    let picked = || {
        chosen
            .iter()
            .enumerate()
            .filter(|(_, &c)| c)
            .map(|(k, _)| k)
    };
    ViaPoints {
        times: picked().map(|k| times[k]).collect(),
        values: picked().map(|k| values[k]).collect(),
    }
}
