//! The floating-point element type of the networks (`f32` for speed, `f64` for gradient checks)
//! and, crate-private, the three matrix products the cells need, over `matrixmultiply` (f32 on
//! AVX-512 CPUs: `gemm_avx512`, the same bits).
//!
//! Owns: the [`Scalar`] trait (sealed), activation functions, safe row-major GEMM wrappers,
//! and `Products`, which tells a forward pass to use them or dot products alone.
//! Does not own: any layer logic. Large products are split into two fixed row blocks, run on
//! one or two threads as the caller's thread count says; the split never depends on the thread
//! count, so results are bit-identical with 1 or 2 threads.

use std::fmt::Debug;
use std::ops::Range;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use sealed::Sealed;

mod sealed {
    /// The crate-private part of [`Scalar`](super::Scalar): unnameable outside the crate, so
    /// neither implementable nor callable there.
    pub trait Sealed: Sized {
        /// C (m×n, row stride `rsc`, column stride `csc`) = A·B + beta·C, with general strides.
        ///
        /// Callers go through `gemm_nt`, `gemm_nn` and `gemm_tn`, which check bounds.
        #[allow(clippy::too_many_arguments)]
        fn gemm_raw(
            m: usize,
            k: usize,
            n: usize,
            a: &[Self],
            sa: (usize, usize),
            b: &[Self],
            sb: (usize, usize),
            beta: Self,
            c: &mut [Self],
            sc: (usize, usize),
        );

        /// C (m×n) = A (m×k) · B (n×k)ᵀ + beta·C by dot products, for the
        /// few rows of A where packing for a GEMM costs more than the
        /// arithmetic (`crate::few_rows`).
        fn few_rows(
            m: usize,
            n: usize,
            k: usize,
            a: &[Self],
            b: &[Self],
            beta: Self,
            c: &mut [Self],
        );
    }
}

/// A float the networks compute in: `f32` (training, inference) or `f64` (gradient checks).
///
/// Sealed: implemented for `f32` and `f64` only.
pub trait Scalar:
    sealed::Sealed
    + Copy
    + Default
    + Debug
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// Zero.
    const ZERO: Self;
    /// One.
    const ONE: Self;
    /// Conversion from `f64` (rounding for `f32`).
    fn from_f64(x: f64) -> Self;
    /// Conversion to `f64` (exact).
    fn to_f64(self) -> f64;
    /// Conversion from `f32` (exact).
    fn from_f32(x: f32) -> Self;
    /// Conversion to `f32` (rounding for `f64`).
    fn to_f32(self) -> f32;
    /// e^x.
    fn exp(self) -> Self;
    /// ln(x).
    fn ln(self) -> Self;
    /// Hyperbolic tangent (f32: the vectorisable approximation of `activation`).
    fn tanh(self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Zero if the value is subnormal, else the value: subnormal operands slow
    /// every product that meets them some 20-fold on x86.
    fn flush_subnormal(self) -> Self;
    /// Logistic sigmoid 1 / (1 + e^-x) (f32: the approximation of `activation`).
    fn sigmoid(self) -> Self;
}

/// Checks that a strided matrix view with `r` rows and `c` columns fits in `len` elements.
#[inline]
#[track_caller]
pub(crate) fn check_view(len: usize, r: usize, c: usize, (rs, cs): (usize, usize)) {
    if r > 0 && c > 0 {
        assert!((r - 1) * rs + (c - 1) * cs < len, "matrix view {r}x{c} exceeds slice of {len}");
    }
}

