//! The product of a few rows, C (m×n) = A (m×k) · B (n×k)ᵀ + beta·C for m of
//! at most four: the one-sequence inference of the online loop, where the
//! GEMM library's packing of B costs some 20 times the arithmetic.
//!
//! Owns: the dot products, [`generic`] for any [`Scalar`] and [`f32`], which
//! runs an AVX2 kernel where the CPU has it. Both compute every entry as
//! [`dot8`] does, eight partial sums in a fixed order, a multiply then an add
//! (no fused multiply-add), so every build and every CPU gives the same bits.
//! Does not own: which products are few-rows (`scalar::gemm_nt` decides by
//! shape alone).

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
/// nothing); four rows of `b` at a time share each load of the row of `a`,
/// and two rounds of horizontal adds then one add make dot8's tree, pair by
/// pair, for the four at once.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn f32_avx2(m: usize, n: usize, k: usize, a: &[f32], b: &[f32], beta: f32, c: &mut [f32]) {
    use std::arch::x86_64::*;
    assert!(a.len() >= m * k && b.len() >= n * k && c.len() >= m * n, "slices below their shapes");
    let (full, rem) = (k / 8 * 8, k % 8);
    let lanes: [i32; 8] = std::array::from_fn(|l| if l < rem { -1 } else { 0 });
    // SAFETY: `lanes` is 8 readable i32s; loadu has no alignment demand.
    let tail = unsafe { _mm256_loadu_si256(lanes.as_ptr().cast()) };
    let quads = n / 4 * 4;
    for i in 0..m {
        let ai = &a[i * k..(i + 1) * k];
        for j in (0..quads).step_by(4) {
            let rows = [0, 1, 2, 3].map(|q| &b[(j + q) * k..(j + q + 1) * k]);
            let mut acc = [_mm256_setzero_ps(); 4];
            for o in (0..full).step_by(8) {
                // SAFETY: o + 8 <= full <= k, the length of `ai` and of every row.
                let x = unsafe { _mm256_loadu_ps(ai.as_ptr().add(o)) };
                for (acc, row) in acc.iter_mut().zip(&rows) {
                    // SAFETY: as above.
                    let y = unsafe { _mm256_loadu_ps(row.as_ptr().add(o)) };
                    *acc = _mm256_add_ps(*acc, _mm256_mul_ps(x, y));
                }
            }
            if rem > 0 {
                // SAFETY: full < k; the masked loads read lanes below rem only, inside the rows.
                let x = unsafe { _mm256_maskload_ps(ai.as_ptr().add(full), tail) };
                for (acc, row) in acc.iter_mut().zip(&rows) {
                    // SAFETY: as above.
                    let y = unsafe { _mm256_maskload_ps(row.as_ptr().add(full), tail) };
                    *acc = _mm256_add_ps(*acc, _mm256_mul_ps(x, y));
                }
            }
            let h = _mm256_hadd_ps(_mm256_hadd_ps(acc[0], acc[1]), _mm256_hadd_ps(acc[2], acc[3]));
            let mut dots = _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps::<1>(h));
            let out = &mut c[i * n + j..i * n + j + 4];
            if beta != 0.0 {
                // SAFETY: `out` is 4 readable f32s.
                let old = unsafe { _mm_loadu_ps(out.as_ptr()) };
                dots = _mm_add_ps(_mm_mul_ps(_mm_set1_ps(beta), old), dots);
            }
            // SAFETY: `out` is 4 writable f32s.
            unsafe { _mm_storeu_ps(out.as_mut_ptr(), dots) };
        }
        for j in quads..n {
            let dot = dot8(ai, &b[j * k..(j + 1) * k]);
            let cij = &mut c[i * n + j];
            *cij = if beta == 0.0 { dot } else { beta * *cij + dot };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_path_gives_dot8_bit_for_bit() {
        // n not a multiple of 4, k not of 8: the quads, the leftover rows and the tails.
        for (m, n, k) in [(1, 203, 50), (4, 7, 1003), (3, 1, 5), (2, 6, 0), (1, 200, 8)] {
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
