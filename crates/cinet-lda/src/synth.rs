//! The LDA generative model (the paper's section II-B): synthetic *worlds*
//! with a known number of contexts, for training and testing. A world is its
//! truth (phi, theta) and the corpus drawn from it. Fitting is elsewhere.

use std::path::{Path, PathBuf};

use rand_distr::{Distribution, Gamma, Poisson};
use serde::{Deserialize, Serialize};

use crate::{rng::Rng, Corpus, Error, Result, Scene, Vocabulary};

/// How many objects a synthetic scene holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SceneSize {
    /// Exactly this many.
    Fixed(usize),
    /// Poisson with this mean (a scene may come out empty).
    Poisson(f64),
}

/// The largest truth [`WorldParams::check_sizes`] lets through: phi is
/// contexts x objects numbers (800 MB at the limit).
pub const MAX_PHI: usize = 100_000_000;
/// The most objects one synthetic scene may hold ([`WorldParams::check_sizes`]):
/// a scene is held whole.
pub const MAX_SCENE_SIZE: f64 = 1e6;

/// Parameters of a synthetic world.
///
/// | name | default | purpose | range |
/// |---|---|---|---|
/// | `contexts` | - | the true number of contexts k | >= 1 |
/// | `scenes` | - | scenes to draw | >= 0 |
/// | `objects` | 1000 | vocabulary size | >= 1 |
/// | `scene_size` | `Fixed(100)` | objects per scene | Poisson mean > 0 |
/// | `alpha` | 0.9 | Dirichlet prior of theta (per scene) | > 0 |
/// | `beta` | 0.01 | Dirichlet prior of phi (per context) | > 0 |
/// | `presence_only` | false | each object at most once per scene, as in real detections | |
/// | `seed` | 0 | the whole world follows from it | |
#[derive(Debug, Clone, PartialEq)]
pub struct WorldParams {
    /// The true number of contexts.
    pub contexts: usize,
    /// Number of scenes.
    pub scenes: usize,
    /// Vocabulary size.
    pub objects: usize,
    /// Objects per scene.
    pub scene_size: SceneSize,
    /// Dirichlet concentration of each scene's context mixture.
    pub alpha: f64,
    /// Dirichlet concentration of each context's object distribution.
    pub beta: f64,
    /// Draw each object at most once per scene.
    pub presence_only: bool,
    /// Seed.
    pub seed: u64,
}

impl WorldParams {
    /// The paper's defaults for `contexts` contexts and `scenes` scenes.
    pub fn new(contexts: usize, scenes: usize) -> Self {
        WorldParams {
            contexts,
            scenes,
            objects: 1000,
            scene_size: SceneSize::Fixed(100),
            alpha: 0.9,
            beta: 0.01,
            presence_only: false,
            seed: 0,
        }
    }

    /// Refuses sizes that would exhaust memory before sampling starts, for
    /// callers that take them from a user (`cinet synth`, the Python
    /// `cinet.synth`): more than [`crate::MAX_CONTEXTS`] contexts, a truth's
    /// phi above [`MAX_PHI`] numbers, scenes above [`MAX_SCENE_SIZE`] objects.
    ///
    /// # Errors
    /// [`Error::InvalidParam`] naming the size at fault.
    pub fn check_sizes(&self) -> Result<()> {
        let max_k = crate::MAX_CONTEXTS;
        if self.contexts > max_k {
            return Err(Error::param("contexts", self.contexts, format!("at most {max_k}")));
        }
        if self.contexts.saturating_mul(self.objects) > MAX_PHI {
            let reason = format!("contexts x objects must be at most {MAX_PHI} (the truth's phi)");
            return Err(Error::param("objects", self.objects, reason));
        }
        let size = match self.scene_size {
            SceneSize::Fixed(n) => n as f64,
            SceneSize::Poisson(mean) => mean,
        };
        if size.is_nan() || size > MAX_SCENE_SIZE {
            let reason = format!("at most {MAX_SCENE_SIZE} objects a scene");
            return Err(Error::param("scene-size", size, reason));
        }
        Ok(())
    }

