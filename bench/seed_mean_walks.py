"""A probe, not the criterion: would several fits per fold steady the held-out
criterion's count? Reads walks that `heldout_walk` dumped with SHED=1 for one
corpus and one alpha from several seeds (every fit differs, the folds and the
scored scenes do not), and applies `cinet::heldout::choose`'s rule (as
`bench/shed_walks.py` has it) to each seed's walk, and to the walk whose
score at each K is the mean over a group of seeds of each scene's score (at
each K and seed, the better of the grown and the shed fit, as `choose`
weighs a K's two fits): what a walk of that many fits per fold would see, short
of averaging their predictive probabilities.

    python3 bench/seed_mean_walks.py GROUP WALK.json...

GROUP: the seeds averaged at once (every group of that many walks, in
combinations). Prints each walk's own count, then each group's.
"""
import itertools
import json
import math
import sys


def within(best, p):
    d = [b - x for b, x in zip(best["by_scene"], p["by_scene"])]
    n = len(d)
    m = sum(d) / n
    v = sum((x - m) ** 2 for x in d) / max(n - 1, 1)
    return m * n <= math.sqrt(v * n)


def choose(pts, step_over=1):
    b = max(range(len(pts)), key=lambda i: pts[i]["score"])
    c = b
    while True:
        k = pts[c]["contexts"]
        below = []
        for step in range(1, step_over + 2):
            below = [i for i in range(len(pts)) if pts[i]["contexts"] + step == k and within(pts[b], pts[i])]
            if below:
                break
        if not below:
            return pts[c]["contexts"]
        c = max(below, key=lambda i: pts[i]["score"])


def best_by_k(pts):
    """Each K's better fit (grown or shed)."""
    out = {}
    for p in pts:
        k = p["contexts"]
        if k not in out or p["score"] > out[k]["score"]:
            out[k] = p
    return out


def mean_walk(walks):
    per = [best_by_k(w) for w in walks]
    ks = sorted(set.intersection(*(set(p) for p in per)))
    pts = []
    for k in ks:
        rows = [p[k] for p in per]
        if any(r["scenes"] != rows[0]["scenes"] for r in rows):
            sys.exit("seed_mean_walks.py: the walks scored different scenes")
        by = [sum(xs) / len(xs) for xs in zip(*(r["by_scene"] for r in rows))]
        pts.append({"contexts": k, "score": sum(r["score"] for r in rows) / len(rows), "by_scene": by})
    return pts


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    group = int(sys.argv[1])
    walks = []
    for f in sys.argv[2:]:
        with open(f) as fh:
            w = json.load(fh)["walks"]
        if len(w) != 1:
            sys.exit(f"seed_mean_walks.py: {f}: one alpha a walk, please")
        walks.append(w[0]["points"])
    print("each seed:", " ".join(str(choose(w)) for w in walks))
    counts = [choose(mean_walk(list(g))) for g in itertools.combinations(walks, group)]
    print(f"means of {group}:", " ".join(map(str, counts)))


main()
