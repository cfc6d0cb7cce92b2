#!/usr/bin/env bash
# Chooses the completer's settings (hidden units, epochs) and its share by five-fold
# cross-validation on the training scenes of a `cinet reproduce reasoning` run
# (SUN RGB-D, min-scenes 3); the test split is never read. See the .py.
#
#   bash bench/completer_cv.sh                  # makes the run first (about 8 minutes)
#   bash bench/completer_cv.sh --trials DIR     # a run already made
#   bash bench/completer_cv.sh -- --nets 512:10  # options to the .py
#
# Not run by CI: it installs numpy from PyPI and takes about fifteen minutes more.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv"
. "$here/venv.sh"
bench_venv "$venv" "${TOMOTOPY[@]}"
. "$here/reasoning_trials.sh"
reasoning_trials "$root" "$@"
"$venv/bin/python" "$here/completer_cv.py" "$TRIALS" --cinet "$root/target/release/cinet" "${REST[@]}"
