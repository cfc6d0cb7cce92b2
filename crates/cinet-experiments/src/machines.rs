//! The incremental Boltzmann machines (`cinet_rbm`) as lines of Figures 5
//! and 8: the scenes taken one at a time in order, the machine's contexts
//! and the paper's system entropy recorded as they arrive, beside the
//! context model's policies.
//!
//! Not for: the machines' counts in the tables (`cinet::online::estimate`
//! makes those, as `cinet estimate --policy irbm` does).

use cinet_rbm::{Dibm, DibmParams, Irbm, IrbmParams};

use crate::Result;

/// One point of a line: after scene `scene` (from 0), the contexts and the
/// system entropy (nats).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// The scene just taken, from 0.
    pub scene: usize,
    /// Contexts then.
    pub contexts: usize,
    /// System entropy then.
    pub entropy: f64,
}

/// Which machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Machine {
    /// The incremental RBM: its hidden units are the contexts.
    Irbm,
    /// The deep incremental Boltzmann machine: its top layer's units.
    Dibm,
}

impl Machine {
    /// The machine of a policy name (`irbm`, `dibm`), if it is one.
    pub fn named(name: &str) -> Option<Machine> {
        match name {
            "irbm" => Some(Machine::Irbm),
            "dibm" => Some(Machine::Dibm),
            _ => None,
        }
    }

    /// The machine's line over `scenes` (object ids), at its default
    /// settings but `seed` (as `cinet estimate --policy irbm` seeds it): a
    /// point every `every` scenes and at the last; the entropy reads every
    /// scene seen so far.
    ///
    /// # Errors
    /// A scene the machine refuses (more objects than its visible layer allows).
    pub fn line(self, scenes: &[&[u32]], every: usize, seed: u64) -> Result<Vec<Point>> {
        let every = every.max(1);
        let irbm = IrbmParams { seed, ..IrbmParams::default() };
        let mut running = match self {
            Machine::Irbm => Running::Irbm(Irbm::new(irbm)?),
            Machine::Dibm => {
                let d = DibmParams::default();
                let upper = IrbmParams { seed, ..d.upper.clone() };
                Running::Dibm(Dibm::new(DibmParams { lower: irbm, upper, ..d })?)
            }
        };
        let mut points = vec![];
        for (i, s) in scenes.iter().enumerate() {
            let contexts = running.observe(s)?;
            if (i + 1) % every == 0 || i + 1 == scenes.len() {
                let entropy = running.system_entropy(&scenes[..=i]);
                points.push(Point { scene: i, contexts, entropy });
            }
        }
        Ok(points)
    }
}

/// A machine taking scenes.
enum Running {
    Irbm(Irbm),
    Dibm(Dibm),
}

impl Running {
    /// Takes a scene; the contexts after it.
    fn observe(&mut self, scene: &[u32]) -> Result<usize> {
        Ok(match self {
            Running::Irbm(m) => {
                m.observe_scene(scene)?;
                m.hidden()
            }
            Running::Dibm(m) => {
                m.observe_scene(scene)?;
                m.sizes().last().copied().unwrap_or(0)
            }
        })
    }

    /// The system entropy over `scenes`.
    fn system_entropy(&self, scenes: &[&[u32]]) -> f64 {
        match self {
            Running::Irbm(m) => m.system_entropy(scenes),
            Running::Dibm(m) => m.system_entropy(scenes),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_has_a_point_every_n_scenes_and_at_the_end_and_grows_on_new_kinds_of_scene() {
        let scenes: Vec<Vec<u32>> = (0..205)
            .map(|i| if i < 100 { vec![0, 1, 2] } else { vec![3 + (i % 2) as u32, 5, 6] })
            .collect();
        let ids: Vec<&[u32]> = scenes.iter().map(|s| s.as_slice()).collect();
        for m in [Machine::Irbm, Machine::Dibm] {
            let line = m.line(&ids, 10, 0).unwrap();
            let at: Vec<usize> = line.iter().map(|p| p.scene).collect();
            assert_eq!(at.len(), 21, "{m:?}: {at:?}");
            assert_eq!((at[0], at[19], at[20]), (9, 199, 204));
            assert!(line.iter().all(|p| p.entropy.is_finite() && p.entropy >= 0.0));
        }
        let irbm = Machine::Irbm.line(&ids, 10, 0).unwrap();
        assert!(irbm[20].contexts > irbm[9].contexts, "a new kind of scene adds a unit: {irbm:?}");
        assert_eq!(Machine::named("dibm"), Some(Machine::Dibm));
        assert_eq!(Machine::named("cinet"), None);
    }
}
