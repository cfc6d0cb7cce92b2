//! `cinet demo`: the first thing a new user runs. Samples a world with a
//! known number of contexts, runs the online loop with the default network
//! over its scenes, shows the contexts growing scene by scene and where the
//! loop stopped against the truth, and plots it.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Result;
use cinet::context_model::ContextModel;
use cinet::online;
use cinet::policy::{CinetPolicy, Policy};
use cinet_experiments::plot::{write_panels, Plot, Series};
use cinet_lda::{recovery, synth};
use serde_json::json;

use crate::resolve::Demo;

pub fn run(a: Demo) -> Result<()> {
    let start = Instant::now();
    let world = synth::sample_world(&a.world)?;
    let (contexts, scenes) = (a.world.contexts, a.world.scenes);
    let vocab = &world.corpus.vocabulary();
    let mut model = ContextModel::new(a.model.clone())?;
    let mut policy = CinetPolicy { net: cinet::net::default_net(), threshold: 0.5 };
    if !a.json {
        crate::outln!(
            "A world with {} contexts (hidden from the robot): {} scenes of 100 objects from a vocabulary of 1000.",
            contexts, scenes
        );
        crate::outln!("The robot starts with one context and asks its network after each scene from scene {} on (after each new context, once 10% more scenes are in).\n", a.warmup);
    }
    let schedule = crate::resolve::schedule(a.warmup, 1)?;
    let mut steps = vec![];
    for (i, s) in world.corpus.scenes().iter().enumerate() {
        let labels: Vec<&str> = s.objects.iter().map(|&o| vocab.label(o)).collect();
        let st = online::scheduled_step(&mut model, &labels, &mut policy, &schedule);
        if !a.json && (st.grew || (i + 1) % 100 == 0) {
            let bar = "#".repeat(st.contexts);
            let what = if st.grew {
                format!("p(add) = {}: added a context", crate::p_text(st.p_increment))
            } else {
                format!("p(add) = {}", crate::p_text(st.p_increment))
            };
            crate::outln!("scene {:4}: {:2} contexts {bar:<12} {what}", i + 1, st.contexts);
        }
        steps.push(st);
    }
    let found = model.contexts();
    let lda = model.lda();
    let r =
        recovery::recover(&lda.p_object_given_context(), &world.truth.phi_over(lda.vocabulary()))?;
    let stem = plot(&a, &steps, found)?;
    let seconds = start.elapsed().as_secs_f64();
    if a.json {
        crate::print_json(&json!({
            "true_contexts": contexts, "contexts": found, "scenes": scenes,
            "increments": steps.iter().filter(|s| s.grew).map(|s| s.scene).collect::<Vec<_>>(),
            "mean_tv": r.mean_tv, "worst_tv": r.worst_tv, "seconds": seconds, "policy": policy.name(),
        }));
        return Ok(());
    }
    let verdict = if found == contexts {
        "exactly the truth".to_string()
    } else {
        format!("the truth is {contexts}")
    };
    crate::outln!("\nThe loop settled on {found} contexts: {verdict}.");
    crate::outln!(
        "Its contexts match the true ones to a mean total variation of {:.3} (worst {:.3}; 0 is exact, 1 disjoint).",
        r.mean_tv, r.worst_tv
    );
    crate::outln!("Plot: {}.png and .svg ({seconds:.1} s in all).", stem.display());
    Ok(())
}

/// Plots the contexts and the system entropy scene by scene into
/// `OUT/demo.svg` and `.png`; returns the stem `OUT/demo`.
fn plot(a: &Demo, steps: &[online::Step], found: usize) -> Result<PathBuf> {
    std::fs::create_dir_all(&a.out)?;
    let series = |name: &str, f: &dyn Fn(&online::Step) -> f64| Series {
        name: name.into(),
        points: steps.iter().map(|s| ((s.scene + 1) as f64, f(s))).collect(),
        band: vec![],
    };
    let panels = [
        Plot {
            title: format!("contexts as scenes arrive (true k = {})", a.world.contexts),
            x_label: "scenes seen".into(),
            y_label: "contexts".into(),
            series: vec![series("cinet", &|s| s.contexts as f64)],
            y_range: Some((0.0, (found.max(a.world.contexts) + 2) as f64)),
            x_range: None,
            vlines: vec![(a.warmup as f64, "first decision".into())],
        },
        Plot {
            title: "system entropy".into(),
            x_label: "scenes seen".into(),
            y_label: "H (nats)".into(),
            series: vec![series("cinet", &|s| s.entropy)],
            y_range: None,
            x_range: None,
            vlines: vec![],
        },
    ];
    let stem = a.out.join("demo");
    write_panels(&panels, 2, &stem)?;
    Ok(stem)
}
