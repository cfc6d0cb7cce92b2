//! Issue 14, "Nothing lost, nothing panics", case by case at the binary:
//! signals and a closed pipe during `run` save what was learned, outputs
//! are checked before any work, empty corpora and damaged models are
//! refused, resume is exact for rule-ambiguity, and sizes are bounded.

mod util;

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};

use serde_json::Value;
use util::Dir;

fn cinet() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cinet"))
}

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Scene lines of a small seeded world.
fn world(d: &Dir, name: &str, scenes: usize, seed: u64) -> String {
    let (n, s) = (scenes.to_string(), seed.to_string());
    let args = ["synth", "--contexts", "3", "--scenes", &n, "--objects", "50"];
    let out =
        d.run(&[&args[..], &["--scene-size", "10", "--seed", &s, "--out", name]].concat(), "");
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::read_to_string(d.path(name)).unwrap()
}

/// The number of scenes in a context model file.
fn scenes_in(path: &std::path::Path) -> usize {
    let v: Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    v["lda"]["scenes"].as_array().unwrap().len()
}

/// Case 1: a signal during a streamed `run` leaves a model that `--resume`
/// accepts and that holds every scene learned before it.
#[test]
fn issue_14_a_signal_during_a_stream_saves_every_scene_learned() {
    let d = Dir::new("robust-signal");
    let text = world(&d, "w.jsonl", 40, 1);
    for (signal, name) in [(2, "INT"), (15, "TERM"), (1, "HUP")] {
        let model = d.path(&format!("{name}.json"));
        let mut child = cinet()
            .args(["run", "--scenes", "-", "--json", "--warmup", "10", "--out"])
            .arg(&model)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // The detector keeps its pipe open: the input never ends.
        let mut stdin = child.stdin.take().unwrap();
        stdin.write_all(text.as_bytes()).unwrap();
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        for _ in 0..40 {
            lines.next().unwrap().unwrap();
        }
        let (sig, pid) = (format!("-{name}"), child.id().to_string());
        assert!(Command::new("kill").args([&sig, &pid]).status().unwrap().success());
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(128 + signal), "{name}: {}", stderr(&out));
        assert!(stderr(&out).contains(&format!("SIG{name} after 40 scenes")), "{}", stderr(&out));
        assert_eq!(scenes_in(&model), 40, "{name}");
        drop(stdin);
        let more = d.write("more.jsonl", &text[..text.find('\n').unwrap() + 1]);
        let m = model.to_str().unwrap();
        let out =
            d.run(&["run", "--scenes", more.to_str().unwrap(), "--resume", m, "--out", m], "");
        assert!(out.status.success(), "{}", stderr(&out));
        assert_eq!(scenes_in(&model), 41);
    }
}

/// Case 3 and 10: a closed output pipe (`| head -1`) ends every command
/// quietly with exit 0, and `run` saves first.
#[test]
fn issue_14_a_closed_pipe_is_a_quiet_exit_0_and_run_saves_first() {
    let d = Dir::new("robust-pipe");
    let text = world(&d, "w.jsonl", 30, 2);
    let model = d.path("m.json");
    let mut child = cinet()
        .args(["run", "--scenes", "-", "--json", "--out"])
        .arg(&model)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The reader is gone before the first line is written.
    drop(child.stdout.take());
    child.stdin.take().unwrap().write_all(text.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stderr(&out), "");
    assert!(scenes_in(&model) >= 1);
    let w = d.path("w.jsonl");
    let w = w.to_str().unwrap();
    for args in [
        &["fit", "--scenes", w, "--contexts", "2"][..],
        &["estimate", "--scenes", w, "--json"][..],
        &["synth", "--contexts", "2", "--scenes", "10", "--out", "s.jsonl"][..],
    ] {
        let mut child = cinet()
            .args(args)
            .current_dir(d.path(""))
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
        // Quiet about the pipe; a note on the scenes themselves may stand.
        let err = stderr(&out);
        let errors: Vec<&str> = err.lines().filter(|l| !l.starts_with("cinet: note:")).collect();
        assert!(errors.is_empty(), "{args:?}: {err}");
    }
}

