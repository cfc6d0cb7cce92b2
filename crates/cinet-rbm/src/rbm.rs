//! A binary restricted Boltzmann machine whose visible and hidden layers both
//! grow: the energy, the conditionals, one contrastive-divergence step, and
//! the two measures of fit (reconstruction error, free energy). When to grow
//! is not decided here ([`crate::irbm`]).

use cinet_lda::rng::Rng;

/// A binary RBM with energy E(v, h) = -bᵀv - cᵀh - vᵀWh, so that
/// p(h_j = 1 | v) = σ(c_j + Σ_i W_ij v_i) and
/// p(v_i = 1 | h) = σ(b_i + Σ_j W_ij h_j).
///
/// Weights are held one row a hidden unit (`w[j][i]`), so adding a unit
/// pushes a row and adding an object pushes a column entry to every row.
#[derive(Debug, Clone, PartialEq)]
pub struct Rbm {
    /// Visible biases b.
    b: Vec<f64>,
    /// Hidden biases c.
    c: Vec<f64>,
    /// W, one row per hidden unit.
    w: Vec<Vec<f64>>,
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// log(1 + e^x) without overflow.
fn softplus(x: f64) -> f64 {
    if x > 30.0 {
        x
    } else {
        x.exp().ln_1p()
    }
}

impl Rbm {
    /// An RBM with no units.
    pub fn new() -> Self {
        Rbm { b: vec![], c: vec![], w: vec![] }
    }

    /// Visible units (objects, or the units of the layer below).
    pub fn visible(&self) -> usize {
        self.b.len()
    }

    /// Hidden units.
    pub fn hidden(&self) -> usize {
        self.c.len()
    }

    /// Widens the visible layer to `n` units (no-op if it is as wide), the new
    /// ones with bias `bias` and zero weights, so the units already there
    /// keep their activations.
    pub fn grow_visible(&mut self, n: usize, bias: f64) {
        if n > self.b.len() {
            self.b.resize(n, bias);
            for row in &mut self.w {
                row.resize(n, 0.0);
            }
        }
    }

    /// Adds a hidden unit with these weights (padded with zeros or cut to
    /// the visible width) and bias.
    pub fn add_hidden(&mut self, mut weights: Vec<f64>, bias: f64) {
        weights.resize(self.visible(), 0.0);
        self.w.push(weights);
        self.c.push(bias);
    }

    /// Σ_i W_ji v_i + c_j for every hidden unit j (`v` no wider than the layer).
    fn hidden_input(&self, v: &[f64]) -> Vec<f64> {
        self.w.iter().zip(&self.c).map(|(row, c)| c + dot(row, v)).collect()
    }

    /// p(h_j = 1 | v) for every hidden unit; `v` may be narrower than the
    /// visible layer (missing units read as 0).
    pub fn hidden_probs(&self, v: &[f64]) -> Vec<f64> {
        self.hidden_input(v).into_iter().map(sigmoid).collect()
    }

    /// p(v_i = 1 | h) for every visible unit.
    pub fn visible_probs(&self, h: &[f64]) -> Vec<f64> {
        let mut x = self.b.clone();
        for (row, &hj) in self.w.iter().zip(h) {
            if hj != 0.0 {
                for (xi, wi) in x.iter_mut().zip(row) {
                    *xi += hj * wi;
                }
            }
        }
        x.into_iter().map(sigmoid).collect()
    }

    /// The mean-field reconstruction error ‖v - p(v | p(h | v))‖², summed
    /// over the visible layer (`v` padded with zeros to its width).
    /// Deterministic: the hidden layer is its probabilities, not a sample,
    /// so the growth rule does not depend on the draw.
    pub fn reconstruction_error(&self, v: &[f64]) -> f64 {
        let r = self.visible_probs(&self.hidden_probs(v));
        r.iter().enumerate().map(|(i, ri)| (v.get(i).copied().unwrap_or(0.0) - ri).powi(2)).sum()
    }

    /// The error of the visible biases alone, ‖v - σ(b)‖²: what the hidden
    /// layer has to explain.
    pub fn bias_error(&self, v: &[f64]) -> f64 {
        let r = self.visible_probs(&[]);
        r.iter().enumerate().map(|(i, ri)| (v.get(i).copied().unwrap_or(0.0) - ri).powi(2)).sum()
    }

