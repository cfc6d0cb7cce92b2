//! Removing a context from a fitted [`LdaModel`]: the inverse of a split, for
//! a model whose count of contexts is revised downwards (the online loop's
//! held-out policy re-counts as scenes arrive, and a count can fall). The
//! removed context's tokens are redrawn from the collapsed conditional over
//! the contexts that remain, as an initial assignment is; the sweeps that
//! follow are the caller's. Which context to remove is the caller's choice.

use crate::rng::Rng;
use crate::{Error, LdaModel, Result};

impl LdaModel {
    /// Removes context `c`: contexts above it move down one id, and each of
    /// its tokens is drawn, scene by scene, from p(context | everything else)
    /// over the rest. Returns the number of tokens redrawn.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] if `c` is not a context or is the only one.
    pub fn remove_context(&mut self, c: usize, seed: u64) -> Result<usize> {
        let k = self.k;
        if c >= k {
            return Err(Error::param("context", c, format!("the model has {k}")));
        }
        if k == 1 {
            return Err(Error::param("context", c, "the only context cannot be removed"));
        }
        let narrow = |counts: &[u32]| -> Vec<u32> {
            counts
                .chunks(k)
                .flat_map(|row| row.iter().enumerate().filter(|&(j, _)| j != c).map(|(_, &n)| n))
                .collect()
        };
        self.nd = narrow(&self.nd);
        self.nw = narrow(&self.nw);
        self.nk.remove(c);
        self.k = k - 1;
        let k = self.k;
        let vbeta = self.vocabulary.len() as f64 * self.beta;
        let mut rng = Rng::new(seed);
        let mut p = vec![0.0; k];
        let mut redrawn = 0;
        for d in 0..self.scenes() {
            for t in self.starts[d]..self.starts[d + 1] {
                let z = self.z[t] as usize;
                if z != c {
                    self.z[t] = if z > c { z as u32 - 1 } else { z as u32 };
                    continue;
                }
                let w = self.objects[t] as usize;
                let mut total = 0.0;
                for (j, pj) in p.iter_mut().enumerate() {
                    let (ndj, nwj) = (self.nd[d * k + j] as f64, self.nw[w * k + j] as f64);
                    total += (ndj + self.alpha) * (nwj + self.beta) / (self.nk[j] as f64 + vbeta);
                    *pj = total;
                }
                let u = rng.uniform() * total;
                let j = p.partition_point(|&x| x <= u).min(k - 1);
                self.z[t] = j as u32;
                self.nd[d * k + j] += 1;
                self.nw[w * k + j] += 1;
                self.nk[j] += 1;
                redrawn += 1;
            }
        }
        Ok(redrawn)
    }
}

#[cfg(test)]
mod tests {
    use crate::{synth, LdaModel, LdaParams};

    #[test]
    fn a_removed_context_leaves_consistent_counts_and_its_tokens_go_where_they_fit() {
        let w =
            synth::sample_world(&synth::WorldParams { seed: 2, ..synth::WorldParams::new(3, 150) })
                .unwrap();
        let p = LdaParams { sweeps: 100, seed: 4, ..LdaParams::new(4) }.check().unwrap();
        let mut m = LdaModel::fit(&w.corpus, &p);
        let before = m.clone();
        let c = crate::argmax(&m.context_counts().iter().map(|&n| -(n as i64)).collect::<Vec<_>>());
        let moved = m.remove_context(c, 9).unwrap();
        assert_eq!(moved, before.context_counts()[c] as usize);
        assert_eq!(m.contexts(), 3);
        // Counts rebuilt from the assignments equal the ones kept in step.
        let rebuilt = LdaModel::from_assignments(
            &w.corpus,
            &LdaParams { sweeps: 0, ..LdaParams::new(3) }.check().unwrap(),
            &(0..m.scenes()).flat_map(|d| m.assignments(d).to_vec()).collect::<Vec<_>>(),
        )
        .unwrap();
        assert_eq!(rebuilt.context_counts(), m.context_counts());
        for o in 0..w.corpus.vocabulary().len() as u32 {
            assert_eq!(rebuilt.object_counts(o), m.object_counts(o));
        }
        // The untouched contexts keep their tokens, under ids shifted past c.
        for (j, &n) in before.context_counts().iter().enumerate().filter(|&(j, _)| j != c) {
            let id = if j > c { j - 1 } else { j };
            assert!(m.context_counts()[id] >= n);
        }
        // A model of 3 true contexts keeps recovering them after sweeps.
        m.run_sweeps(50);
        let truth = w.truth.phi_over(m.vocabulary());
        let r = crate::recover(&m.p_object_given_context(), &truth).unwrap();
        assert!(r.mean_tv < 0.2, "{r:?}");
        assert!(m.remove_context(3, 1).is_err());
        let mut one = LdaModel::fit(
            &w.corpus,
            &LdaParams { sweeps: 1, ..LdaParams::new(1) }.check().unwrap(),
        );
        assert!(one.remove_context(0, 1).is_err());
    }
}
