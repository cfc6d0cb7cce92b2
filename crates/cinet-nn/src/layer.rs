//! One recurrent layer over a packed batch: the forward time loop and backpropagation through
//! time.
//!
//! Owns: [`LayerTape`] (every buffer one layer needs, reused from batch to batch, so the time
//! loop never allocates), [`forward`] and [`backward`]. The input projection is one product over
//! all rows of all steps; each step does one `n × H · H × G·H` recurrent product; the weight
//! gradients are one product each after the loop. Does not own: the gate equations (`cell`).

use crate::batch::Packing;
use crate::cell::{gru, lstm, rnn, CellKind};
use crate::scalar::{gemm_nn, gemm_tn, transpose, Products, Scalar};

/// Shapes of one layer: cell, hidden size H and input size I.
#[derive(Debug, Clone, Copy)]
pub(crate) struct LayerDims {
    pub kind: CellKind,
    pub hidden: usize,
    pub input: usize,
}

impl LayerDims {
    fn gh(&self) -> usize {
        self.kind.gates() * self.hidden
    }
}

/// One layer's parameters, in PyTorch layout.
pub(crate) struct LayerParams<'a, T> {
    /// `weight_ih` `[G·H, I]`.
    pub w_ih: &'a [T],
    /// `weight_hh` `[G·H, H]`.
    pub w_hh: &'a [T],
    /// `bias_ih` `[G·H]`.
    pub b_ih: &'a [T],
    /// `bias_hh` `[G·H]`.
    pub b_hh: &'a [T],
}

/// One layer's gradients, same layout as [`LayerParams`]; overwritten by [`backward`].
pub(crate) struct LayerGrads<'a, T> {
    pub w_ih: &'a mut [T],
    pub w_hh: &'a mut [T],
    pub b_ih: &'a mut [T],
    pub b_hh: &'a mut [T],
}

/// Buffers of one layer for one batch (`rows` packed rows, at most `batch` per step).
#[derive(Debug, Default, Clone)]
pub(crate) struct LayerTape<T> {
    /// `I × G·H` and `H × G·H`: `weight_ih` and `weight_hh` transposed, for the batched
    /// products (the GEMM kernels read B by rows).
    w_ih_t: Vec<T>,
    w_hh_t: Vec<T>,
    /// `rows × G·H`: input projections, `b_ih` included.
    xp: Vec<T>,
    /// `batch × G·H`: the recurrent projection of the current step (scratch).
    hp: Vec<T>,
    /// `rows × G·H`: activated gates (GRU, LSTM).
    act: Vec<T>,
    /// `rows × H`: GRU `W_hn h + b_hn`.
    hn: Vec<T>,
    /// `rows × H`: LSTM cell state and its tanh.
    c: Vec<T>,
    tc: Vec<T>,
    /// `rows × H`: the layer's output.
    pub h: Vec<T>,
    /// `rows × H`: each row's previous output (zeros at step 0), gathered for one `dW_hh` product.
    hprev: Vec<T>,
    /// `rows × H`: gradient of the loss with respect to `h`, filled by the caller before
    /// [`backward`] (and by the recurrence during it).
    pub dh: Vec<T>,
    /// `rows × H`: LSTM cell-state gradient flowing back in time.
    dc: Vec<T>,
    /// `rows × G·H`: pre-activation gradients, input path (and recurrent path but for GRU).
    dgx: Vec<T>,
    /// `rows × G·H`: GRU recurrent-path pre-activation gradients.
    dgh: Vec<T>,
}

