"""SUN RGB-D from Python: how many contexts its training scenes hold, what
they are, and for test scenes what is missing and what is out of place.
From the repository root (the data beside it, in ../shared/data):

    python crates/cinet-py/examples/sun.py [PATH/TO/scenes.jsonl]
"""
import json
import sys

import cinet

path = sys.argv[1] if len(sys.argv) > 1 else "../shared/data/sunrgbd/scenes.jsonl"
rows = [json.loads(line) for line in open(path)]
train = [r["objects"] for r in rows if r["split"] == "train"]
test = [r for r in rows if r["split"] == "test" and len(r["objects"]) >= 3][:3]

model = cinet.ContextModel()  # the default network decides; about a second
found = model.estimate(train)
print(f"{found['contexts']} contexts in {len(train)} training scenes")
for c in model.inspect(top=4)["contexts"]:
    top = ", ".join(o["object"] for o in c["top"])
    print(f"  {c['name']:24} {c['share']:5.1%} of scenes: {top}")
for r in test:
    missing = ", ".join(f"{o} {p:.2f}" for o, p in model.missing(r["objects"], top=3))
    odd, _ = model.outlier(r["objects"])
    print(f"{r['scene_type']}: {r['objects']}\n  missing: {missing}; out of place: {odd}")
