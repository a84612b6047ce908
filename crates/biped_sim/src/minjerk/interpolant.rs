//! The minimum-jerk interpolant through via-points (Flash & Hogan 1985): among all functions
//! that pass through given via-points at given times (and meet the boundary conditions), the one
//! that minimises the jerk integral ∫ (d³x/dt³)² dt. It is piecewise quintic, continuous up to the
//! fourth derivative at every interior via-point: the quintic interpolating spline with knots at
//! the via-points.

use nalgebra::{DMatrix, DVector};

use crate::{Error, Result};

/// Boundary conditions of a [`MinJerk`] interpolant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Boundary {
    /// Periodic with the given period (in the unit of the times, > 0): the trajectory and all its
    /// derivatives up to the fourth are continuous across the wrap from the last via-point back
    /// to the first one, one period later. A gait cycle.
    Periodic {
        /// Period, in the unit of the times.
        period: f64,
    },
    /// Velocity and acceleration prescribed at the first and the last via-point, each as
    /// `[velocity, acceleration]` in value units per time unit (squared). `[0, 0]` at both ends is
    /// the rest-to-rest movement of Flash & Hogan.
    Clamped {
        /// `[velocity, acceleration]` at the first via-point.
        start: [f64; 2],
        /// `[velocity, acceleration]` at the last via-point.
        end: [f64; 2],
    },
}

/// A piecewise-quintic minimum-jerk trajectory through via-points.
///
/// Evaluate it with [`MinJerk::position`] or [`MinJerk::derivative`]. A periodic trajectory is
/// defined for every time; a clamped one holds its end value with zero derivatives before the
/// first and after the last via-point (the rest state for rest-to-rest movements).
///
/// ```
/// use biped_sim::minjerk::MinJerk;
/// // One rest-to-rest segment from 0 to 1 over 2 s: 10s³ − 15s⁴ + 6s⁵ with s = t / 2.
/// let traj = MinJerk::rest_to_rest(&[0.0, 2.0], &[0.0, 1.0]).unwrap();
/// assert!((traj.position(1.0) - 0.5).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MinJerk {
    /// Via-point times as given, strictly increasing.
    times: Vec<f64>,
    /// Via-point values as given.
    values: Vec<f64>,
    boundary: Boundary,
    /// Segment start times followed by the end of the last segment (one period after the first
    /// via-point when periodic).
    breaks: Vec<f64>,
    /// Per segment, the quintic in the normalised time s = (t − start) / width ∈ [0, 1], lowest
    /// order first.
    coefficients: Vec<[f64; 6]>,
}

impl MinJerk {
    /// The periodic minimum-jerk trajectory through `values` at `times` with period `period`.
    ///
    /// `times` must be strictly increasing and span less than one period (the first via-point
    /// recurs at `times[0] + period`); at least one via-point.
    pub fn periodic(times: &[f64], values: &[f64], period: f64) -> Result<Self> {
        Self::new(times, values, Boundary::Periodic { period })
    }

    /// The rest-to-rest minimum-jerk trajectory (zero velocity and acceleration at the first and
    /// last via-point) through `values` at strictly increasing `times`; at least two via-points.
    pub fn rest_to_rest(times: &[f64], values: &[f64]) -> Result<Self> {
        Self::new(
            times,
            values,
            Boundary::Clamped {
                start: [0.0, 0.0],
                end: [0.0, 0.0],
            },
        )
    }

    /// The minimum-jerk trajectory through `values` at `times` with the given boundary
    /// conditions. Errors name the offending argument (`times`, `values`, `period`, `start`,
    /// `end`).
    pub fn new(times: &[f64], values: &[f64], boundary: Boundary) -> Result<Self> {
        validate(times, values, &boundary)?;
        let (breaks, knot_values) = match boundary {
            Boundary::Periodic { period } => {
                let mut breaks = times.to_vec();
                breaks.push(times[0] + period);
                let mut knot_values = values.to_vec();
                knot_values.push(values[0]);
                (breaks, knot_values)
            }
            Boundary::Clamped { .. } => (times.to_vec(), values.to_vec()),
        };
        let slopes = solve_knot_derivatives(&breaks, &knot_values, &boundary)?;
        let coefficients = (0..breaks.len() - 1)
            .map(|j| {
                let width = breaks[j + 1] - breaks[j];
                quintic_hermite(
                    [knot_values[j], slopes[j][0], slopes[j][1]],
                    [knot_values[j + 1], slopes[j + 1][0], slopes[j + 1][1]],
                    width,
                )
            })
            .collect();
        Ok(Self {
            times: times.to_vec(),
            values: values.to_vec(),
            boundary,
            breaks,
            coefficients,
        })
    }

