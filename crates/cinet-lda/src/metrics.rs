//! Measures of a fitted model: system entropy (the CINet paper's H), held-out
//! log-likelihood and perplexity, and two metrics for choosing the number of
//! contexts K (Cao Juan 2009, Deveaud 2014, as `ldatuning` computes them).
//!
//! Models are taken as plain matrices (`&[Vec<f64>]`, one row per context or
//! scene), so this module does not depend on the model type or on how the
//! estimates were made. It does not fit anything; topic recovery against a
//! known truth is in [`crate::recovery`].

use crate::{Corpus, Error, Result};

/// How [`system_entropy`] weights contexts in H(o|c).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ContextWeighting {
    /// H(o|c) = −Σ_c p(c) Σ_o p(o|c) ln p(o|c): the conditional entropy.
    #[default]
    ByContextProbability,
    /// H(o|c) = −(1/K) Σ_c Σ_o p(o|c) ln p(o|c): the mean over contexts,
    /// ignoring `p_c`.
    Uniform,
}

/// The unit of entropies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogBase {
    /// Natural log: nats.
    #[default]
    E,
    /// Log base 2: bits (the nats value divided by ln 2).
    Two,
}

/// Options of [`system_entropy`]. The paper's exact form is unknown
/// (`../shared/docs/baselines.md` §1), so both choices it leaves open are here.
///
/// | field | default | purpose | range |
/// |---|---|---|---|
/// | `rho` | 0.9 | weight of H(o|c) against H(c|s) | [0, 1] |
/// | `weighting` | `ByContextProbability` | how contexts are weighted in H(o|c) | |
/// | `base` | `E` (nats) | the unit | |
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntropyOptions {
    /// Weight of H(o|c); H(c|s) gets `1 - rho`.
    pub rho: f64,
    /// How contexts are weighted in H(o|c).
    pub weighting: ContextWeighting,
    /// The unit of the result.
    pub base: LogBase,
}

impl Default for EntropyOptions {
    fn default() -> Self {
        EntropyOptions { rho: 0.9, weighting: ContextWeighting::default(), base: LogBase::E }
    }
}

/// The system entropy and its two parts, in the unit of [`EntropyOptions::base`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SystemEntropy {
    /// H = ρ H(o|c) + (1 − ρ) H(c|s).
    pub total: f64,
    /// H(o|c), the spread of objects within contexts.
    pub objects_given_context: f64,
    /// H(c|s), the mean spread of contexts within a scene.
    pub context_given_scene: f64,
}

/// The Shannon entropy −Σ p_i ln p_i of `p`, in nats, with 0 ln 0 = 0.
///
/// `p` is used as given: it is not checked or renormalised.
pub fn entropy(p: &[f64]) -> f64 {
    -p.iter().filter(|&&x| x > 0.0).map(|&x| x * x.ln()).sum::<f64>()
}

/// The CINet system entropy of a model (`../shared/docs/baselines.md` §1):
///
/// H = ρ·H(o|c) + (1−ρ)·H(c|s), with
/// - H(o|c) = −Σ_c w_c Σ_o p(o|c) ln p(o|c), where w_c = p(c) (default) or
///   1/K ([`ContextWeighting::Uniform`]);
/// - H(c|s) = −(1/|S|) Σ_s Σ_c θ_sc ln θ_sc.
///
/// Terms with p = 0 contribute 0. With no scenes (`theta` empty) H(c|s) is
/// 0; with no contexts H(o|c) is 0. Inputs are used as given (rows are not
/// renormalised). In bits, every part is divided by ln 2.
///
/// `p_o_given_c` is K rows of V, `p_c` has K entries, `theta` is D rows of K.
///
/// # Errors
/// [`Error::Shape`] if the lengths do not fit; [`Error::InvalidParam`] if
/// `rho` is not in [0, 1].
///
/// # Example
/// ```
/// use cinet_lda::metrics::{system_entropy, EntropyOptions};
/// let h = system_entropy(&[vec![0.5, 0.5]], &[1.0], &[vec![1.0]], &EntropyOptions::default())?;
/// assert!((h.total - 0.9 * 2f64.ln()).abs() < 1e-12);
/// # Ok::<(), cinet_lda::Error>(())
/// ```
pub fn system_entropy(
    p_o_given_c: &[Vec<f64>],
    p_c: &[f64],
    theta: &[Vec<f64>],
    opts: &EntropyOptions,
) -> Result<SystemEntropy> {
    if !(0.0..=1.0).contains(&opts.rho) {
        return Err(Error::param("rho", opts.rho, "must be in [0, 1]"));
    }
    let k = p_o_given_c.len();
    check_rows("p_o_given_c", p_o_given_c)?;
    Error::check_len(|| "p_c".into(), k, p_c.len())?;
    for (s, row) in theta.iter().enumerate() {
        Error::check_len(|| format!("theta row {s}"), k, row.len())?;
    }
    let per_context = p_o_given_c.iter().map(|row| entropy(row));
    let h_oc = match opts.weighting {
        ContextWeighting::ByContextProbability => per_context.zip(p_c).map(|(h, w)| w * h).sum(),
        ContextWeighting::Uniform if k == 0 => 0.0,
        ContextWeighting::Uniform => per_context.sum::<f64>() / k as f64,
    };
    let h_cs = if theta.is_empty() {
        0.0
    } else {
        theta.iter().map(|row| entropy(row)).sum::<f64>() / theta.len() as f64
    };
    let unit = match opts.base {
        LogBase::E => 1.0,
        LogBase::Two => std::f64::consts::LN_2,
    };
    let (h_oc, h_cs) = (h_oc / unit, h_cs / unit);
    Ok(SystemEntropy {
        total: opts.rho * h_oc + (1.0 - opts.rho) * h_cs,
        objects_given_context: h_oc,
        context_given_scene: h_cs,
    })
}

