//! `estimate --policy heldout` end to end on real detections: AI2-THOR's
//! 120 rooms of four types, read from `../shared/data/` (skipped with a note
//! where the data directory is absent).

#[allow(dead_code)] // each test binary uses a part of the helpers
mod util;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use util::{one_json, Dir};

/// AI2-THOR's rooms, if the data directory is there (a note otherwise).
fn ai2thor() -> Option<PathBuf> {
    let data = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data/ai2thor/floorplans.jsonl");
    if !data.exists() {
        eprintln!("note: {} is absent; skipping this test", data.display());
        return None;
    }
    Some(data)
}

/// `cinet reproduce real` on AI2-THOR alone (`data`: its scenes file), written to `out/`
/// in `d`, with `flags`; its JSON.
fn real_on_ai2(d: &Dir, data: &Path, flags: &[&str]) -> serde_json::Value {
    let folder = data.parent().unwrap().parent().unwrap().to_str().unwrap();
    let base = ["reproduce", "real", "--data", folder, "--sets", "ai2", "--out", "out", "--json"];
    one_json(&d.run(&[&base[..], flags].concat(), ""))
}

#[test]
fn the_held_out_criterion_finds_the_room_types_of_ai2thor() {
    let Some(data) = ai2thor() else { return };
    let d = Dir::new("heldout");
    let path = data.to_str().unwrap();
    // One alpha (the one the full criterion picks here) keeps the test short.
    let args = ["estimate", "--scenes", path, "--policy", "heldout", "--alpha", "0.1", "--json"];
    let v = one_json(&d.run(&args, ""));
    let k = v["contexts"].as_u64().unwrap() as usize;
    assert!((3..=6).contains(&k), "{k} contexts for 4 room types");
    assert_eq!(v["alpha"], 0.1);
    assert!(v["trace"].as_array().unwrap().iter().all(|t| t["score"].is_f64()), "{v}");
    // Each context found is mostly one room type.
    let rooms: Vec<String> = std::fs::read_to_string(&data)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()["room_type"].to_string())
        .collect();
    let assigned = v["assignments"].as_array().unwrap();
    assert_eq!(assigned.len(), rooms.len());
    let mut counts: HashMap<u64, HashMap<&str, usize>> = HashMap::new();
    for (c, r) in assigned.iter().zip(&rooms) {
        *counts.entry(c.as_u64().unwrap()).or_default().entry(r).or_default() += 1;
    }
    let majority: usize = counts.values().map(|m| m.values().max().unwrap()).sum();
    let purity = majority as f64 / rooms.len() as f64;
    assert!(purity > 0.9, "purity {purity}: {counts:?}");
    // `run` over the same rooms, in file order, with the same alpha: it
    // counts at 100 scenes, grows or sheds one context a settled decision,
    // and at the end of the input counts all 120 and moves the model there.
    let args = ["run", "--scenes", path, "--policy", "heldout", "--alpha", "0.1", "--json"];
    let out = d.run(&args, "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    let last: serde_json::Value = serde_json::from_str(text.lines().last().unwrap()).unwrap();
    let s = &last["summary"];
    assert_eq!(s["policy"], "heldout");
    assert_eq!(s["settled"]["scenes"], 120, "{s}");
    assert_eq!(s["settled"]["contexts"], s["contexts"], "{s}");
    assert_eq!(s["contexts"].as_u64(), Some(k as u64), "run and estimate: {s}");
    let steps = text.lines().count() - 1;
    assert_eq!(steps, 120);
}

