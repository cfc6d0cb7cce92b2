//! The split test: does a fitted context hide two? For the tokens assigned
//! to context c, compare the collapsed evidence of one context against a
//! two-context LDA fitted to those tokens alone (scenes kept apart), and keep
//! the two-way assignment that was scored, so that growing by a split
//! applies exactly the split whose gain was measured.
//!
//! gain = [ln p(w, z₂ | α, β) − ln p(w | one context, β)] / n, in nats per
//! token over the n tokens tested, where ln p(w, z) = ln p(w | z, β) +
//! ln p(z | α) (Griffiths & Steyvers 2004, both Dirichlet-multinomial
//! marginals). The Dirichlet marginals carry their own Occam penalty, so a
//! context of one true kind scores near or below zero and a merge of two
//! kinds scores clearly above. It depends on neither the vocabulary size nor
//! the number of contexts: a per-context, per-token quantity, meant to carry
//! over from synthetic to real scenes.
//!
//! Which context to split, and when, is not this module's business: the
//! `cinet` crate's growth and policies decide.

use crate::rng::{derive_seed, Rng};
use crate::{Corpus, Error, LdaModel, LdaParams, Result, Scene, Vocabulary};

/// Sweeps of the two-context sub-fit.
pub const SPLIT_SWEEPS: usize = 30;

/// At most this many of the context's tokens enter the test, taken scene by
/// scene in a seeded random order. The cap keeps the test's cost flat as a
/// corpus grows (the online loop runs it every step), and makes the gain a
/// quantity of one sample size, whatever the corpus size, in training and
/// at run time alike.
pub const SPLIT_MAX_TOKENS: usize = 3000;

/// What the split test of one context found: the gain, and the assignment
/// of the context's tokens to the two halves that the gain scored.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitTest {
    context: usize,
    gain: f64,
    /// The model's token count and the context's, when tested: a test is
    /// applied only to the state it was made on.
    tokens: usize,
    context_tokens: u32,
    /// Whether the test saw every token of the context, so that its
    /// assignment covers the context and can be applied.
    whole: bool,
    /// Token positions that go to the new context, ascending (empty unless `whole`).
    moved: Vec<usize>,
}

impl SplitTest {
    /// The context tested.
    pub fn context(&self) -> usize {
        self.context
    }

    /// The gain, in nats per token (see the module docs); 0 for a context of
    /// fewer than two tokens, which has nothing to split.
    pub fn gain(&self) -> f64 {
        self.gain
    }

    /// The context's token count when it was tested.
    pub fn context_tokens(&self) -> u32 {
        self.context_tokens
    }

    /// How many tokens the split moves to the new context.
    pub fn moved_tokens(&self) -> usize {
        self.moved.len()
    }

    /// Whether the test was made on `model` as it is now (same token count,
    /// same size of the context): a cheap guard against stale tests.
    pub fn made_on(&self, model: &LdaModel) -> bool {
        self.context < model.contexts()
            && self.tokens == model.tokens()
            && self.context_tokens == model.context_counts()[self.context]
    }

    /// Whether the test saw the whole context, so it can be applied.
    pub fn whole(&self) -> bool {
        self.whole
    }
}

/// The tokens under test: a corpus over the objects they use, and each
/// sub-token's position in the model.
struct Sample {
    corpus: Corpus,
    positions: Vec<usize>,
}

impl LdaModel {
    /// The split test of every context, in context-id order, context c with
    /// the seed `derive_seed(seed, c)`.
    pub fn split_tests(&self, seed: u64) -> Vec<SplitTest> {
        (0..self.contexts()).map(|c| self.split_test(c, derive_seed(seed, c as u64))).collect()
    }

    /// The split test of context `c` (see the module docs). The two-context
    /// fit sees at most [`SPLIT_MAX_TOKENS`] of the context's tokens (whole
    /// scenes in a seeded order). Where that is the whole context the test
    /// can be applied ([`SplitTest::whole`]): the smaller half of the
    /// sub-fit becomes the new context. A split of 3,000 tokens extended to
    /// a larger context left one context of a k = 10 world half mixed
    /// (worst total variation 0.12 against 0.056 for the whole context's
    /// split; `examples/growth_quality.rs` in `cinet`), so a larger context
    /// is split by its own whole test, which growth runs.
    ///
    /// # Panics
    /// If `c` is not a context of the model.
    #[track_caller]
    pub fn split_test(&self, c: usize, seed: u64) -> SplitTest {
        self.split_test_within(c, seed, SPLIT_MAX_TOKENS)
    }

