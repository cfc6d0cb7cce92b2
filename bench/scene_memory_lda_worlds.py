"""Scene memory on worlds the LDA generative model samples, where the
contexts are the truth: `cinet missing --top 5` with and without
`--neighbours 200` on a held-out third of each world's scenes (one object
removed per scene, seeded), the model `cinet fit` at the true k on the rest.
Standard library only; run from the repository root after `cargo build
--release`:

    python3 bench/scene_memory_lda_worlds.py
"""
import json, random, subprocess, tempfile
from pathlib import Path

CINET = "target/release/cinet"
WORLDS = [  # (name, synth flags, fit flags)
    ("dense, k = 5 (the paper's generator)", ["--contexts", "5", "--seed", "3"], ["--contexts", "5"]),
    ("sparse presence-only, k = 10, Poisson(12) objects",
     ["--contexts", "10", "--seed", "5", "--scene-size", "12", "--poisson", "--presence-only"],
     ["--contexts", "10", "--alpha", "0.1"]),
]


def run(*args):
    return subprocess.run([CINET, *map(str, args), "-q"], check=True, capture_output=True, text=True).stdout


def main():
    tmp = Path(tempfile.mkdtemp())
    print("| world | queries | missing top-5, contexts alone | with `--neighbours 200` |")
    print("|---|---:|---:|---:|")
    for name, synth, fit in WORLDS:
        run("synth", "--scenes", 3000, "--out", tmp / "w.jsonl", *synth)
        scenes = [json.loads(line)["objects"] for line in open(tmp / "w.jsonl")]
        n = len(scenes) * 2 // 3
        with open(tmp / "train.jsonl", "w") as f:
            f.writelines(json.dumps({"objects": s}) + "\n" for s in scenes[:n])
        run("fit", "--scenes", tmp / "train.jsonl", "--sweeps", 200, "--out", tmp / "m.json", *fit)
        rng = random.Random(0)
        removed, queries = [], []
        for s in scenes[n:]:
            r = rng.choice(sorted(set(s)))
            removed.append(r)
            queries.append([o for o in s if o != r])
        with open(tmp / "q.jsonl", "w") as f:
            f.writelines(json.dumps({"objects": q}) + "\n" for q in queries)
        rates = []
        for k in (0, 200):
            out = run("missing", "--model", tmp / "m.json", "--scenes", tmp / "q.jsonl", "--top", 5,
                      "--neighbours", k, "--json")
            hits = sum(r in [m["object"] for m in json.loads(line)["missing"]]
                       for line, r in zip(out.splitlines(), removed))
            rates.append(hits / len(removed))
        print(f"| {name} | {len(removed)} | {rates[0]:.3f} | {rates[1]:.3f} |")


if __name__ == "__main__":
    main()