#[test]
fn reproduce_real_measures_counts_against_the_fixed_k_yardstick_on_ai2thor() {
    let Some(data) = ai2thor() else { return };
    let d = Dir::new("real");
    let flags = [
        "--policies",
        "fixed:3",
        "--fixed-kmax",
        "7",
        "--fig7-kmax",
        "3",
        "--seeds",
        "2",
        "--write-sets",
    ];
    let v = real_on_ai2(&d, &data, &flags);
    let set = &v["sets"][0];
    assert_eq!((set["set"].as_str(), set["categories"].as_u64()), (Some("ai2"), Some(4)));
    // Held-out prediction alone, no categories, puts the best plain LDA at about the 4 room types.
    let best = set["best_fixed_k"].as_u64().unwrap();
    assert!((3..=5).contains(&best), "best fixed K {best}");
    let rows = set["rows"].as_array().unwrap();
    let row =
        |name: &str| rows.iter().find(|r| r["policy"] == name).unwrap_or_else(|| panic!("{v}"));
    assert_eq!(
        (row("fixed:3")["estimate"].as_u64(), row("fixed:3")["run"].as_u64()),
        (Some(3), Some(3))
    );
    // At the number of room types and a low alpha, the contexts are the room types.
    let four = row("fixed:4 alpha 0.1");
    assert!(four["nmi"].as_f64().unwrap() > 0.9, "{v}");
    assert!(four["nmi_infer"].as_f64().unwrap() > 0.9, "{v}");
    assert!(rows.iter().all(|r| r["gap_percent"].as_f64().unwrap() >= 0.0));
    // Every row fitted from seeds 0 and 1, the first being the row's own figures.
    for r in rows {
        let seeds = r["seeds"].as_array().unwrap();
        assert_eq!(seeds.iter().map(|f| f["seed"].as_u64().unwrap()).collect::<Vec<_>>(), [0, 1]);
        for field in ["estimate", "run", "nmi", "nmi_infer"] {
            assert_eq!(seeds[0][field], r[field], "{field}: {r}");
        }
    }
    assert!(row("fixed:4 alpha 0.1")["seeds"][1]["nmi"].as_f64().unwrap() > 0.8, "{v}");
    let per_seed = std::fs::read_to_string(d.path("out/real-seeds.csv")).unwrap();
    assert_eq!(per_seed.lines().count(), 1 + 2 * rows.len(), "{per_seed}");
    let md = std::fs::read_to_string(d.path("out/real.md")).unwrap();
    assert!(md.contains("The same from seeds 0, 1"), "{md}");
    let scenes = std::fs::read_to_string(d.path("out/ai2.jsonl")).unwrap();
    assert_eq!(scenes.lines().count(), 120);
    // Scene reasoning on a held-out fifth: each model grown on the other 96 rooms.
    let r = &set["reasoning"];
    assert_eq!((r["train_scenes"].as_u64(), r["test_scenes"].as_u64()), (Some(96), Some(24)));
    assert!(r["trials"].as_u64().unwrap() >= 1000, "{r}");
    let methods: Vec<&str> =
        r["rows"].as_array().unwrap().iter().map(|x| x["method"].as_str().unwrap()).collect();
    let score = |prefix: &str, field: &str| {
        let i = methods.iter().position(|m| m.starts_with(prefix)).unwrap_or_else(|| panic!("{r}"));
        r["rows"][i][field].as_f64().unwrap()
    };
    let yardstick = format!("fixed K = {best} (the yardstick's best)");
    // A room's missing object is far easier to guess from its contexts than from popularity.
    assert!(score(&yardstick, "missing_top5") > score("popularity", "missing_top5") + 0.3, "{r}");
    assert!(score("fixed:3", "intruder") > score("popularity", "intruder"), "{r}");
    assert!(methods.contains(&"co-occurrence") && methods[0] == "popularity", "{methods:?}");
    // Each row's lead over co-occurrence on the same trials: none for itself.
    let vs = |prefix: &str| &r["rows"][methods.iter().position(|m| m.starts_with(prefix)).unwrap()];
    assert!(vs("co-occurrence")["vs_cooccurrence"].is_null(), "{r}");
    let lead = &vs(&yardstick)["vs_cooccurrence"];
    let diff = score(&yardstick, "missing_top5") - score("co-occurrence", "missing_top5");
    assert!((lead["missing_top5"].as_f64().unwrap() - diff).abs() < 1e-9, "{r}");
    assert!(lead["intruder_half"].as_f64().unwrap() > 0.0, "{r}");
    assert!(md.contains("less co-occurrence's"), "{md}");
    let csv = std::fs::read_to_string(d.path("out/real-reasoning.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + methods.len(), "{csv}");
    assert!(md.contains("Scene reasoning: 24 scenes held out"), "{md}");
    for f in ["real.md", "real.csv", "real-figures.csv", "real-figures.svg", "real-figures.png"] {
        assert!(d.path(&format!("out/{f}")).exists(), "{f}");
    }
}

#[test]
fn reproduce_real_says_so_when_no_held_out_scene_makes_a_trial() {
    let Some(data) = ai2thor() else { return };
    let d = Dir::new("real-no-trials");
    // Kept only if in 110 of the 120 rooms: the few objects left are in nearly every room,
    // so no held-out room has both an object to remove and one absent to intrude.
    let flags =
        ["--policies", "fixed:2", "--min-scenes", "110", "--fixed-kmax", "3", "--fig7-kmax", "2"];
    let v = real_on_ai2(&d, &data, &flags);
    let r = &v["sets"][0]["reasoning"];
    assert_eq!(
        (r["trials"].as_u64(), r["rows"].as_array().map(Vec::len)),
        (Some(0), Some(0)),
        "{r}"
    );
    let md = std::fs::read_to_string(d.path("out/real.md")).unwrap();
    assert!(md.contains("No held-out scene can make a trial"), "{md}");
    let csv = std::fs::read_to_string(d.path("out/real-reasoning.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1, "the header alone: {csv}");
}

#[test]
fn reproduce_like_puts_the_calibrated_world_nearer_the_real_one_than_the_paper_generator() {
    let Some(data) = ai2thor() else { return };
    let d = Dir::new("like");
    let folder = data.parent().unwrap().parent().unwrap().to_str().unwrap().to_owned();
    let args = ["reproduce", "like", "--data", &folder, "--sweeps", "100", "--out", "out"];
    let out = d.run(&args, "");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let md = std::fs::read_to_string(d.path("out/like.md")).unwrap();
    // Each world's row: real, calibrated, paper generator.
    let rows: Vec<Vec<f64>> = md
        .lines()
        .filter(|l| {
            ["| real |", "| calibrated |", "| paper generator |"].iter().any(|p| l.starts_with(p))
        })
        .map(|l| l.split('|').skip(2).filter_map(|x| x.trim().parse().ok()).collect())
        .collect();
    assert_eq!(rows.len(), 6, "{md}");
    for set in rows.chunks(3) {
        let (real, like, paper) = (&set[0], &set[1], &set[2]);
        // Sizes drawn from the real ones.
        assert!((like[1] - real[1]).abs() < 0.1 * real[1], "{md}");
        // The few objects in most scenes: the paper's generator has no such objects.
        assert!((like[3] - real[3]).abs() < (paper[3] - real[3]).abs(), "{md}");
    }
    for f in ["like.md", "like.csv", "like.svg", "like.png"] {
        assert!(d.path(&format!("out/{f}")).exists(), "{f}");
    }
}
