//! The stacked recurrent classifier: 1 to 3 layers of one cell kind and a linear + sigmoid head.
//!
//! Owns: [`NetworkConfig`], [`Network`] (configuration plus one flat parameter vector in
//! PyTorch tensor order), prediction, and the loss gradient of a batch. Does not own: the
//! training loop (`train`), the optimiser (`optim`) or the file format (`weights`).

use std::ops::Range;

use crate::batch::{pack, Packing};
use crate::cell::CellKind;
use crate::error::{Error, Result};
use crate::layer::{self, LayerDims, LayerGrads, LayerParams, LayerTape};
use crate::linear;
use crate::loss::{batch_loss, sigmoid, Objective};
use crate::rng::SplitMix64;
use crate::scalar::{resolve_threads, Products, Scalar};

/// Shape of a network. The default is the paper's: one LSTM layer of 50 units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NetworkConfig {
    /// The recurrent cell.
    pub cell: CellKind,
    /// Stacked layers, 1 to 3.
    pub layers: usize,
    /// Hidden units per layer.
    pub hidden: usize,
    /// Input dimension (values per step).
    pub input: usize,
}

impl Default for NetworkConfig {
    fn default() -> Self {
        Self { cell: CellKind::Lstm, layers: 1, hidden: 50, input: 1000 }
    }
}

impl NetworkConfig {
    /// Refuses layers outside 1..=3 and zero sizes.
    pub fn check(&self) -> Result<()> {
        let bad = |field, value: usize, expected| {
            Err(Error::InvalidConfig { field, value: value.to_string(), expected })
        };
        if !(1..=3).contains(&self.layers) {
            return bad("layers", self.layers, "1..=3");
        }
        if self.hidden == 0 {
            return bad("hidden", 0, "at least 1");
        }
        if self.input == 0 {
            return bad("input", 0, "at least 1");
        }
        Ok(())
    }

    /// The tensors of this shape, in parameter order: per layer `weight_ih_l{k}` `[G·H, I]`,
    /// `weight_hh_l{k}` `[G·H, H]`, `bias_ih_l{k}`, `bias_hh_l{k}` `[G·H]`, then `head.weight`
    /// `[1, H]` and `head.bias` `[1]`; exactly `torch.nn.{RNN,GRU,LSTM}` + `torch.nn.Linear`.
    pub fn tensors(&self) -> Vec<TensorSpec> {
        let (gh, h) = (self.cell.gates() * self.hidden, self.hidden);
        let mut out = Vec::new();
        let mut push = |name: String, shape: Vec<usize>, is_weight| {
            let start = out.last().map_or(0, |t: &TensorSpec| t.range.end);
            let range = start..start + shape.iter().product::<usize>();
            out.push(TensorSpec { name, shape, range, is_weight });
        };
        for l in 0..self.layers {
            let input = if l == 0 { self.input } else { h };
            push(format!("weight_ih_l{l}"), vec![gh, input], true);
            push(format!("weight_hh_l{l}"), vec![gh, h], true);
            push(format!("bias_ih_l{l}"), vec![gh], false);
            push(format!("bias_hh_l{l}"), vec![gh], false);
        }
        push("head.weight".into(), vec![1, h], true);
        push("head.bias".into(), vec![1], false);
        out
    }

    fn dims(&self, l: usize) -> LayerDims {
        let input = if l == 0 { self.input } else { self.hidden };
        LayerDims { kind: self.cell, hidden: self.hidden, input }
    }
}

/// One named tensor of a network's flat parameter vector.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TensorSpec {
    /// PyTorch name, e.g. `weight_hh_l1`.
    pub name: String,
    /// Row-major shape.
    pub shape: Vec<usize>,
    /// Position in [`Network::params`].
    pub range: Range<usize>,
    /// A weight matrix (L2-penalised) rather than a bias.
    pub is_weight: bool,
}

/// A recurrent sequence classifier: `P(y = 1 | x_1..x_len) = σ(head(h_top[len - 1]))`.
///
/// `T` is `f32` for real use; `f64` exists for gradient checks. Sequences are `&[f32]` of
/// `len × input` values (steps concatenated); a batch may mix lengths.
///
/// Batch methods take a thread count: 0 means `min(2, available cores)`, 1 the calling
/// thread only, 2 or more two threads. Training cuts a batch of [`SPLIT_BATCH`] or more in two
/// halves, one a thread; otherwise large matrix products are split in two row blocks. Either
/// cut depends on the shapes alone, so results are bit-identical whatever the count.
///
/// ```
/// use cinet_nn::{CellKind, Network, NetworkConfig};
/// let cfg = NetworkConfig { cell: CellKind::Gru, layers: 2, hidden: 8, input: 3 };
/// let net: Network = Network::new(cfg, 42).unwrap();
/// let p = net.predict_one(&[0.1, 0.2, 0.3, 0.0, 1.0, 0.5]).unwrap(); // two steps
/// assert!(p > 0.0 && p < 1.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Network<T: Scalar = f32> {
    config: NetworkConfig,
    tensors: Vec<TensorSpec>,
    params: Vec<T>,
}

