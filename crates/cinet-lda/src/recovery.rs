//! Topic recovery against a known truth: how close fitted contexts are to the
//! contexts a synthetic world was drawn from, after matching them one to one
//! by the Hungarian algorithm on total variation distance.
//!
//! This module owns the matching ([`hungarian`]) and the [`Recovery`]
//! summary. It does not align object columns (the caller gives fitted and
//! true rows over the same columns, in the same order) and does not read
//! truth files.

use crate::{Error, Result};

/// Total variation distance TV(p, q) = ½ Σ_i |p_i − q_i|, in [0, 1] for
/// distributions.
///
/// # Panics
/// Never; extra entries of the longer slice are ignored (callers check
/// lengths, as [`recover`] does).
pub fn total_variation(p: &[f64], q: &[f64]) -> f64 {
    0.5 * p.iter().zip(q).map(|(a, b)| (a - b).abs()).sum::<f64>()
}

/// How well fitted contexts recover the true ones.
#[derive(Debug, Clone, PartialEq)]
pub struct Recovery {
    /// Mean TV distance over the matched pairs.
    pub mean_tv: f64,
    /// Largest TV distance over the matched pairs.
    pub worst_tv: f64,
    /// Matched `(fitted_index, truth_index)` pairs, by fitted index; there
    /// are min(K_fit, K_true) of them.
    pub matching: Vec<(usize, usize)>,
    /// The TV distance of each pair in `matching`, in the same order.
    pub tv: Vec<f64>,
    /// Fitted contexts left unmatched (when K_fit > K_true), ascending.
    pub unmatched_fitted: Vec<usize>,
    /// True contexts left unmatched (when K_fit < K_true), ascending.
    pub unmatched_truth: Vec<usize>,
}

impl Recovery {
    /// Whether every fitted and every true context was matched (K_fit = K_true).
    pub fn is_complete(&self) -> bool {
        self.unmatched_fitted.is_empty() && self.unmatched_truth.is_empty()
    }
}

/// Matches `fitted` rows (K_fit × V) to `truth` rows (K_true × V) one to one,
/// minimising the total TV distance, and summarises the matched pairs.
///
/// When K_fit ≠ K_true, min(K_fit, K_true) pairs are matched (the best such
/// set) and the rest are listed in `unmatched_fitted` / `unmatched_truth`.
///
/// # Errors
/// [`Error::InvalidParam`] if either side has no rows or an entry is not
/// finite; [`Error::Shape`] if rows differ in length.
pub fn recover(fitted: &[Vec<f64>], truth: &[Vec<f64>]) -> Result<Recovery> {
    if fitted.is_empty() || truth.is_empty() {
        let sizes = format!("{} fitted, {} true", fitted.len(), truth.len());
        return Err(Error::param("contexts", sizes, "both sides need at least one context"));
    }
    let v = fitted[0].len();
    for (name, rows) in [("fitted", fitted), ("truth", truth)] {
        for (i, row) in rows.iter().enumerate() {
            Error::check_len(|| format!("{name} row {i}"), v, row.len())?;
        }
    }
    let cost: Vec<Vec<f64>> =
        fitted.iter().map(|f| truth.iter().map(|t| total_variation(f, t)).collect()).collect();
    let matching = hungarian(&cost)?;
    let tv: Vec<f64> = matching.iter().map(|&(i, j)| cost[i][j]).collect();
    let unmatched = |n: usize, side: fn(&(usize, usize)) -> usize| -> Vec<usize> {
        (0..n).filter(|x| !matching.iter().any(|p| side(p) == *x)).collect()
    };
    Ok(Recovery {
        mean_tv: tv.iter().sum::<f64>() / tv.len() as f64,
        worst_tv: tv.iter().copied().fold(0.0, f64::max),
        unmatched_fitted: unmatched(fitted.len(), |p| p.0),
        unmatched_truth: unmatched(truth.len(), |p| p.1),
        matching,
        tv,
    })
}

