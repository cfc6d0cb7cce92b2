"""Runs cinet fit and tomotopy's LDAModel in turns on the same corpora and
prints tokens/s, the ratio, and topic recovery. See lda_vs_tomotopy.sh.

--sunrgbd [FILE]: instead of the synthetic corpora, all of SUN RGB-D's scenes
(the `objects` of each line of FILE, read in place) at K = 25 (--contexts),
500 sweeps by default. cinet is timed by its own `sampling_seconds` (the
sweeps only, as `cinet fit --json` reports them), tomotopy by `train()` alone;
there is no truth there, so instead of recovery each cinet sampler's log p(w|z)
per token at the end.

--samplers exact,interleaved (the default): the cinet samplers (`cinet fit
--sampler NAME`) run side by side with tomotopy, each seed and sweep count in
turns; every one gets its own tokens/s, ratio to tomotopy and recovery (TV)
or log p(w|z) per token. `--samplers exact` is the bench as it was."""
import argparse, json, platform, statistics, subprocess, time
from pathlib import Path

import numpy as np
import tomotopy as tp
from scipy.optimize import linear_sum_assignment


def recovery(phi, labels, truth):
    """Mean and worst total variation of Hungarian-matched rows, over the
    fitted model's objects (truth rows renormalised over them)."""
    col = {o: i for i, o in enumerate(truth["objects"])}
    t = np.array(truth["phi"])[:, [col[l] for l in labels]]
    t = t / t.sum(axis=1, keepdims=True)
    f = np.asarray(phi)
    cost = 0.5 * np.abs(f[:, None, :] - t[None, :, :]).sum(axis=2)
    r, c = linear_sum_assignment(cost)
    return cost[r, c].mean(), cost[r, c].max()


DEFAULT_SUN = Path(__file__).resolve().parents[2] / "shared/data/sunrgbd/scenes.jsonl"


def run_cinet(exe, corpus, sweeps, seed, k=10, sampler="exact"):
    out = subprocess.run([exe, "fit", "--scenes", corpus, "--contexts", str(k), "--sweeps",
                          str(sweeps), "--seed", str(seed), "--sampler", sampler, "--json"],
                         check=True, capture_output=True, text=True).stdout
    v = json.loads(out)
    assert v["sampler"] == sampler, (v["sampler"], sampler)
    # tokens_per_second is sweeps * tokens / sampling_seconds: the sweeps alone.
    assert abs(v["tokens_per_second"] * v["sampling_seconds"] - v["sweeps"] * v["tokens"]) < 1e-6 * v["sweeps"] * v["tokens"]
    return (v["tokens_per_second"], v["objects"], v["p_object_given_context"], v["tokens"],
            v["log_likelihood"] / v["tokens"])


def run_tomotopy(scenes, sweeps, seed, k=10):
    mdl = tp.LDAModel(k=k, alpha=0.9, eta=0.01, seed=seed, min_cf=0, rm_top=0)
    mdl.optim_interval = 0  # keep alpha and beta fixed, as cinet does
    for s in scenes:
        mdl.add_doc(s)
    mdl.train(0, workers=1)  # initialisation, not timed
    start = time.perf_counter()
    mdl.train(sweeps, workers=1, parallel=tp.ParallelScheme.NONE)
    secs = time.perf_counter() - start
    tokens = sum(len(s) for s in scenes)
    labels = list(mdl.used_vocabs)
    phi = [mdl.get_topic_word_dist(t) for t in range(k)]
    return sweeps * tokens / secs, labels, phi


