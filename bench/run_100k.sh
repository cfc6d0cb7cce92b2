#!/usr/bin/env bash
# `cinet run` over 100,000 scenes: is the cost per scene constant? Prints
# the wall time of each block of 10,000 scenes (read from the JSON stream
# as it arrives) and the last block against the first. Issue 14 asks for
# the last 10,000 to be no slower than the first 10,000 by more than 20%.
#
#   bash bench/run_100k.sh [SCENES] [CINET]
# SCENES defaults to 100000, CINET to target/release/cinet (built if missing).
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-100000}
cinet=${2:-target/release/cinet}
[ -x "$cinet" ] || cargo build --release -p cinet-cli
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# A k = 5 world of 200 objects, 20 objects a scene: the default policy
# grows to 5 contexts early, so the blocks measure the steady state.
"$cinet" synth --contexts 5 --scenes "$n" --objects 200 --scene-size 20 --seed 7 \
    --out "$dir/scenes.jsonl" >/dev/null
echo "$(date -u +%FT%TZ), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
"$cinet" run --scenes "$dir/scenes.jsonl" --json --out "$dir/model.json" | python3 -c '
import sys, time, json
block, t0 = 10000, time.monotonic()
last, times = t0, []
for i, line in enumerate(sys.stdin, 1):
    v = json.loads(line)
    if "summary" in v:
        s = v["summary"]
        total = time.monotonic() - t0
        print("total %.1f s, %d scenes, %d contexts, increments at %s" % (total, s["scenes"], s["contexts"], s["increments"]))
    elif i % block == 0:
        now = time.monotonic()
        times.append(now - last)
        print("scenes %6d-%6d: %6.2f s (%.3f ms/scene), %d contexts" % (i - block, i, now - last, (now - last) / block * 1e3, v["contexts"]), flush=True)
        last = now
if len(times) >= 2:
    print("last block / first block: %.2f" % (times[-1] / times[0]))
'
