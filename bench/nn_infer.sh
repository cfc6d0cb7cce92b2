#!/usr/bin/env bash
# Batch-1 inference, cinet-nn against PyTorch on the CPU, side by side in one
# run: the default network's shape (LSTM-1, 50 hidden, the `stats` input of 5
# a step) at 5, 10 and 20 contexts, and the paper's LSTM-3 on 1000 inputs at
# length 10; one thread each, as the online loop asks one network on one
# thread. PyTorch runs the very networks and inputs cinet wrote and must give
# cinet's answers (within 1e-4) before it is timed. ROUNDS rounds (default
# 5), in turns; prints microseconds a sequence of each and the ratio
# (PyTorch / cinet) of every round, then the medians over the rounds.
#
#   bash bench/nn_infer.sh     # installs PyTorch into bench/.venv-torch (large; by hand only)
#   ROUNDS=2 bash bench/nn_infer.sh
#
# Never run by CI: PyTorch is a multi-gigabyte install.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv-torch"
. "$here/venv.sh"
bench_venv "$venv" torch numpy
(cd "$root" && cargo build --release --quiet -p cinet-nn --example infer_one)
rounds=${ROUNDS:-5}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for round in $(seq 1 "$rounds"); do
  echo "## round $round"
  "$root/target/release/examples/infer_one" "$work/nets" | tee "$work/cinet-$round.txt"
  "$venv/bin/python" "$here/nn_infer_pytorch.py" "$work/nets" | tee "$work/torch-$round.txt"
done
python3 - "$work" "$rounds" <<'PY'
import re, statistics, sys, pathlib
work, rounds = pathlib.Path(sys.argv[1]), int(sys.argv[2])
def us(f):
    return {m[0]: float(m[1]) for m in re.findall(r"^(\S+): ([\d.]+) us", f.read_text(), re.M)}
runs = [(us(work / f"cinet-{r}.txt"), us(work / f"torch-{r}.txt")) for r in range(1, rounds + 1)]
for r, (c, t) in enumerate(runs, 1):
    for k in c:
        print(f"round {r} {k}: cinet {c[k]:.1f} us / pytorch {t[k]:.1f} us = {t[k]/c[k]:.1f}x")
for k in runs[0][0]:
    c, t = (statistics.median(run[side][k] for run in runs) for side in (0, 1))
    ratio = statistics.median(run[1][k] / run[0][k] for run in runs)
    print(f"median of {rounds} {k}: cinet {c:.1f} us / pytorch {t:.1f} us = {ratio:.1f}x")
PY
