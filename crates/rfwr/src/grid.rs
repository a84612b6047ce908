//! Evenly spaced centres: `numpy.linspace` per dimension and their Cartesian product.

use crate::error::{check_value_vector, Error, Result};

/// `count` evenly spaced values from `low` to `high` inclusive, bit-identical to
/// `numpy.linspace(low, high, count)` (same formula: `i·step + low`, last value `high`, and the
/// `(i/(count−1))·(high − low)` form when the step underflows to zero).
pub fn linspace(low: f64, high: f64, count: usize) -> Vec<f64> {
    if count == 1 {
        return vec![low];
    }
    let div = (count - 1) as f64;
    let delta = high - low;
    let step = delta / div;
    let mut values: Vec<f64> = (0..count)
        .map(|i| {
            let i = i as f64;
            if step == 0.0 {
                i / div * delta + low
            } else {
                i * step + low
            }
        })
        .collect();
    if let Some(last) = values.last_mut() {
        *last = high;
    }
    values
}

/// The points of the grid `linspace(low[i], high[i], counts[i])` over every dimension `i`,
/// row-major (`n_points × n`), the last dimension varying fastest — the order of
/// `numpy.stack(numpy.meshgrid(*axes, indexing="ij"), -1).reshape(-1, n)`.
pub(crate) fn grid_points(
    n: usize,
    low: &[f64],
    high: &[f64],
    counts: &[usize],
) -> Result<Vec<f64>> {
    check_value_vector("low", low, n)?;
    check_value_vector("high", high, n)?;
    if counts.len() != n {
        return Err(Error::invalid(
            "counts",
            format!("{} values", counts.len()),
            &format!("{n} values (one per input)"),
        ));
    }
    if let Some(bad) = counts.iter().find(|c| **c == 0) {
        return Err(Error::invalid("counts", bad, "counts >= 1"));
    }
    let total = counts
        .iter()
        .try_fold(1_usize, |acc, c| acc.checked_mul(*c))
        .filter(|t| *t <= MAX_GRID_FIELDS)
        .ok_or_else(|| {
            Error::invalid(
                "counts",
                format!("{counts:?}"),
                &format!("at most {MAX_GRID_FIELDS} grid points in total"),
            )
        })?;
    let axes: Vec<Vec<f64>> = (0..n)
        .map(|i| linspace(low[i], high[i], counts[i]))
        .collect();
    let mut points = Vec::with_capacity(total * n);
    let mut index = vec![0_usize; n];
    for _ in 0..total {
        points.extend(index.iter().zip(&axes).map(|(i, axis)| axis[*i]));
        for dim in (0..n).rev() {
            index[dim] += 1;
            if index[dim] < counts[dim] {
                break;
            }
            index[dim] = 0;
        }
    }
    Ok(points)
}

/// Largest grid `add_grid` builds in one call (a guard against a typo such as `[20, 2000000]`).
pub const MAX_GRID_FIELDS: usize = 1_000_000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_matches_numpy_values() {
        // numpy 2.4: numpy.linspace(-0.2, 0.2, 5).tolist(), including its rounding in the 4th value
        assert_eq!(
            linspace(-0.2, 0.2, 5),
            vec![-0.2, -0.1, 0.0, 0.10000000000000003, 0.2]
        );
        assert_eq!(linspace(0.0, 1.0, 1), vec![0.0]);
        assert_eq!(linspace(1.0, -1.0, 3), vec![1.0, 0.0, -1.0]);
    }

    #[test]
    fn grid_is_row_major_with_last_dimension_fastest() {
        let points = grid_points(2, &[0.0, 10.0], &[1.0, 20.0], &[2, 3]).unwrap();
        let expected = [
            0.0, 10.0, 0.0, 15.0, 0.0, 20.0, 1.0, 10.0, 1.0, 15.0, 1.0, 20.0,
        ];
        assert_eq!(points, expected);
    }

    #[test]
    fn rejects_zero_counts_and_mismatched_lengths() {
        assert!(grid_points(1, &[0.0], &[1.0], &[0]).is_err());
        assert!(grid_points(1, &[0.0], &[1.0, 2.0], &[2]).is_err());
        assert!(grid_points(2, &[0.0], &[1.0], &[2, 2]).is_err());
        assert!(grid_points(2, &[0.0, 0.0], &[1.0, 1.0], &[2]).is_err());
        assert!(grid_points(1, &[f64::NAN], &[1.0], &[2]).is_err());
        assert!(grid_points(2, &[0.0, 0.0], &[1.0, 1.0], &[usize::MAX, 2]).is_err());
    }
}
