#!/usr/bin/env bash
# Batch-1 inference, cinet-nn against PyTorch on the CPU, side by side in one
# run: the default network's shape (LSTM-1, 50 hidden, the `stats` input of 5
# a step) at 5, 10 and 20 contexts, and the paper's LSTM-3 on 1000 inputs at
# length 10; one thread each, as the online loop asks one network on one
# thread. PyTorch runs the very networks and inputs cinet wrote and must give
# cinet's answers (within 1e-4) before it is timed. Two rounds, in turns;
# prints microseconds a sequence of each and the ratio (PyTorch / cinet).
#
#   bash bench/nn_infer.sh     # installs PyTorch into bench/.venv-torch (large; by hand only)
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
(cd "$root" && cargo build --release --quiet -p cinet-nn --example infer_one)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for round in 1 2; do
  echo "## round $round"
  "$root/target/release/examples/infer_one" "$work/nets" | tee "$work/cinet-$round.txt"
  "$venv/bin/python" "$here/nn_infer_pytorch.py" "$work/nets" | tee "$work/torch-$round.txt"
done
python3 - "$work" <<'PY'
import re, sys, pathlib
work = pathlib.Path(sys.argv[1])
def us(f):
    return {m[0]: float(m[1]) for m in re.findall(r"^(\S+): ([\d.]+) us", f.read_text(), re.M)}
for r in (1, 2):
    c, t = us(work / f"cinet-{r}.txt"), us(work / f"torch-{r}.txt")
    for k in c:
        print(f"round {r} {k}: cinet {c[k]:.1f} us / pytorch {t[k]:.1f} us = {t[k]/c[k]:.1f}x")
PY
