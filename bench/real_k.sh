#!/usr/bin/env bash
# The number of contexts on real detections, and how well the contexts match
# the data's categories, through the command line as a user runs it:
#   sun25  the 25 largest SUN RGB-D scene types, 35 scenes each (871; playroom has 31)
#   sun8   the 8 largest types, 110 each (880)
#   sun    all 10,335 SUN RGB-D scenes
#   ai2    AI2-THOR's 120 rooms of 4 types
# Objects seen in fewer than 3 scenes are dropped (--min-scenes 3). Subsets are
# drawn with Python's random.Random(2026). Prints, per set and method, the
# count, the alpha, NMI and purity of each scene's most probable context
# against the categories; `fixed:C` is a model of C contexts, C the category count.
# With RUN=1, `run` over the same scenes (file order) follows each of heldout
# (with the alpha its estimate chose) and cinet, and prints where it settled.
#
#   bash bench/real_k.sh [SET...] [-- POLICY...]
#   bash bench/real_k.sh ai2 sun8 -- "heldout --learn-priors --alpha 0.1" "fixed:8 --learn-priors --alpha 0.1"
#       (a policy word may carry more flags of `estimate`; learned priors are printed)
#   DRAW=1 SETS=DIR bash bench/real_k.sh sun8 -- fixed:8
#       (DRAW: the seed of the subsets' draw, 2026 by default; SETS: keep the set files in DIR)
set -euo pipefail
cd "$(dirname "$0")/.."
data=../shared/data
sets=(); policies=()
while [ $# -gt 0 ] && [ "$1" != "--" ]; do sets+=("$1"); shift; done
[ "${1:-}" = "--" ] && shift
policies=("$@")
[ ${#sets[@]} -eq 0 ] && sets=(ai2 sun8 sun25 sun)
[ ${#policies[@]} -eq 0 ] && policies=(heldout cinet rule-split metric:deveaud2014)
cargo build --release -q -p cinet-cli
bin=target/release/cinet
if [ -n "${SETS:-}" ]; then
  dir=$SETS; mkdir -p "$dir"
else
  dir=$(mktemp -d); trap 'rm -rf "$dir"' EXIT
fi
DRAW=${DRAW:-2026}
[[ $DRAW =~ ^[0-9]+$ ]] || { echo "real_k.sh: DRAW must be a whole number, got '$DRAW'" >&2; exit 2; }
DRAW=$DRAW python3 - "$data" "$dir" <<'PY'
import json, os, random, collections, sys
data, out = sys.argv[1], sys.argv[2]
rows = [json.loads(l) for l in open(f'{data}/sunrgbd/scenes.jsonl')]
by = collections.defaultdict(list)
for r in rows:
    if r['scene_type']:
        by[r['scene_type']].append(r)
types = sorted(by, key=lambda t: (-len(by[t]), t))
def write(name, scenes, field):
    with open(f'{out}/{name}.jsonl', 'w') as f:
        for r in scenes:
            f.write(json.dumps({'category': r[field], 'objects': r['objects']}) + '\n')
for name, n, each in [('sun25', 25, 35), ('sun8', 8, 110)]:
    rng = random.Random(int(os.environ['DRAW']))
    picked = []
    for t in types[:n]:
        picked += rng.sample(by[t], min(each, len(by[t])))
    rng.shuffle(picked)
    write(name, picked, 'scene_type')
write('sun', rows, 'scene_type')
write('ai2', [json.loads(l) for l in open(f'{data}/ai2thor/floorplans.jsonl')], 'room_type')
PY
score() { # FILE JSON -> "K alpha NMI purity"
  python3 - "$1" "$2" <<'PY'
import json, math, sys, collections
cats = [json.loads(l)['category'] for l in open(sys.argv[1])]
v = json.load(open(sys.argv[2])); a = v['assignments']
keep = [(x, c) for x, c in zip(a, cats) if c]
n = len(keep); ca = collections.Counter(x for x, _ in keep); cb = collections.Counter(c for _, c in keep)
cab = collections.Counter(keep)
mi = sum(m / n * math.log(m * n / (ca[x] * cb[y])) for (x, y), m in cab.items())
h = lambda c: -sum(m / n * math.log(m / n) for m in c.values())
nmi = 2 * mi / (h(ca) + h(cb)) if h(ca) + h(cb) > 0 else 0.0
by = collections.defaultdict(collections.Counter)
for x, c in keep:
    by[x][c] += 1
purity = sum(max(m.values()) for m in by.values()) / n
lp = v.get('learned_priors')
learned = f"  learned alpha {lp['alpha']:.4f} beta {lp['beta']:.4f}" if lp else ''
print(f"{v['contexts']:3d}  alpha {v.get('alpha', '-')}  NMI {nmi:.3f}  purity {purity:.3f}{learned}")
PY
}
for s in "${sets[@]}"; do
  f="$dir/$s.jsonl"
  c=$(python3 -c "import json,sys; print(len({json.loads(l)['category'] for l in open('$f')} - {None, ''}))")
  echo "== $s: $(wc -l < "$f") scenes, $c categories"
  for p in "${policies[@]}" "fixed:$c --alpha 0.9" "fixed:$c --alpha 0.1"; do
    # shellcheck disable=SC2086
    start=$(date +%s)
    "$bin" estimate --scenes "$f" --min-scenes 3 --policy $p --json 2>/dev/null > "$dir/out.json"
    printf '%-28s %s  (%ss)\n' "$p" "$(score "$f" "$dir/out.json")" $(( $(date +%s) - start ))
    if [ -n "${RUN:-}" ] && { [ "$p" = heldout ] || [ "$p" = cinet ]; }; then
      alpha=$(python3 -c "import json; print(json.load(open('$dir/out.json'))['alpha'])")
      start=$(date +%s)
      # run has no --min-scenes (a stream cannot know the counts): the rare objects go first.
      python3 - "$f" > "$dir/kept.jsonl" <<'PY'
import json, sys, collections
rows = [json.loads(l) for l in open(sys.argv[1])]
n = collections.Counter(o for r in rows for o in set(r['objects']))
for r in rows:
    print(json.dumps({'objects': [o for o in r['objects'] if n[o] >= 3]}))
PY
      got=$("$bin" run --scenes "$dir/kept.jsonl" --policy "$p" --alpha "$alpha" --json 2>/dev/null \
        | tail -1 | python3 -c 'import json,sys; s=json.load(sys.stdin)["summary"]; print(s["contexts"], "grew at", s["increments"])')
      printf '%-28s %s  (%ss)\n' "  run, alpha $alpha" "$got" $(( $(date +%s) - start ))
    fi
  done
done
