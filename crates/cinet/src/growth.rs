//! How cinet adds a context to a fitted model, the same in the training-set
//! builder and in the online loop (so training features are made the way
//! run-time features are): apply the split whose test gained most
//! (`cinet_lda::split_test`), then keep sampling. When to add is the
//! policies' business, not this module's.

use cinet_lda::{LdaModel, SplitTest};

/// The context to split: the one of largest split gain, the first on ties.
pub fn target(gains: &[f64]) -> usize {
    cinet_lda::argmax(gains)
}

/// Adds one context by splitting the context `test` is of (a test of the
/// model as it is now, usually of [`target`]), then runs `sweeps` Gibbs
/// sweeps. Returns the new context's id. Where the test saw the whole
/// context, its own assignment is applied; where it saw a sample, the
/// context's whole test (seeded with `seed`) is run and applied, since a
/// sample's split extended to a larger context leaves it mixed.
///
/// # Errors
/// If the test was made on another state of the model, or the model is at
/// the largest number of contexts.
pub fn add_context(
    model: &mut LdaModel,
    test: &SplitTest,
    sweeps: usize,
    seed: u64,
) -> cinet_lda::Result<usize> {
    let whole;
    let applied = if test.whole() || !test.made_on(model) {
        test
    } else {
        whole = model.split_test_within(test.context(), seed, usize::MAX);
        &whole
    };
    let id = model.apply_split(applied)?;
    model.run_sweeps(sweeps);
    Ok(id)
}

#[cfg(test)]
mod tests {
    use super::*;
    use cinet_lda::{synth, LdaParams};

    #[test]
    fn growth_applies_the_split_whose_gain_was_scored() {
        let world =
            synth::sample_world(&synth::WorldParams { seed: 3, ..synth::WorldParams::new(3, 200) })
                .unwrap();
        let p = LdaParams { sweeps: 50, seed: 1, ..LdaParams::new(2) }.check().unwrap();
        let mut m = LdaModel::fit(&world.corpus, &p);
        let tests = m.split_tests(7);
        let gains: Vec<f64> = tests.iter().map(|t| t.gain()).collect();
        let best = tests[target(&gains)].clone();
        // The best test saw a sample of a larger context, so growth scores and
        // applies that context's whole test.
        assert!(!best.whole());
        let scored = m.split_test_within(best.context(), 1, usize::MAX);
        let before = m.clone();
        let id = add_context(&mut m, &best, 0, 1).unwrap();
        assert_eq!(id, 2);
        // With no sweep after it, the new context is exactly the scored split's moved half,
        // taken from the context that scored best.
        assert_eq!(m.context_counts()[2] as usize, scored.moved_tokens());
        let best = scored;
        let c = best.context();
        assert_eq!(before.context_counts()[c] - m.context_counts()[c], best.moved_tokens() as u32);
        let other = 1 - c;
        assert_eq!(before.context_counts()[other], m.context_counts()[other]);
        // A stale test is refused rather than applied to a state it did not score.
        assert!(add_context(&mut m, &best, 0, 1).is_err());
    }
}
