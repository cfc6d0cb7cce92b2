//! The incremental Boltzmann machines of Doğan, Çelikkanat and Kalkan (ICRA
//! 2018), a baseline the paper compares CINet with: an RBM over object
//! presence that takes one scene at a time and adds a hidden unit (a context)
//! when a scene is poorly explained ([`Irbm`]), and its deep version that
//! also adds a layer once the top one stops growing ([`Dibm`]).
//!
//! The paper's text and code are not at hand: the growth rules here are the
//! reconstruction that `../shared/docs/baselines.md` (section 3, tagged
//! \[R/I\]) specifies, plus a novelty test where its rule alone does not
//! grow ([`Irbm`] says why), every choice a documented parameter. Not for: topic
//! modelling (the count is handed to an LDA fit elsewhere), nor Côté and
//! Larochelle's infinite RBM, which shares the name "iRBM".
#![deny(missing_docs)]

pub mod dibm;
pub mod entropy;
pub mod error;
pub mod irbm;
pub mod rbm;

pub use dibm::{Dibm, DibmParams, DibmStep};
pub use error::{Error, Result};
pub use irbm::{Irbm, IrbmParams, Step};
pub use rbm::Rbm;

/// A scene's presence vector over `n` objects: 1 where the scene holds the
/// object (any number of times), 0 elsewhere; ids at or past `n` widen it.
pub fn presence(objects: &[u32], n: usize) -> Vec<f64> {
    let width = objects.iter().map(|&o| o as usize + 1).max().unwrap_or(0).max(n);
    let mut v = vec![0.0; width];
    for &o in objects {
        v[o as usize] = 1.0;
    }
    v
}