/// A minimum-cost one-to-one assignment for a rectangular `cost` matrix
/// (n rows of m): min(n, m) `(row, column)` pairs, by row, minimising the
/// sum of their costs. The Hungarian (Kuhn–Munkres) algorithm with
/// potentials, O(min(n,m)² · max(n,m)).
///
/// # Errors
/// [`Error::Shape`] if rows differ in length; [`Error::InvalidParam`] if a
/// cost is not finite (NaN would stop the search from terminating).
pub fn hungarian(cost: &[Vec<f64>]) -> Result<Vec<(usize, usize)>> {
    let n = cost.len();
    let m = cost.first().map_or(0, Vec::len);
    for (i, row) in cost.iter().enumerate() {
        Error::check_len(|| format!("cost row {i}"), m, row.len())?;
        if let Some(x) = row.iter().find(|x| !x.is_finite()) {
            return Err(Error::param("cost", x, format!("row {i}: costs must be finite")));
        }
    }
    if n == 0 || m == 0 {
        return Ok(Vec::new());
    }
    let mut pairs = if n <= m {
        assign_rows(n, m, |i, j| cost[i][j])
    } else {
        let t = assign_rows(m, n, |i, j| cost[j][i]);
        t.into_iter().map(|(j, i)| (i, j)).collect()
    };
    pairs.sort_unstable();
    Ok(pairs)
}

