//! The floating-point element type of the networks (`f32` for speed, `f64` for gradient checks)
//! and the three matrix products the cells need, over `matrixmultiply`.
//!
//! Owns: the [`Scalar`] trait (sealed), activation functions, safe row-major GEMM wrappers.
//! Does not own: any layer logic. Products are single-threaded, so results are bit-identical
//! from run to run whatever the machine's thread count.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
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
    /// Logistic sigmoid 1 / (1 + e^-x) (f32: the approximation of `activation`).
    fn sigmoid(self) -> Self;
    /// C (m×n, row stride `rsc`, column stride `csc`) = A·B + beta·C, with general strides.
    ///
    /// Callers go through [`gemm_nt`], [`gemm_nn`] and [`gemm_tn`], which check bounds.
    #[allow(clippy::too_many_arguments)]
    #[doc(hidden)]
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
}

/// Checks that a strided matrix view with `r` rows and `c` columns fits in `len` elements.
#[inline]
#[track_caller]
fn check_view(len: usize, r: usize, c: usize, (rs, cs): (usize, usize)) {
    if r > 0 && c > 0 {
        assert!((r - 1) * rs + (c - 1) * cs < len, "matrix view {r}x{c} exceeds slice of {len}");
    }
}

macro_rules! impl_scalar {
    ($t:ty, $gemm:path, $tanh:path, $sigmoid:path) => {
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
    crate::activation::tanh_f32,
    crate::activation::sigmoid_f32
);
impl_scalar!(f64, matrixmultiply::dgemm, f64::tanh, sigmoid_f64);

/// C[m×n] = A[m×k] · B[n×k]ᵀ + beta·C, all row-major and contiguous.
#[inline]
#[track_caller]
pub fn gemm_nt<T: Scalar>(m: usize, n: usize, k: usize, a: &[T], b: &[T], beta: T, c: &mut [T]) {
    T::gemm_raw(m, k, n, a, (k, 1), b, (1, k), beta, c, (n, 1));
}

/// C[m×n] = A[m×k] · B[k×n] + beta·C, all row-major and contiguous.
#[inline]
#[track_caller]
pub fn gemm_nn<T: Scalar>(m: usize, n: usize, k: usize, a: &[T], b: &[T], beta: T, c: &mut [T]) {
    T::gemm_raw(m, k, n, a, (k, 1), b, (n, 1), beta, c, (n, 1));
}

/// C[m×n] = A[k×m]ᵀ · B[k×n] + beta·C, all row-major and contiguous.
#[inline]
#[track_caller]
pub fn gemm_tn<T: Scalar>(m: usize, n: usize, k: usize, a: &[T], b: &[T], beta: T, c: &mut [T]) {
    T::gemm_raw(m, k, n, a, (1, m), b, (n, 1), beta, c, (n, 1));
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
        gemm_nt(m, n, k, &a, &bt, 0.0, &mut c);
        assert!(close(&c, &naive(m, n, k, |i, p| a[i * k + p], |p, j| bt[j * k + p])));
        let b: Vec<f64> = (0..k * n).map(|i| (i as f64).cos()).collect();
        gemm_nn(m, n, k, &a, &b, 0.0, &mut c);
        assert!(close(&c, &naive(m, n, k, |i, p| a[i * k + p], |p, j| b[p * n + j])));
        let at: Vec<f64> = (0..k * m).map(|i| i as f64 - 4.0).collect();
        let before = c.clone();
        gemm_tn(m, n, k, &at, &b, 1.0, &mut c);
        let want = naive(m, n, k, |i, p| at[p * m + i], |p, j| b[p * n + j]);
        for ((x, w), b0) in c.iter().zip(&want).zip(&before) {
            assert!((x - w - b0).abs() < 1e-12);
        }
    }
}