    fn check(&self) -> Result<()> {
        if self.contexts == 0 {
            return Err(Error::param("contexts", self.contexts, "must be at least 1"));
        }
        if self.objects == 0 || self.objects > u32::MAX as usize {
            return Err(Error::param("objects", self.objects, "must be in 1..2^32"));
        }
        for (name, v) in [("alpha", self.alpha), ("beta", self.beta)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be a positive number"));
            }
        }
        if let SceneSize::Poisson(m) = self.scene_size {
            if !(m.is_finite() && m > 0.0 && m < 1e9) {
                return Err(Error::param("scene-size", m, "Poisson mean must be in (0, 1e9)"));
            }
        }
        Ok(())
    }
}

/// A synthetic world: the truth and the corpus drawn from it. The corpus
/// vocabulary holds every object label in truth-column order, used or not.
#[derive(Debug, Clone)]
pub struct World {
    /// The parameters and the true distributions.
    pub truth: Truth,
    /// The scenes.
    pub corpus: Corpus,
}

impl World {
    /// Writes the corpus to `out` as JSON Lines, one `{"objects": [labels]}`
    /// per scene (the input format `crate::scenes` reads), and the truth
    /// beside it at [`truth_path`]`(out)`; each file atomically. Returns the
    /// truth's path.
    ///
    /// # Errors
    /// [`Error::Io`] naming the file that could not be written.
    pub fn save(&self, out: &Path) -> Result<PathBuf> {
        let vocab = self.corpus.vocabulary();
        cinet_bits::save::write_atomic(out, |w| {
            for scene in self.corpus.scenes() {
                let labels: Vec<&str> = scene.objects.iter().map(|&o| vocab.label(o)).collect();
                writeln!(w, "{}", serde_json::json!({ "objects": labels }))?;
            }
            Ok(())
        })
        .map_err(|e| Error::io(out, e))?;
        let truth = truth_path(out);
        self.truth.save(&truth)?;
        Ok(truth)
    }
}

/// Where [`World::save`] puts the truth of the corpus file `out`: `out` + `.truth.json`.
pub fn truth_path(out: &Path) -> PathBuf {
    let mut s = out.as_os_str().to_owned();
    s.push(".truth.json");
    s.into()
}

/// What generated a synthetic corpus: written as `FILE.truth.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    /// Always [`Truth::FORMAT`].
    pub format: String,
    /// Always [`Truth::FORMAT_VERSION`] when written by this version.
    pub format_version: u32,
    /// The true number of contexts k.
    pub k: usize,
    /// Object labels, in the column order of `phi`.
    pub objects: Vec<String>,
    /// The generator's alpha.
    pub alpha: f64,
    /// The generator's beta.
    pub beta: f64,
    /// p(object | context): k rows over `objects`.
    pub phi: Vec<Vec<f64>>,
    /// p(context | scene): one row of k per scene, in corpus order.
    pub theta: Vec<Vec<f64>>,
}

impl Truth {
    /// The `format` tag of truth files.
    pub const FORMAT: &'static str = "cinet-truth";
    /// The truth file format this version reads and writes.
    pub const FORMAT_VERSION: u32 = 1;

    /// Writes the truth as JSON.
    pub fn save(&self, path: &Path) -> Result<()> {
        cinet_bits::save::write_atomic(path, |w| {
            serde_json::to_writer(&mut *w, self).map_err(std::io::Error::other)
        })
        .map_err(|e| Error::io(path, e))
    }

