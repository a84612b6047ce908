//! Prediction (eq. 3-5) and its exact Jacobian.
//!
//! Activations are normalised in log space: with `q_k = (x − c_k)ᵀ D (x − c_k)` and the smallest
//! `q_min`, every field gets the weight `w_k = exp(−½ (q_k − q_min))`, i.e. `a_k / max_j a_j`.
//! The nearest field's weight is exactly 1, so the normaliser `Σ w_k ≥ 1` never underflows: far
//! from every centre the prediction stays finite and tends to the nearest field's local model
//! (nearest in the `D` metric). The ratio `Σ w_k h_k / Σ w_k` equals eq. 3 exactly in real
//! arithmetic. Every field takes part (only weights below `e⁻³⁵⁴` relative to the nearest
//! field's, which cannot change a sum that contains 1, are flushed to 0).

use crate::error::{check_value_vector, Error, Result};
use crate::model::Rfwr;
use crate::params::MAX_DIM;
use crate::workspace::{lane_dot, lane_dot3, lane_sum};

impl Rfwr {
    /// Predicts `ĝ(x)` (eq. 3) at `x` (`n_in` values) into `out` (`n_out` values). A model
    /// without fields predicts 0.
    pub fn predict(&self, x: &[f64], out: &mut [f64]) -> Result<()> {
        self.check_input("x", x)?;
        Self::check_output("out", out, self.n_out())?;
        self.predict_unchecked(x, out);
        Ok(())
    }

    /// Predicts every row of `xs` (row-major `n × n_in`) into the rows of `out` (`n × n_out`).
    /// All rows are validated before any is predicted.
    pub fn predict_many(&self, xs: &[f64], out: &mut [f64]) -> Result<()> {
        let (n_in, n_out) = (self.n_in(), self.n_out());
        let rows = xs.len() / n_in;
        if rows * n_in != xs.len() {
            return Err(Error::invalid(
                "x",
                format!("{} values", xs.len()),
                &format!("a multiple of n_in = {n_in} values"),
            ));
        }
        check_value_vector("x", xs, xs.len())?;
        Self::check_output("out", out, rows * n_out)?;
        for (x, y) in xs.chunks_exact(n_in).zip(out.chunks_exact_mut(n_out)) {
            self.predict_unchecked(x, y);
        }
        Ok(())
    }

    /// Writes the Jacobian `∂ĝ/∂x` at `x` into `jacobian` (row-major `n_out × n_in`: entry
    /// `[o, i]` is `∂ĝ_o/∂x_i`), differentiating the activations as well as the local models.
    pub fn gradient(&self, x: &[f64], jacobian: &mut [f64]) -> Result<()> {
        let mut value = [0.0; MAX_DIM];
        self.predict_with_gradient(x, &mut value[..self.n_out()], jacobian)
    }

    /// Writes both `ĝ(x)` (into `value`, `n_out` values; bit-identical to
    /// [`predict`](Self::predict)) and the Jacobian `∂ĝ/∂x` (into `jacobian`, as for
    /// [`gradient`](Self::gradient)) in one pass over the fields.
    ///
    /// With `∂ ln a_k/∂x = −D (x − c_k)` and `B_k` the slope rows of `W_k`,
    /// `∂ĝ/∂x = Σ w_k [B_kᵀ − (h_k − ĝ) (D (x − c_k))ᵀ] / Σ w_k`. It is accumulated around the
    /// nearest field's output `h_ref` (`h_k − ĝ = (h_k − h_ref) − (ĝ − h_ref)`), an exact
    /// identity that keeps the summands small where one field dominates, so that no
    /// cancellation error appears.
    pub fn predict_with_gradient(
        &self,
        x: &[f64],
        value: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<()> {
        let (n_in, n_out, n) = (self.n_in(), self.n_out(), self.n_rf());
        self.check_input("x", x)?;
        Self::check_output("value", value, n_out)?;
        Self::check_output("jacobian", jacobian, n_out * n_in)?;
        value.fill(0.0);
        jacobian.fill(0.0);
        self.with_pass(x, true, |pass, q_min| {
            let Some(q_min) = q_min else {
                return;
            };
            // The first field at q_min (its weight is exactly 1).
            let nearest = pass.q.iter().position(|q| *q == q_min).unwrap_or(0);
            let sum_w = lane_sum(pass.w);
            let mut weighted_metric_d = [0.0; MAX_DIM];
            for (g, metric_d_i) in weighted_metric_d
                .iter_mut()
                .zip(pass.metric_d.chunks_exact(n))
            {
                *g = lane_dot(pass.w, metric_d_i) / sum_w;
            }
            for (o, h_o) in pass.h.chunks_exact_mut(n).enumerate() {
                value[o] = lane_dot(pass.w, h_o) / sum_w;
                let h_ref = h_o[nearest];
                for h in h_o.iter_mut() {
                    *h -= h_ref;
                }
                let shift = lane_dot(pass.w, h_o) / sum_w;
                let row = &mut jacobian[o * n_in..(o + 1) * n_in];
                for (i, (entry, metric_d_i)) in row
                    .iter_mut()
                    .zip(pass.metric_d.chunks_exact(n))
                    .enumerate()
                {
                    let slope = lane_dot(pass.w, &self.weight_columns[i * n_out + o]);
                    let spread = lane_dot3(pass.w, h_o, metric_d_i);
                    *entry = (slope - spread) / sum_w + shift * weighted_metric_d[i];
                }
            }
        });
        Ok(())
    }

    /// [`predict`](Self::predict) without validation.
    pub(crate) fn predict_unchecked(&self, x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        self.with_pass(x, false, |pass, q_min| {
            if q_min.is_some() {
                let n = self.n_rf();
                let sum_w = lane_sum(pass.w);
                for (out_o, h_o) in out.iter_mut().zip(pass.h.chunks_exact(n)) {
                    *out_o = lane_dot(pass.w, h_o) / sum_w;
                }
            }
        });
    }
}