/// Perplexity exp(−ll / N) of a total log-likelihood `ll` (nats) over
/// `tokens` = N tokens. With no tokens it is NaN (undefined).
pub fn perplexity(log_likelihood_total: f64, tokens: usize) -> f64 {
    if tokens == 0 {
        return f64::NAN;
    }
    (-log_likelihood_total / tokens as f64).exp()
}

/// A log-likelihood over a corpus, in nats.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogLikelihood {
    /// Σ over tokens of ln p(token).
    pub total: f64,
    /// The number of tokens summed over.
    pub tokens: usize,
}

impl LogLikelihood {
    /// The mean per token, `total / tokens` (NaN with no tokens).
    pub fn per_token(&self) -> f64 {
        if self.tokens == 0 {
            f64::NAN
        } else {
            self.total / self.tokens as f64
        }
    }

    /// The [`perplexity`] of this log-likelihood.
    pub fn perplexity(&self) -> f64 {
        perplexity(self.total, self.tokens)
    }
}

/// The log-likelihood of `corpus` under topics `phi` (K rows of V, φ_co =
/// p(o|c)) and scene mixtures `theta` (one row of K per scene, in corpus
/// order, e.g. from folding in held-out scenes):
///
/// ll = Σ_s Σ_{o ∈ s} ln Σ_c θ_sc φ_co.
///
/// A token of probability 0 gives −∞, as it should.
///
/// # Errors
/// [`Error::Shape`] if `theta` has not one row per scene, a row is not K
/// long, `phi` is ragged, or an object id is not below V.
pub fn log_likelihood(
    phi: &[Vec<f64>],
    theta: &[Vec<f64>],
    corpus: &Corpus,
) -> Result<LogLikelihood> {
    let v = check_rows("phi", phi)?;
    Error::check_len(|| "theta rows (one per scene)".into(), corpus.len(), theta.len())?;
    let mut total = 0.0;
    for (s, (scene, th)) in corpus.scenes().iter().zip(theta).enumerate() {
        Error::check_len(|| format!("theta row {s}"), phi.len(), th.len())?;
        for &o in &scene.objects {
            let o = o as usize;
            if o >= v {
                return Err(Error::Shape {
                    what: format!("phi columns (object id {o} in scene {s})"),
                    expected: o + 1,
                    got: v,
                });
            }
            let p: f64 = th.iter().zip(phi).map(|(t, row)| t * row[o]).sum();
            total += p.ln();
        }
    }
    Ok(LogLikelihood { total, tokens: corpus.tokens() })
}