    /// The free energy F(v) = -bᵀv - Σ_j log(1 + e^{c_j + W_jᵀv}); lower is
    /// more probable.
    pub fn free_energy(&self, v: &[f64]) -> f64 {
        let hidden: f64 = self.hidden_input(v).into_iter().map(softplus).sum();
        -dot(&self.b, v) - hidden
    }

    /// One CD-1 step on `batch`, the gradient averaged over it: h0 = p(h|v0),
    /// a binary sample of it reconstructs v1 = p(v|h), then h1 = p(h|v1);
    /// W += rate (v0 h0ᵀ - v1 h1ᵀ), b += rate (v0 - v1), c += rate (h0 - h1).
    /// Sampling h (and using probabilities for v1 and h1) is Hinton's
    /// recommended practice. Each vector must be as wide as the visible layer.
    pub fn cd1(&mut self, batch: &[&[f64]], rate: f64, rng: &mut Rng) {
        if batch.is_empty() {
            return;
        }
        let (nv, nh) = (self.visible(), self.hidden());
        let mut dw = vec![vec![0.0; nv]; nh];
        let (mut db, mut dc) = (vec![0.0; nv], vec![0.0; nh]);
        for v0 in batch {
            let h0 = self.hidden_probs(v0);
            let hs: Vec<f64> =
                h0.iter().map(|&p| if rng.uniform() < p { 1.0 } else { 0.0 }).collect();
            let v1 = self.visible_probs(&hs);
            let h1 = self.hidden_probs(&v1);
            for j in 0..nh {
                for i in 0..nv {
                    dw[j][i] += h0[j] * v0[i] - h1[j] * v1[i];
                }
                dc[j] += h0[j] - h1[j];
            }
            for i in 0..nv {
                db[i] += v0[i] - v1[i];
            }
        }
        let step = rate / batch.len() as f64;
        for (row, d) in self.w.iter_mut().zip(&dw) {
            axpy(row, d, step);
        }
        axpy(&mut self.b, &db, step);
        axpy(&mut self.c, &dc, step);
    }
}

impl Default for Rbm {
    fn default() -> Self {
        Rbm::new()
    }
}

/// Σ a_i b_i over the shorter of the two.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// y += s x.
fn axpy(y: &mut [f64], x: &[f64], s: f64) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += s * xi;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_by_one() -> Rbm {
        let mut r = Rbm::new();
        r.grow_visible(2, -1.0);
        r.add_hidden(vec![2.0, -1.0], 0.5);
        r
    }

    #[test]
    fn conditionals_and_free_energy_match_the_formulas() {
        let r = two_by_one();
        let v = [1.0, 0.0];
        assert!((r.hidden_probs(&v)[0] - sigmoid(2.5)).abs() < 1e-12);
        let pv = r.visible_probs(&[1.0]);
        assert!((pv[0] - sigmoid(1.0)).abs() < 1e-12 && (pv[1] - sigmoid(-2.0)).abs() < 1e-12);
        // F(v) = -b'v - log(1 + e^{c + W'v}) = 1 - log(1 + e^{2.5}).
        assert!((r.free_energy(&v) - (1.0 - softplus(2.5))).abs() < 1e-12);
        // Brute force: F(v) = -log Σ_h e^{-E(v,h)}.
        let (b0, c, w0) = (-1.0, 0.5, 2.0);
        let e = |h: f64| -b0 * v[0] - c * h - w0 * h * v[0];
        let brute = -((-e(0.0)).exp() + (-e(1.0)).exp()).ln();
        assert!((r.free_energy(&v) - brute).abs() < 1e-12);
    }

    #[test]
    fn cd1_lowers_the_reconstruction_error_of_what_it_sees() {
        let mut r = Rbm::new();
        r.grow_visible(6, 0.0);
        r.add_hidden(vec![0.01; 6], 0.0);
        let v = [1.0, 1.0, 1.0, 0.0, 0.0, 0.0];
        let before = r.reconstruction_error(&v);
        let mut rng = Rng::new(1);
        for _ in 0..200 {
            r.cd1(&[&v], 0.1, &mut rng);
        }
        let after = r.reconstruction_error(&v);
        assert!(after < 0.2 * before, "{before} -> {after}");
    }

    #[test]
    fn widening_keeps_the_activations() {
        let mut r = two_by_one();
        let before = r.hidden_probs(&[1.0, 1.0]);
        r.grow_visible(5, -3.0);
        assert_eq!(r.hidden_probs(&[1.0, 1.0, 0.0, 1.0, 1.0]), before);
        assert_eq!(r.visible(), 5);
    }
}