    /// Reads a truth file, refusing other formats and versions.
    pub fn load(path: &Path) -> Result<Truth> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let bad = |problem: String| Error::BadFile { path: path.into(), problem };
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad(format!("not a cinet truth file: {e}")))?;
        crate::model_file::check_format(&v, Self::FORMAT, Self::FORMAT_VERSION, "truth")
            .map_err(|e| e.in_file(path))?;
        let t: Truth =
            serde_json::from_value(v).map_err(|e| bad(format!("damaged truth file: {e}")))?;
        if t.phi.len() != t.k || t.phi.iter().any(|r| r.len() != t.objects.len()) {
            return Err(bad("phi is not k rows over the objects".into()));
        }
        Ok(t)
    }

    /// The true topic rows over the columns of `vocabulary` (a fitted model's
    /// object order), renormalised over those columns; objects the vocabulary
    /// lacks are dropped (they were never drawn, so their mass is tiny).
    pub fn phi_over(&self, vocabulary: &Vocabulary) -> Vec<Vec<f64>> {
        let cols: Vec<Option<usize>> =
            vocabulary.labels().iter().map(|l| self.objects.iter().position(|o| o == l)).collect();
        self.phi
            .iter()
            .map(|row| {
                let r: Vec<f64> = cols.iter().map(|c| c.map_or(0.0, |c| row[c])).collect();
                let s: f64 = r.iter().sum();
                r.into_iter().map(|x| if s > 0.0 { x / s } else { 0.0 }).collect()
            })
            .collect()
    }
}

/// A draw from the symmetric Dirichlet(`concentration`) over `n` outcomes.
///
/// Small concentrations (the paper's beta = 0.01) make Gamma draws underflow
/// to zero in f64, so draws are made in log space: if G ~ Gamma(a + 1) and
/// U ~ U(0, 1), then G U^(1/a) ~ Gamma(a), whose log is ln G + ln(U) / a.
pub fn dirichlet(rng: &mut Rng, concentration: f64, n: usize) -> Vec<f64> {
    let gamma = Gamma::new(concentration + 1.0, 1.0).expect("shape > 1");
    let logs: Vec<f64> = (0..n)
        .map(|_| {
            let u = 1.0 - rng.uniform(); // in (0, 1]
            gamma.sample(rng).ln() + u.ln() / concentration
        })
        .collect();
    let max = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let w: Vec<f64> = logs.iter().map(|l| (l - max).exp()).collect();
    let s: f64 = w.iter().sum();
    w.into_iter().map(|x| x / s).collect()
}

/// Cumulative sums, for inverse-CDF draws.
pub(crate) fn cumulative(p: &[f64]) -> Vec<f64> {
    p.iter()
        .scan(0.0, |acc, &x| {
            *acc += x;
            Some(*acc)
        })
        .collect()
}

/// Index of a draw from the distribution with cumulative sums `cdf`.
pub(crate) fn draw(rng: &mut Rng, cdf: &[f64]) -> usize {
    let u = rng.uniform() * cdf[cdf.len() - 1];
    cdf.partition_point(|&c| c <= u).min(cdf.len() - 1)
}

/// Labels `o000`, `o001`, ... wide enough for `n` objects, sorting in id order.
pub fn object_labels(n: usize) -> Vec<String> {
    let width = n.saturating_sub(1).to_string().len().max(3);
    (0..n).map(|i| format!("o{i:0width$}")).collect()
}