macro_rules! impl_scalar {
    ($t:ty, $gemm:path, $wide:expr, $tanh:path, $sigmoid:path, $few:path) => {
        impl Scalar for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline]
            fn from_f64(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn from_f32(x: f32) -> Self {
                x as $t
            }
            #[inline]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline]
            fn exp(self) -> Self {
                <$t>::exp(self)
            }
            #[inline]
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            #[inline(always)]
            fn tanh(self) -> Self {
                $tanh(self)
            }
            #[inline(always)]
            fn sigmoid(self) -> Self {
                $sigmoid(self)
            }
            #[inline]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline]
            fn flush_subnormal(self) -> Self {
                if self.is_subnormal() {
                    0.0
                } else {
                    self
                }
            }
        }

        impl Sealed for $t {
            fn few_rows(
                m: usize,
                n: usize,
                k: usize,
                a: &[Self],
                b: &[Self],
                beta: Self,
                c: &mut [Self],
            ) {
                $few(m, n, k, a, b, beta, c)
            }

            #[track_caller]
            fn gemm_raw(
                m: usize,
                k: usize,
                n: usize,
                a: &[Self],
                sa: (usize, usize),
                b: &[Self],
                sb: (usize, usize),
                beta: Self,
                c: &mut [Self],
                sc: (usize, usize),
            ) {
                check_view(a.len(), m, k, sa);
                check_view(b.len(), k, n, sb);
                check_view(c.len(), m, n, sc);
                if m == 0 || n == 0 {
                    return;
                }
                if k == 0 {
                    // An empty sum: C = beta·C, with beta = 0 overwriting (even NaN).
                    for i in 0..m {
                        for j in 0..n {
                            let e = &mut c[i * sc.0 + j * sc.1];
                            *e = if beta == 0.0 { 0.0 } else { beta * *e };
                        }
                    }
                    return;
                }
                if $wide(m, k, n, a, sa, b, sb, beta, &mut *c, sc) {
                    return;
                }
                let strides = |s: (usize, usize)| (s.0 as isize, s.1 as isize);
                let ((rsa, csa), (rsb, csb), (rsc, csc)) = (strides(sa), strides(sb), strides(sc));
                // SAFETY: check_view proved every index (i*rs + j*cs) of the three views lies
                // inside its slice; `c` is borrowed mutably, so it aliases neither `a` nor `b`.
                unsafe {
                    $gemm(
                        m,
                        k,
                        n,
                        1.0,
                        a.as_ptr(),
                        rsa,
                        csa,
                        b.as_ptr(),
                        rsb,
                        csb,
                        beta,
                        c.as_mut_ptr(),
                        rsc,
                        csc,
                    );
                }
            }
        }
    };
}

fn sigmoid_f64(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

impl_scalar!(
    f32,
    matrixmultiply::sgemm,
    crate::gemm_avx512::gemm_if_available,
    crate::activation::tanh_f32,
    crate::activation::sigmoid_f32,
    crate::few_rows::f32
);
// f64 has no kernel of its own: matrixmultiply computes all its products.
impl_scalar!(
    f64,
    matrixmultiply::dgemm,
    |_, _, _, _, _, _, _, _, _, _| false,
    f64::tanh,
    sigmoid_f64,
    crate::few_rows::generic
);

/// Products with at least this many multiply-adds are split in two row blocks.
const SPLIT_WORK: usize = 1 << 24;

/// The thread count a caller asked for, made concrete: 0 means `min(2, available cores)` (the
/// workload is two large products per layer, so a third thread would have little to do); any
/// other value is kept. Results never depend on it: the split of a product into row blocks
/// depends only on its shape, and the threads only choose who computes a block.
pub(crate) fn resolve_threads(threads: usize) -> usize {
    match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get().min(2)),
        n => n,
    }
}

/// Computes the rows of C (`m × n`, contiguous) with `work(rows, c_rows)`, as two fixed row
/// blocks when the product is large (the split point depends on `m` only, a multiple of 8),
/// the second on a scoped thread if `threads > 1` (0 counts as 1 here: resolve it first).
fn by_rows<T: Scalar>(
    m: usize,
    n: usize,
    k: usize,
    c: &mut [T],
    threads: usize,
    work: impl Fn(Range<usize>, &mut [T]) + Sync,
) {
    if m * n * k < SPLIT_WORK || m < 16 {
        return work(0..m, &mut c[..m * n]);
    }
    let s = m.div_ceil(2).next_multiple_of(8);
    let (c0, c1) = c[..m * n].split_at_mut(s * n);
    if threads > 1 {
        std::thread::scope(|scope| {
            scope.spawn(|| work(s..m, c1));
            work(0..s, c0);
        });
    } else {
        work(0..s, c0);
        work(s..m, c1);
    }
}

