//! The hidden-unit counts an iRBM ends with on presence-only synthetic
//! worlds (100 objects, 8 a scene, 600 scenes, alpha 0.1, beta 0.02) at
//! k = 2, 3, 5, 8, 10, three seeds each: the figures in `Irbm`'s docs.
//! Settings from the environment, to compare growth rules:
//! `Z`, `NOVELTY`, `WARMUP` (e.g. `WARMUP=1000000` turns the z test off,
//! `NOVELTY=0.000001` the novelty test).
//!
//! cargo run --release -p cinet-rbm --example count

use cinet_lda::synth::{sample_world, SceneSize, WorldParams};
use cinet_rbm::{Irbm, IrbmParams};

fn env(name: &str, default: f64) -> f64 {
    std::env::var(name).ok().and_then(|x| x.parse().ok()).unwrap_or(default)
}

fn main() {
    let d = IrbmParams::default();
    let params = IrbmParams {
        z: env("Z", d.z),
        novelty: env("NOVELTY", d.novelty),
        warmup: env("WARMUP", d.warmup as f64) as usize,
        ..d
    };
    for k in [2, 3, 5, 8, 10] {
        let counts: Vec<usize> = (1..=3)
            .map(|seed| {
                let wp = WorldParams {
                    objects: 100,
                    scene_size: SceneSize::Fixed(8),
                    alpha: 0.1,
                    beta: 0.02,
                    presence_only: true,
                    seed,
                    ..WorldParams::new(k, 600)
                };
                let world = sample_world(&wp).expect("valid world");
                Irbm::fit(&world.corpus, params.clone()).expect("valid params").hidden()
            })
            .collect();
        println!("k = {k:2}: units {counts:?}");
    }
}
