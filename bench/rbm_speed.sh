#!/usr/bin/env bash
# Time per scene of the iRBM and the diBM (default settings, one thread):
# a synthetic presence-only world of k = 10 (1,000 scenes of 8 objects over
# 100) and all of SUN RGB-D, each scene timed through observe_scene; prints
# the median and 90th-percentile microseconds and the units at the end.
#
#   bash bench/rbm_speed.sh [SCENES.jsonl]  # default ../shared/data/sunrgbd/scenes.jsonl
#
# Not run by CI.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
cargo run --release --quiet -p cinet-rbm --example speed -- "$@"
