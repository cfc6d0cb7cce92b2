"""Chooses the scene memory's defaults (`cinet::reasoning::memory`: the
neighbours recalled, the sharpness of their votes, the memory's share of a
mixed answer) by five-fold cross-validation on the training scenes of a
`cinet reproduce reasoning` run; its trials (the test split) are never read.

Each fold: `cinet fit` at K (alpha 0.1, beta 0.1, 300 sweeps, the fold's
seed) on the other four fifths; each held-out scene of two or more distinct
objects gives one query, one object removed at random (missing top-5), and
that removal plus one intruder drawn uniformly from the objects the scene
lacks (named if it gets the lowest score). The contexts' p(o|s) is the
fixed-point fold-in of the saved state (`Reasoner`'s), the memory's is
`Memory::p_objects`, and a mix at share w is (1 - w) contexts + w memory, as
`Ensemble::with_memory` computes them. Prints one table per sharpness: the
missing top-5 and intruder hit rates of each (neighbours, share)."""
import argparse, json, subprocess, sys, tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from reasoning_vs_tomotopy import read_trials  # noqa: E402


def fixed_point(phi, alpha, ids):
    k = phi.shape[0]
    t = np.full(k, 1 / k)
    rows = phi[:, ids]
    for _ in range(200):
        r = t[:, None] * rows
        r /= r.sum(0, keepdims=True)
        new = (alpha + r.sum(1)) / (len(ids) + k * alpha)
        if np.abs(new - t).max() <= 1e-6:
            return new
        t = new
    return t


def fit_fold(cinet, fit, contexts, seed, tmp, index):
    """`cinet fit` of the scenes `fit` at K = `contexts` (alpha 0.1, beta 0.1, 300 sweeps,
    `seed`) into tmp/fold.json: the model file, its phi over `index`'s objects, and the
    scenes' object indicators, raw and of unit length (the memory's index)."""
    v = len(index)
    with open(tmp / "fit.jsonl", "w") as out:
        for s in fit:
            out.write(json.dumps({"objects": s}) + "\n")
    subprocess.run([cinet, "fit", "--scenes", str(tmp / "fit.jsonl"), "--contexts", str(contexts),
                    "--sweeps", "300", "--alpha", "0.1", "--beta", "0.1", "--seed", str(seed),
                    "--out", str(tmp / "fold.json"), "-q"], check=True, stdout=subprocess.DEVNULL)
    m = json.load(open(tmp / "fold.json"))
    counts = np.zeros((contexts, v))
    for s, z in zip(m["scenes"], m["assignments"]):
        for o, c in zip(s, z):
            counts[c, index[m["objects"][o]]] += 1
    phi = (counts + m["beta"]) / (counts.sum(1, keepdims=True) + v * m["beta"])
    x = np.zeros((len(fit), v))
    for i, s in enumerate(fit):
        x[i, [index[o] for o in s]] = 1
    xn = x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-12)
    return m, phi, x, xn


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path, help="the --out DIR of a `cinet reproduce reasoning` run")
    ap.add_argument("--cinet", default="target/release/cinet")
    ap.add_argument("--contexts", type=int, default=21, help="K of each fold's model")
    ap.add_argument("--neighbours", default="25,50,100,200,400")
    ap.add_argument("--sharpness", default="1,2,4,8")
    ap.add_argument("--shares", default="0,0.2,0.35,0.5,0.65,0.8,1")
    ap.add_argument("--seed", type=int, default=11)
    a = ap.parse_args()
    head, train, _ = read_trials(a.dir / "trials.jsonl")
    vocab = head["vocabulary"]
    index = {w: i for i, w in enumerate(vocab)}
    v = len(vocab)
    ks = [int(x) for x in a.neighbours.split(",")]
    pws = [float(x) for x in a.sharpness.split(",")]
    shares = [float(x) for x in a.shares.split(",")]
    rng = np.random.default_rng(a.seed)
    folds = np.array_split(rng.permutation(len(train)), 5)
    hits_m, hits_u, n = {}, {}, 0
    tmp = Path(tempfile.mkdtemp())
    for f, held in enumerate(folds):
        held = set(held.tolist())
        fit = [train[i] for i in range(len(train)) if i not in held]
        m, phi, x, xn = fit_fold(a.cinet, fit, a.contexts, f, tmp, index)

        def memory(ids):
            q = np.zeros(v)
            q[ids] = 1
            sim = xn @ (q / np.linalg.norm(q))
            order = np.argsort(-sim, kind="stable")
            out = {}
            for k in ks:
                near = order[:k][sim[order[:k]] > 0]
                for pw in pws:
                    p = (sim[near] ** pw) @ x[near]
                    out[k, pw] = p / p.sum() if p.sum() > 0 else None
            return out

        def mix(ctx, mem, w):
            return ctx if mem is None else (1 - w) * ctx + w * mem

        for i in sorted(held):
            d = list(dict.fromkeys(index[o] for o in train[i]))
            if len(d) < 2:
                continue
            n += 1
            removed = d[rng.integers(len(d))]
            rest = [o for o in d if o != removed]
            ctx = fixed_point(phi, m["alpha"], rest) @ phi
            mem = memory(rest)
            absent = [o for o in range(v) if o not in d]
            scene = rest + [absent[rng.integers(len(absent))]]
            loo = []
            for o in scene:
                others = [g for g in scene if g != o]
                loo.append((fixed_point(phi, m["alpha"], others) @ phi, memory(others)))
            for key in mem:
                for w in shares:
                    s = mix(ctx, mem[key], w).copy()
                    s[rest] = -np.inf
                    top = np.argsort(-s, kind="stable")[:5]
                    hits_m[key + (w,)] = hits_m.get(key + (w,), 0) + int(removed in top)
                    scores = [mix(c, mm[key], w)[o] for (c, mm), o in zip(loo, scene)]
                    hits_u[key + (w,)] = hits_u.get(key + (w,), 0) + int(int(np.argmin(scores)) == len(scene) - 1)
        print(f"fold {f + 1} of 5: {n} queries so far", file=sys.stderr, flush=True)
    print(f"{head['dataset']}: {len(train)} training scenes, five folds, {n} queries, K = {a.contexts}; "
          "missing top-5 / intruder (uniform); share 0 is the contexts alone, share 1 the memory alone\n")
    for pw in pws:
        print(f"sharpness {pw:g}\n")
        print("| share | " + " | ".join(f"{k} neighbours" for k in ks) + " |")
        print("|---:|" + "---:|" * len(ks))
        for w in shares:
            cells = [f"{hits_m[(k, pw, w)] / n:.3f} / {hits_u[(k, pw, w)] / n:.3f}" for k in ks]
            print(f"| {w:g} | " + " | ".join(cells) + " |")
        print()


if __name__ == "__main__":
    main()
