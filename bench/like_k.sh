#!/usr/bin/env bash
# The number of contexts found on worlds calibrated to SUN RGB-D (`synth --like`):
# K = 5, 10 and 20 contexts fitted to the real scenes, 2,000 scenes sampled from
# each (seed K), and each policy's `estimate` on them (objects in at least 3 scenes).
# KS="10 20" sets the Ks, SCENES=N the scenes sampled (the first 2,000 scenes of a
# larger world are the 2,000-scene world: one seed, one sequence of scenes).
#
#     bash bench/like_k.sh [POLICY...]     # default: heldout cinet metric:deveaud2014
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q -p cinet-cli --bin cinet
bin=target/release/cinet
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
policies=("$@")
[ ${#policies[@]} -eq 0 ] && policies=(heldout cinet metric:deveaud2014)
for k in ${KS:-5 10 20}; do
  "$bin" synth --like ../shared/data/sunrgbd/scenes.jsonl --contexts "$k" --scenes "${SCENES:-2000}" \
    --seed "$k" --out "$dir/w.jsonl" >/dev/null
  for p in "${policies[@]}"; do
    start=$(date +%s)
    got=$("$bin" estimate --scenes "$dir/w.jsonl" --min-scenes 3 --policy "$p" --json --quiet \
      | python3 -c 'import json,sys; v=json.load(sys.stdin); print(v["contexts"], "alpha", v["alpha"])')
    echo "k=$k scenes=${SCENES:-2000} $p: $got ($(( $(date +%s) - start )) s)"
  done
done
