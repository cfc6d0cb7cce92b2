//! Topic-number metrics: a score of the model at every K up to a limit,
//! the best K winning ([`super::best_k`]). Not policies: they need the
//! whole walk before they can answer. Formulas in
//! `../shared/docs/baselines.md` (from the R package ldatuning).

use crate::context_model::ContextModel;

/// A topic-number metric.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// Mean pairwise cosine similarity of the contexts; the smallest wins.
    CaoJuan2009,
    /// Mean pairwise symmetric KL divergence of the contexts; the largest wins.
    Deveaud2014,
}

impl Metric {
    /// The metric's name, as `metric:NAME` on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Metric::CaoJuan2009 => "metric:caojuan2009",
            Metric::Deveaud2014 => "metric:deveaud2014",
        }
    }

    /// The metric's value for `model`, oriented so that larger is better.
    pub fn score(self, model: &ContextModel) -> f64 {
        let phi = model.lda().p_object_given_context();
        match self {
            Metric::CaoJuan2009 => -cinet_lda::cao_juan_2009(&phi).unwrap_or(1.0),
            Metric::Deveaud2014 => cinet_lda::deveaud_2014(&phi).unwrap_or(0.0),
        }
    }
}
