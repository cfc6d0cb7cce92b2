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
python3 - "$cinet" "$dir" <<'PY'
# Wall time per block, and CPU time (user + system, from /proc) of the cinet
# process: on a machine shared with other jobs the CPU time is the steadier measure.
import json, subprocess, sys, time
cinet, d = sys.argv[1], sys.argv[2]
p = subprocess.Popen([cinet, "run", "--scenes", d + "/scenes.jsonl", "--json", "--out", d + "/model.json"],
                     stdout=subprocess.PIPE, text=True)
tick = 100.0  # USER_HZ
def cpu():
    f = open("/proc/%d/stat" % p.pid).read().rsplit(")", 1)[1].split()
    return (int(f[11]) + int(f[12])) / tick
block, t0 = 10000, time.monotonic()
last, last_cpu, walls, cpus = t0, 0.0, [], []
for i, line in enumerate(p.stdout, 1):
    if i % block == 0:
        now, c = time.monotonic(), cpu()
        walls.append(now - last); cpus.append(c - last_cpu)
        v = json.loads(line)
        print("scenes %6d-%6d: wall %5.2f s, cpu %5.2f s (%.3f ms/scene), %d contexts"
              % (i - block, i, now - last, c - last_cpu, (c - last_cpu) / block * 1e3, v["contexts"]), flush=True)
        last, last_cpu = now, c
    elif line.startswith('{"summary"'):
        s = json.loads(line)["summary"]
        print("total wall %.1f s, %d scenes, %d contexts, increments at %s"
              % (time.monotonic() - t0, s["scenes"], s["contexts"], s["increments"]))
p.wait()
if len(cpus) >= 2:
    print("last block / first block: wall %.2f, cpu %.2f" % (walls[-1] / walls[0], cpus[-1] / cpus[0]))
PY