/// Cao Juan et al. 2009 (minimise): the mean pairwise cosine similarity of
/// the rows of `phi` (K rows of V), over the K(K−1)/2 pairs i < j:
///
/// (2 / (K(K−1))) Σ_{i<j} φ_i·φ_j / (‖φ_i‖ ‖φ_j‖).
///
/// A zero row has similarity 0 with every row (`ldatuning` gives NaN). With
/// K < 2 there are no pairs; the value is then defined as 1.0, the
/// similarity of a topic with itself and the worst possible score, so that
/// the metric never picks K = 1 (`ldatuning` refuses K < 2).
///
/// # Errors
/// [`Error::Shape`] if the rows differ in length.
pub fn cao_juan_2009(phi: &[Vec<f64>]) -> Result<f64> {
    check_rows("phi", phi)?;
    let k = phi.len();
    if k < 2 {
        return Ok(1.0);
    }
    let norms: Vec<f64> = phi.iter().map(|r| dot(r, r).sqrt()).collect();
    let mut sum = 0.0;
    for i in 0..k {
        for j in i + 1..k {
            let denom = norms[i] * norms[j];
            if denom > 0.0 {
                sum += dot(&phi[i], &phi[j]) / denom;
            }
        }
    }
    Ok(sum / (k * (k - 1) / 2) as f64)
}

/// The ε that [`deveaud_2014`] adds, as `ldatuning` does: R's
/// `.Machine$double.xmin`, the smallest positive normal f64.
pub const DEVEAUD_EPSILON: f64 = f64::MIN_POSITIVE;

/// Deveaud et al. 2014 (maximise), exactly as `ldatuning` computes it:
///
/// Σ_{i<j} ½[KL(φ_i‖φ_j) + KL(φ_j‖φ_i)] / (K(K−1)), KL(x‖y) = Σ_w x_w ln(x_w/y_w).
///
/// If any entry of `phi` is 0, [`DEVEAUD_EPSILON`] is added to every entry
/// first (`ldatuning`'s rule; on non-zero entries it changes nothing at f64
/// precision, so it is the same as adding ε to the zero entries). Note the
/// divisor K(K−1), not the number of pairs: the value is a quarter of the mean
/// symmetric KL. With K < 2 there are no pairs; the value is then defined as
/// 0.0, the divergence of a topic from itself and the worst possible score.
///
/// # Errors
/// [`Error::Shape`] if the rows differ in length.
pub fn deveaud_2014(phi: &[Vec<f64>]) -> Result<f64> {
    check_rows("phi", phi)?;
    let k = phi.len();
    if k < 2 {
        return Ok(0.0);
    }
    let eps = if phi.iter().flatten().any(|&x| x == 0.0) { DEVEAUD_EPSILON } else { 0.0 };
    let kl = |x: &[f64], y: &[f64]| -> f64 {
        x.iter().zip(y).map(|(&a, &b)| (a + eps) * ((a + eps) / (b + eps)).ln()).sum()
    };
    let mut sum = 0.0;
    for i in 0..k {
        for j in i + 1..k {
            sum += 0.5 * (kl(&phi[i], &phi[j]) + kl(&phi[j], &phi[i]));
        }
    }
    Ok(sum / (k * (k - 1)) as f64)
}

/// Griffiths and Steyvers 2004 (maximise), as `ldatuning` computes it: the
/// harmonic mean of p(w | z) over samples of the chain, from their log
/// values `lls` (`LdaModel::log_likelihood` after each sweep past burn-in),
/// taken stably about the median m: m − ln mean(exp(m − ll_s)).
/// `NaN` for no sample.
pub fn griffiths_2004(lls: &[f64]) -> f64 {
    if lls.is_empty() {
        return f64::NAN;
    }
    let mut sorted = lls.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let m = if n % 2 == 1 { sorted[n / 2] } else { 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]) };
    let mean = lls.iter().map(|&ll| (m - ll).exp()).sum::<f64>() / n as f64;
    m - mean.ln()
}

/// Arun et al. 2010 (minimise), as `ldatuning` computes it: cm1, the singular
/// values of phi (K x V), and cm2 = L^T theta / max(L) with L the scenes'
/// lengths, each sorted in descending order and not renormalised; the score
/// Σ cm1 ln(cm1 / cm2) + Σ cm2 ln(cm2 / cm1). Terms with a zero are left out.
///
/// # Errors
/// [`Error::Shape`] if the rows of phi or theta differ in length, theta's
/// rows are not K long, or `lengths` is not one per row of theta.
pub fn arun_2010(phi: &[Vec<f64>], theta: &[Vec<f64>], lengths: &[usize]) -> Result<f64> {
    check_rows("phi", phi)?;
    let kt = check_rows("theta", theta)?;
    let k = phi.len();
    if theta.len() != lengths.len() {
        let (expected, got) = (lengths.len(), theta.len());
        return Err(Error::Shape { what: "theta rows (one per length)".into(), expected, got });
    }
    if !theta.is_empty() && kt != k {
        return Err(Error::Shape { what: "theta row".into(), expected: k, got: kt });
    }
    let mut cm1 = singular_values(phi);
    let max_l = lengths.iter().copied().max().unwrap_or(0).max(1) as f64;
    let mut cm2 = vec![0.0; k];
    for (row, &l) in theta.iter().zip(lengths) {
        for (c, &t) in cm2.iter_mut().zip(row) {
            *c += l as f64 * t / max_l;
        }
    }
    cm1.sort_by(|a, b| b.total_cmp(a));
    cm2.sort_by(|a, b| b.total_cmp(a));
    Ok(cm1
        .iter()
        .zip(&cm2)
        .filter(|(&a, &b)| a > 0.0 && b > 0.0)
        .map(|(&a, &b)| a * (a / b).ln() + b * (b / a).ln())
        .sum())
}

