//! The trained network as a policy (CINet): p(add) is the network's answer
//! on the model's context summary.

use super::Policy;
use crate::context_model::ContextModel;
use crate::net::IncrementNet;

/// The trained network (CINet).
#[derive(Debug, Clone)]
pub struct CinetPolicy {
    /// The network.
    pub net: IncrementNet,
    /// Add when p exceeds this (default 0.5).
    pub threshold: f64,
}

impl Policy for CinetPolicy {
    fn name(&self) -> String {
        "cinet".into()
    }
    fn p_increment(&mut self, model: &ContextModel, _: Option<usize>) -> f64 {
        self.net.p_increment(&model.summary(self.net.slots())) as f64
    }
    fn threshold(&self) -> f64 {
        self.threshold
    }
}
