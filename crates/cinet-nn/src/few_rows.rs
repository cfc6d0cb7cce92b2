//! The product C (m×n) = A (m×k) · B (n×k)ᵀ + beta·C by dot products: the
//! few rows of a step's recurrent product (m of at most four), and every
//! product of a one-sequence inference, where the GEMM library's packing of
//! B costs more than the arithmetic (some 20 times at one row; at ten rows,
//! the paper's first layer spent 61% of its time packing `weight_ih`).
//!
//! Owns: the dot products, [`generic`] for any [`Scalar`] and [`f32`], which
//! runs an AVX2 kernel where the CPU has it. Both compute every entry as
//! [`dot8`] does, eight partial sums in a fixed order, a multiply then an add
//! (no fused multiply-add), so every build and every CPU gives the same bits.
//! Does not own: which products are by dot products (`scalar::Products`
//! decides, by shape alone or for one sequence).

use crate::scalar::Scalar;

/// Σ x_i y_i over eight interleaved partial sums, so the adds do not wait on
/// each other and the loop vectorises; a fixed order, so a fixed result.
#[inline]
pub(crate) fn dot8<T: Scalar>(x: &[T], y: &[T]) -> T {
    let mut acc = [T::ZERO; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        let (a, b): (&[T; 8], &[T; 8]) =
            (a.try_into().expect("chunks of 8"), b.try_into().expect("chunks of 8"));
        for l in 0..8 {
            acc[l] += a[l] * b[l];
        }
    }
    for (l, (&a, &b)) in xr.iter().zip(yr).enumerate() {
        acc[l] += a * b;
    }
    reduce(acc)
}

/// The eight partial sums of [`dot8`] added in its tree order.
#[inline(always)]
fn reduce<T: Scalar>(a: [T; 8]) -> T {
    ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
}

/// `c[i n + j] = beta c[i n + j] + dot8(row i of a, row j of b)` (beta 0
/// overwrites, NaN included), for `a` m×k, `b` n×k and `c` m×n.
///
/// # Panics
/// If a slice is shorter than its shape.
pub(crate) fn generic<T: Scalar>(
    m: usize,
    n: usize,
    k: usize,
    a: &[T],
    b: &[T],
    beta: T,
    c: &mut [T],
) {
    for i in 0..m {
        let (ai, ci) = (&a[i * k..(i + 1) * k], &mut c[i * n..(i + 1) * n]);
        for (j, cij) in ci.iter_mut().enumerate() {
            let dot = dot8(ai, &b[j * k..(j + 1) * k]);
            *cij = if beta == T::ZERO { dot } else { beta * *cij + dot };
        }
    }
}

/// [`generic`] for f32, by the AVX2 kernel where the CPU has AVX2; the same bits either way.
pub(crate) fn f32(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], beta: f32, c: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has AVX2 (checked just above).
        return unsafe { f32_avx2(m, n, k, a, b, beta, c) };
    }
    generic(m, n, k, a, b, beta, c)
}

/// [`generic`]'s sums for f32 in 256-bit registers: lane l of a register is
/// partial sum l of [`dot8`] (the tail masked in, a product of zeros adding
/// nothing). A tile of two rows of `a` by four rows of `b` shares each load
/// between the products that use it, and four rows of `b` are the outer
/// loop, so `b` (a weight matrix, 800 KB for the paper's first layer) is
/// read once from memory while the few rows of `a` stay in L1; [`reduce4`]
/// makes dot8's tree.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn f32_avx2(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], beta: f32, c: &mut [f32]) {
    use std::arch::x86_64::*;
    assert!(a.len() >= m * k && b.len() >= n * k && c.len() >= m * n, "slices below their shapes");
    let lanes: [i32; 8] = std::array::from_fn(|l| if l < k % 8 { -1 } else { 0 });
    // SAFETY: `lanes` is 8 readable i32s; loadu has no alignment demand.
    let tail = unsafe { _mm256_loadu_si256(lanes.as_ptr().cast()) };
    let store = |c: &mut [f32], at: usize, dots: __m128| {
        let out = &mut c[at..at + 4];
        // SAFETY (both blocks): `out` is 4 readable and writable f32s.
        let dots = if beta == 0.0 {
            dots
        } else {
            let old = unsafe { _mm_loadu_ps(out.as_ptr()) };
            _mm_add_ps(_mm_mul_ps(_mm_set1_ps(beta), old), dots)
        };
        unsafe { _mm_storeu_ps(out.as_mut_ptr(), dots) };
    };
    let row = |x: &[f32], i: usize| x[i * k..(i + 1) * k].as_ptr();
    // Stores the dots of row `i` of `a` with rows j.. of `b`, four at a time.
    let put = |c: &mut [f32], i: usize, j: usize, acc: &[__m256]| {
        for (q, acc) in acc.chunks_exact(4).enumerate() {
            store(c, i * n + j + 4 * q, reduce4([acc[0], acc[1], acc[2], acc[3]]));
        }
    };
    let mut j = 0;
    if m == 1 {
        // One row (a step's recurrent product): eight rows of `b` a tile, so that
        // eight independent sums hide the latency of the adds.
        while j + 8 <= n {
            let mut bj = [std::ptr::null(); 8];
            for (q, p) in bj.iter_mut().enumerate() {
                *p = row(b, j + q);
            }
            // SAFETY: every pointer starts a row of k f32s inside its slice (asserted above).
            let [acc] = unsafe { tile::<1, 8>([row(a, 0)], bj, k, tail) };
            put(c, 0, j, &acc);
            j += 8;
        }
    }
    while j + 4 <= n {
        let bj = [row(b, j), row(b, j + 1), row(b, j + 2), row(b, j + 3)];
        for i in (0..m / 2 * 2).step_by(2) {
            // SAFETY: as above.
            let [a0, a1] = unsafe { tile::<2, 4>([row(a, i), row(a, i + 1)], bj, k, tail) };
            put(c, i, j, &a0);
            put(c, i + 1, j, &a1);
        }
        if m % 2 == 1 {
            // SAFETY: as above.
            let [acc] = unsafe { tile::<1, 4>([row(a, m - 1)], bj, k, tail) };
            put(c, m - 1, j, &acc);
        }
        j += 4;
    }
    for j in j..n {
        for i in 0..m {
            let dot = dot8(&a[i * k..(i + 1) * k], &b[j * k..(j + 1) * k]);
            let cij = &mut c[i * n + j];
            *cij = if beta == 0.0 { dot } else { beta * *cij + dot };
        }
    }
}

