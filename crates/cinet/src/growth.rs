//! How cinet adds a context to a fitted model, the same in the training-set
//! builder and in the online loop (so training features are made the way
//! run-time features are): apply the split whose test gained most
//! (`cinet_lda::split_test`), then keep sampling. When to add is the
//! policies' business, not this module's.

use cinet_lda::{LdaModel, SplitTest};

/// Adds one context by applying the split of `tests` (one per context, of
/// the model as it is now) with the largest gain, ties to the lower id, then
/// runs `sweeps` Gibbs sweeps. Returns the new context's id.
///
/// # Errors
/// If `tests` is empty, or its best test was made on another state of the
/// model, or the model is at the largest number of contexts.
pub fn add_context(
    model: &mut LdaModel,
    tests: &[SplitTest],
    sweeps: usize,
) -> cinet_lda::Result<usize> {
    let best = tests.iter().reduce(|b, t| if t.gain() > b.gain() { t } else { b });
    let best = best.ok_or_else(|| cinet_lda::Error::param("split tests", 0, "one per context"))?;
    let id = model.apply_split(best)?;
    model.run_sweeps(sweeps);
    Ok(id)
}