/// The singular values of the K x V matrix `m`: the square roots of the
/// eigenvalues of m m^T (K x K), by cyclic Jacobi rotations (K is small).
fn singular_values(m: &[Vec<f64>]) -> Vec<f64> {
    let k = m.len();
    let mut a: Vec<Vec<f64>> =
        (0..k).map(|i| (0..k).map(|j| dot(&m[i], &m[j])).collect()).collect();
    for _ in 0..100 {
        let off: f64 = (0..k)
            .flat_map(|i| (0..k).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i][j] * a[i][j])
            .sum();
        let scale: f64 = (0..k).map(|i| a[i][i] * a[i][i]).sum::<f64>().max(f64::MIN_POSITIVE);
        if off <= 1e-30 * scale {
            break;
        }
        for p in 0..k {
            for q in p + 1..k {
                if a[p][q] == 0.0 {
                    continue;
                }
                let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
                let sign = if theta < 0.0 { -1.0 } else { 1.0 };
                let t = sign / (theta.abs() + (theta * theta + 1.0).sqrt());
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for row in a.iter_mut() {
                    let (arp, arq) = (row[p], row[q]);
                    row[p] = c * arp - s * arq;
                    row[q] = s * arp + c * arq;
                }
                let (head, tail) = a.split_at_mut(q);
                for (apr, aqr) in head[p].iter_mut().zip(tail[0].iter_mut()) {
                    (*apr, *aqr) = (c * *apr - s * *aqr, s * *apr + c * *aqr);
                }
            }
        }
    }
    (0..k).map(|i| a[i][i].max(0.0).sqrt()).collect()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Checks that all rows have the first row's length; returns it (0 if none).
