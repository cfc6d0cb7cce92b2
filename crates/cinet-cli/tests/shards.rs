//! The dataset build on a cluster (issue 11): four shards built by four
//! processes at once, as a Kubernetes Indexed Job or a Slurm array runs them
//! (`deploy/`), then merged, give the one-process build byte for byte.

#[allow(dead_code)] // These tests need only `Dir`'s `new`, `path`, `write` and `run`.
mod util;

use std::process::Command;

use util::Dir;

#[test]
fn four_shard_processes_merge_into_the_one_process_build_byte_for_byte() {
    let d = Dir::new("shards");
    let small = [
        "dataset",
        "--train-worlds",
        "14",
        "--test-worlds",
        "3",
        "--scenes",
        "60",
        "--scene-size",
        "12",
        "--k-max",
        "4",
        "--seed",
        "11",
        "--quiet",
    ];
    let one = d.run(&[&small[..], &["--out", "one.bin"]].concat(), "");
    assert!(one.status.success(), "{}", String::from_utf8_lossy(&one.stderr));
    let shards: Vec<String> = (0..4).map(|i| format!("shard-{i}.bin")).collect();
    let running: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(i, out)| {
            Command::new(env!("CARGO_BIN_EXE_cinet"))
                .args(small)
                .args(["--shard", &format!("{i}/4"), "--threads", "1", "--out", out])
                .current_dir(d.path(""))
                .spawn()
                .unwrap()
        })
        .collect();
    for mut child in running {
        assert!(child.wait().unwrap().success());
    }
    // The merge takes the shards in any order.
    let mut merge = vec!["dataset", "--merge"];
    merge.extend(shards.iter().rev().map(String::as_str));
    let merged = d.run(&[&merge[..], &["--out", "merged.bin", "--quiet"]].concat(), "");
    assert!(merged.status.success(), "{}", String::from_utf8_lossy(&merged.stderr));
    let (a, b) =
        (std::fs::read(d.path("one.bin")).unwrap(), std::fs::read(d.path("merged.bin")).unwrap());
    assert!(a.len() > 1000, "a dataset of some size: {} bytes", a.len());
    assert!(a == b, "merged {} bytes against {} from one process", b.len(), a.len());
    // A shard alone is not the whole.
    assert_ne!(std::fs::read(d.path("shard-0.bin")).unwrap(), a);
}

#[test]
fn calibrated_worlds_shard_and_merge_too_and_another_file_does_not_merge() {
    let d = Dir::new("shards-like");
    let rooms =
        [["cup", "plate", "fridge", "sink", "oven"], ["bed", "lamp", "pillow", "desk", "book"]];
    let real: String = (0..60)
        .map(|i| {
            let room = &rooms[i % 2];
            let labels: Vec<String> =
                (0..2 + i % 3).map(|j| format!("\"{}\"", room[(i + j) % 5])).collect();
            format!("{{\"objects\": [{}]}}\n", labels.join(", "))
        })
        .collect();
    d.write("real.jsonl", &real);
    d.write("other.jsonl", &real.replace("lamp", "torch"));
    let small = ["dataset", "--train-worlds", "6", "--test-worlds", "2", "--scenes", "40"];
    let like = ["--scene-size", "10", "--k-max", "3", "--like-share", "0.5", "--like-sweeps", "20"];
    let build = |file: &str, extra: &[&str], out: &str| {
        let args = [&small[..], &like[..], &["--like", file, "--quiet", "--out", out], extra];
        let o = d.run(&args.concat(), "");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    build("real.jsonl", &[], "one.bin");
    build("real.jsonl", &["--shard", "0/2"], "s0.bin");
    build("real.jsonl", &["--shard", "1/2"], "s1.bin");
    build("other.jsonl", &["--shard", "1/2"], "o1.bin");
    let merged =
        d.run(&["dataset", "--merge", "s0.bin", "s1.bin", "--out", "m.bin", "--quiet"], "");
    assert!(merged.status.success(), "{}", String::from_utf8_lossy(&merged.stderr));
    assert!(std::fs::read(d.path("one.bin")).unwrap() == std::fs::read(d.path("m.bin")).unwrap());
    let mixed = d.run(&["dataset", "--merge", "s0.bin", "o1.bin", "--out", "x.bin"], "");
    assert!(!mixed.status.success());
    assert!(String::from_utf8_lossy(&mixed.stderr).contains("other parameters"));
    // A share out of [0, 1] is refused before anything is built.
    let bad = d.run(
        &[&small[..], &["--like", "real.jsonl", "--like-share", "2", "--out", "b.bin"]].concat(),
        "",
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("like-share"));
}