/// Every buffer of one batch, reused across batches.
#[derive(Debug, Default)]
pub(crate) struct Tape<T> {
    pk: Packing,
    x: Vec<T>,
    layers: Vec<LayerTape<T>>,
    logits: Vec<T>,
    dlogits: Vec<T>,
    /// The second half of a batch split in two ([`SPLIT_BATCH`]): its tape
    /// and its gradient.
    twin: Option<Box<(Tape<T>, Vec<T>)>>,
}

/// Batches of at least this many sequences are cut in two halves for
/// training, each with its own forward and backward pass and the second
/// half's gradient added to the first's: the halves run on two threads when
/// there are two, one after the other when not, so the result depends on
/// the batch alone. On two threads this shares all of the work; split
/// products alone left the recurrent steps to one thread (LSTM-3 on
/// `performance.md`'s workload ran 1.31x its one-thread rate).
pub const SPLIT_BATCH: usize = 32;

impl<T: Scalar> Network<T> {
    /// A network with PyTorch's default initialisation, every parameter uniform in
    /// `[-1/√H, 1/√H)`, drawn from `seed` (the same values in f32 and f64, up to rounding).
    pub fn new(config: NetworkConfig, seed: u64) -> Result<Self> {
        config.check()?;
        let tensors = config.tensors();
        let mut rng = SplitMix64::new(seed);
        let bound = 1.0 / (config.hidden as f64).sqrt();
        let n = tensors.last().map_or(0, |t| t.range.end);
        let params = (0..n).map(|_| T::from_f64(rng.symmetric(bound))).collect();
        Ok(Self { config, tensors, params })
    }

    /// A network from a flat parameter vector in [`NetworkConfig::tensors`] order.
    ///
    /// # Panics
    /// If `params` has the wrong length.
    #[track_caller]
    pub fn from_params(config: NetworkConfig, mut params: Vec<T>) -> Result<Self> {
        config.check()?;
        let tensors = config.tensors();
        assert_eq!(params.len(), tensors.last().map_or(0, |t| t.range.end), "parameter count");
        // Subnormal weights (from other trainers, or files written before
        // training flushed them) change no output visibly and slow every product.
        params.iter_mut().for_each(|p| *p = p.flush_subnormal());
        Ok(Self { config, tensors, params })
    }

    /// The shape.
    pub fn config(&self) -> &NetworkConfig {
        &self.config
    }

    /// The named tensors, in parameter order.
    pub fn tensors(&self) -> &[TensorSpec] {
        &self.tensors
    }

    /// All parameters, flat, in [`Network::tensors`] order.
    pub fn params(&self) -> &[T] {
        &self.params
    }

    /// All parameters, mutable.
    pub fn params_mut(&mut self) -> &mut [T] {
        &mut self.params
    }

    /// One tensor's values by PyTorch name, row-major.
    pub fn tensor(&self, name: &str) -> Option<&[T]> {
        self.tensors.iter().find(|t| t.name == name).map(|t| &self.params[t.range.clone()])
    }

    /// The same network in another precision.
    pub fn cast<U: Scalar>(&self) -> Network<U> {
        let params = self.params.iter().map(|&x| U::from_f64(x.to_f64())).collect();
        Network { config: self.config, tensors: self.tensors.clone(), params }
    }

    /// The logits `z` (P(y = 1) = σ(z)) for each sequence, in the given order, on up to
    /// `threads` threads (see [`Network`]).
    pub fn logits<S: AsRef<[f32]>>(&self, seqs: &[S], threads: usize) -> Result<Vec<f64>> {
        let mut tape = Tape::default();
        let prod = Products::Batched(resolve_threads(threads));
        self.run(&as_slices(seqs), &mut tape, false, prod)?;
        let mut out = vec![0.0; seqs.len()];
        for (k, &i) in tape.pk.order.iter().enumerate() {
            out[i] = tape.logits[k].to_f64();
        }
        Ok(out)
    }