/// Products with at most this many rows of A skip the GEMM library: its
/// packing and register tiles cost some 20x the arithmetic at one row (the
/// steps of a batch's last few sequences). The choice depends on the shape
/// only, so results stay the same whatever the thread count.
const FEW_ROWS: usize = 4;

/// C[m×n] = A[m×k] · B[n×k]ᵀ + beta·C, all row-major and contiguous, on up to `threads`
/// threads (resolved, see [`resolve_threads`]); `bt` is B transposed (`k × n`, see
/// [`transpose`]), which the GEMM kernels read by rows.
#[track_caller]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gemm_nt<T: Scalar>(
    m: usize,
    n: usize,
    k: usize,
    a: &[T],
    b: &[T],
    bt: &[T],
    beta: T,
    c: &mut [T],
    threads: usize,
) {
    if m <= FEW_ROWS {
        return T::few_rows(m, n, k, &a[..m * k], &b[..n * k], beta, &mut c[..m * n]);
    }
    gemm_nn(m, n, k, a, bt, beta, c, threads)
}

/// `dst` (resized to `cols × rows`) = `src` (`rows × cols`, row-major) transposed.
pub(crate) fn transpose<T: Scalar>(rows: usize, cols: usize, src: &[T], dst: &mut Vec<T>) {
    dst.resize(rows * cols, T::ZERO);
    // Row by row of `dst`: its writes run on, and the column of `src` it reads is the
    // neighbour of the last one, so in cache for the next 15.
    for (j, out) in dst.chunks_exact_mut(rows).enumerate() {
        for (o, row) in out.iter_mut().zip(src.chunks_exact(cols)) {
            *o = row[j];
        }
    }
}

/// How a forward pass computes its `A · Bᵀ` products.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Products {
    /// A batch, for training and [`predict`](crate::Network::predict): [`gemm_nt`] on up to
    /// this many threads (resolved), which takes the weights transposed.
    Batched(usize),
    /// One sequence ([`predict_one`](crate::Network::predict_one)): every product by dot
    /// products (`crate::few_rows`), whatever its rows, on the calling thread. Its length
    /// makes the rows of the input product, too few to repay the GEMM library's packing of
    /// the weights, and its sums are the same bits on every CPU.
    Dots,
}

impl Products {
    /// Whether [`Products::nt`] reads B transposed (`bt`).
    pub(crate) fn transposed(self) -> bool {
        matches!(self, Products::Batched(_))
    }

    /// C[m×n] = A[m×k] · B[n×k]ᵀ + beta·C, all row-major and contiguous; `bt` is B transposed
    /// if [`Products::transposed`], else unread.
    #[track_caller]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn nt<T: Scalar>(
        self,
        m: usize,
        n: usize,
        k: usize,
        a: &[T],
        b: &[T],
        bt: &[T],
        beta: T,
        c: &mut [T],
    ) {
        match self {
            Products::Batched(threads) => gemm_nt(m, n, k, a, b, bt, beta, c, threads),
            Products::Dots => T::few_rows(m, n, k, &a[..m * k], &b[..n * k], beta, &mut c[..m * n]),
        }
    }
}

/// C[m×n] = A[m×k] · B[k×n] + beta·C, all row-major and contiguous, on up to `threads` threads.
#[track_caller]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gemm_nn<T: Scalar>(
    m: usize,
    n: usize,
    k: usize,
    a: &[T],
    b: &[T],
    beta: T,
    c: &mut [T],
    threads: usize,
) {
    by_rows(m, n, k, c, threads, |r, c| {
        T::gemm_raw(r.len(), k, n, &a[r.start * k..], (k, 1), b, (n, 1), beta, c, (n, 1));
    });
}

