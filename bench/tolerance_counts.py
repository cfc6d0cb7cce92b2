"""The count a parsimony rule on the fixed-K yardstick of `cinet reproduce
real` would give: the fewest contexts whose held-out log-likelihood per
object is within a tolerance of the best fixed K's, for each set of each
real-figures.csv given.

    python3 bench/tolerance_counts.py docs/results/real/*/real-figures.csv docs/results/real/real-figures.csv
"""
import collections
import csv
import sys

TOLERANCES = (0.0025, 0.005, 0.01)

if len(sys.argv) < 2:
    sys.exit("usage: python3 bench/tolerance_counts.py REAL-FIGURES.csv...")
for path in sys.argv[1:]:
    by_set = collections.defaultdict(dict)
    try:
        with open(path) as f:
            for r in csv.DictReader(f):
                if r["panel"] == "yardstick" and r["series"] == "fixed":
                    by_set[r["set"]][int(r["x"])] = float(r["y"])
    except (OSError, KeyError, ValueError) as e:
        sys.exit(f"tolerance_counts.py: {path}: not a real-figures.csv of `cinet reproduce real` ({e!r})")
    if not by_set:
        sys.exit(f"tolerance_counts.py: {path}: no yardstick rows")
    for name, ll in by_set.items():
        best_k = max(ll, key=ll.get)
        # Scores are negative: within t of the best means at least best * (1 + t).
        within = [min(k for k, v in ll.items() if v >= ll[best_k] * (1 + t)) for t in TOLERANCES]
        cells = ", ".join(f"{t * 100:g}%: {k}" for t, k in zip(TOLERANCES, within))
        print(f"{path}\t{name}\tbest fixed K {best_k}\t{cells}")
