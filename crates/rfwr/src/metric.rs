//! The distance metric `D` of eq. 5: validation and the two products the hot path needs.

use serde::{Deserialize, Serialize};

use crate::error::{check_finite_vector, Error, Result};

/// Relative asymmetry `|D_ij − D_ji| / max|D|` accepted (and then symmetrised away) in a full
/// metric, so that a matrix computed in floating point (e.g. `L @ L.T`) is accepted.
const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// A distance metric as the user gives it, before validation.
#[derive(Debug, Clone, PartialEq)]
pub enum Metric {
    /// The diagonal of `D` (`n_in` positive values), in 1/(input unit)².
    Diagonal(Vec<f64>),
    /// The full `n_in × n_in` matrix `D`, row-major, symmetric positive definite.
    Full(Vec<f64>),
}

/// A validated symmetric positive definite distance metric `D` (eq. 5), shared by all receptive
/// fields of a model. The activation of a field at distance `d = x − c` is
/// `exp(−½ dᵀ D d)`, so `D_ii = 1/σ_i²` for a field of width `σ_i` along input `i`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DistanceMetric {
    /// Input dimension `n`.
    dim: usize,
    /// `D`, row-major `n × n`, exactly symmetric.
    matrix: Vec<f64>,
    /// Whether every off-diagonal entry is zero; the hot path then skips them (the skipped
    /// terms are exact zeros, so results are bit-identical to the full products).
    diagonal: bool,
}

impl DistanceMetric {
    /// Validates `metric` for `dim` inputs: a diagonal must hold `dim` positive finite values; a
    /// full matrix `dim²` finite values forming a symmetric (to a relative 1e-10, then
    /// symmetrised) positive definite matrix.
    pub fn new(metric: &Metric, dim: usize) -> Result<Self> {
        match metric {
            Metric::Diagonal(values) => {
                check_finite_vector("D", values, dim)?;
                if let Some(bad) = values.iter().find(|v| **v <= 0.0) {
                    return Err(Error::invalid(
                        "D",
                        bad,
                        "a positive diagonal (a symmetric positive definite metric)",
                    ));
                }
                let mut matrix = vec![0.0; dim * dim];
                for (i, v) in values.iter().enumerate() {
                    matrix[i * dim + i] = *v;
                }
                Ok(Self {
                    dim,
                    matrix,
                    diagonal: true,
                })
            }
            Metric::Full(values) => Self::from_full(values, dim),
        }
    }

    fn from_full(values: &[f64], dim: usize) -> Result<Self> {
        if values.len() != dim * dim {
            return Err(Error::invalid(
                "D",
                format!("{} values", values.len()),
                &format!("{dim} diagonal values or a {dim}x{dim} matrix"),
            ));
        }
        check_finite_vector("D", values, dim * dim)?;
        let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let mut matrix = values.to_vec();
        for i in 0..dim {
            for j in (i + 1)..dim {
                let (upper, lower) = (values[i * dim + j], values[j * dim + i]);
                if (upper - lower).abs() > SYMMETRY_TOLERANCE * scale {
                    return Err(Error::invalid(
                        "D",
                        format!("D[{i},{j}] = {upper} but D[{j},{i}] = {lower}"),
                        "a symmetric positive definite matrix",
                    ));
                }
                let mean = 0.5 * (upper + lower);
                matrix[i * dim + j] = mean;
                matrix[j * dim + i] = mean;
            }
        }
        let as_nalgebra = nalgebra::DMatrix::from_row_slice(dim, dim, &matrix);
        if nalgebra::Cholesky::new(as_nalgebra).is_none() {
            return Err(Error::invalid(
                "D",
                format!("{values:?}"),
                "a symmetric positive definite matrix (Cholesky factorisation failed)",
            ));
        }
        let diagonal = (0..dim).all(|i| (0..dim).all(|j| i == j || matrix[i * dim + j] == 0.0));
        Ok(Self {
            dim,
            matrix,
            diagonal,
        })
    }

    /// Input dimension `n`.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// `D` as a row-major `n × n` matrix.
    pub fn matrix(&self) -> &[f64] {
        &self.matrix
    }

    /// Whether `D` is diagonal.
    pub fn is_diagonal(&self) -> bool {
        self.diagonal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diagonal_given_as_full_matrix_is_recognised_and_full_is_symmetrised() {
        let diag = DistanceMetric::new(&Metric::Diagonal(vec![2500.0, 90.0]), 2).unwrap();
        let full = DistanceMetric::new(&Metric::Full(vec![2500.0, 0.0, 0.0, 90.0]), 2).unwrap();
        assert_eq!(diag, full);
        assert!(full.is_diagonal());
        let nearly =
            DistanceMetric::new(&Metric::Full(vec![4.0, 1.0, 1.0 + 1e-12, 3.0]), 2).unwrap();
        assert!(!nearly.is_diagonal());
        assert_eq!(nearly.matrix()[1], nearly.matrix()[2]);
    }

    #[test]
    fn rejects_non_spd_wrong_size_and_non_finite() {
        let cases = [
            (Metric::Diagonal(vec![1.0, 0.0]), "positive"),
            (Metric::Diagonal(vec![1.0]), "2 values"),
            (Metric::Diagonal(vec![1.0, f64::NAN]), "finite"),
            (Metric::Full(vec![1.0, 2.0, 2.0, 1.0]), "Cholesky"),
            (Metric::Full(vec![1.0, 0.5, 0.0, 1.0]), "symmetric"),
            (Metric::Full(vec![1.0, 0.0, 0.0]), "2x2"),
        ];
        for (metric, needle) in cases {
            let err = DistanceMetric::new(&metric, 2).unwrap_err().to_string();
            assert!(err.starts_with("invalid D: got "), "{err}");
            assert!(err.contains(needle), "{err} should mention {needle}");
        }
    }
}
