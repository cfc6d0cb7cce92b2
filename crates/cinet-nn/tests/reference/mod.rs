//! The slow, obviously correct twin of the network: one sequence at a time, one step at a
//! time, naive loops in f64, the equations copied from the PyTorch documentation.
//!
//! Owns: [`logit`] and [`loss`], against which the fast path (packed batches, GEMM, hand-written
//! BPTT) is checked, and whose finite differences check the fast gradients.
//! Does not own: gradients (there are none here on purpose) or anything fast. A test oracle,
//! not part of the crate: it reads the network only through its public API.

use cinet_nn::loss::{bce_with_logits, Objective};
use cinet_nn::{CellKind, Network};

fn sig(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// `W v + b` for `W` of `rows × v.len()`, row-major.
fn affine(w: &[f64], b: &[f64], v: &[f64]) -> Vec<f64> {
    (0..b.len())
        .map(|r| b[r] + (0..v.len()).map(|i| w[r * v.len() + i] * v[i]).sum::<f64>())
        .collect()
}

/// One layer over a whole sequence of input vectors; returns the output at every step.
fn layer(net: &Network<f64>, l: usize, xs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let t = |name: &str| net.tensor(&format!("{name}_l{l}")).expect("tensor");
    let (w_ih, w_hh, b_ih, b_hh) = (t("weight_ih"), t("weight_hh"), t("bias_ih"), t("bias_hh"));
    let hd = net.config().hidden;
    let (mut h, mut c) = (vec![0.0; hd], vec![0.0; hd]);
    let mut out = Vec::new();
    for x in xs {
        let a = affine(w_ih, b_ih, x); // W_ih x + b_ih, all gates
        let r = affine(w_hh, b_hh, &h); // W_hh h + b_hh, all gates
        h = match net.config().cell {
            CellKind::Rnn => (0..hd).map(|j| (a[j] + r[j]).tanh()).collect(),
            CellKind::Gru => (0..hd)
                .map(|j| {
                    let rg = sig(a[j] + r[j]);
                    let z = sig(a[hd + j] + r[hd + j]);
                    let n = (a[2 * hd + j] + rg * r[2 * hd + j]).tanh();
                    (1.0 - z) * n + z * h[j]
                })
                .collect(),
            CellKind::Lstm => (0..hd)
                .map(|j| {
                    let i = sig(a[j] + r[j]);
                    let f = sig(a[hd + j] + r[hd + j]);
                    let g = (a[2 * hd + j] + r[2 * hd + j]).tanh();
                    let o = sig(a[3 * hd + j] + r[3 * hd + j]);
                    c[j] = f * c[j] + i * g;
                    o * c[j].tanh()
                })
                .collect(),
        };
        out.push(h.clone());
    }
    out
}

/// The logit of one sequence (`len × input` values): head applied to the top layer's last step.
pub fn logit(net: &Network<f64>, seq: &[f32]) -> f64 {
    let input = net.config().input;
    let mut xs: Vec<Vec<f64>> =
        seq.chunks_exact(input).map(|s| s.iter().map(|&v| v as f64).collect()).collect();
    for l in 0..net.config().layers {
        xs = layer(net, l, &xs);
    }
    let last = xs.last().expect("non-empty sequence");
    let w = net.tensor("head.weight").expect("head");
    net.tensor("head.bias").expect("head")[0] + w.iter().zip(last).map(|(a, b)| a * b).sum::<f64>()
}

/// The objective on a batch: mean class-weighted BCE plus `λ Σ W²` over weight matrices.
pub fn loss(net: &Network<f64>, seqs: &[&[f32]], labels: &[bool], obj: &Objective) -> f64 {
    let data: f64 = seqs
        .iter()
        .zip(labels)
        .map(|(s, &y)| obj.weight(y) * bce_with_logits(logit(net, s), y))
        .sum();
    let l2: f64 = net
        .tensors()
        .iter()
        .filter(|t| t.is_weight)
        .flat_map(|t| &net.params()[t.range.clone()])
        .map(|w| w * w)
        .sum();
    data / seqs.len() as f64 + obj.l2 as f64 * l2
}