/// Case 3: an output that cannot be written is refused before any work.
#[test]
fn issue_14_outputs_are_checked_before_any_work() {
    let d = Dir::new("robust-out");
    let w = d.write("w.jsonl", "{\"objects\": [\"a\", \"b\"]}\n");
    let w = w.to_str().unwrap();
    let runs: [&[&str]; 7] = [
        &["run", "--scenes", w, "--out", "no/such/dir/m.json"],
        &["run", "--scenes", w, "--out", "/dev/full"],
        &["estimate", "--scenes", w, "--out", "no/such/dir/m.json"],
        &["fit", "--scenes", w, "--contexts", "2", "--out", "no/such/dir/m.json"],
        &["synth", "--contexts", "2", "--scenes", "5", "--out", "no/such/dir/c.jsonl"],
        &["train", "--dataset", "ds.bin", "--out", "no/such/dir/n.safetensors"],
        &["dataset", "--train-worlds", "1", "--test-worlds", "1", "--out", "no/dir/d.bin"],
    ];
    for args in runs {
        // A run that started would print a line for the scene.
        let out = d.run(args, "");
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?} did work first");
        let target = args.last().unwrap();
        assert!(stderr(&out).contains(target), "{args:?}: {}", stderr(&out));
    }
}

/// Case 4: a corpus without objects is an error naming the file.
#[test]
fn issue_14_empty_input_is_an_error_naming_the_file() {
    let d = Dir::new("robust-empty");
    for (name, text) in
        [("none.jsonl", ""), ("blank.jsonl", "\n\n"), ("e.jsonl", "{\"objects\":[]}\n")]
    {
        d.write(name, text);
        for args in [
            &["estimate", "--scenes", name][..],
            &["fit", "--scenes", name, "--contexts", "2", "--out", "f.json"][..],
        ] {
            let out = d.run(args, "");
            assert_eq!(out.status.code(), Some(1), "{args:?}");
            let e = stderr(&out);
            assert!(e.contains(name) && e.contains("no objects"), "{args:?}: {e}");
        }
        assert!(!d.path("f.json").exists(), "no empty model is saved");
    }
    let out = d.run(&["run", "--scenes", "none.jsonl", "--out", "r.json"], "");
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("none.jsonl: no scenes"), "{}", stderr(&out));
}

/// Case 5: rule-ambiguity's running statistics are saved, so a resumed run
/// goes on as the uninterrupted one. The second half comes from a world
/// of unknown objects, which the log-likelihood rule fires on at once:
/// without the statistics (the old file) it waited ten scenes.
#[test]
fn issue_14_rule_ambiguity_resumes_exactly() {
    let d = Dir::new("robust-ambiguity");
    let first = world(&d, "a.jsonl", 200, 1);
    let second = world(&d, "b.jsonl", 30, 2).replace("\"o0", "\"x0");
    d.write("b.jsonl", &second);
    d.write("ab.jsonl", &format!("{first}{second}"));
    let run = |args: &[&str]| -> Vec<String> {
        let base = ["run", "--policy", "rule-ambiguity", "--json"];
        let out = d.run(&[&base[..], args].concat(), "");
        assert!(out.status.success(), "{}", stderr(&out));
        let text = String::from_utf8(out.stdout).unwrap();
        text.lines().filter(|l| !l.contains("summary")).map(String::from).collect()
    };
    let whole = run(&["--scenes", "ab.jsonl"]);
    let mut resumed = run(&["--scenes", "a.jsonl", "--out", "m.json"]);
    resumed.extend(run(&["--scenes", "b.jsonl", "--resume", "m.json"]));
    assert_eq!(whole.len(), 230);
    assert_eq!(whole, resumed);
}

/// Case 7: a model file with a flipped digit is refused, not half-read.
#[test]
fn issue_14_a_damaged_model_file_is_refused() {
    let d = Dir::new("robust-digest");
    world(&d, "w.jsonl", 20, 3);
    let out = d.run(&["run", "--scenes", "w.jsonl", "--out", "m.json"], "");
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(d.path("m.json")).unwrap();
    let at = text.find("\"scenes\":[[").unwrap() + 11;
    let mut bytes = text.into_bytes();
    bytes[at] = if bytes[at] == b'1' { b'2' } else { b'1' };
    std::fs::write(d.path("bad.json"), &bytes).unwrap();
    let out = d.run(&["run", "--scenes", "w.jsonl", "--resume", "bad.json"], "");
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.contains("bad.json") && e.contains("digest mismatch"), "{e}");
}

/// Case 8: `fit --beta 1e20` reported -8,388,608-like sums; with phi
/// uniform the log-likelihood is -N ln V.
#[test]
fn issue_14_a_huge_beta_keeps_the_log_likelihood() {
    let d = Dir::new("robust-beta");
    world(&d, "w.jsonl", 100, 4);
    let out =
        d.run(&["fit", "--scenes", "w.jsonl", "--contexts", "3", "--beta", "1e20", "--json"], "");
    let v = util::one_json(&out);
    let v_objects = v["objects"].as_array().unwrap().len() as f64;
    let want = -1000.0 * v_objects.ln();
    let got = v["log_likelihood"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-6 * want.abs(), "{got} against {want}");
}

