//! The dataset build on a cluster (issue 11): four shards built by four
//! processes at once, as a Kubernetes Indexed Job or a Slurm array runs them
//! (`deploy/`), then merged, give the one-process build byte for byte.

#[allow(dead_code)] // This test needs only `Dir`'s `new`, `path` and `run`.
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