/// Samples a world.
///
/// # Errors
/// [`Error::InvalidParam`] for a parameter out of range.
pub fn sample_world(params: &WorldParams) -> Result<World> {
    params.check()?;
    let mut rng = Rng::new(params.seed);
    let k = params.contexts;
    let phi: Vec<Vec<f64>> =
        (0..k).map(|_| dirichlet(&mut rng, params.beta, params.objects)).collect();
    let phi_cdf: Vec<Vec<f64>> = phi.iter().map(|r| cumulative(r)).collect();
    let poisson = match params.scene_size {
        SceneSize::Poisson(m) => Some(Poisson::new(m).expect("checked")),
        SceneSize::Fixed(_) => None,
    };
    let mut theta = Vec::with_capacity(params.scenes);
    let mut scenes = Vec::with_capacity(params.scenes);
    for _ in 0..params.scenes {
        let th = dirichlet(&mut rng, params.alpha, k);
        let th_cdf = cumulative(&th);
        let size = match (params.scene_size, &poisson) {
            (SceneSize::Fixed(n), _) => n,
            (_, Some(p)) => p.sample(&mut rng) as usize,
            _ => unreachable!(),
        };
        let objects = draw_scene(&mut rng, &th_cdf, &phi_cdf, size, params.presence_only);
        theta.push(th);
        scenes.push(Scene { objects, category: None });
    }
    let labels = object_labels(params.objects);
    let corpus = Corpus { vocabulary: Vocabulary::from_labels(&labels), scenes };
    let truth = Truth {
        format: Truth::FORMAT.into(),
        format_version: Truth::FORMAT_VERSION,
        k,
        objects: labels,
        alpha: params.alpha,
        beta: params.beta,
        phi,
        theta,
    };
    Ok(World { truth, corpus })
}

