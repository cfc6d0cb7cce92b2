#!/usr/bin/env bash
# cinet-nn's hand-written recurrent cells against PyTorch on the CPU, side by
# side in one run, on performance.md's workload: batch 100, 50 hidden units,
# input 1000, sequence length 10, BCE + L2, Adam, 3,000 sequences per epoch,
# 2 threads. Prints training sequences per second of each and the ratio.
#
#   bash bench/nn_vs_pytorch.sh        # installs CPU PyTorch into bench/.venv-torch (large; by hand only)
#
# Never run by CI: PyTorch is a multi-gigabyte install.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv-torch"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet torch numpy
fi
(cd "$root" && cargo build --release --quiet -p cinet-nn --example throughput)
for round in 1 2; do
  echo "## round $round"
  "$root/target/release/examples/throughput" 2 | tee "$here/.cinet-$round.txt"
  "$venv/bin/python" "$here/nn_pytorch.py" --threads 2 | tee "$here/.torch-$round.txt"
done
python3 - "$here" <<'PY'
import re, sys, pathlib
here = pathlib.Path(sys.argv[1])
def rates(f):
    return {m[0]: float(m[1]) for m in re.findall(r"^(\S+-\d): (\d+) training", f.read_text(), re.M)}
for r in (1, 2):
    c, t = rates(here / f".cinet-{r}.txt"), rates(here / f".torch-{r}.txt")
    for k in c:
        if k in t:
            print(f"round {r} {k}: cinet {c[k]:.0f} / pytorch {t[k]:.0f} seq/s = {c[k]/t[k]:.2f}x")
PY
