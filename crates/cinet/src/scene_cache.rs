//! Per-scene statistics of a context model, kept current scene by scene so
//! that an online step costs the same at scene 100,000 as at scene 1,000:
//! each scene's context entropy H(theta_s) (for the system entropy) and its
//! most probable context (for the network's dominance share). An online
//! update changes the counts of the new scene and of the scenes it
//! rejuvenates only ([`cinet_lda::LdaModel::add_scene_traced`]); growth
//! resamples everything and rebuilds the cache.
//!
//! The entropies are summed in fixed point (units of 2^-52 nats, in an
//! `i128`), so the sum is exact and does not depend on the order in which
//! scenes were added, updated or rebuilt: a resumed model gives the same
//! bits as an uninterrupted one. Against the float sum over every scene
//! that it replaces, the mean differs by less than 1e-12 relative.

use cinet_lda::LdaModel;

/// The fixed-point scale of a scene's entropy.
const SCALE: f64 = (1u64 << 52) as f64;

/// What the context model keeps of each scene.
#[derive(Debug, Clone, PartialEq, Default)]
pub(crate) struct SceneCache {
    /// H(theta_s) of each scene, in units of 2^-52 nats.
    entropy: Vec<i64>,
    /// Their exact sum.
    total: i128,
    /// The most probable context of each scene.
    context: Vec<u32>,
    /// Scenes per most probable context.
    dominant: Vec<usize>,
}

impl SceneCache {
    /// The cache of every scene of `lda`.
    pub(crate) fn build(lda: &LdaModel) -> Self {
        let mut c = SceneCache { dominant: vec![0; lda.contexts()], ..Default::default() };
        for d in 0..lda.scenes() {
            c.update(lda, d);
        }
        c
    }

    /// Brings scene `d` up to date: a new scene if `d` is the next index.
    pub(crate) fn update(&mut self, lda: &LdaModel, d: usize) {
        let row = lda.scene_counts(d);
        let h = (scene_entropy(row, lda.alpha()) * SCALE).round() as i64;
        let c = cinet_lda::argmax(row) as u32;
        if d == self.entropy.len() {
            self.entropy.push(h);
            self.context.push(c);
        } else {
            self.total -= self.entropy[d] as i128;
            self.dominant[self.context[d] as usize] -= 1;
            (self.entropy[d], self.context[d]) = (h, c);
        }
        self.total += h as i128;
        self.dominant[c as usize] += 1;
    }

    /// The mean over scenes of H(theta_s), in nats (0 without scenes).
    pub(crate) fn mean_entropy(&self) -> f64 {
        if self.entropy.is_empty() {
            return 0.0;
        }
        self.total as f64 / SCALE / self.entropy.len() as f64
    }

    /// Scenes per most probable context.
    pub(crate) fn dominant(&self) -> &[usize] {
        &self.dominant
    }
}

/// H(theta_s) of a scene with context counts `row`, theta_sc = (n_sc + α) / (n_s + Kα).
fn scene_entropy(row: &[u32], alpha: f64) -> f64 {
    let z = row.iter().sum::<u32>() as f64 + row.len() as f64 * alpha;
    let (mut h, mut zeros) = (0.0, 0usize);
    for &n in row {
        if n == 0 {
            zeros += 1;
        } else {
            let p = (n as f64 + alpha) / z;
            h -= p * p.ln();
        }
    }
    let p0 = alpha / z;
    h - zeros as f64 * p0 * p0.ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use cinet_lda::{synth, LdaParams, OnlineParams};

    #[test]
    fn kept_current_it_equals_a_rebuild_and_the_float_sum() {
        let mut p = synth::WorldParams::new(3, 120);
        p.objects = 40;
        p.scene_size = synth::SceneSize::Fixed(15);
        let w = synth::sample_world(&p).unwrap();
        let fit = LdaParams { sweeps: 10, ..LdaParams::new(3) }.check().unwrap();
        let mut first = w.corpus.clone();
        first.truncate(60);
        let mut m = LdaModel::fit(&first, &fit);
        let mut cache = SceneCache::build(&m);
        for s in &w.corpus.scenes()[60..] {
            let labels: Vec<&str> =
                s.objects.iter().map(|&o| w.corpus.vocabulary().label(o)).collect();
            let (d, swept) = m.add_scene_traced(&labels, &OnlineParams::default());
            cache.update(&m, d);
            swept.iter().for_each(|&o| cache.update(&m, o));
        }
        assert_eq!(cache, SceneCache::build(&m));
        let hcs = (m.system_entropy(0.0) - cache.mean_entropy()).abs();
        assert!(hcs < 1e-12, "{hcs}");
        let mut dominant = vec![0; 3];
        m.scene_contexts().into_iter().for_each(|c| dominant[c] += 1);
        assert_eq!(cache.dominant(), dominant);
    }
}