/// The Hungarian algorithm for n ≤ m rows (the e-maxx formulation). Indices
/// inside are 1-based, with column 0 a sentinel; `p[j]` is the row assigned
/// to column j, `u`, `v` the row and column potentials, and `way[j]` the
/// previous column on the augmenting path.
fn assign_rows(n: usize, m: usize, a: impl Fn(usize, usize) -> f64) -> Vec<(usize, usize)> {
    let (mut u, mut v) = (vec![0.0; n + 1], vec![0.0; m + 1]);
    let (mut p, mut way) = (vec![0usize; m + 1], vec![0usize; m + 1]);
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0;
        let mut minv = vec![f64::INFINITY; m + 1];
        let mut used = vec![false; m + 1];
        loop {
            used[j0] = true;
            let (i0, mut delta, mut j1) = (p[j0], f64::INFINITY, 0);
            for j in 1..=m {
                if !used[j] {
                    let cur = a(i0 - 1, j - 1) - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=m {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        while j0 != 0 {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
        }
    }
    (1..=m).filter(|&j| p[j] != 0).map(|j| (p[j] - 1, j - 1)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The least total cost over all injective maps of the smaller side into
    /// the larger: the slow, obviously correct twin of [`hungarian`].
    fn brute_force(cost: &[Vec<f64>]) -> f64 {
        fn go(cost: &[Vec<f64>], i: usize, used: &mut Vec<bool>) -> f64 {
            if i == cost.len() {
                return 0.0;
            }
            let mut best = f64::INFINITY;
            for j in 0..used.len() {
                if !used[j] {
                    used[j] = true;
                    best = best.min(cost[i][j] + go(cost, i + 1, used));
                    used[j] = false;
                }
            }
            best
        }
        let (n, m) = (cost.len(), cost[0].len());
        if n <= m {
            go(cost, 0, &mut vec![false; m])
        } else {
            let t: Vec<Vec<f64>> = (0..m).map(|j| (0..n).map(|i| cost[i][j]).collect()).collect();
            go(&t, 0, &mut vec![false; n])
        }
    }

    #[test]
    fn hungarian_matches_brute_force_on_random_matrices() {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        for case in 0..400 {
            let (n, m) = (rng.random_range(1..=6), rng.random_range(1..=6));
            // Some cases on a coarse grid, so that ties occur.
            let coarse = case % 2 == 0;
            let cost: Vec<Vec<f64>> = (0..n)
                .map(|_| {
                    (0..m)
                        .map(|_| {
                            let x: f64 = rng.random_range(-5.0..5.0);
                            if coarse {
                                x.round()
                            } else {
                                x
                            }
                        })
                        .collect()
                })
                .collect();
            let pairs = hungarian(&cost).unwrap();
            assert_eq!(pairs.len(), n.min(m), "case {case}");
            let mut rows: Vec<_> = pairs.iter().map(|p| p.0).collect();
            let mut cols: Vec<_> = pairs.iter().map(|p| p.1).collect();
            rows.dedup();
            cols.sort_unstable();
            cols.dedup();
            assert_eq!(
                (rows.len(), cols.len()),
                (n.min(m), n.min(m)),
                "case {case}: not one to one"
            );
            let total: f64 = pairs.iter().map(|&(i, j)| cost[i][j]).sum();
            let best = brute_force(&cost);
            assert!((total - best).abs() < 1e-9, "case {case}: {total} vs {best}, {cost:?}");
        }
    }

    #[test]
    fn hungarian_edge_cases() {
        assert!(hungarian(&[]).unwrap().is_empty());
        assert!(hungarian(&[vec![], vec![]]).unwrap().is_empty());
        assert_eq!(hungarian(&[vec![3.0]]).unwrap(), [(0, 0)]);
        assert!(hungarian(&[vec![1.0, f64::NAN]]).is_err());
        assert!(hungarian(&[vec![1.0, 2.0], vec![1.0]]).is_err());
        // The greedy choice (0,0) is wrong here.
        assert_eq!(hungarian(&[vec![1.0, 2.0], vec![1.5, 10.0]]).unwrap(), [(0, 1), (1, 0)]);
    }

    #[test]
    fn tv_by_hand() {
        assert_eq!(total_variation(&[0.5, 0.5, 0.0], &[0.25, 0.25, 0.5]), 0.5);
        assert_eq!(total_variation(&[1.0, 0.0], &[0.0, 1.0]), 1.0);
        assert_eq!(total_variation(&[0.3, 0.7], &[0.3, 0.7]), 0.0);
    }

    fn truth() -> Vec<Vec<f64>> {
        vec![vec![1.0, 0.0, 0.0], vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0]]
    }

    #[test]
    fn recovers_a_permutation_exactly() {
        let t = truth();
        let fitted = vec![t[2].clone(), t[0].clone(), t[1].clone()];
        let r = recover(&fitted, &t).unwrap();
        assert_eq!(r.matching, [(0, 2), (1, 0), (2, 1)]);
        assert_eq!((r.mean_tv, r.worst_tv), (0.0, 0.0));
        assert!(r.is_complete());
    }

    #[test]
    fn noisy_recovery_by_hand() {
        // Fitted 0 ≈ truth 1 (TV 0.1), fitted 1 ≈ truth 0 (TV 0.2), fitted 2 = truth 2.
        let fitted = vec![vec![0.1, 0.9, 0.0], vec![0.8, 0.0, 0.2], vec![0.0, 0.0, 1.0]];
        let r = recover(&fitted, &truth()).unwrap();
        assert_eq!(r.matching, [(0, 1), (1, 0), (2, 2)]);
        assert!((r.mean_tv - 0.1).abs() < 1e-12);
        assert!((r.worst_tv - 0.2).abs() < 1e-12);
    }

    #[test]
    fn fewer_fitted_than_true() {
        let fitted = vec![vec![0.0, 0.0, 1.0]];
        let r = recover(&fitted, &truth()).unwrap();
        assert_eq!(r.matching, [(0, 2)]);
        assert_eq!((r.unmatched_fitted.len(), r.unmatched_truth.clone()), (0, vec![0, 1]));
        assert!(!r.is_complete());
    }

    #[test]
    fn more_fitted_than_true() {
        let t = truth();
        let fitted = vec![vec![0.5, 0.5, 0.0], t[1].clone(), t[0].clone(), t[2].clone()];
        let r = recover(&fitted, &t).unwrap();
        assert_eq!(r.matching, [(1, 1), (2, 0), (3, 2)]);
        assert_eq!(r.unmatched_fitted, [0]);
        assert!(r.unmatched_truth.is_empty());
        assert_eq!(r.mean_tv, 0.0);
    }

    #[test]
    fn recover_refuses_bad_input() {
        assert!(matches!(recover(&[], &truth()), Err(Error::InvalidParam { .. })));
        assert!(matches!(recover(&[vec![1.0, 0.0]], &truth()), Err(Error::Shape { .. })));
        assert!(recover(&[vec![f64::NAN, 0.0, 0.0]], &truth()).is_err());
    }
}