    /// Via-point times, as given.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Via-point values, as given.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The boundary conditions.
    pub fn boundary(&self) -> Boundary {
        self.boundary
    }

    /// The period, if periodic.
    pub fn period(&self) -> Option<f64> {
        match self.boundary {
            Boundary::Periodic { period } => Some(period),
            Boundary::Clamped { .. } => None,
        }
    }

    /// Position at time `t` (any finite time). At a via-point time this is the via-point value
    /// exactly.
    #[inline]
    pub fn position(&self, t: f64) -> f64 {
        match self.locate(t) {
            Located::Inside { segment, s, .. } => {
                let c = &self.coefficients[segment];
                ((((c[5] * s + c[4]) * s + c[3]) * s + c[2]) * s + c[1]) * s + c[0]
            }
            Located::Held { value } => value,
        }
    }

    /// The `order`-th time derivative at `t`: 0 position, 1 velocity, 2 acceleration, 3 jerk,
    /// 4 snap, 5 crackle; orders above 5 are zero. At a break between two segments the segment
    /// that starts there is used.
    #[inline]
    pub fn derivative(&self, t: f64, order: usize) -> f64 {
        if order == 0 {
            return self.position(t);
        }
        match self.locate(t) {
            Located::Inside { segment, s, width } => {
                polynomial_derivative(&self.coefficients[segment], s, order)
                    / width.powi(order as i32)
            }
            Located::Held { .. } => 0.0,
        }
    }

    /// The segment and normalised time of `t`, or the held end value outside a clamped span.
    #[inline]
    fn locate(&self, t: f64) -> Located {
        let first = self.breaks[0];
        let last = self.breaks[self.breaks.len() - 1];
        let t = match self.boundary {
            // Times inside the first period are used as given, so that a via-point time maps to
            // its own segment start exactly.
            Boundary::Periodic { period } if t < first || t >= last => {
                first + (t - first).rem_euclid(period)
            }
            Boundary::Periodic { .. } => t,
            Boundary::Clamped { .. } if t < first => {
                return Located::Held {
                    value: self.values[0],
                }
            }
            Boundary::Clamped { .. } if t > last => {
                return Located::Held {
                    value: self.values[self.values.len() - 1],
                }
            }
            Boundary::Clamped { .. } => t,
        };
        let segment = self
            .breaks
            .partition_point(|&b| b <= t)
            .saturating_sub(1)
            .min(self.coefficients.len() - 1);
        let start = self.breaks[segment];
        let width = self.breaks[segment + 1] - start;
        Located::Inside {
            segment,
            s: (t - start) / width,
            width,
        }
    }

    /// The jerk integral ∫ (d³x/dt³)² dt over the via-point span (one period when periodic),
    /// computed exactly from the quintic coefficients. This is the cost the trajectory minimises.
    pub fn jerk_integral(&self) -> f64 {
        self.coefficients
            .iter()
            .zip(self.breaks.windows(2))
            .map(|(c, b)| {
                let width = b[1] - b[0];
                // d³p/ds³ = q0 + q1 s + q2 s² with:
                let (q0, q1, q2) = (6.0 * c[3], 24.0 * c[4], 60.0 * c[5]);
                let integral_s = q0 * q0
                    + q0 * q1
                    + (q1 * q1 + 2.0 * q0 * q2) / 3.0
                    + q1 * q2 / 2.0
                    + q2 * q2 / 5.0;
                integral_s / width.powi(5)
            })
            .sum()
    }
}

/// Where a time falls: inside a segment, or outside a clamped span where the end value holds.
enum Located {
    Inside { segment: usize, s: f64, width: f64 },
    Held { value: f64 },
}

