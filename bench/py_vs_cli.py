"""Runs `cinet fit`, cinet.LDA.fit and (if installed) tomotopy's LDAModel in
turns on the same corpora and prints tokens/s and the ratios. See py_vs_cli.sh."""
import argparse, json, platform, statistics, subprocess, time
from pathlib import Path

import numpy as np

import cinet

try:
    from lda_vs_tomotopy import run_tomotopy  # the project's tomotopy run, reused
except ImportError:
    run_tomotopy = None


def run_cli(exe, corpus, sweeps, seed, sampler):
    out = subprocess.run([exe, "fit", "--scenes", corpus, "--contexts", "10", "--sweeps",
                          str(sweeps), "--seed", str(seed), "--sampler", sampler, "--json"],
                         check=True, capture_output=True, text=True).stdout
    v = json.loads(out)
    return v["tokens_per_second"], np.array(v["p_object_given_context"])


def run_python(corpus, sweeps, seed, sampler):
    """Timed as the CLI times itself: the sweeps, not reading or the random start."""
    lda = cinet.LDA(10, seed=seed, sampler=sampler)
    lda.add_scenes(corpus)
    lda.fit(0)
    start = time.perf_counter()
    lda.fit(sweeps)
    secs = time.perf_counter() - start
    return sweeps * lda.tokens / secs, lda.phi


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cinet", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--sweeps", default="200,500")
    ap.add_argument("--rounds", type=int, default=4, help="CLI and Python runs per row")
    ap.add_argument("--sampler", default="exact", help="cinet's sampler: exact or interleaved")
    a = ap.parse_args()
    tomotopy = run_tomotopy is not None
    print(f"# cinet.LDA.fit (Python) vs cinet fit (CLI), sampler {a.sampler}"
          f"{' vs tomotopy LDAModel (Python)' if tomotopy else ''}, one thread, k = 10, "
          f"1440 x 100 objects, median of {a.rounds} runs each in turns; {platform.processor() or platform.machine()}, "
          f"{time.strftime('%Y-%m-%d')}")
    print("| sweeps | seed | CLI M tok/s | Python M tok/s | Python / CLI |"
          + (" tomotopy M tok/s | Python / tomotopy |" if tomotopy else ""))
    print("|---|---|---|---|---|" + ("---|---|" if tomotopy else ""))
    vs_cli, vs_tp = [], []
    for seed in range(1, a.seeds + 1):
        corpus = str(Path(a.work) / f"c{seed}.jsonl")
        subprocess.run([a.cinet, "synth", "--contexts", "10", "--scenes", "1440",
                        "--seed", str(seed), "--out", corpus], check=True, capture_output=True)
        scenes = cinet.read_scenes(corpus)
        for sweeps in [int(s) for s in a.sweeps.split(",")]:
            # In turns, the order swapped each round: the machine's load drifts.
            c_runs, p_runs = [], []
            for r in range(a.rounds):
                for side in (("cli", "py") if r % 2 == 0 else ("py", "cli")):
                    if side == "cli":
                        c_tps, c_phi = run_cli(a.cinet, corpus, sweeps, seed, a.sampler)
                        c_runs.append(c_tps)
                    else:
                        p_tps, p_phi = run_python(corpus, sweeps, seed, a.sampler)
                        p_runs.append(p_tps)
                assert np.array_equal(c_phi, p_phi), "Python's fit is not the CLI's"
            c_tps, p_tps = statistics.median(c_runs), statistics.median(p_runs)
            vs_cli.append(p_tps / c_tps)
            row = f"| {sweeps} | {seed} | {c_tps/1e6:.1f} | {p_tps/1e6:.1f} | {p_tps/c_tps:.3f} |"
            if tomotopy:
                t_tps, _, _ = run_tomotopy(scenes, sweeps, seed)
                vs_tp.append(p_tps / t_tps)
                row += f" {t_tps/1e6:.1f} | {p_tps/t_tps:.2f} |"
            print(row, flush=True)
    print(f"\nmedian ratio Python / CLI tokens per second: {statistics.median(vs_cli):.3f}"
          f" (min {min(vs_cli):.3f}, max {max(vs_cli):.3f}); the phi of every fit is the CLI's")
    if tomotopy:
        print(f"median ratio Python cinet / Python tomotopy: {statistics.median(vs_tp):.2f}"
              f" (min {min(vs_tp):.2f}, max {max(vs_tp):.2f})")


if __name__ == "__main__":
    main()