impl<T: Scalar> LayerTape<T> {
    /// Sizes every buffer for `pk` (contents unspecified; the loops overwrite what they read).
    pub fn resize(&mut self, d: LayerDims, pk: &Packing, train: bool) {
        let (rows, h, gh) = (pk.rows(), d.hidden, d.gh());
        let size = |v: &mut Vec<T>, n: usize| v.resize(n, T::ZERO);
        size(&mut self.xp, rows * gh);
        size(&mut self.hp, pk.batch() * gh);
        size(&mut self.h, rows * h);
        size(&mut self.hprev, rows * h);
        let gated = d.kind != CellKind::Rnn;
        size(&mut self.act, if gated { rows * gh } else { 0 });
        size(&mut self.hn, if d.kind == CellKind::Gru { rows * h } else { 0 });
        let lstm = d.kind == CellKind::Lstm;
        size(&mut self.c, if lstm { rows * h } else { 0 });
        size(&mut self.tc, if lstm { rows * h } else { 0 });
        let r = if train { rows } else { 0 };
        size(&mut self.dh, r * h);
        size(&mut self.dc, if lstm { r * h } else { 0 });
        size(&mut self.dgx, r * gh);
        size(&mut self.dgh, if d.kind == CellKind::Gru { r * gh } else { 0 });
    }
}

/// Adds `bias` to every row of the row-major matrix `m`.
fn add_bias<T: Scalar>(m: &mut [T], bias: &[T]) {
    for row in m.chunks_exact_mut(bias.len()) {
        for (x, &b) in row.iter_mut().zip(bias) {
            *x += b;
        }
    }
}

/// Column sums of the row-major matrix `m` into `out` (overwritten).
fn col_sums<T: Scalar>(m: &[T], out: &mut [T]) {
    out.fill(T::ZERO);
    for row in m.chunks_exact(out.len()) {
        for (o, &x) in out.iter_mut().zip(row) {
            *o += x;
        }
    }
}

/// Runs the layer over the packed input `x` (`rows × I`), leaving outputs in `tp.h`; `prod`
/// says how the products are computed.
pub(crate) fn forward<T: Scalar>(
    d: LayerDims,
    p: &LayerParams<T>,
    x: &[T],
    pk: &Packing,
    tp: &mut LayerTape<T>,
    prod: Products,
) {
    let (hd, gh, rows) = (d.hidden, d.gh(), pk.rows());
    if prod.transposed() {
        transpose(gh, d.input, p.w_ih, &mut tp.w_ih_t);
        transpose(gh, hd, p.w_hh, &mut tp.w_hh_t);
    }
    let (x, xp) = (&x[..rows * d.input], &mut tp.xp[..rows * gh]);
    prod.nt(rows, gh, d.input, x, p.w_ih, &tp.w_ih_t, T::ZERO, xp);
    add_bias(&mut tp.xp[..rows * gh], p.b_ih);
    for t in 0..pk.steps() {
        let (off, n) = (pk.offsets[t], pk.sizes[t]);
        let (cur, cur_g) = (off * hd..(off + n) * hd, off * gh..(off + n) * gh);
        let hp = &mut tp.hp[..n * gh];
        let prev = if t == 0 { 0 } else { pk.offsets[t - 1] * hd };
        if t == 0 {
            tp.hprev[cur.clone()].fill(T::ZERO);
            hp.fill(T::ZERO);
        } else {
            tp.hprev[cur.clone()].copy_from_slice(&tp.h[prev..prev + n * hd]);
            prod.nt(n, gh, hd, &tp.hprev[cur.clone()], p.w_hh, &tp.w_hh_t, T::ZERO, hp);
        }
        let (xp, hprev) = (&tp.xp[cur_g.clone()], &tp.hprev[cur.clone()]);
        match d.kind {
            CellKind::Rnn => rnn::forward_rows(hd, xp, hp, p.b_hh, &mut tp.h[cur]),
            CellKind::Gru => {
                let (act, hn) = (&mut tp.act[cur_g], &mut tp.hn[cur.clone()]);
                gru::forward_rows(hd, xp, hp, p.b_hh, hprev, act, hn, &mut tp.h[cur]);
            }
            CellKind::Lstm => {
                let (c_lo, c_hi) = tp.c.split_at_mut(off * hd);
                let cprev = if t == 0 { hprev } else { &c_lo[prev..prev + n * hd] };
                let (c, act) = (&mut c_hi[..n * hd], &mut tp.act[cur_g]);
                let (tc, h) = (&mut tp.tc[cur.clone()], &mut tp.h[cur]);
                lstm::forward_rows(hd, xp, hp, p.b_hh, cprev, act, c, tc, h);
            }
        }
    }
}