/// One scene: a context per position, then an object from that context.
/// Presence-only scenes redraw repeats until `size` distinct objects are in,
/// giving up after `50 * size` draws (a context mix whose support is smaller
/// than `size` would otherwise never finish).
fn draw_scene(
    rng: &mut Rng,
    theta_cdf: &[f64],
    phi_cdf: &[Vec<f64>],
    size: usize,
    presence_only: bool,
) -> Vec<u32> {
    let mut objects = Vec::with_capacity(size);
    let mut draws = 0usize;
    while objects.len() < size {
        if presence_only && draws >= 50 * size {
            break;
        }
        draws += 1;
        let c = draw(rng, theta_cdf);
        let o = draw(rng, &phi_cdf[c]) as u32;
        if presence_only && objects.contains(&o) {
            continue;
        }
        objects.push(o);
    }
    objects
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_that_would_exhaust_memory_are_refused_before_sampling() {
        let ok = WorldParams::new(10, 5);
        assert!(ok.check_sizes().is_ok());
        let too_many = |p: WorldParams, what: &str| {
            let e = p.check_sizes().unwrap_err().to_string();
            assert!(e.contains(what), "{e}");
        };
        too_many(WorldParams { contexts: crate::MAX_CONTEXTS + 1, ..ok.clone() }, "contexts");
        too_many(WorldParams { objects: MAX_PHI / 10 + 1, ..ok.clone() }, "contexts x objects");
        too_many(WorldParams { scene_size: SceneSize::Fixed(2_000_000), ..ok.clone() }, "scene");
        too_many(WorldParams { scene_size: SceneSize::Poisson(f64::NAN), ..ok }, "scene-size");
    }

    #[test]
    fn dirichlet_sums_to_one_and_has_the_right_mean_and_sparsity() {
        let mut rng = Rng::new(1);
        let n = 1000;
        let mut mean = vec![0.0; n];
        let reps = 200;
        let mut big = 0usize;
        for _ in 0..reps {
            let p = dirichlet(&mut rng, 0.01, n);
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-9);
            assert!(p.iter().all(|x| x.is_finite() && *x >= 0.0));
            big += p.iter().filter(|&&x| x > 1e-3).count();
            for (m, x) in mean.iter_mut().zip(&p) {
                *m += x / reps as f64;
            }
        }
        // E[p_i] = 1/n for every i; the average over outcomes and reps of a
        // symmetric Dirichlet is exactly 1/n, so check its spread instead:
        // the mean of the first half of the coordinates is near 1/2.
        let half: f64 = mean[..n / 2].iter().sum();
        assert!((half - 0.5).abs() < 0.08, "{half}");
        // With beta = 0.01 over 1000 objects a context concentrates on some
        // tens of objects (`../shared/docs/replication.md`: about 80 are used per context).
        let per_context = big as f64 / reps as f64;
        assert!((10.0..150.0).contains(&per_context), "{per_context}");
    }

    #[test]
    fn dirichlet_with_large_concentration_is_near_uniform() {
        let mut rng = Rng::new(2);
        let p = dirichlet(&mut rng, 1000.0, 10);
        assert!(p.iter().all(|x| (x - 0.1).abs() < 0.02), "{p:?}");
    }

    #[test]
    fn world_statistics_match_the_parameters() {
        let mut params = WorldParams::new(4, 3000);
        params.objects = 50;
        params.beta = 0.5;
        params.scene_size = SceneSize::Fixed(40);
        params.seed = 11;
        let w = sample_world(&params).unwrap();
        assert_eq!(w.corpus.len(), 3000);
        assert!(w.corpus.scenes().iter().all(|s| s.objects.len() == 40));
        // The empirical object frequencies match sum_s theta_s phi.
        let mut expected = vec![0.0; 50];
        let mut seen = vec![0.0; 50];
        for (s, th) in w.corpus.scenes().iter().zip(&w.truth.theta) {
            for (c, t) in th.iter().enumerate() {
                for (o, e) in expected.iter_mut().enumerate() {
                    *e += t * w.truth.phi[c][o] * 40.0;
                }
            }
            for &o in &s.objects {
                seen[o as usize] += 1.0;
            }
        }
        let total: f64 = seen.iter().sum();
        let tv: f64 =
            seen.iter().zip(&expected).map(|(a, b)| (a - b).abs()).sum::<f64>() / (2.0 * total);
        assert!(tv < 0.02, "total variation {tv}");
        // theta ~ Dir(alpha): E[theta_c] = 1/k and E[theta_c^2] = (alpha+1)/(k(k alpha + 1)).
        let m2: f64 = w.truth.theta.iter().map(|t| t[0] * t[0]).sum::<f64>() / 3000.0;
        let want = (0.9 + 1.0) / (4.0 * (4.0 * 0.9 + 1.0));
        assert!((m2 - want).abs() < 0.01, "{m2} vs {want}");
    }

    #[test]
    fn poisson_sizes_and_presence_only() {
        let mut params = WorldParams::new(3, 2000);
        params.scene_size = SceneSize::Poisson(12.0);
        params.presence_only = true;
        let w = sample_world(&params).unwrap();
        let sizes: Vec<usize> = w.corpus.scenes().iter().map(|s| s.objects.len()).collect();
        let mean = sizes.iter().sum::<usize>() as f64 / sizes.len() as f64;
        let var =
            sizes.iter().map(|&s| (s as f64 - mean).powi(2)).sum::<f64>() / sizes.len() as f64;
        assert!((mean - 12.0).abs() < 0.3, "{mean}");
        assert!((var - 12.0).abs() < 1.5, "{var}");
        for s in w.corpus.scenes() {
            let mut o = s.objects.clone();
            o.sort();
            o.dedup();
            assert_eq!(o.len(), s.objects.len(), "a repeated object in a presence-only scene");
        }
    }

    #[test]
    fn same_seed_same_world() {
        let p = WorldParams { seed: 5, ..WorldParams::new(3, 20) };
        let (a, b) = (sample_world(&p).unwrap(), sample_world(&p).unwrap());
        assert_eq!(a.corpus, b.corpus);
        assert_eq!(a.truth, b.truth);
        let c = sample_world(&WorldParams { seed: 6, ..p }).unwrap();
        assert_ne!(a.corpus, c.corpus);
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(sample_world(&WorldParams::new(0, 5)).is_err());
        assert!(sample_world(&WorldParams { alpha: -1.0, ..WorldParams::new(2, 5) }).is_err());
        assert!(sample_world(&WorldParams { beta: f64::NAN, ..WorldParams::new(2, 5) }).is_err());
        assert!(sample_world(&WorldParams { objects: 0, ..WorldParams::new(2, 5) }).is_err());
    }
}
