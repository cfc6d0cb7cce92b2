//! Loads the two real scene files of `shared/data/` and checks facts about
//! them (counts verified with an independent Python reading of the files).
//! Where the data directory is absent (a clone without its sibling
//! `shared/`), each test prints a note and passes.

use std::collections::{HashMap, HashSet};
use std::path::PathBuf;
use std::time::Instant;

use cinet_lda::scenes::{read_corpus, ReadOptions, ReadReport};

/// `<repo>/../shared/data/<rel>`, if it exists.
fn data_file(rel: &str) -> Option<PathBuf> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data").join(rel);
    if path.exists() {
        Some(path)
    } else {
        eprintln!("note: {} is absent; skipping this test", path.display());
        None
    }
}

fn load(rel: &str, category: &str) -> Option<ReadReport> {
    let path = data_file(rel)?;
    let start = Instant::now();
    let report = read_corpus(&path, &ReadOptions::default().with_category(category)).unwrap();
    eprintln!("read {} scenes from {rel} in {:?}", report.corpus.len(), start.elapsed());
    Some(report)
}

fn category_sizes(report: &ReadReport) -> HashMap<Option<&str>, usize> {
    let mut sizes = HashMap::new();
    for s in report.corpus.scenes() {
        *sizes.entry(s.category.as_deref()).or_default() += 1;
    }
    sizes
}

#[test]
fn sunrgbd_scenes() {
    let Some(r) = load("sunrgbd/scenes.jsonl", "scene_type") else { return };
    let c = &r.corpus;
    assert_eq!((c.len(), r.lines, r.blank_lines, r.skipped.len()), (10_335, 10_335, 0, 0));
    assert_eq!(c.vocabulary().len(), 4_705);
    assert_eq!(c.tokens(), 86_577);
    // Presence only: no label repeats within a scene.
    assert!(c
        .scenes()
        .iter()
        .all(|s| s.objects.iter().collect::<HashSet<_>>().len() == s.objects.len()));
    // One empty scene, index 7965 (`"objects": []`), kept.
    let empty: Vec<usize> = (0..c.len()).filter(|&i| c.scenes()[i].objects.is_empty()).collect();
    assert_eq!(empty, [7964]);
    // 45 scene types; the 40 `null` scene types read as no category.
    let sizes = category_sizes(&r);
    assert_eq!(sizes.len(), 46);
    assert_eq!(sizes[&None], 40);
    assert_eq!(
        (sizes[&Some("bedroom")], sizes[&Some("office")], sizes[&Some("idk")]),
        (1082, 1040, 274)
    );
    // `unknown` is a label in 663 scenes. data/README.md says `wall` and
    // `floor` are missing from every scene; the file has them in a few
    // (as cleaned labels, never as raw labels): wall in 5 scenes, floor in 9.
    let in_scenes = |label: &str| {
        let id = c.vocabulary().id(label).unwrap();
        c.scenes().iter().filter(|s| s.objects.contains(&id)).count()
    };
    assert_eq!((in_scenes("unknown"), in_scenes("wall"), in_scenes("floor")), (663, 5, 9));
}

#[test]
fn ai2thor_floorplans() {
    let Some(r) = load("ai2thor/floorplans.jsonl", "room_type") else { return };
    let c = &r.corpus;
    assert_eq!((c.len(), r.skipped.len()), (120, 0));
    assert_eq!(c.vocabulary().len(), 110);
    assert_eq!(c.tokens(), 3_603);
    let sizes = category_sizes(&r);
    let expected: HashMap<Option<&str>, usize> =
        ["kitchen", "living_room", "bedroom", "bathroom"].map(|t| (Some(t), 30)).into();
    assert_eq!(sizes, expected);
    // Kitchens are FloorPlan1-30, the first 30 lines.
    assert!(c.scenes()[..30].iter().all(|s| s.category.as_deref() == Some("kitchen")));
}

#[test]
fn the_wrong_category_field_gives_no_categories() {
    // AI2-THOR has no `scene_type`: every category is None, nothing fails.
    let Some(r) = load("ai2thor/floorplans.jsonl", "scene_type") else { return };
    assert_eq!(r.corpus.len(), 120);
    assert!(r.corpus.scenes().iter().all(|s| s.category.is_none()));
}
