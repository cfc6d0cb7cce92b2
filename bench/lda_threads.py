"""cinet fit (serial, --threads 1, --threads 2, each with the exact and the
interleaved sampler) against tomotopy LDAModel (workers = 1, workers = 2) in
turns on the same corpora. See lda_threads.sh.

cinet is timed by its own `sampling_seconds` (the sweeps alone), tomotopy by
`train()` alone. Quality: recovery TV against the synthetic truth on the
dense corpus; on SUN RGB-D, log p(w|z) per token, computed the same way for
both from the final assignments (Griffiths & Steyvers 2004, eq. 2)."""
import argparse, json, os, platform, statistics, subprocess, time, warnings
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import tomotopy as tp
from scipy.special import gammaln

from lda_vs_tomotopy import DEFAULT_SUN, recovery

ALPHA, BETA = 0.9, 0.01
# tomotopy warns that workers != 1 is not reproducible; known, and shown here.
warnings.filterwarnings("ignore", message="The training result may differ")


def log_p_w_given_z(nkw):
    """log p(w|z) of a K x V count matrix, beta symmetric."""
    k, v = nkw.shape
    nk = nkw.sum(axis=1)
    return (k * (gammaln(v * BETA) - v * gammaln(BETA)) + gammaln(nkw + BETA).sum()
            - gammaln(nk + v * BETA).sum())


def cinet(exe, corpus, k, sweeps, seed, threads, sampler):
    args = [exe, "fit", "--scenes", corpus, "--contexts", str(k), "--sweeps", str(sweeps),
            "--seed", str(seed), "--sampler", sampler, "--json"]
    if threads:
        args += ["--threads", str(threads)]
    v = json.loads(subprocess.run(args, check=True, capture_output=True, text=True).stdout)
    return {"tps": v["tokens_per_second"], "labels": v["objects"],
            "phi": v["p_object_given_context"], "ll": v["log_likelihood"] / v["tokens"]}


def tomotopy(scenes, k, sweeps, seed, workers):
    mdl = tp.LDAModel(k=k, alpha=ALPHA, eta=BETA, seed=seed, min_cf=0, rm_top=0)
    mdl.optim_interval = 0  # alpha and beta fixed, as cinet keeps them
    for s in scenes:
        mdl.add_doc(s)
    mdl.train(0, workers=workers)  # initialisation, not timed
    scheme = tp.ParallelScheme.NONE if workers == 1 else tp.ParallelScheme.DEFAULT
    start = time.perf_counter()
    mdl.train(sweeps, workers=workers, parallel=scheme)
    secs = time.perf_counter() - start
    tokens = sum(len(s) for s in scenes)
    nkw = np.zeros((k, len(mdl.used_vocabs)))
    for d in mdl.docs:
        np.add.at(nkw, (np.asarray(d.topics), np.asarray(d.words)), 1)
    return {"tps": sweeps * tokens / secs, "labels": list(mdl.used_vocabs),
            "phi": [mdl.get_topic_word_dist(t) for t in range(k)],
            "ll": log_p_w_given_z(nkw) / tokens}


RUNS = [("cinet serial", "c", None, "exact"), ("cinet --threads 1", "c", 1, "exact"),
        ("cinet --threads 2", "c", 2, "exact"), ("cinet interleaved", "c", None, "interleaved"),
        ("cinet interleaved --threads 2", "c", 2, "interleaved"),
        ("tomotopy workers=1", "t", 1, None), ("tomotopy workers=2", "t", 2, None)]


def two_at_once(a, path, k, sweeps, seed):
    """Two one-thread interleaved fits at once: their summed rate, to set beside one fit's. The
    host's check: near 2 when both CPUs were the benchmark's, lower when the host took one."""
    with ThreadPoolExecutor(2) as pool:
        runs = [pool.submit(cinet, a.cinet, path, k, sweeps, seed + i, None, "interleaved")
                for i in range(2)]
        return sum(r.result()["tps"] for r in runs)