def sunrgbd(a):
    scenes = [json.loads(l)["objects"] for l in open(a.sunrgbd)]
    scenes = [s for s in scenes if s]
    tokens = sum(len(s) for s in scenes)
    sweeps = int(a.sweeps) if a.sweeps != "200,500" else 500
    print(f"# cinet fit vs tomotopy {tp.__version__} LDAModel, one thread, SUN RGB-D "
          f"({len(scenes)} scenes, {tokens} objects), K = {a.contexts}, {sweeps} sweeps; "
          f"{platform.processor() or platform.machine()}, {time.strftime('%Y-%m-%d')}")
    names = a.samplers
    print("| seed | " + " | ".join(f"cinet {n} M tok/s" for n in names) + " | tomotopy M tok/s | "
          + " | ".join(f"ratio {n}" for n in names) + " | "
          + " | ".join(f"log p(w|z)/token {n}" for n in names) + " |")
    print("|---" * (1 + 3 * len(names) + 1) + "|")
    ratios = {n: [] for n in names}
    lls = {n: [] for n in names}
    for seed in range(1, a.seeds + 1):
        runs = {}
        for n in names:
            c_tps, _, _, c_tokens, ll = run_cinet(a.cinet, str(a.sunrgbd), sweeps, seed, a.contexts, n)
            assert c_tokens == tokens, (c_tokens, tokens)
            runs[n] = (c_tps, ll)
        t_tps, _, _ = run_tomotopy(scenes, sweeps, seed, a.contexts)
        for n in names:
            ratios[n].append(runs[n][0] / t_tps)
            lls[n].append(runs[n][1])
        print(f"| {seed} | " + " | ".join(f"{runs[n][0]/1e6:.1f}" for n in names)
              + f" | {t_tps/1e6:.1f} | " + " | ".join(f"{runs[n][0]/t_tps:.2f}" for n in names)
              + " | " + " | ".join(f"{runs[n][1]:.4f}" for n in names) + " |", flush=True)
    print()
    for n in names:
        r = ratios[n]
        print(f"{n}: median ratio (cinet / tomotopy tokens per second) {statistics.median(r):.2f}"
              f" (min {min(r):.2f}, max {max(r):.2f}); log p(w|z) per token mean "
              f"{statistics.mean(lls[n]):.4f} (min {min(lls[n]):.4f}, max {max(lls[n]):.4f})")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cinet", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sweeps", default="200,500")
    ap.add_argument("--sunrgbd", nargs="?", const=DEFAULT_SUN, type=Path)
    ap.add_argument("--contexts", type=int, default=25, help="K of the --sunrgbd mode")
    ap.add_argument("--samplers", default="exact,interleaved",
                    type=lambda v: [n for n in v.split(",") if n],
                    help="cinet fit --sampler names to run, comma-separated")
    a = ap.parse_args()
    if a.sunrgbd:
        return sunrgbd(a)
    print(f"# cinet fit vs tomotopy {tp.__version__} LDAModel, one thread, k = 10, "
          f"1440 x 100 objects; {platform.processor() or platform.machine()}, "
          f"{time.strftime('%Y-%m-%d')}")
    names = a.samplers
    print("| sweeps | seed | " + " | ".join(f"cinet {n} M tok/s" for n in names)
          + " | tomotopy M tok/s | " + " | ".join(f"ratio {n}" for n in names) + " | "
          + " | ".join(f"{n} TV" for n in names) + " | tomotopy TV |")
    print("|---" * (2 + 3 * len(names) + 2) + "|")
    rows = []
    for seed in range(1, a.seeds + 1):
        corpus = str(Path(a.work) / f"c{seed}.jsonl")
        subprocess.run([a.cinet, "synth", "--contexts", "10", "--scenes", "1440",
                        "--seed", str(seed), "--out", corpus], check=True, capture_output=True)
        truth = json.loads(Path(corpus + ".truth.json").read_text())
        scenes = [json.loads(l)["objects"] for l in open(corpus)]
        for sweeps in [int(s) for s in a.sweeps.split(",")]:
            runs = {}
            for n in names:
                c_tps, c_lab, c_phi, _, _ = run_cinet(a.cinet, corpus, sweeps, seed, 10, n)
                runs[n] = (c_tps, recovery(c_phi, c_lab, truth)[0])
            t_tps, t_lab, t_phi = run_tomotopy(scenes, sweeps, seed)
            t_tv, _ = recovery(t_phi, t_lab, truth)
            rows.append((sweeps, {n: runs[n][0] / t_tps for n in names},
                         {n: runs[n][1] for n in names}, t_tv))
            print(f"| {sweeps} | {seed} | " + " | ".join(f"{runs[n][0]/1e6:.1f}" for n in names)
                  + f" | {t_tps/1e6:.1f} | "
                  + " | ".join(f"{runs[n][0]/t_tps:.2f}" for n in names) + " | "
                  + " | ".join(f"{runs[n][1]:.4f}" for n in names) + f" | {t_tv:.4f} |", flush=True)
    print()
    t_mean = statistics.mean(r[3] for r in rows)
    for n in names:
        ratios = [r[1][n] for r in rows]
        tv = statistics.mean(r[2][n] for r in rows)
        print(f"{n}: median ratio (cinet / tomotopy tokens per second) {statistics.median(ratios):.2f}"
              f" (min {min(ratios):.2f}, max {max(ratios):.2f}); mean recovery TV {tv:.4f}"
              f" (tomotopy {t_mean:.4f}, difference {tv - t_mean:+.4f})")


if __name__ == "__main__":
    main()
