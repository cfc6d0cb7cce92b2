#!/usr/bin/env bash
# A candidate for the default network trained where the problem is hard
# (issue 9, item 4): varied worlds (sparse and dense, presence-only half the
# time) with k = 1..30, a third of them calibrated to SUN RGB-D (`dataset
# --like`), six networks on the stats input, the choice by the dataset's
# validation worlds and by sparse presence-only corpora of the development
# seeds (7,000,000 + 1,000 k + s, the ones the held-out criterion was tuned
# on); then the chosen one and the default on the test worlds, the sparse
# corpora of bench/sparse_k.sh (8,000,000) and the real sets of
# bench/real_k.sh. About 15 minutes on the 2-core machine.
#
#   bash bench/like_network.sh [WORKDIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/target/like-network}
mkdir -p "$work"
(cd "$root" && cargo build --release --quiet --bin cinet)
cinet="$root/target/release/cinet"
default="$root/crates/cinet/assets/default-net.safetensors"
"$cinet" dataset --varied --like "$root/../shared/data/sunrgbd/scenes.jsonl" --k-max 30 \
  --train-worlds 600 --test-worlds 90 --scenes 1000 --seed 21 --out "$work/like30.bin" --json
for base in 7000000 8000000; do
  mkdir -p "$work/sparse-$base"
  for k in 3 5 7 10 15 20; do
    for s in 0 1; do
      f="$work/sparse-$base/k$k-s$s.jsonl"
      [ -f "$f" ] || "$cinet" synth --contexts "$k" --scenes 1000 --scene-size 12 --poisson \
        --presence-only --seed $((base + 1000 * k + s)) --out "$f" > /dev/null
    done
  done
done
sparse() { # NET BASE -> answers, exact, MAE on the 12 sparse corpora
  local ans=() ex=0 abs=0
  for k in 3 5 7 10 15 20; do
    for s in 0 1; do
      got=$("$cinet" estimate --scenes "$work/sparse-$2/k$k-s$s.jsonl" --net "$1" --sweep 40 --json \
        2>/dev/null | python3 -c 'import json,sys; print(json.load(sys.stdin)["contexts"])')
      ans+=("k=$k:$got"); d=$((got - k)); d=${d#-}; abs=$((abs + d)); [ $d -eq 0 ] && ex=$((ex + 1))
    done
  done
  echo "exact $ex/12 MAE $(python3 -c "print(round($abs / 12, 2))") (${ans[*]})"
}
evaluate() { # NET SPLIT -> exact k and MAE on the dataset's worlds of SPLIT
  "$cinet" evaluate --dataset "$work/like30.bin" --net "$1" --split "$2" --json 2>/dev/null \
    | python3 -c 'import json,sys; e=json.load(sys.stdin)["estimate"]; print("exact %.3f MAE %.2f" % (e["exact"], e["mean_abs_error"]))'
}
echo "== validation: the dataset's validation worlds; sparse corpora of seeds 7,000,000"
printf '%-8s %s | %s\n' default "$(evaluate "$default" validation)" "$(sparse "$default" 7000000)"
for spec in "lstm 1" "gru 1" "lstm 2" "gru 2" "lstm 3" "rnn 2"; do
  set -- $spec
  net="$work/$1$2.safetensors"
  "$cinet" train --dataset "$work/like30.bin" --cell "$1" --layers "$2" --input stats --class-weighted \
    --max-epochs 300 --patience 25 --lr 3e-3 --out "$net" --json > "$work/$1$2.json"
  printf '%-8s %s | %s\n' "$1$2" "$(evaluate "$net" validation)" "$(sparse "$net" 7000000)"
done
echo "chosen: the most exact answers on the validation worlds, then the lowest MAE"
echo "== test: the dataset's test worlds; sparse corpora of seeds 8,000,000 (bench/sparse_k.sh)"
for net in "$default" "$work"/*.safetensors; do
  printf '%-8s %s | %s\n' "$(basename "$net" .safetensors)" "$(evaluate "$net" test)" "$(sparse "$net" 8000000)"
done
