//! A fixed number of contexts: the yardstick every other policy is read against.

use super::Policy;
use crate::context_model::ContextModel;

/// Grow to exactly K contexts.
#[derive(Debug, Clone, Copy)]
pub struct FixedPolicy(pub usize);

impl Policy for FixedPolicy {
    fn name(&self) -> String {
        format!("fixed:{}", self.0)
    }
    fn p_increment(&mut self, model: &ContextModel, _: Option<usize>) -> f64 {
        (model.contexts() < self.0) as u8 as f64
    }
}