    /// [`LdaModel::split_test`] on at most `cap` tokens; `usize::MAX` tests
    /// the whole context, which makes the test one that can be applied.
    ///
    /// # Panics
    /// If `c` is not a context of the model.
    #[track_caller]
    pub fn split_test_within(&self, c: usize, seed: u64, cap: usize) -> SplitTest {
        assert!(c < self.k, "context {c} of {}", self.k);
        let mut test = SplitTest {
            context: c,
            gain: 0.0,
            tokens: self.tokens(),
            context_tokens: self.nk[c],
            whole: self.nk[c] < 2,
            moved: vec![],
        };
        let sample = self.sample_of(c, cap, seed);
        let n = sample.corpus.tokens();
        if n < 2 {
            return test;
        }
        let params = LdaParams {
            alpha: self.alpha,
            beta: self.beta,
            sweeps: SPLIT_SWEEPS,
            seed,
            ..LdaParams::new(2)
        }
        .check()
        .expect("valid: copied from a fitted model");
        let one = LdaModel::init(
            &sample.corpus,
            &LdaParams { contexts: 1, ..(*params).clone() }.check().expect("valid"),
        );
        let two = LdaModel::fit(&sample.corpus, &params);
        test.gain = (two.log_likelihood() + two.log_p_z() - one.log_likelihood()) / n as f64;
        test.whole = sample.positions.len() == self.nk[c] as usize;
        if test.whole {
            test.moved = Self::moved_by(&sample, &two);
        }
        test
    }

    /// Adds one context made of the tokens `test` moves, and returns its id
    /// (the old K: ids of existing contexts do not change). Run sweeps
    /// afterwards to let the new context settle.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] if the test saw only a sample of the context,
    /// was made on another state of the model (tokens added or reassigned
    /// since), or if the model has
    /// [`crate::MAX_CONTEXTS`] contexts.
    pub fn apply_split(&mut self, test: &SplitTest) -> Result<usize> {
        let c = test.context;
        let stale = !test.made_on(self) || test.moved.iter().any(|&t| self.z[t] as usize != c);
        if stale {
            return Err(Error::param("split test", c, "made on another state of the model"));
        }
        if !test.whole {
            return Err(Error::param(
                "split test",
                c,
                "saw a sample of the context, not all of it",
            ));
        }
        if self.k >= crate::MAX_CONTEXTS {
            return Err(Error::param("contexts", self.k + 1, "above the largest supported"));
        }
        let (k, new) = (self.k, self.k);
        self.nd = widen(&self.nd, k);
        self.nw = widen(&self.nw, k);
        self.nk.push(0);
        self.k = k + 1;
        for &t in &test.moved {
            let d = self.starts.partition_point(|&s| s <= t) - 1;
            let w = self.objects[t] as usize;
            self.nd[d * (k + 1) + c] -= 1;
            self.nw[w * (k + 1) + c] -= 1;
            self.nk[c] -= 1;
            self.nd[d * (k + 1) + new] += 1;
            self.nw[w * (k + 1) + new] += 1;
            self.nk[new] += 1;
            self.z[t] = new as u32;
        }
        Ok(new)
    }

    /// The scenes' tokens assigned to context `c`, whole scenes in a seeded
    /// random order until `cap` tokens are in, as a corpus over the objects
    /// they use (scenes with none dropped; they carry no evidence).
    fn sample_of(&self, c: usize, cap: usize, seed: u64) -> Sample {
        let mut remap = vec![u32::MAX; self.vocabulary.len()];
        let mut vocabulary = Vocabulary::new();
        let (mut scenes, mut positions) = (vec![], vec![]);
        let mut order: Vec<usize> = (0..self.scenes()).collect();
        let mut rng = Rng::new(seed ^ 0xC0FF_EE00);
        rng.shuffle(&mut order);
        let mut taken = 0;
        for d in order {
            if taken >= cap {
                break;
            }
            let mut objects = vec![];
            for t in self.starts[d]..self.starts[d + 1] {
                if self.z[t] as usize != c {
                    continue;
                }
                let w = self.objects[t] as usize;
                if remap[w] == u32::MAX {
                    remap[w] = vocabulary.insert(self.vocabulary.label(w as u32));
                }
                objects.push(remap[w]);
                positions.push(t);
            }
            if !objects.is_empty() {
                taken += objects.len();
                scenes.push(Scene { objects, category: None });
            }
        }
        Sample { corpus: Corpus { vocabulary, scenes }, positions }
    }

