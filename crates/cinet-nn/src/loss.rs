//! The training objective: class-weighted binary cross-entropy on logits plus L2 on weights.
//!
//! Owns: [`Objective`], [`bce_with_logits`], [`sigmoid`] and the batch loss with its logit
//! gradient. Loss = mean over the batch of `w_y · BCE(z, y)` + `l2 · Σ W²` over the weight
//! matrices (`weight_*`, `head.weight`), never the biases. Does not own: the network.

use crate::scalar::Scalar;

/// What the training minimises.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Objective {
    /// λ in `λ · Σ W²` (gradient `2λW`); biases are not penalised.
    pub l2: f32,
    /// Per-class weights `[w_negative, w_positive]` on the BCE terms; `None` = `[1, 1]`.
    pub class_weights: Option<[f32; 2]>,
}

impl Default for Objective {
    fn default() -> Self {
        Self { l2: 1e-3, class_weights: None }
    }
}

impl Objective {
    /// The weight of a term with label `y`.
    pub fn weight(&self, y: bool) -> f64 {
        self.class_weights.map_or(1.0, |w| w[y as usize] as f64)
    }
}

/// Numerically stable `BCE(σ(z), y) = max(z, 0) - z·y + ln(1 + e^-|z|)`.
pub fn bce_with_logits(z: f64, y: bool) -> f64 {
    z.max(0.0) - if y { z } else { 0.0 } + (-z.abs()).exp().ln_1p()
}

/// Logistic sigmoid, stable for large |z|.
pub fn sigmoid(z: f64) -> f64 {
    if z >= 0.0 {
        1.0 / (1.0 + (-z).exp())
    } else {
        let e = z.exp();
        e / (1.0 + e)
    }
}

/// Weighted BCE summed over these logits and divided by `total`, the batch's size (these
/// logits may be a part of it; labels in the same order as the logits), writing
/// `dlogits[k] = w_y (σ(z_k) - y_k) / total`.
pub(crate) fn batch_loss<T: Scalar>(
    obj: &Objective,
    logits: &[T],
    labels: impl Iterator<Item = bool>,
    dlogits: &mut [T],
    total: usize,
) -> f64 {
    let b = total as f64;
    let mut total = 0.0;
    for ((&z, y), dz) in logits.iter().zip(labels).zip(dlogits.iter_mut()) {
        let (z, w) = (z.to_f64(), obj.weight(y));
        total += w * bce_with_logits(z, y);
        *dz = T::from_f64(w * (sigmoid(z) - y as u8 as f64) / b);
    }
    total / b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bce_is_stable_and_right() {
        let naive = |z: f64, y: bool| {
            let p = 1.0 / (1.0 + (-z).exp());
            -(if y { p.ln() } else { (1.0 - p).ln() })
        };
        for &z in &[-5.0, -0.3, 0.0, 0.7, 4.0] {
            for y in [false, true] {
                assert!((bce_with_logits(z, y) - naive(z, y)).abs() < 1e-12);
            }
        }
        assert!((bce_with_logits(1000.0, false) - 1000.0).abs() < 1e-9);
        assert!(bce_with_logits(1000.0, true).abs() < 1e-12);
        assert!((bce_with_logits(-1000.0, true) - 1000.0).abs() < 1e-9);
        assert_eq!(sigmoid(-1000.0), 0.0);
        assert_eq!(sigmoid(1000.0), 1.0);
    }
}
