//! Adam (Kingma and Ba 2015), exactly as `torch.optim.Adam` without weight decay (the L2 term
//! is part of the objective, see `loss`).
//!
//! Owns: [`AdamConfig`] and [`Adam`], which update a flat parameter slice in place.
//! Does not own: the gradients or any schedule.

use crate::scalar::Scalar;

/// Adam's hyperparameters. Defaults: lr 1e-3, β1 0.9, β2 0.999, ε 1e-8.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamConfig {
    /// Learning rate.
    pub lr: f64,
    /// Decay of the first moment.
    pub beta1: f64,
    /// Decay of the second moment.
    pub beta2: f64,
    /// Added to the root of the second moment.
    pub eps: f64,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self { lr: 1e-3, beta1: 0.9, beta2: 0.999, eps: 1e-8 }
    }
}

/// Adam state for one flat parameter vector.
#[derive(Debug, Clone)]
pub struct Adam<T: Scalar = f32> {
    config: AdamConfig,
    m: Vec<T>,
    v: Vec<T>,
    t: u32,
}

impl<T: Scalar> Adam<T> {
    /// Fresh state (zero moments) for `n` parameters.
    pub fn new(config: AdamConfig, n: usize) -> Self {
        Self { config, m: vec![T::ZERO; n], v: vec![T::ZERO; n], t: 0 }
    }

    /// One update: `m ← β1 m + (1-β1) g`, `v ← β2 v + (1-β2) g²`,
    /// `p ← p - lr/(1-β1^t) · m / (√v / √(1-β2^t) + ε)` (PyTorch's arrangement).
    ///
    /// # Panics
    /// If the slices' lengths differ from the state's.
    #[track_caller]
    pub fn step(&mut self, params: &mut [T], grads: &[T]) {
        assert_eq!(params.len(), self.m.len(), "parameter count");
        assert_eq!(grads.len(), self.m.len(), "gradient count");
        self.t += 1;
        let c = &self.config;
        let bc1 = 1.0 - c.beta1.powi(self.t as i32);
        let bc2 = 1.0 - c.beta2.powi(self.t as i32);
        let (b1, b2) = (T::from_f64(c.beta1), T::from_f64(c.beta2));
        let (one_b1, one_b2) = (T::from_f64(1.0 - c.beta1), T::from_f64(1.0 - c.beta2));
        let step = T::from_f64(c.lr / bc1);
        let (inv_sqrt_bc2, eps) = (T::from_f64(1.0 / bc2.sqrt()), T::from_f64(c.eps));
        for ((p, &g), (m, v)) in
            params.iter_mut().zip(grads).zip(self.m.iter_mut().zip(&mut self.v))
        {
            *m = b1 * *m + one_b1 * g;
            *v = b2 * *v + one_b2 * g * g;
            // L2 decay drives unused weights towards zero and into subnormals,
            // which made inference 4x slower; they are flushed to zero.
            *p = (*p - step * *m / (v.sqrt() * inv_sqrt_bc2 + eps)).flush_subnormal();
            *m = m.flush_subnormal();
            *v = v.flush_subnormal();
        }
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u32 {
        self.t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_each_parameter_by_lr() {
        // With zero moments, the bias-corrected first step is lr · g / (|g| + ε) ≈ lr · sign(g).
        let mut adam = Adam::<f64>::new(AdamConfig::default(), 2);
        let mut p = [1.0, -1.0];
        adam.step(&mut p, &[0.5, -3.0]);
        assert!((p[0] - (1.0 - 1e-3)).abs() < 1e-10);
        assert!((p[1] - (-1.0 + 1e-3)).abs() < 1e-10);
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut adam = Adam::<f64>::new(AdamConfig { lr: 0.05, ..Default::default() }, 1);
        let mut p = [3.0];
        for _ in 0..2000 {
            let g = [2.0 * (p[0] - 1.0)];
            adam.step(&mut p, &g);
        }
        assert!((p[0] - 1.0).abs() < 1e-3, "{}", p[0]);
    }
}
