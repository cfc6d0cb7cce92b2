//! The rows of `reproduce reasoning` whose answers mix more than the contexts: the grown
//! model and its chains with the scene memory (`cinet missing --neighbours`), with a completer
//! too (`--completer`), and each of those alone. Owns which mixes are measured and their notes;
//! the mixing is `cinet::reasoning::Ensemble`'s, the scoring `trials`'.

use cinet::reasoning::memory::{DEFAULT_NEIGHBOURS, DEFAULT_SHARE, DEFAULT_SHARPNESS};
use cinet::reasoning::{Completer, Ensemble, FoldInMethod, Memory, Reasoner};
use cinet_lda::LdaModel;

use super::trials::{missing_accuracy, outlier_accuracy, Trial};
use super::Row;
use crate::Result;

/// The held-out criterion's model and its chains with the memory of the
/// training scenes mixed in (`cinet missing --neighbours`, at the library's
/// defaults, chosen on SUN RGB-D's training split by
/// `bench/scene_memory_cv.sh`), and the memory alone.
pub(super) fn memory_rows(
    held: &LdaModel,
    ens: &Ensemble,
    (states, every): (usize, usize),
    states_name: &str,
    trials: &[Trial],
) -> Vec<Row> {
    let memory = || Memory::from_model(held, DEFAULT_NEIGHBOURS);
    let how = format!(
        "the {DEFAULT_NEIGHBOURS} training scenes most like the query, each weighted by its \
         cosine similarity to the power {DEFAULT_SHARPNESS}"
    );
    let alone =
        Ensemble::of(Reasoner::averaged_every(held, states, every, FoldInMethod::FixedPoint));
    let k = held.contexts();
    let cases = [
        (
            format!("heldout-grown, K = {k}, {states_name}, with memory (share {DEFAULT_SHARE})"),
            alone.clone().with_memory(memory(), DEFAULT_SHARE),
            format!("the grown model's p(o|s) mixed with memory's: {how}, answering p(o) = the share of their objects that are o (`cinet missing --neighbours {DEFAULT_NEIGHBOURS}`)"),
            Some(k),
        ),
        (
            format!("heldout-grown and {} more chains, with memory (share {DEFAULT_SHARE})", ens.chains() - 1),
            ens.clone().with_memory(memory(), DEFAULT_SHARE),
            format!("the chains' mean p(o|s) mixed with memory's ({how})"),
            Some(k),
        ),
        (
            format!("memory alone ({DEFAULT_NEIGHBOURS} scenes, no LDA)"),
            alone.with_memory(memory(), 1.0),
            format!("{how}, alone (share 1): what the contexts add to the rows above; an object no neighbour holds scores 0, so the intruder is named among ties"),
            None,
        ),
    ];
    scored(cases, trials)
}

/// The held-out criterion's model and its chains with the memory and a completer trained
/// on the training scenes mixed in (`cinet train-completer` and `cinet missing --neighbours
/// 200 --completer`, at the library's defaults, chosen on SUN RGB-D's training split by
/// `bench/completer_cv.sh`), and the completer alone.
pub(super) fn completer_rows(
    held: &LdaModel,
    ens: &Ensemble,
    (states, every): (usize, usize),
    states_name: &str,
    trials: &[Trial],
) -> Result<Vec<Row>> {
    use cinet::reasoning::completion::DEFAULT_SHARE as NET_SHARE;
    let config = cinet_nn::BagConfig::default();
    let completer = Completer::train(held, &config)?;
    let net = || completer.clone().align(held.vocabulary());
    let memory = || Memory::from_model(held, DEFAULT_NEIGHBOURS);
    let how = format!(
        "a network of {} hidden units trained {} epochs on the training scenes to name each \
         object of a scene from the rest (`cinet train-completer`)",
        config.hidden, config.epochs
    );
    let alone =
        Ensemble::of(Reasoner::averaged_every(held, states, every, FoldInMethod::FixedPoint));
    let k = held.contexts();
    let cases = [
        (
            format!("heldout-grown, K = {k}, {states_name}, with memory and completer (share {NET_SHARE})"),
            alone.clone().with_memory(memory(), DEFAULT_SHARE).with_completer(net(), NET_SHARE),
            format!("the row with memory, mixed with the completer's answer: {how} (`cinet missing --neighbours {DEFAULT_NEIGHBOURS} --completer FILE`)"),
            Some(k),
        ),
        (
            format!("heldout-grown and {} more chains, with memory and completer (share {NET_SHARE})", ens.chains() - 1),
            ens.clone().with_memory(memory(), DEFAULT_SHARE).with_completer(net(), NET_SHARE),
            format!("the chains' row with memory, mixed with the completer's answer ({how})"),
            Some(k),
        ),
        (
            "completer alone (no LDA)".to_string(),
            alone.with_completer(net(), 1.0),
            format!("{how}, alone (share 1)"),
            None,
        ),
    ];
    Ok(scored(cases, trials))
}

/// One row per (name, answerer, note, contexts), scored on `trials`.
fn scored(cases: [(String, Ensemble, String, Option<usize>); 3], trials: &[Trial]) -> Vec<Row> {
    cases
        .into_iter()
        .map(|(name, e, note, contexts)| {
            let mut r = Row::named(name);
            r.note = note;
            r.contexts = contexts;
            r.set_missing(missing_accuracy(trials, |_, s| e.missing_ids(s, 10)));
            r.set_outlier(outlier_accuracy(trials, |_, s| e.outlier_scores_ids(s)));
            r
        })
        .collect()
}
