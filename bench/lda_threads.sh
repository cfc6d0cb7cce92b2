#!/usr/bin/env bash
# cinet's samplers on one and two threads against tomotopy 0.14 with one and
# two workers, side by side in one run: `cinet fit` (the serial sampler),
# `cinet fit --threads 1` and `--threads 2` (the partitioned sampler), the
# same two with `--sampler interleaved` (one thread and two), tomotopy
# workers = 1 and workers = 2. Prints tokens per second, the ratios, and the
# quality of each: topic recovery (mean TV after Hungarian matching) on the
# dense corpus (k = 10, 1,440 scenes of 100 objects, 500 sweeps), log p(w|z)
# per token on SUN RGB-D (K = 25, 500 sweeps; no truth there). The load
# average is printed before and after, and after each seed two one-thread
# interleaved fits run at once: their summed rate over one fit's is near 2
# only when the host gave the benchmark both CPUs (a shared machine's other
# tenants can take one for seconds), so a run's two-thread ratios count where
# that check is. On a shared machine the ratios of one run are what counts.
#
#   bash bench/lda_threads.sh            # dense corpus, seeds 1-3
#   bash bench/lda_threads.sh --sunrgbd  # SUN RGB-D (../shared/data/sunrgbd/scenes.jsonl,
#       or --sunrgbd FILE; --contexts K, --sweeps N, --seeds S)
#
# Not run by CI: it installs tomotopy from PyPI into bench/.venv and takes minutes.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv"
. "$here/venv.sh"
bench_venv "$venv" "${TOMOTOPY[@]}"
(cd "$root" && cargo build --release --quiet --bin cinet)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$venv/bin/python" "$here/lda_threads.py" --cinet "$root/target/release/cinet" --work "$work" "$@"
