"""Scores tomotopy 0.14's LDAModel, with its alpha learned, on the very trials
of a `cinet reproduce reasoning` run, beside that run's own rows. See
reasoning_vs_tomotopy.sh.

Reads DIR/trials.jsonl (the training scenes as cinet's methods saw them, the
vocabulary and the trials) and DIR/reasoning.csv. It first recomputes
co-occurrence from the file, as `reasoning/baselines.rs` defines it, and
stops unless its missing top-5 and uniform intruder match the CSV's
co-occurrence row to the CSV's four decimals: the check that both sides read
the same trials. Then, for each K, tomotopy fits the training scenes and
answers every trial as cinet's LDA rows do:

- missing: theta of the rest of the scene by `infer`, p(o) = sum_c theta_c
  phi_c(o), the objects not in the scene ranked, ties to the lower id; a hit
  if the removed one is in the top 5;
- intruder: each distinct object o scored by p(o | theta of the scene
  without o), the lowest named, ties to the lower id (cinet's leave-one-out).

Prints each method's accuracies and its lead over co-occurrence on the same
trials, with the 95% half-width clustered by test scene (as the report's
"Against co-occurrence" section)."""
import argparse, csv, json, math, time
from collections import defaultdict
from pathlib import Path

import numpy as np
import tomotopy as tp

FORMAT, VERSION = "cinet-reasoning-trials", 1


def read_trials(path):
    with open(path) as f:
        head = json.loads(f.readline())
        if head.get("format") != FORMAT or head.get("version") != VERSION:
            raise SystemExit(f"{path}: line 1: not a {FORMAT} file of version {VERSION}: {head.get('format')} {head.get('version')}")
        train, trials = [], []
        for n, line in enumerate(f, start=2):
            x = json.loads(line)
            if "train" in x:
                train.append(x["train"])
            elif "removed" in x:
                trials.append(x)
            else:
                raise SystemExit(f"{path}: line {n}: neither a training scene nor a trial")
    if len(train) != head["train_scenes"] or len(trials) != head["trials"]:
        raise SystemExit(f"{path}: the header counts {head['train_scenes']} scenes and {head['trials']} trials; the file holds {len(train)} and {len(trials)}")
    return head, train, trials


class Cooccurrence:
    """`reasoning/baselines.rs`'s: P(o | g) = (n(o, g) + p(o)) / (df(g) + 1)."""

    def __init__(self, train, index):
        v = len(index)
        self.d = len(train)
        self.df = np.zeros(v)
        self.n = np.zeros((v, v))
        for s in train:
            ids = sorted({index[o] for o in s})
            for a in ids:
                self.df[a] += 1
                for b in ids:
                    if a != b:
                        self.n[a, b] += 1
        self.p = self.df / max(self.d, 1)

    def p_given(self, given):
        """Row g: P(. | g) for every object."""
        return (self.n[given] + self.p) / (self.df[given] + 1)

    def missing_scores(self, ids):
        return np.mean([self.p_given(g) for g in ids], axis=0)

    def outlier_scores(self, ids):
        # In cinet's order of operations, so that near-ties fall the same way.
        def p(o, g):
            return (self.n[g, o] + self.p[o]) / (self.df[g] + 1)
        return [sum(p(o, g) for g in ids if g != o) / (len(ids) - 1) for o in ids]


def top5(scores, present):
    order = sorted((o for o in range(len(scores)) if o not in present), key=lambda o: (-scores[o], o))
    return order[:5]


def lowest(ids, scores):
    """The object of least score, ties to the first in the scene."""
    best = None
    for o, s in zip(ids, scores):
        if best is None or s < best[1]:
            best = (o, s)
    return best[0]


def score(trials, index, missing_scores, outlier_scores):
    """Per-trial hits: missing top-5, uniform intruder, popular intruder."""
    m, u, p = [], [], []
    for t in trials:
        rest = [index[o] for o in t["rest"]]
        m.append(index[t["removed"]] in top5(missing_scores(rest), set(rest)))
        for kind, hits in (("uniform", u), ("popular", p)):
            ids = list(dict.fromkeys(index[o] for o in t[kind]["scene"]))  # cinet's `distinct`
            hits.append(lowest(ids, outlier_scores(ids)) == index[t[kind]["intruder"]])
    return m, u, p


def paired(trials, a, b):
    """Mean of a - b and its 95% half-width, clustered by test scene."""
    d = [int(x) - int(y) for x, y in zip(a, b)]
    n = len(d)
    mean = sum(d) / n
    by = defaultdict(float)
    for t, x in zip(trials, d):
        by[t["scene"]] += x - mean
    g = len(by)
    se = math.sqrt(sum(x * x for x in by.values())) / n * math.sqrt(g / max(g - 1, 1))
    return mean, 1.96 * se