/// The eight partial sums of [`dot8`] of each of `R` rows of `a` with each
/// of `C` rows of `b`, each row `k` f32s, for [`reduce4`] to finish.
///
/// # Safety
/// The CPU has AVX2, and every pointer is valid for reading `k` f32s.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn tile<const R: usize, const C: usize>(
    a: [*const f32; R],
    b: [*const f32; C],
    k: usize,
    tail: std::arch::x86_64::__m256i,
) -> [[std::arch::x86_64::__m256; C]; R] {
    use std::arch::x86_64::*;
    let mut acc = [[_mm256_setzero_ps(); C]; R];
    let mut o = 0;
    while o + 8 <= k {
        let mut y = [_mm256_setzero_ps(); C];
        for (y, p) in y.iter_mut().zip(b) {
            // SAFETY: o + 8 <= k, inside every row.
            *y = unsafe { _mm256_loadu_ps(p.add(o)) };
        }
        for (acc, p) in acc.iter_mut().zip(a) {
            // SAFETY: as above.
            let x = unsafe { _mm256_loadu_ps(p.add(o)) };
            for (acc, y) in acc.iter_mut().zip(y) {
                *acc = _mm256_add_ps(*acc, _mm256_mul_ps(x, y));
            }
        }
        o += 8;
    }
    if o < k {
        let mut y = [_mm256_setzero_ps(); C];
        for (y, p) in y.iter_mut().zip(b) {
            // SAFETY: the masked loads read the k - o < 8 lanes left in every row only.
            *y = unsafe { _mm256_maskload_ps(p.add(o), tail) };
        }
        for (acc, p) in acc.iter_mut().zip(a) {
            // SAFETY: as above.
            let x = unsafe { _mm256_maskload_ps(p.add(o), tail) };
            for (acc, y) in acc.iter_mut().zip(y) {
                *acc = _mm256_add_ps(*acc, _mm256_mul_ps(x, y));
            }
        }
    }
    acc
}

/// Four registers of eight partial sums to four dots in [`reduce`]'s tree: two
/// rounds of horizontal adds pair the lanes as `(0+1)+(2+3)` and `(4+5)+(6+7)`
/// in each 128-bit half, and one add of the halves finishes the tree.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
fn reduce4(acc: [std::arch::x86_64::__m256; 4]) -> std::arch::x86_64::__m128 {
    use std::arch::x86_64::*;
    let h = _mm256_hadd_ps(_mm256_hadd_ps(acc[0], acc[1]), _mm256_hadd_ps(acc[2], acc[3]));
    _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps::<1>(h))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_path_gives_dot8_bit_for_bit() {
        // n not a multiple of 4, k not of 8: the quads, the leftover rows and the tails;
        // m odd and even: the row pairs and the last row of a one-sequence inference;
        // one row: the blocks of eight rows of b, then of four.
        let shapes = [(1, 203, 50), (4, 7, 1003), (3, 1, 5), (2, 6, 0), (1, 200, 8), (1, 14, 50)];
        for (m, n, k) in
            shapes.into_iter().chain([(10, 203, 1003), (5, 12, 13), (11, 9, 50), (7, 200, 5)])
        {
            let a: Vec<f32> =
                (0..m * k).map(|i| ((i * 7919) % 1000) as f32 / 999.0 - 0.5).collect();
            let b: Vec<f32> =
                (0..n * k).map(|i| ((i * 104_729) % 997) as f32 / 996.0 - 0.5).collect();
            let want: Vec<f32> = (0..m * n)
                .map(|ij| 0.5 * 1.0 + dot8(&a[ij / n * k..][..k], &b[ij % n * k..][..k]))
                .collect();
            for beta in [0.5, 0.0] {
                let want: Vec<f32> = if beta == 0.0 {
                    (0..m * n)
                        .map(|ij| dot8(&a[ij / n * k..][..k], &b[ij % n * k..][..k]))
                        .collect()
                } else {
                    want.clone()
                };
                let mut c = vec![1.0f32; m * n];
                generic(m, n, k, &a, &b, beta, &mut c);
                assert_eq!(c, want, "generic {m}x{n}x{k}");
                let mut c = vec![1.0f32; m * n];
                f32(m, n, k, &a, &b, beta, &mut c);
                assert_eq!(c, want, "f32 {m}x{n}x{k}");
            }
        }
    }
}
