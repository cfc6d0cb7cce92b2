//! Statistics of a fitted model's contexts computed from the sparse counts
//! instead of the dense estimates: the online loop needs them after every
//! scene, and a context's objects are mostly zero counts, which share one
//! smoothed probability. Each equals its dense definition (tests below).

use crate::LdaModel;

impl LdaModel {
    /// H(phi_c) = −Σ_o phi_co ln phi_co for each context, in nats.
    pub fn context_entropies(&self) -> Vec<f64> {
        let (k, v, b) = (self.k, self.vocabulary.len(), self.beta);
        let z: Vec<f64> = self.nk.iter().map(|&n| n as f64 + v as f64 * b).collect();
        let mut h = vec![0.0; k];
        let mut nonzero = vec![0usize; k];
        for row in self.nw.chunks(k) {
            for (c, &n) in row.iter().enumerate() {
                if n > 0 {
                    let p = (n as f64 + b) / z[c];
                    h[c] -= p * p.ln();
                    nonzero[c] += 1;
                }
            }
        }
        for c in 0..k {
            let p0 = b / z[c];
            h[c] -= (v - nonzero[c]) as f64 * p0 * p0.ln();
        }
        h
    }

    /// The cosine similarity of every pair of contexts' phi rows (K x K).
    ///
    /// With phi_co = (n_co + β)/Z_c: phi_a · phi_b = [Σ_o n_ao n_bo + β (n_a + n_b) + V β²] / (Z_a Z_b).
    pub fn context_cosines(&self) -> Vec<Vec<f64>> {
        let (k, v, b) = (self.k, self.vocabulary.len() as f64, self.beta);
        let mut cross = vec![0.0f64; k * k];
        let mut nz = Vec::with_capacity(k);
        for row in self.nw.chunks(k) {
            nz.clear();
            nz.extend(row.iter().enumerate().filter(|(_, &n)| n > 0).map(|(c, &n)| (c, n as f64)));
            for &(a, x) in &nz {
                for &(c, y) in &nz {
                    cross[a * k + c] += x * y;
                }
            }
        }
        let n: Vec<f64> = self.nk.iter().map(|&x| x as f64).collect();
        let dot = |a: usize, c: usize| cross[a * k + c] + b * (n[a] + n[c]) + v * b * b;
        (0..k)
            .map(|a| (0..k).map(|c| dot(a, c) / (dot(a, a) * dot(c, c)).sqrt()).collect())
            .collect()
    }

    /// The paper's system entropy ρ H(o|c) + (1 − ρ) H(c|s) in nats, with
    /// H(o|c) = Σ_c p(c) H(phi_c) and H(c|s) the mean over scenes of H(theta_s):
    /// the same as `metrics::system_entropy` on this model's estimates with
    /// the default options, computed from the counts.
    pub fn system_entropy(&self, rho: f64) -> f64 {
        let pc = self.p_context();
        let hoc: f64 = self.context_entropies().iter().zip(&pc).map(|(h, p)| h * p).sum();
        let (k, a) = (self.k, self.alpha);
        let mut hcs = 0.0;
        for d in 0..self.scenes() {
            let row = self.scene_counts(d);
            let z = row.iter().sum::<u32>() as f64 + k as f64 * a;
            let mut zeros = 0usize;
            for &n in row {
                if n == 0 {
                    zeros += 1;
                } else {
                    let p = (n as f64 + a) / z;
                    hcs -= p * p.ln();
                }
            }
            let p0 = a / z;
            hcs -= zeros as f64 * p0 * p0.ln();
        }
        let hcs = if self.scenes() == 0 { 0.0 } else { hcs / self.scenes() as f64 };
        rho * hoc + (1.0 - rho) * hcs
    }
}

#[cfg(test)]
mod tests {
    use crate::metrics::{entropy, system_entropy, EntropyOptions};
    use crate::{synth, LdaModel, LdaParams};

    #[test]
    fn sparse_statistics_equal_their_dense_definitions() {
        let mut p = synth::WorldParams::new(4, 120);
        p.objects = 300;
        p.scene_size = synth::SceneSize::Fixed(30);
        let w = synth::sample_world(&p).unwrap();
        for k in [1, 3, 6] {
            let m = LdaModel::fit(
                &w.corpus,
                &LdaParams { sweeps: 20, ..LdaParams::new(k) }.check().unwrap(),
            );
            let phi = m.p_object_given_context();
            for (h, row) in m.context_entropies().iter().zip(&phi) {
                assert!((h - entropy(row)).abs() < 1e-9, "{h} vs {}", entropy(row));
            }
            let cos = m.context_cosines();
            for a in 0..k {
                for c in 0..k {
                    let d: f64 = phi[a].iter().zip(&phi[c]).map(|(x, y)| x * y).sum();
                    let na: f64 = phi[a].iter().map(|x| x * x).sum::<f64>().sqrt();
                    let nc: f64 = phi[c].iter().map(|x| x * x).sum::<f64>().sqrt();
                    assert!((cos[a][c] - d / (na * nc)).abs() < 1e-9);
                }
            }
            let dense = system_entropy(
                &phi,
                &m.p_context(),
                &m.p_context_given_scene(),
                &EntropyOptions::default(),
            )
            .unwrap();
            assert!(
                (m.system_entropy(0.9) - dense.total).abs() < 1e-9,
                "{} vs {}",
                m.system_entropy(0.9),
                dense.total
            );
        }
    }
}