    /// P(y = 1) for each sequence, in the given order, on up to `threads` threads (see
    /// [`Network`]).
    pub fn predict<S: AsRef<[f32]>>(&self, seqs: &[S], threads: usize) -> Result<Vec<f32>> {
        Ok(self.logits(seqs, threads)?.into_iter().map(|z| sigmoid(z) as f32).collect())
    }

    /// P(y = 1) for one sequence of `len × input` values, on the calling thread (one sequence
    /// is too little work to share).
    ///
    /// Every product is a plain dot product, eight partial sums in a fixed order (the same
    /// bits on every CPU and build), which skips the GEMM library's packing of the weights:
    /// at ten steps of 1,000 inputs that packing was most of the time. So the answer is
    /// [`Network::predict`]'s to rounding, not to the bit (the tests hold it within 1e-6):
    /// `predict` sums batches in the GEMM library's order, which follows the CPU's features.
    /// For sequences of at most four steps `predict` takes the same dot products, and the
    /// two agree to the bit.
    pub fn predict_one(&self, seq: &[f32]) -> Result<f32> {
        let mut tape = Tape::default();
        self.run(&[seq], &mut tape, false, Products::Dots)?;
        Ok(sigmoid(tape.logits[0].to_f64()) as f32)
    }

    /// The objective on a batch and its gradient with respect to [`Network::params`]
    /// (`grad` is overwritten), on up to `threads` threads (see [`Network`]).
    ///
    /// # Panics
    /// If `labels` and `seqs`, or `grad` and the parameters, differ in length.
    #[track_caller]
    pub fn loss_and_grad<S: AsRef<[f32]>>(
        &self,
        seqs: &[S],
        labels: &[bool],
        obj: &Objective,
        grad: &mut [T],
        threads: usize,
    ) -> Result<f64> {
        let (mut tape, seqs) = (Tape::default(), as_slices(seqs));
        self.loss_and_grad_with(&mut tape, &seqs, labels, obj, grad, resolve_threads(threads))
    }

    /// [`Network::loss_and_grad`] reusing the buffers of `tape`, `threads` resolved.
    pub(crate) fn loss_and_grad_with(
        &self,
        tape: &mut Tape<T>,
        seqs: &[&[f32]],
        labels: &[bool],
        obj: &Objective,
        grad: &mut [T],
        threads: usize,
    ) -> Result<f64> {
        assert_eq!(labels.len(), seqs.len(), "one label per sequence");
        assert_eq!(grad.len(), self.params.len(), "gradient length");
        let n = seqs.len();
        let loss = if n < SPLIT_BATCH {
            self.part_loss_and_grad(tape, seqs, labels, obj, grad, n, threads)?
        } else {
            let h = n.div_ceil(2);
            let mut twin = tape.twin.take().unwrap_or_default();
            let (tape_b, grad_b) = &mut *twin;
            grad_b.resize(grad.len(), T::ZERO);
            let (sa, sb) = seqs.split_at(h);
            let (la, lb) = labels.split_at(h);
            let part = |tape: &mut Tape<T>, s: &[&[f32]], l: &[bool], g: &mut [T]| {
                self.part_loss_and_grad(tape, s, l, obj, g, n, 1)
            };
            let (a, b) = if threads > 1 {
                std::thread::scope(|scope| {
                    let b = scope.spawn(|| part(tape_b, sb, lb, grad_b));
                    let a = part(tape, sa, la, grad);
                    (a, b.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                })
            } else {
                (part(tape, sa, la, grad), part(tape_b, sb, lb, grad_b))
            };
            for (g, &gb) in grad.iter_mut().zip(grad_b.iter()) {
                *g += gb;
            }
            tape.twin = Some(twin);
            a? + b?
        };
        Ok(loss + self.add_l2(obj.l2, grad))
    }

    /// The loss over `seqs`, a part of a batch of `total` sequences, and its
    /// gradient (`grad` overwritten), both as shares of the whole batch's
    /// mean; without the L2 term.
    #[allow(clippy::too_many_arguments)]
    fn part_loss_and_grad(
        &self,
        tape: &mut Tape<T>,
        seqs: &[&[f32]],
        labels: &[bool],
        obj: &Objective,
        grad: &mut [T],
        total: usize,
        threads: usize,
    ) -> Result<f64> {
        self.run(seqs, tape, true, Products::Batched(threads))?;
        let Tape { pk, logits, dlogits, .. } = tape;
        let sorted = pk.order.iter().map(|&i| labels[i]);
        let loss = batch_loss(obj, logits, sorted, dlogits, total);
        self.backprop(tape, grad, threads);
        Ok(loss)
    }

    /// Adds `2λW` to the weight gradients and returns `λ Σ W²`.
    fn add_l2(&self, l2: f32, grad: &mut [T]) -> f64 {
        if l2 == 0.0 {
            return 0.0;
        }
        let (l2t, mut sum) = (T::from_f32(l2), 0.0);
        for t in self.tensors.iter().filter(|t| t.is_weight) {
            for (g, &w) in grad[t.range.clone()].iter_mut().zip(&self.params[t.range.clone()]) {
                *g += (l2t + l2t) * w;
                sum += w.to_f64() * w.to_f64();
            }
        }
        l2 as f64 * sum
    }

    fn layer_params(&self, l: usize) -> LayerParams<'_, T> {
        let s = |i: usize| &self.params[self.tensors[4 * l + i].range.clone()];
        LayerParams { w_ih: s(0), w_hh: s(1), b_ih: s(2), b_hh: s(3) }
    }

