//! How cinet adds a context to a fitted model, the same in the training-set
//! builder and in the online loop (so training features are made the way
//! run-time features are): split the context whose split test gains most
//! (`features::split`), then keep sampling. When to add is the policies'
//! business, not this module's.

use cinet_lda::{LdaModel, NewContext};

use crate::features::split::SPLIT_SWEEPS;

/// Adds one context by splitting the context with the largest gain in
/// `gains` (one per context, as `split::split_gains` gives; ties to the lower
/// id), then runs `sweeps` Gibbs sweeps. Returns the new context's id.
///
/// # Panics
/// If `gains.len()` is not the model's number of contexts.
#[track_caller]
pub fn add_context(model: &mut LdaModel, gains: &[f64], sweeps: usize) -> usize {
    assert_eq!(gains.len(), model.contexts(), "one split gain per context");
    let mut target = 0;
    for (c, g) in gains.iter().enumerate() {
        if *g > gains[target] {
            target = c;
        }
    }
    let id = model.add_context(NewContext::Split { context: target, sweeps: SPLIT_SWEEPS });
    model.run_sweeps(sweeps);
    id
}
