#!/usr/bin/env bash
# Issue 14's fault injection, end to end with the release binary: signals
# during a streamed `run`, kill -9 during saves, a full disk (a small tmpfs
# where the machine allows a mount, else a file-size limit: a write that
# fails), and a closed output pipe. Each case checks that the model on disk
# loads and holds every scene learned up to the last save, and prints one
# line; the last line is "nothing lost" or the first failure.
#
#   bash scripts/fault_injection.sh [CINET]      # CINET: target/release/cinet
#   FAULT_NO_MOUNT=1 bash scripts/fault_injection.sh   # the ulimit -f case even where mount works
set -uo pipefail
cd "$(dirname "$0")/.."
cinet=$(realpath "${1:-target/release/cinet}")
[ -x "$cinet" ] || { echo "build first: cargo build --release -p cinet-cli"; exit 2; }
dir=$(mktemp -d)
mounted=""
cleanup() {
    [ -n "$mounted" ] && umount "$mounted" 2>/dev/null
    rm -rf "$dir"
}
trap cleanup EXIT
cd "$dir"
fail() { echo "FAIL: $*"; exit 1; }
# Scenes in a model file (the file must parse and carry a valid digest).
scenes_in() {
    "$cinet" run --scenes /dev/null --resume "$1" >/dev/null 2>err.txt || { cat err.txt; echo -1; return; }
    python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["lda"]["scenes"]))' "$1"
}
"$cinet" synth --contexts 4 --scenes 6000 --objects 200 --scene-size 20 --seed 5 --out w.jsonl >/dev/null

# 1. Signals during a stream that never ends (a detector's pipe held open).
for sig in INT TERM HUP; do
    rm -f m.json
    mkfifo feed
    ( head -300 w.jsonl; sleep 30 ) > feed &
    feeder=$!
    "$cinet" run --scenes - --json --out m.json < feed > out.jsonl 2> err.txt &
    pid=$!
    for _ in $(seq 200); do [ "$(cat out.jsonl 2>/dev/null | wc -l)" -ge 300 ] && break; sleep 0.05; done
    kill -"$sig" "$pid"
    wait "$pid"; code=$?
    kill "$feeder" 2>/dev/null; wait "$feeder" 2>/dev/null; rm -f feed
    n=$(scenes_in m.json)
    [ "$n" = 300 ] || fail "SIG$sig: the model holds $n of 300 scenes ($(cat err.txt))"
    echo "SIG$sig after 300 streamed scenes: exit $code, model saved with $n scenes, --resume accepts it"
done

# 2. kill -9 at random moments of `run --resume big --out big`, saving every 100 scenes.
head -3000 w.jsonl > first.jsonl
tail -n +3001 w.jsonl > rest.jsonl
"$cinet" run --scenes first.jsonl --out big.json >/dev/null
have=$(scenes_in big.json)
kills=0
for round in $(seq 12); do
    "$cinet" run --scenes rest.jsonl --resume big.json --out big.json --checkpoint-every 100 \
        >/dev/null 2>&1 &
    pid=$!
    sleep "0.$(( (RANDOM % 9) + 1 ))"
    kill -9 "$pid" 2>/dev/null && kills=$((kills + 1))
    wait "$pid" 2>/dev/null
    n=$(scenes_in big.json)
    [ "$n" -ge "$have" ] || fail "kill -9 round $round: the model holds $n scenes, had $have"
    have=$n
done
left=$(ls -a | grep -c '^\.big\.json\.tmp-' || true)
[ "$left" -le 1 ] || fail "$left temporary files of killed saves left beside big.json"
echo "kill -9 x$kills during run --resume big.json --out big.json (saving every 100 scenes):" \
     "every file loads, never fewer scenes than the last save ($have now), $left stale temporary file"

# 3. A full disk during the save: the previous model stays whole.
full=$dir/full
mkdir "$full"
if [ -z "${FAULT_NO_MOUNT:-}" ] && mount -t tmpfs -o size=2m tmpfs "$full" 2>/dev/null; then
    mounted=$full
    cp big.json "$full/m.json" 2>/dev/null || { head -1000 w.jsonl > s.jsonl; "$cinet" run --scenes s.jsonl --out "$full/m.json" >/dev/null; }
    before=$(sha256sum < "$full/m.json")
    size=$(stat -c %s "$full/m.json")
    # Leave less room than one more copy of the model needs.
    avail=$(( $(df --output=avail -B1 "$full" | tail -1) ))
    fill=$(( avail - size / 2 ))
    [ "$fill" -gt 0 ] && head -c "$fill" /dev/zero > "$full/filler"
    "$cinet" run --scenes rest.jsonl --resume "$full/m.json" --out "$full/m.json" > /dev/null 2> full-err.txt
    code=$?
    how="a 2 MB tmpfs"
else
    cp big.json m.json
    before=$(sha256sum < m.json)
    size=$(stat -c %s m.json)
    ( ulimit -f $(( size / 1024 / 2 )); exec "$cinet" run --scenes rest.jsonl --resume m.json --out m.json ) \
        > /dev/null 2> full-err.txt
    code=$?
    how="a file-size limit, ulimit -f: the kernel stops the write with SIGXFSZ"
    full=$dir
fi
[ "$code" != 0 ] || fail "the save onto a full disk reported success"
after=$(sha256sum < "$full/m.json")
[ "$before" = "$after" ] || fail "the full disk changed the previous model"
[ "$(scenes_in "$full/m.json")" -ge 1 ] || fail "the previous model no longer loads"
echo "full disk ($how): save failed with exit $code ("$(tail -1 full-err.txt | cut -c1-90)"), previous model byte-identical and loads"

# 4. A closed output pipe: quiet exit 0, the model saved first.
rm -f p.json
"$cinet" run --scenes w.jsonl --json --out p.json 2> err.txt | head -1 > /dev/null
code=${PIPESTATUS[0]}
n=$(scenes_in p.json)
[ "$code" = 0 ] && [ ! -s err.txt ] && [ "$n" -ge 1 ] || fail "| head -1: exit $code, $n scenes, $(cat err.txt)"
"$cinet" fit --scenes w.jsonl --contexts 4 --json 2> err.txt | head -c 1 > /dev/null
fcode=${PIPESTATUS[0]}
[ "$fcode" = 0 ] && [ ! -s err.txt ] || fail "fit | head: exit $fcode, $(cat err.txt)"
echo "run --json | head -1: exit 0, nothing on stderr, model saved with $n scenes; fit | head: exit 0"
echo "nothing lost"
