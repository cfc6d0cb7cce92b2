//! How cinet adds a context to a fitted model, the same in the training-set
//! builder and in the online loop (so training features are made the way
//! run-time features are): apply the split whose test gained most
//! (`cinet_lda::split_test`), then keep sampling. When to add is the
//! policies' business, not this module's.

use cinet_lda::{LdaModel, SplitTest};

/// Adds one context by splitting the context whose test in `tests` (one per
/// context, of the model as it is now) gains most, ties to the lower id,
/// then runs `sweeps` Gibbs sweeps. Returns the new context's id. Where that
/// test saw the whole context, its own assignment is applied; where it saw a
/// sample, the context's whole test (seeded with `seed`) is run and applied,
/// since a sample's split extended to a larger context leaves it mixed.
///
/// # Errors
/// If `tests` is empty, or its best test was made on another state of the
/// model, or the model is at the largest number of contexts.
pub fn add_context(
    model: &mut LdaModel,
    tests: &[SplitTest],
    sweeps: usize,
    seed: u64,
) -> cinet_lda::Result<usize> {
    let best = tests.iter().reduce(|b, t| if t.gain() > b.gain() { t } else { b });
    let best = best.ok_or_else(|| cinet_lda::Error::param("split tests", 0, "one per context"))?;
    if !best.made_on(model) {
        return Err(cinet_lda::Error::param("split test", best.context(), "made on another state"));
    }
    let whole;
    let applied = if best.whole() {
        best
    } else {
        whole = model.split_test_within(best.context(), seed, usize::MAX);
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
        let best = tests.iter().max_by(|a, b| a.gain().total_cmp(&b.gain())).unwrap().clone();
        // The best test saw a sample of a larger context, so growth scores and
        // applies that context's whole test.
        assert!(!best.whole());
        let scored = m.split_test_within(best.context(), 1, usize::MAX);
        let before = m.clone();
        let id = add_context(&mut m, &tests, 0, 1).unwrap();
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
        assert!(add_context(&mut m, &tests, 0, 1).is_err());
    }
}
