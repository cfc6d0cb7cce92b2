#!/usr/bin/env bash
# How the default network (crates/cinet/assets/default-net.safetensors) is
# made: a training set of varied worlds (k = 1..20), six candidate networks
# on the stats input, and the choice among them by how well each estimates k
# on validation worlds (k = 3..10, 15, 20; never the test worlds of
# `cinet reproduce estimate`), and the rule-split threshold fitted on the
# same training pairs. About 20 minutes on the 2-core machine.
#
#   bash bench/default_network.sh [WORKDIR]      # then copy WORKDIR/<chosen>.safetensors to the assets
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
work=${1:-$root/target/default-network}
mkdir -p "$work"
(cd "$root" && cargo build --release --quiet --bin cinet)
cinet="$root/target/release/cinet"
"$cinet" dataset --varied --k-max 20 --train-worlds 800 --test-worlds 100 --scenes 1000 --seed 21 \
  --out "$work/varied20.bin" --json
(cd "$root" && cargo run --release --quiet -p cinet --example split_threshold -- "$work/varied20.bin")
models=()
for spec in "gru 1" "gru 2" "lstm 1" "lstm 2" "lstm 3" "rnn 2"; do
  set -- $spec
  "$cinet" train --dataset "$work/varied20.bin" --cell "$1" --layers "$2" --input stats --class-weighted \
    --max-epochs 300 --patience 25 --lr 3e-3 --out "$work/$1$2.safetensors" --json > "$work/$1$2.json"
  models+=("$work/$1$2.safetensors")
done
"$cinet" reproduce estimate --validation --big-seeds 2 --models "$(IFS=,; echo "${models[*]}")" --out "$work/selection"
python3 - "$work/selection/estimate.csv" <<'PY'
import csv, collections, sys
agg = collections.defaultdict(lambda: [0, 0, 0.0])
for r in csv.DictReader(open(sys.argv[1])):
    a = agg[r["method"]]; k, e = int(r["k"]), int(r["contexts"])
    a[0] += k == e; a[1] += 1; a[2] += abs(k - e)
for m, (ex, n, err) in sorted(agg.items(), key=lambda x: (-x[1][0], x[1][2])):
    print(f"{m:24s} exact {ex}/{n}  MAE {err / n:.2f}")
PY
echo "chosen: the cinet row with the most exact answers, then the lowest MAE"
