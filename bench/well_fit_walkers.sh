#!/usr/bin/env bash
# Networks and rule-split reading well-fitted models (`examples/well_fit_walkers.rs`:
# one model grown with the held-out criterion's budget of token updates a
# fit) on three kinds of corpus, k = 3, 5, 7, 10, 15, 20, two seeds each:
# sparse presence-only (bench/sparse_k.sh's: Poisson(12) scenes, each object
# once, 1,000 scenes, 1,000 objects, alpha 0.9), dense (the paper's 100
# objects a scene) and calibrated to SUN RGB-D (`cinet synth --like`, 3,000
# scenes). Prints each corpus's answers and, per kind and method, exact and MAE.
#
#   NETS=a.safetensors,b.safetensors bash bench/well_fit_walkers.sh [SEED_BASE] [OUT_DIR]
#   HELDOUT=1 FITS=1 ...   (the held-out walk grows the model, and its answer is printed too)
#   TAU=-0.2 ...           (rule-split's threshold)
#   QUICK=1 ...            (`cinet estimate` with the default network instead: its own quick fits)
#   KINDS="sparse dense" KS="10 20" SEEDS=0 ...
# The validation worlds that choose a network use SEED_BASE 7000000; the test
# corpora of bench/shed_walks.sh use 8000000 (sparse) and 9000000 (dense).
set -euo pipefail
cd "$(dirname "$0")/.."
base=${1:-7000000}
out=${2:-$(mktemp -d)}
source bench/corpus_kinds.sh
mkdir -p "$out"
cargo build --release -q -p cinet-cli -p cinet --bin cinet --example well_fit_walkers
tag=$(echo "${NETS:-default}${HELDOUT:+-heldout}${TAU:+-$TAU}${QUICK:+-quick}" | md5sum | cut -c1-8)
for kind in ${KINDS:-sparse dense calibrated}; do
  for k in ${KS:-3 5 7 10 15 20}; do
    for s in ${SEEDS:-0 1}; do
      f="$out/$kind-c$base-k$k-s$s"
      make_corpus "$kind" "$k" $((base + 1000 * k + s)) "$f.jsonl"
      if [ -n "${QUICK:-}" ] && [ ! -s "$f.$tag.answers" ]; then
        n=$(target/release/cinet estimate --scenes "$f.jsonl" --alpha "$alpha" --json --quiet 2>/dev/null |
          python3 -c 'import json, sys; print(json.load(sys.stdin)["contexts"])')
        printf '%s\testimate %s\n' "$f.jsonl" "$n" > "$f.$tag.answers"
      fi
      [ -s "$f.$tag.answers" ] || target/release/examples/well_fit_walkers "$f.jsonl" "$alpha" \
        > "$f.$tag.answers" 2> "$f.$tag.walk.txt"
      printf '%s\t%s\t%s\n' "$kind" "$k" "$(cut -f2- "$f.$tag.answers")"
    done
  done
done | tee "$out/answers-$tag.tsv"
python3 - "$out/answers-$tag.tsv" <<'PY'
import collections, sys
agg = collections.defaultdict(lambda: [0, 0, 0])
for line in open(sys.argv[1]):
    kind, k, *answers = line.rstrip("\n").split("\t")
    for a in answers:
        name, n = a.rsplit(" ", 1)
        x = agg[(kind, name)]; x[0] += int(n) == int(k); x[1] += 1; x[2] += abs(int(n) - int(k))
for (kind, name), (ex, n, err) in sorted(agg.items()):
    print(f"{kind:11s} {name:40s} exact {ex}/{n}  MAE {err / n:.2f}")
PY