    /// The positions of context `c`'s tokens that `two` puts in its smaller half.
    fn moved_by(sample: &Sample, two: &LdaModel) -> Vec<usize> {
        let smaller = (two.nk[1] < two.nk[0]) as u32;
        let mut moved: Vec<usize> = sample
            .positions
            .iter()
            .zip(&two.z)
            .filter(|&(_, &z)| z == smaller)
            .map(|(&t, _)| t)
            .collect();
        moved.sort_unstable();
        moved
    }

    /// ln p(z | α) = Σ_d [lnΓ(Kα) − K lnΓ(α) + Σ_k lnΓ(n_dk + α) − lnΓ(n_d + Kα)],
    /// the prior probability of the assignments (Griffiths & Steyvers 2004).
    pub fn log_p_z(&self) -> f64 {
        let (k, a) = (self.k as f64, self.alpha);
        let lg = libm::lgamma;
        let mut s = 0.0;
        for d in 0..self.scenes() {
            let row = self.scene_counts(d);
            let n: u32 = row.iter().sum();
            s += lg(k * a) - k * lg(a) - lg(n as f64 + k * a);
            s += row.iter().map(|&x| lg(x as f64 + a)).sum::<f64>();
        }
        s
    }
}

/// Rows of width k widened to k + 1 with a zero column at the end.
fn widen(m: &[u32], k: usize) -> Vec<u32> {
    let mut out = Vec::with_capacity(m.len() / k * (k + 1));
    for row in m.chunks(k) {
        out.extend_from_slice(row);
        out.push(0);
    }
    out
}

#[cfg(test)]
mod tests {
    use crate::{synth, LdaModel, LdaParams};

    fn fit(world: &synth::World, k: usize) -> LdaModel {
        let p = LdaParams { sweeps: 100, seed: 1, ..LdaParams::new(k) }.check().unwrap();
        LdaModel::fit(&world.corpus, &p)
    }

    fn max_gain(m: &LdaModel) -> f64 {
        m.split_tests(5).iter().map(|t| t.gain()).fold(f64::MIN, f64::max)
    }

    #[test]
    fn a_merged_context_gains_from_a_split_and_a_pure_one_does_not() {
        let world =
            synth::sample_world(&synth::WorldParams { seed: 2, ..synth::WorldParams::new(3, 300) })
                .unwrap();
        let (right, under) = (max_gain(&fit(&world, 3)), max_gain(&fit(&world, 2)));
        assert!(under > right + 0.2, "merged {under} vs pure {right}");
        assert!(under > 0.0, "a merge of two contexts gains: {under}");
        // Applying the best-scoring split of the two-context model makes every context pure.
        let mut grown = fit(&world, 2);
        let tests = grown.split_tests(5);
        let best = tests.iter().max_by(|a, b| a.gain().total_cmp(&b.gain())).unwrap();
        let best = grown.split_test_within(best.context(), 5, usize::MAX);
        assert_eq!(grown.apply_split(&best).unwrap(), 2);
        grown.run_sweeps(50);
        assert!(max_gain(&grown) < under - 0.2, "{}", max_gain(&grown));
    }

    #[test]
    fn the_split_applied_is_the_one_scored() {
        // 300 scenes of 100 objects at k = 2 into one context: far more than
        // SPLIT_MAX_TOKENS, so the sampled test cannot be applied; the whole one can.
        let world =
            synth::sample_world(&synth::WorldParams { seed: 4, ..synth::WorldParams::new(2, 300) })
                .unwrap();
        let m = fit(&world, 1);
        let sampled = m.split_test(0, 9);
        assert!(!sampled.whole() && m.clone().apply_split(&sampled).is_err());
        let test = m.split_test_within(0, 9, usize::MAX);
        assert!(test.whole());
        assert_eq!(test, m.split_test_within(0, 9, usize::MAX), "same seed, same test");
        let mut split = m.clone();
        split.apply_split(&test).unwrap();
        let moved: Vec<usize> = (0..m.tokens()).filter(|&t| split.z[t] == 1).collect();
        assert_eq!(moved, test.moved);
        assert_eq!(split.context_counts()[1] as usize, test.moved_tokens());
        assert!(test.moved_tokens() > m.tokens() / 4, "{} of {}", test.moved_tokens(), m.tokens());
        // The split, before any sweep, already separates the true contexts.
        let truth = world.truth.phi_over(split.vocabulary());
        let r = crate::recover(&split.p_object_given_context(), &truth).unwrap();
        assert!(r.mean_tv < 0.1, "mean TV {} right after the split", r.mean_tv);
        // A test made before the model moved on is refused.
        let mut moved_on = m.clone();
        moved_on.add_scene(&["a", "b"], &Default::default());
        assert!(moved_on.apply_split(&test).is_err());
    }
}