    fn head(&self) -> (&[T], T) {
        let n = self.tensors.len();
        let w = &self.params[self.tensors[n - 2].range.clone()];
        (w, self.params[self.tensors[n - 1].range.start])
    }

    /// Packs `seqs` and runs every layer and the head, leaving the logits in `tape`; `prod`
    /// says how the products are computed.
    pub(crate) fn run(
        &self,
        seqs: &[&[f32]],
        tape: &mut Tape<T>,
        train: bool,
        prod: Products,
    ) -> Result<()> {
        let cfg = &self.config;
        pack(seqs, cfg.input, &mut tape.pk, &mut tape.x)?;
        tape.layers.resize_with(cfg.layers, LayerTape::default);
        for l in 0..cfg.layers {
            let (lo, hi) = tape.layers.split_at_mut(l);
            let x = if l == 0 { &tape.x } else { &lo[l - 1].h };
            hi[0].resize(cfg.dims(l), &tape.pk, train);
            layer::forward(cfg.dims(l), &self.layer_params(l), x, &tape.pk, &mut hi[0], prod);
        }
        tape.logits.resize(seqs.len(), T::ZERO);
        tape.dlogits.resize(seqs.len(), T::ZERO);
        let (w, b) = self.head();
        let top = &tape.layers[cfg.layers - 1].h;
        linear::forward(w, b, top, &tape.pk, &mut tape.logits);
        Ok(())
    }

    /// Backpropagates `tape.dlogits` after [`Network::run`] with `train`, into `grad`.
    fn backprop(&self, tape: &mut Tape<T>, grad: &mut [T], threads: usize) {
        let cfg = &self.config;
        let n = self.tensors.len();
        let (g_layers, g_head) = grad.split_at_mut(self.tensors[n - 2].range.start);
        let (dw, db) = g_head.split_at_mut(cfg.hidden);
        let top = &mut tape.layers[cfg.layers - 1];
        linear::backward(
            self.head().0,
            &top.h,
            &tape.pk,
            &tape.dlogits,
            &mut top.dh,
            dw,
            &mut db[0],
        );
        let mut rest = g_layers;
        let mut per_layer = Vec::with_capacity(cfg.layers);
        for l in 0..cfg.layers {
            let len = self.tensors[4 * l + 3].range.end - self.tensors[4 * l].range.start;
            let (mine, tail) = rest.split_at_mut(len);
            per_layer.push(mine);
            rest = tail;
        }
        for (l, g) in per_layer.into_iter().enumerate().rev() {
            let (lo, hi) = tape.layers.split_at_mut(l);
            let g = self.split_grads(l, g);
            let (d, p) = (cfg.dims(l), self.layer_params(l));
            match lo.last_mut() {
                None => layer::backward(d, &p, &tape.x, &tape.pk, &mut hi[0], g, None, threads),
                Some(below) => {
                    let dx = Some(&mut below.dh[..]);
                    layer::backward(d, &p, &below.h, &tape.pk, &mut hi[0], g, dx, threads);
                }
            }
        }
    }

    fn split_grads<'a>(&self, l: usize, g: &'a mut [T]) -> LayerGrads<'a, T> {
        let len = |i: usize| self.tensors[4 * l + i].range.len();
        let (w_ih, g) = g.split_at_mut(len(0));
        let (w_hh, g) = g.split_at_mut(len(1));
        let (b_ih, b_hh) = g.split_at_mut(len(2));
        LayerGrads { w_ih, w_hh, b_ih, b_hh }
    }
}

fn as_slices<S: AsRef<[f32]>>(seqs: &[S]) -> Vec<&[f32]> {
    seqs.iter().map(|s| s.as_ref()).collect()
}
