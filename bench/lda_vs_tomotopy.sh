#!/usr/bin/env bash
# cinet's collapsed Gibbs sampler against tomotopy 0.14 on the same corpora,
# side by side in one run: k = 10, 1,440 scenes of 100 objects (paper
# defaults), single-threaded, 200 and 500 sweeps, three seeds, in turns.
# Prints tokens per second of each, their ratio, and each one's topic
# recovery error (mean total variation after Hungarian matching).
#
#   bash bench/lda_vs_tomotopy.sh            # installs tomotopy into bench/.venv
#   bash bench/lda_vs_tomotopy.sh --sunrgbd  # SUN RGB-D, K = 25, 500 sweeps (from
#       ../shared/data/sunrgbd/scenes.jsonl, or --sunrgbd FILE; --contexts K, --sweeps N)
#   --samplers exact,interleaved (the default): both cinet samplers (`cinet fit
#       --sampler`) side by side with tomotopy, each with its ratio and recovery
#       (log p(w|z) per token on SUN RGB-D); --samplers exact runs the exact one only
#
# Not run by CI: it installs from PyPI and takes a few minutes.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv"
. "$here/venv.sh"
bench_venv "$venv" "${TOMOTOPY[@]}"
(cd "$root" && cargo build --release --quiet --bin cinet)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$venv/bin/python" "$here/lda_vs_tomotopy.py" --cinet "$root/target/release/cinet" --work "$work" "$@"