/// Case 9: `--resume` does not silently ignore model flags.
#[test]
fn issue_14_resume_refuses_flags_that_disagree_with_the_model() {
    let d = Dir::new("robust-resume-flags");
    world(&d, "w.jsonl", 20, 5);
    let out = d.run(&["run", "--scenes", "w.jsonl", "--out", "m.json", "--alpha", "0.7"], "");
    assert!(out.status.success(), "{}", stderr(&out));
    for (flag, value) in
        [("--alpha", "0.5"), ("--beta", "0.1"), ("--seed", "3"), ("--max-contexts", "9")]
    {
        let out = d.run(&["run", "--scenes", "w.jsonl", "--resume", "m.json", flag, value], "");
        assert_eq!(out.status.code(), Some(2), "{flag}");
        assert!(stderr(&out).contains("keeps its own settings"), "{}", stderr(&out));
    }
    let same =
        ["run", "--scenes", "w.jsonl", "--resume", "m.json", "--alpha", "0.7", "--seed", "0"];
    assert!(d.run(&same, "").status.success());
}

/// Case 10: sizes a user can mistype are refused with exit 2, and a shard
/// header naming shard 5 of 2 is refused, not indexed.
#[test]
fn issue_14_sizes_are_bounded_and_a_bad_shard_header_is_refused() {
    let d = Dir::new("robust-sizes");
    let out = d.run(&["train", "--dataset", "ds.bin", "--hidden", "100000", "--out", "n.st"], "");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let out = d.run(&["dataset", "--threads", "100000", "--out", "d.bin"], "");
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    for (flag, value) in
        [("--contexts", "100000"), ("--objects", "1000000000"), ("--scene-size", "1e12")]
    {
        let mut args = vec!["synth", "--contexts", "2", "--scenes", "5", "--out", "x.jsonl"];
        args.extend([flag, value]);
        let out = d.run(&args, "");
        assert_eq!(out.status.code(), Some(2), "{flag}: {}", stderr(&out));
    }
    let tiny =
        ["--train-worlds", "2", "--test-worlds", "1", "--scenes", "30", "--scene-size", "10"];
    let small = [&tiny[..], &["--k-max", "2", "--sweeps", "5", "--grow-sweeps", "5"]].concat();
    for (i, name) in ["s0.bin", "s1.bin"].iter().enumerate() {
        let shard = format!("{i}/2");
        let out =
            d.run(&[&["dataset"][..], &small, &["--shard", &shard, "--out", name]].concat(), "");
        assert!(out.status.success(), "{}", stderr(&out));
    }
    // Shard 1/2 rewritten as 5/2, with a checksum that matches.
    let mut bytes = std::fs::read(d.path("s1.bin")).unwrap();
    let at = bytes.windows(10).position(|w| w == b"\"shard\":[1").unwrap() + 9;
    bytes[at] = b'5';
    let body = bytes.len() - 8;
    let sum = bytes[..body]
        .iter()
        .fold(0xcbf2_9ce4_8422_2325u64, |h, &x| (h ^ x as u64).wrapping_mul(0x0000_0100_0000_01b3));
    bytes[body..].copy_from_slice(&sum.to_le_bytes());
    std::fs::write(d.path("bad.bin"), &bytes).unwrap();
    let out = d.run(&["dataset", "--merge", "s0.bin", "bad.bin", "--out", "m.bin"], "");
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("bad.bin") && stderr(&out).contains("shard 5/2"),
        "{}",
        stderr(&out)
    );
}

/// Cases 1 and 2: `kill -9` gives no chance to save, so `--checkpoint-every`
/// is what survives it: the model holds every scene up to the last checkpoint.
#[test]
fn issue_14_kill_9_keeps_the_last_checkpoint() {
    let d = Dir::new("robust-kill9");
    let text = world(&d, "w.jsonl", 25, 6);
    let model = d.path("m.json");
    let mut child = cinet()
        .args(["run", "--scenes", "-", "--json", "--checkpoint-every", "10", "--out"])
        .arg(&model)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    stdin.write_all(text.as_bytes()).unwrap();
    let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
    for _ in 0..25 {
        lines.next().unwrap().unwrap();
    }
    child.kill().unwrap();
    child.wait().unwrap();
    drop(stdin);
    assert_eq!(scenes_in(&model), 20);
}
