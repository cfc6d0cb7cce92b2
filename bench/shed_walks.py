"""The held-out criterion's answer with and without the shed fits, from the
walks `heldout_walk` dumps with SHED=1 (every point, grown then shed), as
`estimate --policy heldout` chooses: per alpha, the rule of
`cinet::heldout::choose` (from the best score down, one K at a time, the
better of a K's fits within one standard error of the best, the standard
error of the scene-by-scene differences, stepping over at most STEP_OVER = 1
K in a row none of whose fits is within); the alpha of the best score wins.
Without the shed fits: the grown points alone, the walk as it was. The third
line is the rule as it was before STEP_OVER (0), on the same points.

    python3 bench/shed_walks.py WALK.json...   (the truth from "-k<K>-" in a name)
    DETAIL=1 python3 bench/shed_walks.py WALK.json...   (also each point of the best
        alpha's walk: K, score, total below the best over the scored scenes, and
        its standard error, as `within` weighs them)
    BAND=pair:2 python3 bench/shed_walks.py WALK.json...   (an experiment, not the
        criterion: a K is within if its total below the best is at most 2 standard
        errors of the scene-by-scene differences; BAND=marginal:0.5, at most half
        the standard error of the best's own total, the classic one-standard-error
        rule's yardstick; BAND=cluster:1, the standard error of the differences
        clustered by fold; BAND=conservative:1, the larger of that and pair's;
        the criterion is pair:1)
"""
import json
import math
import os
import re
import sys


def total_se(xs):
    """The total of xs and its standard error, xs taken as independent draws."""
    n = len(xs)
    m = sum(xs) / n
    v = sum((x - m) ** 2 for x in xs) / max(n - 1, 1)
    return m * n, math.sqrt(v * n)


def below_best(best, p):
    """The total of p's scene-by-scene scores below best's, and its standard error."""
    return total_se([b - x for b, x in zip(best["by_scene"], p["by_scene"])])


def clustered(best, p):
    """The total of p's scores below best's, and its standard error clustered by
    fold (scene d was held out in fold d mod 5): the scenes of a fold share its
    fits, so their differences are not independent draws."""
    d = [b - x for b, x in zip(best["by_scene"], p["by_scene"])]
    mean = sum(d) / len(d)
    folds = {}
    for x, scene in zip(d, p["scenes"]):
        folds[scene % 5] = folds.get(scene % 5, 0.0) + (x - mean)
    g = len(folds)
    if g < 2:
        return total_se(d)
    return sum(d), math.sqrt(g / (g - 1) * sum(v * v for v in folds.values()))


def conservative(best, p):
    """The larger of the two standard errors above: clustering by fold with five
    folds is itself a noisy estimate, smaller than the scene-by-scene one at
    some K."""
    total, se = below_best(best, p)
    return total, max(se, clustered(best, p)[1])


def marginal(best, p):
    """The total of p's scores below best's, and the standard error of best's own total."""
    total, _ = below_best(best, p)
    return total, total_se(best["by_scene"])[1]


try:
    KIND, Z = os.environ.get("BAND", "pair:1").split(":")
    Z = float(Z)
    SPREAD = {"pair": below_best, "marginal": marginal, "cluster": clustered, "conservative": conservative}[KIND]
except (ValueError, KeyError):
    sys.exit(f"shed_walks.py: BAND must be pair:Z or marginal:Z, got {os.environ.get('BAND')!r}")


def within(best, p):
    total, se = SPREAD(best, p)
    return total <= Z * se


STEP_OVER = 1


def choose(pts, step_over=STEP_OVER):
    b = max(range(len(pts)), key=lambda i: pts[i]["score"])
    c = b
    while True:
        k = pts[c]["contexts"]
        for step in range(1, step_over + 2):
            below = [i for i in range(len(pts)) if pts[i]["contexts"] + step == k and within(pts[b], pts[i])]
            if below:
                break
        if not below:
            return c
        c = max(below, key=lambda i: pts[i]["score"])


def grown(pts):
    out = pts[:1]
    for p in pts[1:]:
        if p["contexts"] != out[-1]["contexts"] + 1:
            break
        out.append(p)
    return out


def answer(walk, shed, step_over):
    res = []
    for w in walk["walks"]:
        pts = w["points"] if shed else grown(w["points"])
        res.append((max(p["score"] for p in pts), w["alpha"], pts[choose(pts, step_over)]["contexts"]))
    return max(res)


for shed, step_over, label in ((False, STEP_OVER, "grown alone: "), (True, STEP_OVER, "with shed:   "),
                               (True, 0, "step over 0: ")):
    got, exact, err, n = [], 0, 0, 0
    for f in sys.argv[1:]:
        try:
            with open(f) as fh:
                _, alpha, k = answer(json.load(fh), shed, step_over)
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"shed_walks.py: {f}: not a walk of heldout_walk ({e})")
        name = re.sub(r"\.walk\.json$", "", f.split("/")[-1])
        got.append(f"{name}:{k}@{alpha}")
        m = re.search(r"-k(\d+)-", name)
        if m:
            t = int(m.group(1))
            n, exact, err = n + 1, exact + (k == t), err + abs(k - t)
    tail = f"  exact {exact} of {n}, MAE {err / n:.2f}" if n else ""
    print(label + " ".join(got) + tail)

if os.environ.get("DETAIL"):
    for f in sys.argv[1:]:
        with open(f) as fh:
            w = max(json.load(fh)["walks"], key=lambda w: max(p["score"] for p in w["points"]))
        best = max(w["points"], key=lambda p: p["score"])
        print(f"{f} (alpha {w['alpha']}): K score below-best (standard error), grown then shed")
        for p in w["points"]:
            total, se = below_best(best, p)
            print(f"  {p['contexts']:3d} {p['score']:.5f} {total:8.1f} ({se:.1f})")
