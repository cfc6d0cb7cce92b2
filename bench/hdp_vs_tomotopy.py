"""Runs cinet's HDP (the `hdp_speed` example) and tomotopy's HDPModel in turns
on the same corpora and prints tokens per second of sampling, live contexts at
the end, and the ratio. See hdp_vs_tomotopy.sh.

Corpora: synthetic worlds of k = 5 and k = 10 (`cinet synth`, paper defaults:
1,440 scenes of 100 objects over 1,000, alpha 0.9, beta 0.01; world seed =
chain seed), then all of SUN RGB-D (the `objects` of each line of --sunrgbd,
read in place; skipped if the file is missing).

Both: the same sweeps, one thread, eta 0.01, alpha = gamma = 1 at the start,
two contexts at the start (tomotopy's least initial_k). Ours resamples alpha
and gamma every sweep (Teh et al.'s auxiliary variables, Gamma(1, 1) priors:
its default); tomotopy re-estimates them every optim_interval = 10 sweeps
from burn_in = 0 (its defaults). Ours is timed by `Hdp::sweep` alone inside
the example, tomotopy by `train(sweeps)` after an untimed `train(0)` that sets
the chain up."""
import argparse, json, platform, statistics, subprocess, time
from pathlib import Path

import tomotopy as tp

DEFAULT_SUN = Path(__file__).resolve().parents[2] / "shared/data/sunrgbd/scenes.jsonl"


def run_cinet(exe, corpus, a, seed):
    out = subprocess.run([exe, corpus, str(a.sweeps), str(seed), str(a.initial), str(a.alpha),
                          str(a.gamma), str(a.eta)], check=True, capture_output=True, text=True)
    v = json.loads(out.stdout)
    assert abs(v["tokens_per_second"] * v["seconds"] - v["sweeps"] * v["tokens"]) < 1e-6 * v["sweeps"] * v["tokens"]
    return v["tokens_per_second"], v["live"], v["tokens"]


def run_tomotopy(scenes, a, seed):
    mdl = tp.HDPModel(initial_k=a.initial, alpha=a.alpha, eta=a.eta, gamma=a.gamma, seed=seed,
                      min_cf=0, rm_top=0)
    for s in scenes:
        mdl.add_doc(s)
    mdl.train(0, workers=1)  # initialisation, not timed
    start = time.perf_counter()
    mdl.train(a.sweeps, workers=1, parallel=tp.ParallelScheme.NONE)
    secs = time.perf_counter() - start
    return a.sweeps * sum(len(s) for s in scenes) / secs, mdl.live_k


def corpus_rows(name, corpus_for, a):
    """One row a seed for one corpus; returns the per-seed figures."""
    rows = []
    for seed in range(1, a.seeds + 1):
        path = corpus_for(seed)
        scenes = [s for s in (json.loads(l)["objects"] for l in open(path)) if s]
        c_tps, c_live, c_tokens = run_cinet(a.speed, str(path), a, seed)
        assert c_tokens == sum(len(s) for s in scenes), (c_tokens, path)
        t_tps, t_live = run_tomotopy(scenes, a, seed)
        rows.append((c_tps, t_tps, c_live, t_live))
        print(f"| {name} | {seed} | {c_tps/1e6:.2f} | {t_tps/1e6:.2f} | {c_tps/t_tps:.2f} | "
              f"{c_live} | {t_live} |", flush=True)
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cinet", required=True, help="the cinet binary (for `cinet synth`)")
    ap.add_argument("--speed", required=True, help="the hdp_speed example binary")
    ap.add_argument("--work", required=True)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sweeps", type=int, default=500)
    ap.add_argument("--alpha", type=float, default=1.0)
    ap.add_argument("--gamma", type=float, default=1.0)
    ap.add_argument("--eta", type=float, default=0.01)
    ap.add_argument("--initial", type=int, default=2)
    ap.add_argument("--sunrgbd", default=DEFAULT_SUN, type=Path)
    a = ap.parse_args()
    print(f"# cinet Hdp vs tomotopy {tp.__version__} HDPModel ({tp.isa}), one thread, "
          f"{a.sweeps} sweeps, eta {a.eta}, alpha = {a.alpha}, gamma = {a.gamma}, "
          f"{a.initial} initial contexts; {platform.processor() or platform.machine()}, "
          f"{time.strftime('%Y-%m-%d %H:%M %Z')}")
    print("| corpus | seed | cinet M tok/s | tomotopy M tok/s | ratio (cinet / tomotopy) | cinet live | tomotopy live |")
    print("|---|---|---|---|---|---|---|")
    corpora = []
    for k in (5, 10):
        def synth(seed, k=k):
            out = Path(a.work) / f"k{k}s{seed}.jsonl"
            subprocess.run([a.cinet, "synth", "-q", "--contexts", str(k), "--scenes", "1440",
                            "--seed", str(seed), "--out", str(out)], check=True,
                           capture_output=True)
            return out
        corpora.append((f"synthetic k = {k}", synth))
    if a.sunrgbd.exists():
        corpora.append(("SUN RGB-D", lambda seed: a.sunrgbd))
    else:
        print(f"({a.sunrgbd}: not found, SUN RGB-D skipped)")
    summary = [(name, corpus_rows(name, f, a)) for name, f in corpora]
    print("\n| corpus | median cinet M tok/s | median tomotopy M tok/s | median ratio (min, max) "
          "| median live cinet | median live tomotopy |")
    print("|---|---|---|---|---|---|")
    med = statistics.median
    for name, rows in summary:
        ratios = [r[0] / r[1] for r in rows]
        print(f"| {name} | {med(r[0] for r in rows)/1e6:.2f} | {med(r[1] for r in rows)/1e6:.2f} "
              f"| {med(ratios):.2f} ({min(ratios):.2f}, {max(ratios):.2f}) "
              f"| {med(r[2] for r in rows)} | {med(r[3] for r in rows)} |")


if __name__ == "__main__":
    main()
