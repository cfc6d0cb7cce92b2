//! Learning the symmetric priors alpha and beta from a fitted state by
//! Minka's fixed-point iteration for the Dirichlet-multinomial (Minka 2000,
//! "Estimating a Dirichlet distribution", eq. 55; the update MALLET and
//! tomotopy use), interleaved with sampling by the caller. Symmetric only:
//! per-context alphas run away on sparse corpora (`../shared/docs/sparse-k.md`:
//! totals of 180-520 at k = 20), so each value is also kept within
//! [`PRIOR_RANGE`].

use crate::LdaModel;

/// Learned priors are kept within this range.
pub const PRIOR_RANGE: (f64, f64) = (1e-4, 10.0);

/// The digamma function ψ(x) for x > 0: the recurrence up to 10, then the
/// asymptotic series from 10 on (error below 1e-13 there).
pub fn digamma(mut x: f64) -> f64 {
    let mut r = 0.0;
    while x < 10.0 {
        r -= 1.0 / x;
        x += 1.0;
    }
    let f = 1.0 / (x * x);
    let tail =
        f * (1.0 / 12.0 - f * (1.0 / 120.0 - f * (1.0 / 252.0 - f * (1.0 / 240.0 - f / 132.0))));
    r + x.ln() - 0.5 / x - tail
}

/// One fixed-point step for a symmetric Dirichlet a over rows of `width`
/// counts: a' = a Σ_rows Σ_i [ψ(n_i + a) − ψ(a)] / (width Σ_rows [ψ(n + width a) − ψ(width a)]).
fn step(a: f64, width: usize, rows: impl Iterator<Item = (u32, impl Iterator<Item = u32>)>) -> f64 {
    let (w, pa, pwa) = (width as f64, digamma(a), digamma(width as f64 * a));
    let (mut num, mut den) = (0.0, 0.0);
    for (total, counts) in rows {
        if total == 0 {
            continue;
        }
        num += counts.filter(|&n| n > 0).map(|n| digamma(n as f64 + a) - pa).sum::<f64>();
        den += digamma(total as f64 + w * a) - pwa;
    }
    if den <= 0.0 || num <= 0.0 {
        return a;
    }
    (a * num / (w * den)).clamp(PRIOR_RANGE.0, PRIOR_RANGE.1)
}

impl LdaModel {
    /// Runs `iterations` fixed-point steps for alpha (over the scenes'
    /// context counts) and for beta (over the contexts' object counts) on
    /// the current assignments, and sets them; returns (alpha, beta). The
    /// caller interleaves this with sweeps, as tomotopy's `optim_interval` does.
    pub fn learn_priors(&mut self, iterations: usize) -> (f64, f64) {
        let k = self.k;
        let v = self.vocabulary.len();
        for _ in 0..iterations {
            let rows = self.nd.chunks(k).map(|r| (r.iter().sum::<u32>(), r.iter().copied()));
            self.alpha = step(self.alpha, k, rows);
            if v > 0 {
                let nw = &self.nw;
                let rows = (0..k).map(|c| (self.nk[c], (0..v).map(move |w| nw[w * k + c])));
                self.beta = step(self.beta, v, rows);
            }
        }
        (self.alpha, self.beta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{synth, LdaParams};

    #[test]
    fn digamma_matches_known_values() {
        assert!((digamma(1.0) + 0.577_215_664_901_532_9).abs() < 1e-12);
        assert!((digamma(0.5) + 1.963_510_026_021_423_5).abs() < 1e-12);
        assert!((digamma(10.0) - 2.251_752_589_066_721).abs() < 1e-12);
    }

    #[test]
    fn learned_priors_move_towards_the_generators() {
        let params = synth::WorldParams { seed: 5, alpha: 0.2, ..synth::WorldParams::new(5, 400) };
        let w = synth::sample_world(&params).unwrap();
        let p = LdaParams { alpha: 2.0, beta: 0.5, sweeps: 0, seed: 1, ..LdaParams::new(5) };
        let mut m = LdaModel::init(&w.corpus, &p.check().unwrap());
        for _ in 0..20 {
            m.run_sweeps(10);
            m.learn_priors(5);
        }
        let (a, b) = (m.alpha(), m.beta());
        // The generator's alpha 0.2 and beta 0.01; started 10x and 50x too large.
        assert!(a > 0.1 && a < 0.4, "alpha {a}");
        assert!(b > 0.003 && b < 0.05, "beta {b}");
    }
}
