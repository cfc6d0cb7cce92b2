#!/usr/bin/env bash
# Chooses the scene memory's defaults (neighbours, sharpness, share) by five-fold
# cross-validation on the training scenes of a `cinet reproduce reasoning` run
# (SUN RGB-D, min-scenes 3); the test split is never read. See the .py.
#
#   bash bench/scene_memory_cv.sh                  # makes the run first (about 8 minutes)
#   bash bench/scene_memory_cv.sh --trials DIR     # a run already made
#   bash bench/scene_memory_cv.sh -- --contexts 30 # options to the .py
#
# Not run by CI: it installs numpy from PyPI and takes about five minutes more.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv"
. "$here/venv.sh"
bench_venv "$venv" "${TOMOTOPY[@]}"
dir=""
if [ "${1:-}" = "--trials" ]; then
  dir=$2
  shift 2
fi
[ "${1:-}" = "--" ] && shift
(cd "$root" && cargo build --release --quiet --bin cinet)
if [ -z "$dir" ]; then
  dir=$(mktemp -d)
  trap 'rm -rf "$dir"' EXIT
  "$root/target/release/cinet" reproduce reasoning \
    --data "$root/../shared/data/sunrgbd/scenes.jsonl" --min-scenes 3 --out "$dir" --quiet >/dev/null
fi
"$venv/bin/python" "$here/scene_memory_cv.py" "$dir" --cinet "$root/target/release/cinet" "$@"