/// C[m×n] = A[k×m]ᵀ · B[k×n] + beta·C, all row-major and contiguous, on up to `threads` threads.
#[track_caller]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gemm_tn<T: Scalar>(
    m: usize,
    n: usize,
    k: usize,
    a: &[T],
    b: &[T],
    beta: T,
    c: &mut [T],
    threads: usize,
) {
    by_rows(m, n, k, c, threads, |r, c| {
        T::gemm_raw(r.len(), k, n, &a[r.start..], (1, m), b, (n, 1), beta, c, (n, 1));
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naive(
        m: usize,
        n: usize,
        k: usize,
        a: impl Fn(usize, usize) -> f64,
        b: impl Fn(usize, usize) -> f64,
    ) -> Vec<f64> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                c[i * n + j] = (0..k).map(|p| a(i, p) * b(p, j)).sum();
            }
        }
        c
    }

    #[test]
    fn the_three_products_match_naive_loops() {
        let (m, n, k) = (3, 4, 5);
        let a: Vec<f64> = (0..m * k).map(|i| i as f64 * 0.5 - 3.0).collect();
        let bt: Vec<f64> = (0..n * k).map(|i| (i as f64).sin()).collect();
        let mut c = vec![1.0; m * n];
        let close = |x: &[f64], y: &[f64]| x.iter().zip(y).all(|(a, b)| (a - b).abs() < 1e-12);
        let mut b_t = Vec::new();
        transpose(n, k, &bt, &mut b_t);
        gemm_nt(m, n, k, &a, &bt, &b_t, 0.0, &mut c, 1);
        assert!(close(&c, &naive(m, n, k, |i, p| a[i * k + p], |p, j| bt[j * k + p])));
        let b: Vec<f64> = (0..k * n).map(|i| (i as f64).cos()).collect();
        gemm_nn(m, n, k, &a, &b, 0.0, &mut c, 1);
        assert!(close(&c, &naive(m, n, k, |i, p| a[i * k + p], |p, j| b[p * n + j])));
        let at: Vec<f64> = (0..k * m).map(|i| i as f64 - 4.0).collect();
        let before = c.clone();
        gemm_tn(m, n, k, &at, &b, 1.0, &mut c, 1);
        let want = naive(m, n, k, |i, p| at[p * m + i], |p, j| b[p * n + j]);
        for ((x, w), b0) in c.iter().zip(&want).zip(&before) {
            assert!((x - w - b0).abs() < 1e-12);
        }
    }

    #[test]
    fn split_products_are_the_same_with_one_or_two_threads() {
        let (m, n, k) = (300, 300, 200); // above SPLIT_WORK, so split in two row blocks
        let a: Vec<f32> = (0..m * k).map(|i| ((i * 7919) % 1000) as f32 / 999.0 - 0.5).collect();
        let b: Vec<f32> = (0..n * k).map(|i| ((i * 104_729) % 997) as f32 / 996.0 - 0.5).collect();
        let mut bt = Vec::new();
        transpose(n, k, &b, &mut bt);
        let run = |threads| {
            let mut c = vec![0.0f32; m * n];
            gemm_nt(m, n, k, &a, &b, &bt, 0.0, &mut c, threads);
            let mut d = vec![0.0f32; m * k];
            gemm_nn(m, k, n, &c, &b, 0.0, &mut d, threads);
            let mut e = vec![0.0f32; n * k];
            gemm_tn(n, k, m, &c, &a, 0.0, &mut e, threads);
            (c, d, e)
        };
        let (one, two) = (run(1), run(2));
        assert!(one == two, "thread count changed a product");
        let want = naive(m, n, k, |i, p| a[i * k + p] as f64, |p, j| b[j * k + p] as f64);
        let gap = one.0.iter().zip(&want).map(|(x, w)| (*x as f64 - w).abs()).fold(0.0, f64::max);
        assert!(gap < 1e-4, "gap {gap:e}");
    }
}
