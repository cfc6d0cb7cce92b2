#!/usr/bin/env bash
# cinet-nn's hand-written recurrent cells against PyTorch on the CPU, side by
# side in one run, on performance.md's workload: batch 100, 50 hidden units,
# input 1000, sequence length 10, BCE + L2, Adam, 3,000 sequences per epoch,
# 2 threads. Prints training sequences per second of each and the ratio,
# round by round (the two in turns), then the median ratio over the rounds:
# on a shared machine a second core comes and goes, for both alike.
#
#   bash bench/nn_vs_pytorch.sh        # installs CPU PyTorch into bench/.venv-torch (large; by hand only)
#   ROUNDS=3 bash bench/nn_vs_pytorch.sh   # rounds (default 5)
#
# Never run by CI: PyTorch is a multi-gigabyte install.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv-torch"
. "$here/venv.sh"
bench_venv "$venv" torch numpy
(cd "$root" && cargo build --release --quiet -p cinet-nn --example throughput)
rounds=${ROUNDS:-5}
for round in $(seq "$rounds"); do
  echo "## round $round"
  "$root/target/release/examples/throughput" 2 | tee "$here/.cinet-$round.txt"
  "$venv/bin/python" "$here/nn_pytorch.py" --threads 2 | tee "$here/.torch-$round.txt"
done
python3 - "$here" "$rounds" <<'PY'
import re, statistics, sys, pathlib
here, rounds = pathlib.Path(sys.argv[1]), int(sys.argv[2])
def rates(f):
    return {m[0]: float(m[1]) for m in re.findall(r"^(\S+-\d): (\d+) training", f.read_text(), re.M)}
ratios = {}
for r in range(1, rounds + 1):
    c, t = rates(here / f".cinet-{r}.txt"), rates(here / f".torch-{r}.txt")
    for k in c:
        if k in t:
            ratios.setdefault(k, []).append(c[k] / t[k])
            print(f"round {r} {k}: cinet {c[k]:.0f} / pytorch {t[k]:.0f} seq/s = {c[k]/t[k]:.2f}x")
for k, v in ratios.items():
    print(f"{k}: median {statistics.median(v):.2f}x over {len(v)} rounds "
          f"({min(v):.2f}-{max(v):.2f})")
PY
