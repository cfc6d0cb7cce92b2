#!/usr/bin/env bash
# The held-out criterion's answers with and without the fits shed from the
# best K (`HeldOut::shed`), from one walk a corpus: the sparse presence-only
# corpora of bench/sparse_k.sh (Poisson(12) scenes, each object once, 1,000
# scenes, 1,000 objects, alpha 0.9, beta 0.01, two seeds per k), each walk
# dumped with SHED=1 by the `heldout_walk` example (alphas 0.9, 0.3, 0.1),
# then bench/shed_walks.py (which prints the answers also by the rule before
# it stepped over a poor K, `heldout::STEP_OVER`). Minutes a corpus; KS and
# SEEDS pick a subset.
#
#   bash bench/shed_walks.sh [SEED_BASE] [OUT_DIR]
#   KS="15 20" SEEDS="0 1 2 3" bash bench/shed_walks.sh 9000000
#   DENSE=1 ALPHA=0.9 KS="3 7 10 15 20" SEEDS=0 bash bench/shed_walks.sh   (the paper's
#       worlds, as bench/sparse_k.sh makes them; ALPHA: the one alpha walked)
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-8000000}
out=${2:-$(mktemp -d)}
mkdir -p "$out"
cargo build --release -q -p cinet-cli -p cinet --bin cinet --example heldout_walk
walks=()
for k in ${KS:-3 5 7 10 15 20}; do
  for s in ${SEEDS:-0 1}; do
    f="$out/${DENSE:+dense-}c$base-k$k-s$s"
    if [ -n "${DENSE:-}" ]; then shape=(--scene-size 100); else shape=(--scene-size 12 --poisson --presence-only); fi
    [ -f "$f.jsonl" ] || target/release/cinet synth --contexts "$k" --scenes 1000 "${shape[@]}" \
      --seed $((base + 1000 * k + s)) --out "$f.jsonl" >/dev/null
    [ -s "$f.walk.json" ] || SHED=1 target/release/examples/heldout_walk "$f.jsonl" 1 \
      "${ALPHA:-0.9,0.3,0.1}" > "$f.walk.json"
    walks+=("$f.walk.json")
  done
done
python3 bench/shed_walks.py "${walks[@]}"
