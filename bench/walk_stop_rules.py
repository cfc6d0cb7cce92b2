"""A stop rule learned from one-fold held-out walks (bench/walk_stop_rules.sh),
against the one-standard-error rule of `cinet::heldout::choose` (without
shedding) and thresholds on the z of the next gains.

    python3 bench/walk_stop_rules.py TRAIN_DIR TEST_DIR   (the walks: *.walk1.json, k in the name)
"""
import collections
import glob
import json
import math
import re
import sys


def load(path):
    w = json.load(open(path))["walks"][0]["points"]
    pts = sorted(w, key=lambda p: p["contexts"])
    k = int(re.search(r"-k(\d+)-", path).group(1))
    kind = path.split("/")[-1].split("-")[0]
    return kind, k, pts

def z(a, b):
    """z of b's by-scene scores over a's (positive: b better)."""
    d = [y - x for x, y in zip(a["by_scene"], b["by_scene"])]
    n = len(d); m = sum(d) / n
    v = sum((x - m) ** 2 for x in d) / max(n - 1, 1)
    return m * n / math.sqrt(v * n) if v > 0 else 0.0

def one_se(pts):
    best = max(range(len(pts)), key=lambda i: pts[i]["score"])
    within = lambda i: z(pts[i], pts[best]) <= 1.0
    c = best
    while True:
        k = pts[c]["contexts"]
        below = None
        for step in (1, 2):
            cand = [i for i in range(len(pts)) if pts[i]["contexts"] + step == k and within(i)]
            if cand:
                below = max(cand, key=lambda i: pts[i]["score"]); break
        if below is None:
            return pts[c]["contexts"]
        c = below

def features(pts, i):
    """At the walk's i-th K: a bias, the z of the gains to K+1 and to K+2, their
    larger, the z of the walk's best over K, the gain to K+1 (centinats an
    object) and ln K. Labels: add iff K < k."""
    n = len(pts)
    nxt = lambda j: pts[min(j, n - 1)]
    best = max(range(n), key=lambda j: pts[j]["score"])
    z1 = z(pts[i], nxt(i + 1)); z2 = z(pts[i], nxt(i + 2))
    d1 = nxt(i + 1)["score"] - pts[i]["score"]
    zb = z(pts[i], pts[best])
    return [1.0, z1, z2, max(z1, z2), zb, 100 * d1, math.log(pts[i]["contexts"])]

def rows(walks):
    X, y = [], []
    for kind, k, pts in walks:
        for i in range(len(pts) - 1):
            X.append(features(pts, i)); y.append(1.0 if pts[i]["contexts"] < k else 0.0)
    return X, y

def fit(X, y, epochs=3000, lr=0.05, l2=1e-3):
    d = len(X[0]); w = [0.0] * d
    pos = sum(y); neg = len(y) - pos
    cw = [len(y) / (2 * neg), len(y) / (2 * pos)]
    # standardise
    mu = [sum(x[j] for x in X) / len(X) for j in range(d)]
    sd = [math.sqrt(sum((x[j] - mu[j]) ** 2 for x in X) / len(X)) or 1.0 for j in range(d)]
    mu[0], sd[0] = 0.0, 1.0
    Xs = [[(x[j] - mu[j]) / sd[j] for j in range(d)] for x in X]
    for _ in range(epochs):
        g = [0.0] * d
        for x, t in zip(Xs, y):
            s = sum(a * b for a, b in zip(w, x)); s = max(min(s, 30), -30)
            p = 1 / (1 + math.exp(-s)); c = cw[int(t)]
            for j in range(d):
                g[j] += c * (p - t) * x[j]
        w = [wj - lr * (gj / len(Xs) + l2 * wj) for wj, gj in zip(w, g)]
    return lambda x: 1 / (1 + math.exp(-max(min(sum(a * (b - m) / s for a, b, m, s in zip(w, x, mu, sd)), 30), -30)))

def first_stop(pts, decide):
    for i in range(len(pts) - 1):
        if not decide(pts, i):
            return pts[i]["contexts"]
    return pts[-1]["contexts"]

def tune_threshold(walks, j):
    best = None
    for tau in [x / 10 for x in range(-20, 60)]:
        ex = sum(first_stop(p, lambda pts, i: features(pts, i)[j] > tau) == k for _, k, p in walks)
        if best is None or ex > best[0]:
            best = (ex, tau)
    return best[1]

def loads(pattern):
    out = []
    for p in sorted(glob.glob(pattern)):
        try:
            out.append(load(p))
        except ValueError:
            pass
    return out

if len(sys.argv) != 3:
    sys.exit("usage: python3 bench/walk_stop_rules.py TRAIN_DIR TEST_DIR")
train = loads(sys.argv[1] + "/*.walk1.json")
test = loads(sys.argv[2] + "/*.walk1.json")
for d, walks in zip(sys.argv[1:], (train, test)):
    if not walks:
        sys.exit(f"walk_stop_rules.py: {d}: no walks (*.walk1.json of heldout_walk, k in the name)")
print(f"{len(train)} training walks, {len(test)} test walks")
X, y = rows(train)
model = fit(X, y)
tau1 = tune_threshold(train, 1)
tau3 = tune_threshold(train, 3)
print(f"thresholds tuned on training walks (exact count): z1 > {tau1}, max(z1, z2) > {tau3}")
methods = {
    "one standard error (heldout's rule)": lambda pts: one_se(pts),
    f"threshold z(K->K+1) > {tau1}": lambda pts: first_stop(pts, lambda p, i: features(p, i)[1] > tau1),
    f"threshold max z(K->K+1, K->K+2) > {tau3}": lambda pts: first_stop(pts, lambda p, i: features(p, i)[3] > tau3),
    "logistic on the walk's features": lambda pts: first_stop(pts, lambda p, i: model(features(p, i)) > 0.5),
}
for name, sets in (("training walks", train), ("the other walks", test)):
    print(f"== {name}")
    for m, f in methods.items():
        agg = collections.defaultdict(lambda: [0, 0, 0])
        for kind, k, pts in sets:
            a = f(pts); x = agg[kind]; x[0] += a == k; x[1] += 1; x[2] += abs(a - k)
        print(f"  {m:45s} " + "  ".join(f"{kd} {e}/{n} ({err / n:.2f})" for kd, (e, n, err) in sorted(agg.items())))
