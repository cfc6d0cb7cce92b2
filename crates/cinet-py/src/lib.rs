//! Python bindings of cinet: `import cinet`. A thin layer over the `cinet`
//! and `cinet-lda` library APIs, with the CLI's meaning and files:
//! `cinet.LDA` (`cinet fit`), `cinet.ContextModel` (`estimate`, `run`,
//! `inspect`, `missing`, `outlier`), `cinet.synth` and `cinet.read_scenes`.
//! Sampling runs with the GIL released; the core's errors become Python
//! exceptions carrying its message (`errors.rs`). Built with maturin
//! (`pip install ./crates/cinet-py`); the stubs are `cinet.pyi`.

#![deny(missing_docs)]

mod arrays;
mod context_model;
mod errors;
mod lda;
mod scenes;
mod synth;

use pyo3::prelude::*;

/// A JSON value (the CLI's `--json` objects) as Python dicts, lists and numbers.
// The query methods' `states = 50` is spelt out in their signatures, so the
// stubs can read it; it is the CLI's default.
const _: () = assert!(cinet::reasoning::DEFAULT_STATES == 50);

/// The queries' reasoner in `slot`, rebuilt from `model` unless it was built
/// for the same `states` and `every` (the slot is emptied whenever the model
/// changes). `states` or `every` of 0 is refused, as the CLI's `--states` and
/// `--states-every` refuse it.
fn averaged<'a>(
    slot: &'a mut Option<((usize, usize), cinet::reasoning::Reasoner)>,
    model: &cinet_lda::LdaModel,
    (states, every): (usize, usize),
) -> PyResult<&'a cinet::reasoning::Reasoner> {
    use cinet::reasoning::{FoldInMethod, Reasoner};
    if states == 0 {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "states must be at least 1 (1: the model's current state alone)",
        ));
    }
    if every == 0 {
        return Err(pyo3::exceptions::PyValueError::new_err(
            "states_every must be at least 1 (1: consecutive states)",
        ));
    }
    if slot.as_ref().is_none_or(|r| r.0 != (states, every)) {
        let r = Reasoner::averaged_every(model, states, every, FoldInMethod::FixedPoint);
        *slot = Some(((states, every), r));
    }
    Ok(&slot.as_ref().expect("built above").1)
}

fn json_to_py<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (v.to_string(),))
}

/// Incremental context modeling for robots: LDA topic models over detected
/// object labels, and a small recurrent network that decides when to add a
/// context. The Rust core of the `cinet` command line, from Python.
#[pymodule]
#[pyo3(name = "cinet")]
fn cinet_py(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<lda::Lda>()?;
    m.add_class::<context_model::PyContextModel>()?;
    m.add_function(wrap_pyfunction!(synth::synth, m)?)?;
    m.add_function(wrap_pyfunction!(scenes::read_scenes, m)?)?;
    m.add("Error", py.get_type::<errors::Error>())?;
    m.add("SceneError", py.get_type::<errors::SceneError>())?;
    Ok(())
}