/// Backpropagates `tp.dh` through the layer after [`forward`] on the same `x`, `pk`.
/// Writes the weight gradients into `g` and, if asked, the input gradient `dx` (`rows × I`).
/// The large products use up to `threads` threads (resolved).
#[allow(clippy::too_many_arguments)]
pub(crate) fn backward<T: Scalar>(
    d: LayerDims,
    p: &LayerParams<T>,
    x: &[T],
    pk: &Packing,
    tp: &mut LayerTape<T>,
    g: LayerGrads<T>,
    dx: Option<&mut [T]>,
    threads: usize,
) {
    let (hd, gh, rows) = (d.hidden, d.gh(), pk.rows());
    if d.kind == CellKind::Lstm {
        tp.dc[..rows * hd].fill(T::ZERO);
    }
    for t in (0..pk.steps()).rev() {
        backward_step(d, p, pk, tp, t, threads);
    }
    let dgx = &tp.dgx[..rows * gh];
    let dgh = if d.kind == CellKind::Gru { &tp.dgh[..rows * gh] } else { dgx };
    let x = &x[..rows * d.input];
    gemm_tn(gh, d.input, rows, dgx, x, T::ZERO, g.w_ih, threads);
    col_sums(dgx, g.b_ih);
    let n0 = pk.sizes[0];
    let (dgh1, hprev1) = (&dgh[n0 * gh..], &tp.hprev[n0 * hd..rows * hd]);
    gemm_tn(gh, hd, rows - n0, dgh1, hprev1, T::ZERO, g.w_hh, threads);
    col_sums(dgh, g.b_hh);
    if let Some(dx) = dx {
        gemm_nn(rows, d.input, gh, dgx, p.w_ih, T::ZERO, &mut dx[..rows * d.input], threads);
    }
}

/// One step of BPTT: pre-activation gradients of step `t`, then the recurrent contribution
/// to the previous step's `dh` (and `dc`).
fn backward_step<T: Scalar>(
    d: LayerDims,
    p: &LayerParams<T>,
    pk: &Packing,
    tp: &mut LayerTape<T>,
    t: usize,
    threads: usize,
) {
    let (hd, gh) = (d.hidden, d.gh());
    let (off, n) = (pk.offsets[t], pk.sizes[t]);
    let (cur, cur_g) = (off * hd..(off + n) * hd, off * gh..(off + n) * gh);
    let prev = if t == 0 { 0 } else { pk.offsets[t - 1] * hd };
    let (dh_lo, dh_hi) = tp.dh.split_at_mut(off * hd);
    let dh = &dh_hi[..n * hd];
    let mut dh_prev = (t > 0).then(|| &mut dh_lo[prev..prev + n * hd]);
    let dgx = &mut tp.dgx[cur_g.clone()];
    match d.kind {
        CellKind::Rnn => rnn::backward_rows(&tp.h[cur], dh, dgx),
        CellKind::Gru => {
            let (act, hn, hprev) = (&tp.act[cur_g.clone()], &tp.hn[cur.clone()], &tp.hprev[cur]);
            let dgh = &mut tp.dgh[cur_g.clone()];
            gru::backward_rows(hd, act, hn, hprev, dh, dgx, dgh, dh_prev.as_deref_mut());
        }
        CellKind::Lstm => {
            let cprev = if t == 0 { &tp.hprev[cur.clone()] } else { &tp.c[prev..prev + n * hd] };
            let (dc_lo, dc_hi) = tp.dc.split_at_mut(off * hd);
            let dc_prev = (t > 0).then(|| &mut dc_lo[prev..prev + n * hd]);
            let (act, tc) = (&tp.act[cur_g.clone()], &tp.tc[cur]);
            lstm::backward_rows(hd, act, cprev, tc, dh, &dc_hi[..n * hd], dgx, dc_prev);
        }
    }
    if let Some(dhp) = dh_prev {
        let dgh = if d.kind == CellKind::Gru { &tp.dgh[cur_g] } else { &tp.dgx[cur_g] };
        gemm_nn(n, hd, gh, dgh, p.w_hh, T::ONE, dhp, threads);
    }
}
