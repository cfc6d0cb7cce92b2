"""Chooses the completer's settings (`cinet train-completer`: hidden units, epochs) and its
share of a mixed answer (`--completer-share`) by five-fold cross-validation on the training
scenes of a `cinet reproduce reasoning` run, as `scene_memory_cv.py` chose the memory's; the
trials (the test split) are never read.

Each fold: `cinet fit` at K = 21 (alpha 0.1, beta 0.1, 300 sweeps) on the other four fifths
and `cinet train-completer` on that model; each held-out scene of two or more distinct objects
gives one query, one object removed at random (missing top-5), and that removal plus one
intruder drawn uniformly from the objects the scene lacks (named if it gets the lowest score).
The answers are those of `Ensemble`: the contexts' fixed-point p(o|s), the memory's (200
neighbours, sharpness 4) mixed in at share 0.8, and the completer's (its file read here, its
forward pass in numpy) mixed into that at share w. Prints one row per (network, w)."""
import argparse, json, struct, subprocess, sys, tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from reasoning_vs_tomotopy import read_trials  # noqa: E402
from scene_memory_cv import fit_fold, fixed_point  # noqa: E402


def read_completer(path, index):
    """The completer file's tensors, its items put in `index`'s order (an object it lacks
    gets no row of w1 and no output, as `completion::Aligned` answers)."""
    raw = Path(path).read_bytes()
    n = struct.unpack("<Q", raw[:8])[0]
    head = json.loads(raw[8:8 + n])
    meta = head.pop("__metadata__")
    assert meta["format"] == "cinet-nn-bag" and meta["format_version"] == "1", meta
    t = {k: np.frombuffer(raw[8 + n + v["data_offsets"][0]:8 + n + v["data_offsets"][1]], "<f4").reshape(v["shape"])
         for k, v in head.items()}
    order = [index[o] for o in json.loads(meta["objects"])]
    v, h = len(index), t["b1"].shape[0]
    full = {"b1": t["b1"], "known": np.zeros(v, bool), "w1": np.zeros((v, h), np.float32),
            "w2": np.zeros((h, v), np.float32), "b2": np.full(v, -np.inf, np.float32)}
    full["known"][order] = True
    full["w1"][order] = t["w1"]
    full["w2"][:, order] = t["w2"]
    full["b2"][order] = t["b2"]
    return full


def net_answer(t, ids):
    known = [o for o in ids if t["known"][o]]
    if not known:
        return None  # the completer knows no object of the query: the rest answers alone
    h = np.maximum(t["b1"] + t["w1"][known].sum(0) / np.sqrt(len(known)), 0)
    z = (t["b2"] + h @ t["w2"]).astype(np.float64)
    z[ids] = -np.inf
    p = np.exp(z - z.max())
    return p / p.sum()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path, help="the --out DIR of a `cinet reproduce reasoning` run")
    ap.add_argument("--cinet", default="target/release/cinet")
    ap.add_argument("--nets", default="512:10,256:10,512:20", help="hidden:epochs of each network tried")
    ap.add_argument("--shares", default="0,0.2,0.35,0.5,0.65,0.8,1")
    ap.add_argument("--seed", type=int, default=11)
    a = ap.parse_args()
    head, train, _ = read_trials(a.dir / "trials.jsonl")
    vocab = head["vocabulary"]
    index = {w: i for i, w in enumerate(vocab)}
    v, k = len(vocab), 21
    nets = [tuple(int(x) for x in s.split(":")) for s in a.nets.split(",")]
    shares = [float(x) for x in a.shares.split(",")]
    rng = np.random.default_rng(a.seed)
    folds = np.array_split(rng.permutation(len(train)), 5)
    hits, n = {}, 0
    tmp = Path(tempfile.mkdtemp())
    for f, held in enumerate(folds):
        held = set(held.tolist())
        fit = [train[i] for i in range(len(train)) if i not in held]
        m, phi, x, xn = fit_fold(a.cinet, fit, k, f, tmp, index)

        def before(ids):
            """The contexts with the memory mixed in at 0.8, as `--neighbours 200` answers."""
            ctx = fixed_point(phi, m["alpha"], ids) @ phi
            q = np.zeros(v)
            q[ids] = 1
            sim = xn @ (q / np.linalg.norm(q))
            order = np.argsort(-sim, kind="stable")[:200]
            near = order[sim[order] > 0]
            p = (sim[near] ** 4) @ x[near]
            return ctx if p.sum() == 0 else 0.2 * ctx + 0.8 * p / p.sum()

        queries = []
        for i in sorted(held):
            d = list(dict.fromkeys(index[o] for o in train[i]))
            if len(d) < 2:
                continue
            removed = d[rng.integers(len(d))]
            rest = [o for o in d if o != removed]
            absent = [o for o in range(v) if o not in d]
            scene = rest + [absent[rng.integers(len(absent))]]
            loo = [[g for g in scene if g != o] for o in scene]
            queries.append((removed, rest, scene, loo, before(rest), [before(l) for l in loo]))
        n += len(queries)
        for hidden, epochs in nets:
            subprocess.run([a.cinet, "train-completer", "--model", str(tmp / "fold.json"), "--out",
                            str(tmp / "net.safetensors"), "--hidden", str(hidden), "--epochs", str(epochs),
                            "--seed", str(f), "-q"], check=True, stdout=subprocess.DEVNULL)
            t = read_completer(tmp / "net.safetensors", index)
            for removed, rest, scene, loo, b, bl in queries:
                p = net_answer(t, rest)
                pl = [net_answer(t, l) for l in loo]
                for w in shares:
                    s = b.copy() if p is None else (1 - w) * b + w * p
                    s[rest] = -np.inf
                    hm = int(removed in np.argsort(-s, kind="stable")[:5])
                    sc = [bb[o] if pp is None else (1 - w) * bb[o] + w * pp[o] for bb, pp, o in zip(bl, pl, scene)]
                    hu = int(int(np.argmin(sc)) == len(scene) - 1)
                    key = (hidden, epochs, w)
                    hm0, hu0 = hits.get(key, (0, 0))
                    hits[key] = (hm0 + hm, hu0 + hu)
        print(f"fold {f + 1} of 5: {n} queries so far", file=sys.stderr, flush=True)
    print(f"{head['dataset']}: {len(train)} training scenes, five folds, {n} queries, K = {k}, "
          "200 neighbours at share 0.8; missing top-5 / intruder (uniform); share 0 is the "
          "contexts and the memory alone, share 1 the completer alone\n")
    print("| completer share | " + " | ".join(f"{h} hidden, {e} epochs" for h, e in nets) + " |")
    print("|---:|" + "---:|" * len(nets))
    for w in shares:
        cells = [f"{hits[(h, e, w)][0] / n:.3f} / {hits[(h, e, w)][1] / n:.3f}" for h, e in nets]
        print(f"| {w:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