fn check_rows(name: &str, rows: &[Vec<f64>]) -> Result<usize> {
    let v = rows.first().map_or(0, Vec::len);
    for (i, row) in rows.iter().enumerate() {
        Error::check_len(|| format!("{name} row {i}"), v, row.len())?;
    }
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn griffiths_2004_is_the_harmonic_mean_of_the_likelihoods() {
        // Two samples of p(w|z) = e^-10 and e^-12: the harmonic mean is
        // 2 / (e^10 + e^12), whose log is about -11.87.
        let expected = (2.0 / (10f64.exp() + 12f64.exp())).ln();
        assert!((griffiths_2004(&[-10.0, -12.0]) - expected).abs() < 1e-12);
        assert!((griffiths_2004(&[-5.0; 3]) + 5.0).abs() < 1e-12);
        assert!(griffiths_2004(&[]).is_nan());
    }

    #[test]
    fn arun_2010_on_hand_made_cases() {
        // phi = 2 x 2 diagonal with 0.6 and 0.8: singular values 0.8, 0.6.
        let phi = vec![vec![0.6, 0.0], vec![0.0, 0.8]];
        // Two scenes of lengths 10 and 5, theta (1, 0) and (0, 1): cm2 = (1.0, 0.5).
        let theta = vec![vec![1.0, 0.0], vec![0.0, 1.0]];
        let got = arun_2010(&phi, &theta, &[10, 5]).unwrap();
        let term = |a: f64, b: f64| a * (a / b).ln() + b * (b / a).ln();
        assert!((got - (term(0.8, 1.0) + term(0.6, 0.5))).abs() < 1e-12, "{got}");
        // Equal vectors score 0; a full (non-diagonal) phi goes through the rotations.
        let phi = vec![vec![0.5, 0.5], vec![0.5, 0.5]];
        let sv = singular_values(&phi);
        assert!((sv.iter().copied().fold(0.0, f64::max) - 1.0).abs() < 1e-12, "{sv:?}");
        assert!(sv.iter().copied().fold(1.0, f64::min) < 1e-7, "{sv:?}");
        assert!(arun_2010(&phi, &theta, &[1]).is_err());
    }

    const LN2: f64 = std::f64::consts::LN_2;

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}: gap {}", (a - b).abs());
    }

    // The 2×3 example, by hand (nats):
    //   p(o|c) = [[1/2, 1/2, 0], [1/4, 1/4, 1/2]], p(c) = [3/4, 1/4]
    //   H(row 0) = ln 2 (the 0 term contributes 0)
    //   H(row 1) = 2·(1/4)·ln 4 + (1/2)·ln 2 = (3/2) ln 2
    //   H(o|c)   = (3/4)·ln 2 + (1/4)·(3/2) ln 2 = (9/8) ln 2
    //   uniform  = (1/2)(ln 2 + (3/2) ln 2) = (5/4) ln 2
    //   θ = [[1, 0], [1/2, 1/2]]: H = 0 and ln 2, so H(c|s) = (1/2) ln 2
    //   H = 0.9·(9/8) ln 2 + 0.1·(1/2) ln 2 = (1.0125 + 0.05) ln 2 = 1.0625 ln 2
    fn example() -> (Vec<Vec<f64>>, Vec<f64>, Vec<Vec<f64>>) {
        (
            vec![vec![0.5, 0.5, 0.0], vec![0.25, 0.25, 0.5]],
            vec![0.75, 0.25],
            vec![vec![1.0, 0.0], vec![0.5, 0.5]],
        )
    }

    #[test]
    fn system_entropy_by_hand() {
        let (p, pc, th) = example();
        let h = system_entropy(&p, &pc, &th, &EntropyOptions::default()).unwrap();
        close(h.objects_given_context, 1.125 * LN2);
        close(h.context_given_scene, 0.5 * LN2);
        close(h.total, 1.0625 * LN2);
    }

    #[test]
    fn system_entropy_uniform_and_bits() {
        let (p, pc, th) = example();
        let opts = EntropyOptions { weighting: ContextWeighting::Uniform, ..Default::default() };
        let h = system_entropy(&p, &pc, &th, &opts).unwrap();
        close(h.objects_given_context, 1.25 * LN2);
        let opts = EntropyOptions { base: LogBase::Two, ..Default::default() };
        let h = system_entropy(&p, &pc, &th, &opts).unwrap();
        close(h.total, 1.0625);
        close(h.objects_given_context, 1.125);
        close(h.context_given_scene, 0.5);
    }

    #[test]
    fn system_entropy_rho_extremes_and_empty() {
        let (p, pc, th) = example();
        let at = |rho| {
            system_entropy(&p, &pc, &th, &EntropyOptions { rho, ..Default::default() }).unwrap()
        };
        close(at(1.0).total, 1.125 * LN2);
        close(at(0.0).total, 0.5 * LN2);
        let h = system_entropy(&[], &[], &[], &EntropyOptions::default()).unwrap();
        assert_eq!((h.total, h.objects_given_context, h.context_given_scene), (0.0, 0.0, 0.0));
        let h = system_entropy(&p, &pc, &[], &EntropyOptions::default()).unwrap();
        assert_eq!(h.context_given_scene, 0.0);
    }

    #[test]
    fn system_entropy_refuses_bad_input() {
        let (p, pc, th) = example();
        let o = EntropyOptions::default();
        assert!(matches!(system_entropy(&p, &[1.0], &th, &o), Err(Error::Shape { .. })));
        assert!(matches!(system_entropy(&p, &pc, &[vec![1.0]], &o), Err(Error::Shape { .. })));
        let ragged = vec![vec![1.0], vec![0.5, 0.5]];
        assert!(matches!(system_entropy(&ragged, &pc, &th, &o), Err(Error::Shape { .. })));
        let o = EntropyOptions { rho: 1.5, ..o };
        assert!(matches!(system_entropy(&p, &pc, &th, &o), Err(Error::InvalidParam { .. })));
    }

    #[test]
    fn entropy_zero_terms_contribute_nothing() {
        assert_eq!(entropy(&[1.0, 0.0, 0.0]), 0.0);
        assert_eq!(entropy(&[]), 0.0);
        close(entropy(&[0.25; 4]), 4f64.ln());
    }

    #[test]
    fn perplexity_and_log_likelihood() {
        close(perplexity(-10.0 * 3f64.ln(), 10), 3.0);
        assert!(perplexity(0.0, 0).is_nan());
        // Scene 0: objects 0, 2 under θ = [1, 0]: ln(1/2) + ln(0) = −∞ ...
        // so use scene objects 0, 1: ln(1/2) + ln(1/2).
        // Scene 1: object 2 under θ = [1/2, 1/2]: ln(0·1/2 + 1/2·1/2) = ln(1/4).
        let (phi, _, theta) = example();
        let mut corpus = Corpus::new();
        corpus.push_labels(["a", "b"], None);
        corpus.push_labels(["c"], None);
        let ll = log_likelihood(&phi, &theta, &corpus).unwrap();
        assert_eq!(ll.tokens, 3);
        close(ll.total, 2.0 * 0.5f64.ln() + 0.25f64.ln());
        close(ll.per_token(), -4.0 * LN2 / 3.0);
        close(ll.perplexity(), 2f64.powf(4.0 / 3.0));
        // A token of probability 0.
        let zero = log_likelihood(&phi, &[vec![1.0, 0.0], vec![1.0, 0.0]], &corpus).unwrap();
        assert_eq!(zero.total, f64::NEG_INFINITY);
    }

    #[test]
    fn log_likelihood_refuses_bad_shapes() {
        let (phi, _, theta) = example();
        let mut corpus = Corpus::new();
        corpus.push_labels(["a", "b", "c", "d"], None);
        assert!(log_likelihood(&phi, &theta, &corpus).is_err()); // 1 scene, 2 rows
        let e = log_likelihood(&phi, &theta[..1], &corpus).unwrap_err();
        assert!(e.to_string().contains("object id 3"), "{e}");
    }

    #[test]
    fn cao_juan_by_hand() {
        // cos = (1/8 + 1/8) / (√(1/2) · √(3/8)) = (1/4) / √(3/16) = 1/√3.
        let (phi, _, _) = example();
        close(cao_juan_2009(&phi).unwrap(), 1.0 / 3f64.sqrt());
        // Three rows: orthogonal pairs 0 and 0, identical pair 1: mean 1/3.
        let rows = vec![vec![1.0, 0.0], vec![0.0, 1.0], vec![0.0, 2.0]];
        close(cao_juan_2009(&rows).unwrap(), 1.0 / 3.0);
        assert_eq!(cao_juan_2009(&[vec![0.5, 0.5]]).unwrap(), 1.0);
        assert_eq!(cao_juan_2009(&[]).unwrap(), 1.0);
        assert_eq!(cao_juan_2009(&[vec![0.0, 0.0], vec![1.0, 0.0]]).unwrap(), 0.0);
    }

    #[test]
    fn deveaud_by_hand_without_zeros() {
        // x = [1/2, 1/2], y = [1/4, 3/4]:
        // KL(x‖y) = (1/2) ln 2 + (1/2) ln(2/3); KL(y‖x) = (1/4) ln(1/2) + (3/4) ln(3/2)
        // value = ½ (KL(x‖y) + KL(y‖x)) / (2·1)
        let rows = vec![vec![0.5, 0.5], vec![0.25, 0.75]];
        let kl_xy = 0.5 * LN2 + 0.5 * (2.0f64 / 3.0).ln();
        let kl_yx = 0.25 * 0.5f64.ln() + 0.75 * 1.5f64.ln();
        close(deveaud_2014(&rows).unwrap(), 0.5 * (kl_xy + kl_yx) / 2.0);
    }

    #[test]
    fn deveaud_by_hand_with_a_zero() {
        // The 2×3 example has a 0, so ε is added everywhere.
        // KL(r0‖r1) = 2·(1/2) ln 2 + ε ln(2ε) ≈ ln 2
        // KL(r1‖r0) = 2·(1/4) ln(1/2) + (1/2) ln(1/(2ε)) = −ln 2 − (1/2) ln ε
        // value = ½ (ln 2 − ln 2 − (1/2) ln ε) / 2 = −(1/8) ln ε ≈ 88.55
        let (phi, _, _) = example();
        let v = deveaud_2014(&phi).unwrap();
        close(v, -0.125 * DEVEAUD_EPSILON.ln());
        assert!(v.is_finite());
        assert_eq!(deveaud_2014(&[vec![1.0]]).unwrap(), 0.0);
        assert_eq!(deveaud_2014(&[vec![0.0, 1.0], vec![0.0, 1.0]]).unwrap(), 0.0);
    }

    #[test]
    fn metrics_refuse_ragged_rows() {
        let ragged = vec![vec![1.0], vec![0.5, 0.5]];
        assert!(cao_juan_2009(&ragged).is_err());
        assert!(deveaud_2014(&ragged).is_err());
    }
}
