#!/usr/bin/env bash
# A stop rule learned from held-out walks, against the held-out criterion's
# one-standard-error rule (a probe). One-fold walks (`heldout_walk`, FITS=1,
# no shedding, the generator's alpha or 0.1 for calibrated worlds) on
# training worlds (seed base 6000000: sparse presence-only, dense and
# calibrated to SUN RGB-D, k = 2..20, three seeds) and on the validation worlds
# of bench/well_fit_walkers.sh (7000000, k = 3..20, two seeds), then
# bench/walk_stop_rules.py: thresholds and a logistic regression over the
# walk's features, fitted on the training walks, scored on the others.
# About 25 minutes on the 2-core machine.
#
#   bash bench/walk_stop_rules.sh [OUT_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
mkdir -p "$out/train" "$out/validation"
cargo build --release -q -p cinet-cli -p cinet --bin cinet --example heldout_walk
job() {
  source bench/corpus_kinds.sh
  kind=$1 k=$2 s=$3 base=$4 dir=$5
  f="$dir/$kind-c$base-k$k-s$s"
  make_corpus "$kind" "$k" $((base + 1000 * k + s)) "$f.jsonl"
  [ -s "$f.walk1.json" ] || FITS=1 SHED=0 target/release/examples/heldout_walk "$f.jsonl" 1 "$alpha" \
    > "$f.walk1.json"
}
export -f job
{
  for kind in sparse calibrated dense; do
    for k in 2 3 4 5 6 7 8 10 12 15 18 20; do for s in 0 1 2; do echo "$kind $k $s 6000000 $out/train"; done; done
  done
  for kind in sparse calibrated dense; do
    for k in 3 5 7 10 15 20; do for s in 0 1; do echo "$kind $k $s 7000000 $out/validation"; done; done
  done
} | xargs -P 2 -L 1 bash -c 'job "$@"' _
python3 bench/walk_stop_rules.py "$out/train" "$out/validation"