/// Checks the via-points and boundary conditions, naming the offending argument.
fn validate(times: &[f64], values: &[f64], boundary: &Boundary) -> Result<()> {
    if times.len() != values.len() {
        return Err(Error::invalid(
            "values",
            format!("{} values", values.len()),
            &format!("one value per time ({} times)", times.len()),
        ));
    }
    if let Some(bad) = times.iter().chain(values).find(|v| !v.is_finite()) {
        return Err(Error::invalid(
            "times/values",
            bad,
            "finite via-point times and values",
        ));
    }
    // Derivatives divide by up to the fifth power of a segment's length, which must stay a
    // normal number (segments below about 1e-61 gave NaN).
    if let Some(pair) = times
        .windows(2)
        .find(|w| !(w[1] > w[0] && (w[1] - w[0]).powi(5) >= f64::MIN_POSITIVE))
    {
        return Err(Error::invalid(
            "times",
            format!("{} followed by {}", pair[0], pair[1]),
            "strictly increasing times, at least 1e-61 apart",
        ));
    }
    match *boundary {
        Boundary::Periodic { period } => {
            if times.is_empty() {
                return Err(Error::invalid(
                    "times",
                    "no via-points",
                    "at least one via-point",
                ));
            }
            // The same bound for the period, the wrap-around segment's scale.
            if !(period.is_finite() && period.powi(5) >= f64::MIN_POSITIVE) {
                return Err(Error::invalid(
                    "period",
                    period,
                    "a finite period > 0 whose fifth power is a normal float (>= 1e-61)",
                ));
            }
            let span = times[times.len() - 1] - times[0];
            if span >= period {
                return Err(Error::invalid(
                    "period",
                    period,
                    &format!("a period longer than the via-point span {span}"),
                ));
            }
        }
        Boundary::Clamped { start, end } => {
            if times.len() < 2 {
                return Err(Error::invalid(
                    "times",
                    format!("{} via-point(s)", times.len()),
                    "at least two via-points (start and end)",
                ));
            }
            for (name, pair) in [("start", start), ("end", end)] {
                if pair.iter().any(|v| !v.is_finite()) {
                    return Err(Error::invalid(
                        name,
                        format!("{pair:?}"),
                        "finite [velocity, acceleration]",
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The quintic on s ∈ [0, 1] with position, velocity and acceleration `[y, v, a]` (per unit of
/// time) at both ends of a segment of the given width, lowest order first.
fn quintic_hermite(start: [f64; 3], end: [f64; 3], width: f64) -> [f64; 6] {
    let (y0, v0, a0) = (start[0], start[1] * width, start[2] * width * width);
    let (y1, v1, a1) = (end[0], end[1] * width, end[2] * width * width);
    let c2 = 0.5 * a0;
    let residual_position = y1 - y0 - v0 - c2;
    let residual_velocity = v1 - v0 - a0;
    let residual_acceleration = a1 - a0;
    [
        y0,
        v0,
        c2,
        10.0 * residual_position - 4.0 * residual_velocity + 0.5 * residual_acceleration,
        -15.0 * residual_position + 7.0 * residual_velocity - residual_acceleration,
        6.0 * residual_position - 3.0 * residual_velocity + 0.5 * residual_acceleration,
    ]
}

/// The `order`-th s-derivative of the quintic with `coefficients` (lowest order first) at `s`.
#[inline]
fn polynomial_derivative(coefficients: &[f64; 6], s: f64, order: usize) -> f64 {
    if order > 5 {
        return 0.0;
    }
    let mut result = 0.0;
    for k in (order..6).rev() {
        // d^order/ds^order of s^k = k! / (k − order)! · s^(k − order).
        let falling: f64 = ((k - order + 1)..=k).map(|i| i as f64).product();
        result = result * s + falling * coefficients[k];
    }
    result
}

/// Solves for `[velocity, acceleration]` at every break so that jerk and snap are continuous at
/// every interior break (and across the wrap when periodic).
///
/// Unknowns are scaled by the mean segment width `H` (velocity · H, acceleration · H²) and the
/// equations by H³ and H⁴, so that the matrix entries are O(1) whatever the time unit.
fn solve_knot_derivatives(
    breaks: &[f64],
    values: &[f64],
    boundary: &Boundary,
) -> Result<Vec<[f64; 2]>> {
    let segments = breaks.len() - 1;
    let mean_width = (breaks[segments] - breaks[0]) / segments as f64;
    // Which breaks carry unknowns, and the known scaled [V, A] of the others.
    let (unknown_breaks, known): (Vec<usize>, Vec<(usize, [f64; 2])>) = match *boundary {
        Boundary::Periodic { .. } => ((0..segments).collect(), Vec::new()),
        Boundary::Clamped { start, end } => {
            let scale = |va: [f64; 2]| [va[0] * mean_width, va[1] * mean_width * mean_width];
            (
                (1..segments).collect(),
                vec![(0, scale(start)), (segments, scale(end))],
            )
        }
    };
    // The variable slot of break i: periodic break `segments` is break 0 again.
    let slot = |i: usize| -> Option<usize> {
        let i = match boundary {
            Boundary::Periodic { .. } if i == segments => 0,
            _ => i,
        };
        unknown_breaks.iter().position(|&b| b == i)
    };
    let known_at = |i: usize| -> [f64; 2] {
        known
            .iter()
            .find(|(b, _)| *b == i)
            .map_or([0.0, 0.0], |(_, va)| *va)
    };
    let size = 2 * unknown_breaks.len();
    let mut matrix = DMatrix::<f64>::zeros(size, size);
    let mut rhs = DVector::<f64>::zeros(size);
    for (row_pair, &knot) in unknown_breaks.iter().enumerate() {
        let before = if knot == 0 { segments - 1 } else { knot - 1 };
        let after = knot;
        // Continuity rows: (end of `before`) − (start of `after`) = 0, for jerk then snap.
        for (sign, segment, at_end) in [(1.0, before, true), (-1.0, after, false)] {
            let width_ratio = (breaks[segment + 1] - breaks[segment]) / mean_width;
            let rows = jerk_snap_forms(width_ratio, at_end);
            // Form entries: [y0, V0, A0, y1, V1, A1].
            for (derivative, form) in rows.iter().enumerate() {
                let row = 2 * row_pair + derivative;
                for (end_index, break_index) in [(0, segment), (1, segment + 1)] {
                    rhs[row] -= sign * form[3 * end_index] * values[break_index];
                    let coefficient = [form[3 * end_index + 1], form[3 * end_index + 2]];
                    match slot(break_index) {
                        Some(col) => {
                            matrix[(row, 2 * col)] += sign * coefficient[0];
                            matrix[(row, 2 * col + 1)] += sign * coefficient[1];
                        }
                        None => {
                            let va = known_at(break_index);
                            rhs[row] -= sign * (coefficient[0] * va[0] + coefficient[1] * va[1]);
                        }
                    }
                }
            }
        }
    }
    let solution = if size == 0 {
        DVector::zeros(0)
    } else {
        matrix.lu().solve(&rhs).ok_or_else(|| {
            Error::Numerical("minimum-jerk continuity system is singular".to_owned())
        })?
    };
    if solution.iter().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(
            "minimum-jerk continuity system is too ill-conditioned (via-points too close)"
                .to_owned(),
        ));
    }
    let unscale = |va: [f64; 2]| [va[0] / mean_width, va[1] / (mean_width * mean_width)];
    Ok((0..breaks.len())
        .map(|i| match slot(i) {
            Some(col) => unscale([solution[2 * col], solution[2 * col + 1]]),
            // Known end conditions are returned as given, not round-tripped through the scale.
            None => match *boundary {
                Boundary::Clamped { start, .. } if i == 0 => start,
                Boundary::Clamped { end, .. } => end,
                Boundary::Periodic { .. } => unscale(known_at(i)),
            },
        })
        .collect())
}

/// Linear forms over `[y0, V0, A0, y1, V1, A1]` (scaled end derivatives, see
/// [`solve_knot_derivatives`]) giving H³·jerk and H⁴·snap at the start (`at_end = false`) or the
/// end of a segment whose width is `ratio` · H.
fn jerk_snap_forms(ratio: f64, at_end: bool) -> [[f64; 6]; 2] {
    let r2 = ratio * ratio;
    let position = [-1.0, -ratio, -0.5 * r2, 1.0, 0.0, 0.0];
    let velocity = [0.0, -ratio, -r2, 0.0, ratio, 0.0];
    let acceleration = [0.0, 0.0, -r2, 0.0, 0.0, r2];
    let combine = |p: f64, v: f64, a: f64| -> [f64; 6] {
        std::array::from_fn(|i| p * position[i] + v * velocity[i] + a * acceleration[i])
    };
    let c3 = combine(10.0, -4.0, 0.5);
    let c4 = combine(-15.0, 7.0, -1.0);
    let c5 = combine(6.0, -3.0, 0.5);
    let (r3, r4) = (r2 * ratio, r2 * r2);
    let jerk: [f64; 6] = std::array::from_fn(|i| {
        let s_form = if at_end {
            6.0 * c3[i] + 24.0 * c4[i] + 60.0 * c5[i]
        } else {
            6.0 * c3[i]
        };
        s_form / r3
    });
    let snap: [f64; 6] = std::array::from_fn(|i| {
        let s_form = if at_end {
            24.0 * c4[i] + 120.0 * c5[i]
        } else {
            24.0 * c4[i]
        };
        s_form / r4
    });
    [jerk, snap]
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test
mod tests {
    use super::*;

    /// Relative size of `a − b` against the scale of the derivative.
    fn relative_gap(a: f64, b: f64, scale: f64) -> f64 {
        (a - b).abs() / scale.max(1e-300)
    }

    /// Derivatives 0..=4 from both sides of every interior break (and across the wrap when
    /// periodic) agree: the interpolant is C⁴ there.
    fn assert_c4(traj: &MinJerk, wraps: bool) {
        let segments = traj.coefficients.len();
        let joins: Vec<(usize, usize)> = (0..segments)
            .filter_map(|j| {
                if j + 1 < segments {
                    Some((j, j + 1))
                } else if wraps {
                    Some((j, 0))
                } else {
                    None
                }
            })
            .collect();
        for (left, right) in joins {
            let width = |j: usize| traj.breaks[j + 1] - traj.breaks[j];
            for order in 0..=4 {
                let end = polynomial_derivative(&traj.coefficients[left], 1.0, order)
                    / width(left).powi(order as i32);
                let start = polynomial_derivative(&traj.coefficients[right], 0.0, order)
                    / width(right).powi(order as i32);
                let scale = (0..segments)
                    .map(|j| {
                        (polynomial_derivative(&traj.coefficients[j], 0.0, order)
                            / width(j).powi(order as i32))
                        .abs()
                    })
                    .fold(0.0, f64::max);
                assert!(
                    relative_gap(end, start, scale) < 1e-9,
                    "order {order} jumps at break {right}: {end} vs {start}"
                );
            }
        }
    }

    #[test]
    fn periodic_is_c4_at_every_via_point_and_across_the_wrap() {
        let times = [0.0, 0.4, 1.1, 1.5, 2.9, 3.3, 5.0];
        let values = [0.3, -0.2, 0.5, 0.45, -1.0, 0.1, 0.9];
        let traj = MinJerk::periodic(&times, &values, 6.0).unwrap();
        assert_c4(&traj, true);
    }

    #[test]
    fn clamped_is_c4_inside_and_meets_its_end_conditions() {
        let times = [0.0, 0.1, 0.35, 0.4, 0.9];
        let values = [1.0, 0.2, -0.3, 0.0, 2.0];
        let traj = MinJerk::rest_to_rest(&times, &values).unwrap();
        assert_c4(&traj, false);
        for t in [0.0, 0.9] {
            // The last break is the end of the last segment: evaluate there from its left.
            let eval = |order| traj.derivative(if t == 0.0 { t } else { t - 1e-13 }, order);
            assert!(
                eval(1).abs() < 1e-9 && eval(2).abs() < 1e-7,
                "not at rest at {t}"
            );
        }
        let start = [0.7, -3.0];
        let end = [-0.2, 5.0];
        let traj = MinJerk::new(&times, &values, Boundary::Clamped { start, end }).unwrap();
        assert_c4(&traj, false);
        assert!((traj.derivative(0.0, 1) - 0.7).abs() < 1e-14);
        assert!((traj.derivative(0.0, 2) + 3.0).abs() < 1e-13);
        assert!((traj.derivative(0.9 - 1e-15, 1) + 0.2).abs() < 1e-9);
        assert!((traj.derivative(0.9 - 1e-15, 2) - 5.0).abs() < 1e-7);
    }

    #[test]
    fn polynomial_derivative_matches_hand_differentiation() {
        let c = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let s = 0.3_f64;
        let third = 6.0 * 4.0 + 24.0 * 5.0 * s + 60.0 * 6.0 * s * s;
        assert!((polynomial_derivative(&c, s, 3) - third).abs() < 1e-12);
        assert_eq!(polynomial_derivative(&c, s, 5), 720.0);
        assert_eq!(polynomial_derivative(&c, s, 6), 0.0);
    }
}