class Tomotopy:
    def __init__(self, train, vocab, k, alpha, eta, iters, seed):
        self.mdl = tp.LDAModel(k=k, alpha=alpha, eta=eta, seed=seed, min_cf=0, rm_top=0)
        for s in train:
            if s:
                self.mdl.add_doc(s)
        self.mdl.burn_in = 100
        self.mdl.train(iters, workers=1, parallel=tp.ParallelScheme.NONE)
        at = {w: i for i, w in enumerate(self.mdl.used_vocabs)}
        phi = np.array([self.mdl.get_topic_word_dist(c) for c in range(k)])
        # phi over cinet's ids; an object tomotopy never saw gets nothing.
        self.phi = np.zeros((k, len(vocab)))
        for o, w in enumerate(vocab):
            if w in at:
                self.phi[:, o] = phi[:, at[w]]
        self.vocab = vocab
        self.cache = {}

    def theta(self, ids):
        key = tuple(sorted(ids))
        if key not in self.cache:
            doc = self.mdl.make_doc([self.vocab[o] for o in key])
            dist, _ = self.mdl.infer(doc, iterations=100, workers=1, parallel=tp.ParallelScheme.NONE)
            self.cache[key] = np.asarray(dist)
        return self.cache[key]

    def missing_scores(self, ids):
        return self.theta(ids) @ self.phi

    def outlier_scores(self, ids):
        return [self.theta([g for g in ids if g != o]) @ self.phi[:, o] for o in ids]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", type=Path, help="the --out DIR of a `cinet reproduce reasoning` run")
    ap.add_argument("--ks", default="21,30,43", help="K values for tomotopy (comma-separated)")
    ap.add_argument("--alpha", type=float, default=0.1, help="tomotopy's starting alpha (learned)")
    ap.add_argument("--eta", type=float, default=0.1, help="tomotopy's beta (fixed)")
    ap.add_argument("--iters", type=int, default=1000, help="tomotopy's training iterations")
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    head, train, trials = read_trials(a.dir / "trials.jsonl")
    vocab = head["vocabulary"]
    index = {w: i for i, w in enumerate(vocab)}
    with open(a.dir / "reasoning.csv") as f:
        rows = list(csv.DictReader(f))
    co = Cooccurrence(train, index)
    co_hits = score(trials, index, co.missing_scores, co.outlier_scores)
    theirs = next(r for r in rows if r["method"] == "co-occurrence")
    ours = [sum(h) / len(h) for h in co_hits[:2]]
    for name, x, col in (("missing top-5", ours[0], "missing_top5"), ("intruder", ours[1], "outlier_uniform")):
        if f"{x:.4f}" != theirs[col]:
            raise SystemExit(f"co-occurrence {name}: {x:.4f} here, {theirs[col]} in reasoning.csv: not the same trials")
    print(f"{head['dataset']}: {len(train)} training scenes, {len(trials)} trials, {len(vocab)} objects; "
          f"co-occurrence recomputed: {ours[0]:.4f}, {ours[1]:.4f}, as reasoning.csv has it")
    print()
    print("| method | K | missing top-5 | intruder (uniform) | (popular) | missing top-5 less co-occurrence's | intruder less co-occurrence's | seconds |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    for r in rows:
        if r["missing_top5"] and r["outlier_uniform"]:
            vs = ("", "")
            if r.get("missing_top5_vs_cooccurrence"):
                vs = tuple(f"{float(r[c]):+.3f} ± {float(r[c + '_half']):.3f}"
                           for c in ("missing_top5_vs_cooccurrence", "outlier_uniform_vs_cooccurrence"))
            print(f"| cinet: {r['method']} | {r['contexts'] or '—'} | {float(r['missing_top5']):.3f} | "
                  f"{float(r['outlier_uniform']):.3f} | {float(r['outlier_popular']):.3f} | {vs[0]} | {vs[1]} | |", flush=True)
    for k in (int(x) for x in a.ks.split(",")):
        start = time.perf_counter()
        t = Tomotopy(train, vocab, k, a.alpha, a.eta, a.iters, a.seed)
        m, u, p = score(trials, index, t.missing_scores, t.outlier_scores)
        dm, hm = paired(trials, m, co_hits[0])
        du, hu = paired(trials, u, co_hits[1])
        alpha = np.asarray(t.mdl.alpha)
        print(f"| tomotopy LDAModel, alpha learned (mean {alpha.mean():.4f}, {alpha.min():.4f} to {alpha.max():.4f}), eta {a.eta}, {a.iters} iterations | {k} | "
              f"{np.mean(m):.3f} | {np.mean(u):.3f} | {np.mean(p):.3f} | {dm:+.3f} ± {hm:.3f} | {du:+.3f} ± {hu:.3f} | "
              f"{time.perf_counter() - start:.0f} |", flush=True)


if __name__ == "__main__":
    main()
