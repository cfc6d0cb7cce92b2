#!/usr/bin/env bash
# cinet's HDP sampler against tomotopy 0.14's HDPModel on the same corpora,
# side by side in one run, in turns: synthetic worlds of k = 5 and k = 10
# (1,440 scenes of 100 objects, paper defaults) and all of SUN RGB-D; one
# thread, 500 sweeps, eta 0.01, alpha = gamma = 1 and two contexts at the
# start, three seeds. Prints tokens per second of sampling for each, their
# ratio, and the live contexts each ends with; then the medians.
#
#   bash bench/hdp_vs_tomotopy.sh      # installs tomotopy into bench/.venv
#   bash bench/hdp_vs_tomotopy.sh --sunrgbd FILE --seeds 5 --sweeps 200
#       (SUN RGB-D from ../shared/data/sunrgbd/scenes.jsonl by default;
#       also --alpha, --gamma, --eta, --initial)
#
# Not run by CI: it installs from PyPI and takes several minutes.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv"
. "$here/venv.sh"
bench_venv "$venv" "${TOMOTOPY[@]}"
(cd "$root" && cargo build --release --quiet --bin cinet &&
  cargo build --release --quiet -p cinet-lda --example hdp_speed)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$venv/bin/python" "$here/hdp_vs_tomotopy.py" --cinet "$root/target/release/cinet" \
  --speed "$root/target/release/examples/hdp_speed" --work "$work" "$@"
