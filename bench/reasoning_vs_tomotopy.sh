#!/usr/bin/env bash
# The scene-reasoning trials of `cinet reproduce reasoning`, answered by
# tomotopy 0.14's LDAModel with its alpha learned (the library the issue
# measured beside co-occurrence), next to cinet's rows on the same trials.
# The Python side first recomputes co-occurrence from the trials file and
# stops unless it matches the run's CSV. Accuracy, not speed.
#
#   bash bench/reasoning_vs_tomotopy.sh                 # SUN RGB-D, min-scenes 3
#   bash bench/reasoning_vs_tomotopy.sh --trials DIR    # a run already made
#   bash bench/reasoning_vs_tomotopy.sh -- --ks 10,21   # options to the .py
#
# Not run by CI: it installs from PyPI and the run takes about ten minutes.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv"
. "$here/venv.sh"
bench_venv "$venv" "${TOMOTOPY[@]}"
. "$here/reasoning_trials.sh"
reasoning_trials "$root" "$@"
"$venv/bin/python" "$here/reasoning_vs_tomotopy.py" "$TRIALS" "${REST[@]}"