def bench(a, corpora, k, sweeps, quality):
    """corpora: (seed, path, scenes, truth or None). Prints one row per run and seed."""
    load0 = os.getloadavg()
    rows = {name: [] for name, _, _, _ in RUNS}
    host = []
    print(f"| seed | {' | '.join(n + ' M tok/s' for n, _, _, _ in RUNS)} | two interleaved fits at "
          f"once / one | {quality} (same order) |")
    print("|---" * (len(RUNS) + 3) + "|")
    for seed, path, scenes, truth in corpora:
        got = []
        for name, tool, n, sampler in RUNS:
            r = (cinet(a.cinet, path, k, sweeps, seed, n, sampler) if tool == "c"
                 else tomotopy(scenes, k, sweeps, seed, n))
            q = recovery(r["phi"], r["labels"], truth)[0] if truth else r["ll"]
            rows[name].append((r["tps"], q))
            got.append((r["tps"], q))
        host.append(two_at_once(a, path, k, sweeps, seed) / rows["cinet interleaved"][-1][0])
        tps = " | ".join(f"{t/1e6:.1f}" for t, _ in got)
        qs = ", ".join(f"{q:.4f}" for _, q in got)
        print(f"| {seed} | {tps} | {host[-1]:.2f} | {qs} |", flush=True)
    load1 = os.getloadavg()
    med = {n: statistics.median(t for t, _ in rows[n]) for n in rows}
    mq = {n: statistics.mean(q for _, q in rows[n]) for n in rows}
    print(f"\nmedian M tokens/s: " + ", ".join(f"{n} {med[n]/1e6:.1f}" for n in med))
    print(f"mean {quality}: " + ", ".join(f"{n} {mq[n]:.4f}" for n in mq))
    c1, b1, b2 = med["cinet serial"], med["cinet --threads 1"], med["cinet --threads 2"]
    t1, t2 = med["tomotopy workers=1"], med["tomotopy workers=2"]
    print(f"ratios (medians): --threads 2 / serial {b2/c1:.2f}, --threads 2 / --threads 1 "
          f"{b2/b1:.2f}, --threads 1 / serial {b1/c1:.2f}, serial / tomotopy w1 {c1/t1:.2f}, "
          f"--threads 2 / tomotopy w2 {b2/t2:.2f}, tomotopy w2 / w1 {t2/t1:.2f}")
    i1, i2 = med["cinet interleaved"], med["cinet interleaved --threads 2"]
    print(f"interleaved (medians): --threads 2 / one thread {i2/i1:.2f}, --threads 2 / exact "
          f"serial {i2/c1:.2f}, one thread / tomotopy w1 {i1/t1:.2f}, --threads 2 / tomotopy w2 "
          f"{i2/t2:.2f}")
    print(f"host: two interleaved one-thread fits at once / one, by seed: "
          + ", ".join(f"{h:.2f}" for h in host) + " (near 2: both CPUs were free)")
    print(f"load average (1, 5, 15 min): before {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}, "
          f"after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}; {os.cpu_count()} CPUs")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cinet", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sweeps", type=int, default=500)
    ap.add_argument("--sunrgbd", nargs="?", const=DEFAULT_SUN, type=Path)
    ap.add_argument("--contexts", type=int, default=25, help="K of the --sunrgbd mode")
    a = ap.parse_args()
    host = f"{platform.processor() or platform.machine()}, {time.strftime('%Y-%m-%d')}"
    if a.sunrgbd:
        scenes = [s for s in (json.loads(l)["objects"] for l in open(a.sunrgbd)) if s]
        print(f"# cinet fit vs tomotopy {tp.__version__}, one and two threads, SUN RGB-D "
              f"({len(scenes)} scenes, {sum(map(len, scenes))} objects), K = {a.contexts}, "
              f"{a.sweeps} sweeps; {host}")
        corpora = [(s, str(a.sunrgbd), scenes, None) for s in range(1, a.seeds + 1)]
        return bench(a, corpora, a.contexts, a.sweeps, "log p(w|z) per token")
    print(f"# cinet fit vs tomotopy {tp.__version__}, one and two threads, k = 10, "
          f"1440 x 100 objects, {a.sweeps} sweeps; {host}")
    corpora = []
    for seed in range(1, a.seeds + 1):
        path = str(Path(a.work) / f"c{seed}.jsonl")
        subprocess.run([a.cinet, "synth", "--contexts", "10", "--scenes", "1440", "--seed",
                        str(seed), "--out", path], check=True, capture_output=True)
        truth = json.loads(Path(path + ".truth.json").read_text())
        corpora.append((seed, path, [json.loads(l)["objects"] for l in open(path)], truth))
    bench(a, corpora, 10, a.sweeps, "recovery TV")


if __name__ == "__main__":
    main()
