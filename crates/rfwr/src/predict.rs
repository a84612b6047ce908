//! Prediction (eq. 3-5) and its exact Jacobian.
//!
//! Activations are normalised in log space: with `q_k = (x − c_k)ᵀ D (x − c_k)` and the smallest
//! `q_min`, every field gets the weight `w_k = exp(−½ (q_k − q_min))`, i.e. `a_k / max_j a_j`.
//! The nearest field's weight is exactly 1, so the normaliser `Σ w_k ≥ 1` never underflows: far
//! from every centre the prediction stays finite and tends to the nearest field's local model
//! (nearest in the `D` metric). The ratio `Σ w_k h_k / Σ w_k` equals eq. 3 exactly in real
//! arithmetic. No field is skipped.

use crate::error::Result;
use crate::model::Rfwr;
use crate::params::MAX_DIM;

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
        let n_in = self.n_in();
        let rows = xs.len() / n_in;
        if rows * n_in != xs.len() {
            return Err(crate::Error::invalid(
                "x",
                format!("{} values", xs.len()),
                &format!("a multiple of n_in = {n_in} values"),
            ));
        }
        crate::error::check_finite_vector("x", xs, xs.len())?;
        Self::check_output("out", out, rows * self.n_out())?;
        for (x, y) in xs
            .chunks_exact(n_in)
            .zip(out.chunks_exact_mut(self.n_out()))
        {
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
    /// With `g_k = ∂ ln a_k/∂x = −D (x − c_k)` and `B_k` the slope rows of `W_k`,
    /// `∂ĝ/∂x = Σ w_k [B_kᵀ + (h_k − ĝ) g_kᵀ] / Σ w_k`. It is accumulated around the nearest
    /// field's output `h_ref` (`h_k − ĝ = (h_k − h_ref) − (ĝ − h_ref)`), an exact identity that
    /// keeps the sums small where one field dominates, so that no cancellation error appears.
    pub fn predict_with_gradient(
        &self,
        x: &[f64],
        value: &mut [f64],
        jacobian: &mut [f64],
    ) -> Result<()> {
        let (n_in, n_out) = (self.n_in(), self.n_out());
        self.check_input("x", x)?;
        Self::check_output("value", value, n_out)?;
        Self::check_output("jacobian", jacobian, n_out * n_in)?;
        value.fill(0.0);
        jacobian.fill(0.0);
        let Some((nearest, q_min)) = self.nearest(x) else {
            return Ok(());
        };
        let mut d = [0.0; MAX_DIM];
        let mut h_ref = [0.0; MAX_DIM];
        self.local_output(nearest, x, &mut d[..n_in], &mut h_ref[..n_out]);
        let metric = self.params.metric();
        let mut d_metric = [0.0; MAX_DIM];
        let mut deviation = [0.0; MAX_DIM];
        let mut log_activation_gradient = [0.0; MAX_DIM];
        let mut sum_w = 0.0;
        let w_len = self.weights_len();
        for (center, weights) in self
            .centers
            .chunks_exact(n_in)
            .zip(self.weights.chunks_exact(w_len))
        {
            let d = &mut d[..n_in];
            for ((di, xi), ci) in d.iter_mut().zip(x).zip(center) {
                *di = xi - ci;
            }
            let w = (-0.5 * (metric.quadratic_form(d) - q_min)).exp();
            metric.apply(d, &mut d_metric[..n_in]);
            sum_w += w;
            for o in 0..n_out {
                let h = local_output_one(weights, d, n_in, n_out, o);
                value[o] += w * h;
                let r = h - h_ref[o];
                deviation[o] += w * r;
                let row = &mut jacobian[o * n_in..(o + 1) * n_in];
                for i in 0..n_in {
                    row[i] += w * (weights[i * n_out + o] - r * d_metric[i]);
                }
            }
            for i in 0..n_in {
                log_activation_gradient[i] -= w * d_metric[i];
            }
        }
        for o in 0..n_out {
            value[o] /= sum_w;
            let shift = deviation[o] / sum_w;
            let row = &mut jacobian[o * n_in..(o + 1) * n_in];
            for i in 0..n_in {
                row[i] = row[i] / sum_w - shift * (log_activation_gradient[i] / sum_w);
            }
        }
        Ok(())
    }

    /// [`predict`](Self::predict) without validation.
    pub(crate) fn predict_unchecked(&self, x: &[f64], out: &mut [f64]) {
        out.fill(0.0);
        if let Some((_, q_min)) = self.nearest(x) {
            self.weighted_sum(x, q_min, out, |_, _| {});
        }
    }

    /// Accumulates `Σ w_k h_k / Σ w_k` into `out` (which must be zero) with
    /// `w_k = exp(−½ (q_k − q_min))`, calling `visit(k, w_k)` for each field; returns `Σ w_k`.
    #[inline]
    pub(crate) fn weighted_sum(
        &self,
        x: &[f64],
        q_min: f64,
        out: &mut [f64],
        mut visit: impl FnMut(usize, f64),
    ) -> f64 {
        let (n_in, n_out) = (self.n_in(), self.n_out());
        let metric = self.params.metric();
        let mut d = [0.0; MAX_DIM];
        let d = &mut d[..n_in];
        let mut sum_w = 0.0;
        let w_len = self.weights_len();
        for (k, (center, weights)) in self
            .centers
            .chunks_exact(n_in)
            .zip(self.weights.chunks_exact(w_len))
            .enumerate()
        {
            for ((di, xi), ci) in d.iter_mut().zip(x).zip(center) {
                *di = xi - ci;
            }
            let w = (-0.5 * (metric.quadratic_form(d) - q_min)).exp();
            visit(k, w);
            sum_w += w;
            for (o, out_o) in out.iter_mut().enumerate() {
                *out_o += w * local_output_one(weights, d, n_in, n_out, o);
            }
        }
        for out_o in out.iter_mut() {
            *out_o /= sum_w;
        }
        sum_w
    }

    /// The field nearest to `x` in the `D` metric and its `q = (x − c)ᵀ D (x − c)` (the first
    /// one on ties), or `None` for a model without fields.
    pub(crate) fn nearest(&self, x: &[f64]) -> Option<(usize, f64)> {
        let n_in = self.n_in();
        let metric = self.params.metric();
        let mut d = [0.0; MAX_DIM];
        let d = &mut d[..n_in];
        let mut best: Option<(usize, f64)> = None;
        for (k, center) in self.centers.chunks_exact(n_in).enumerate() {
            for ((di, xi), ci) in d.iter_mut().zip(x).zip(center) {
                *di = xi - ci;
            }
            let q = metric.quadratic_form(d);
            if best.is_none_or(|(_, q_best)| q < q_best) {
                best = Some((k, q));
            }
        }
        best
    }

    /// Writes `d = x − c_k` and the local model output `h_k(x) = W_kᵀ x̃_k` (eq. 4).
    pub(crate) fn local_output(&self, k: usize, x: &[f64], d: &mut [f64], h: &mut [f64]) {
        let (n_in, n_out) = (self.n_in(), self.n_out());
        let center = &self.centers[k * n_in..(k + 1) * n_in];
        for ((di, xi), ci) in d.iter_mut().zip(x).zip(center) {
            *di = xi - ci;
        }
        let w_len = self.weights_len();
        let weights = &self.weights[k * w_len..(k + 1) * w_len];
        for (o, h_o) in h.iter_mut().enumerate() {
            *h_o = local_output_one(weights, d, n_in, n_out, o);
        }
    }
}

/// Output `o` of a local model: `Σ_i W[i, o] d_i + W[n_in, o]`.
#[inline(always)]
fn local_output_one(weights: &[f64], d: &[f64], n_in: usize, n_out: usize, o: usize) -> f64 {
    let mut h = weights[n_in * n_out + o];
    for (i, di) in d.iter().enumerate() {
        h += weights[i * n_out + o] * di;
    }
    h
}
