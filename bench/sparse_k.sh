#!/usr/bin/env bash
# The number of contexts on sparse presence-only corpora, through the command
# line as a user runs it: Poisson(12) scenes, each object once, 1,000 scenes,
# 1,000 objects, alpha 0.9, beta 0.01, k = 3, 5, 7, 10, 15, 20, two seeds each
# (the corpora of ../shared/docs/sparse-k.md, drawn with our own generator).
#
#   bash bench/sparse_k.sh [SEED_BASE] [POLICY...]
#   ALPHA=0.9 bash bench/sparse_k.sh ...   (--alpha 0.9: heldout then tries no other alpha)
#   KS="5 10" SEEDS=0 bash bench/sparse_k.sh ...   (a subset of the corpora)
#   DENSE=1 bash bench/sparse_k.sh ...      (the paper's worlds instead: 100 objects a scene, counted)
#   EXTRA="--learn-priors" bash bench/sparse_k.sh ...   (more flags for every estimate)
#
# SEED_BASE picks the corpora (default 8000000; the held-out criterion's
# settings were chosen on 7000000, so the default set was not looked at
# while choosing them). Prints each answer, then exact hits and MAE per policy.
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-8000000}
shift || true
policies=("${@:-heldout}")
cargo build --release -q -p cinet-cli
bin=target/release/cinet
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
for p in "${policies[@]}"; do
  exact=0; abs=0; n=0; answers=()
  for k in ${KS:-3 5 7 10 15 20}; do
    for s in ${SEEDS:-0 1}; do
      f="$dir/k$k-s$s.jsonl"
      if [ -n "${DENSE:-}" ]; then shape=(--scene-size 100); else shape=(--scene-size 12 --poisson --presence-only); fi
      [ -f "$f" ] || "$bin" synth --contexts "$k" --scenes 1000 "${shape[@]}" \
        --seed $((base + 1000 * k + s)) --out "$f" >/dev/null
      got=$("$bin" estimate --scenes "$f" --policy "$p" --sweep 40 ${ALPHA:+--alpha "$ALPHA"} ${EXTRA:-} --json \
        | python3 -c 'import json,sys; print(json.load(sys.stdin)["contexts"])')
      answers+=("k=$k:$got")
      n=$((n + 1)); d=$((got - k)); d=${d#-}; abs=$((abs + d))
      [ "$d" -eq 0 ] && exact=$((exact + 1))
    done
  done
  echo "$p: ${answers[*]}"
  echo "$p: exact $exact of $n, MAE $(python3 -c "print(round($abs / $n, 2))")"
done
