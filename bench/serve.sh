#!/usr/bin/env bash
# Requests per second and p50/p99 latency of `cinet serve` on loopback, for
# /infer (no learning) and /scenes (the online step), at 25 contexts and
# 1,000 objects. Bounded: each run stops after REQUESTS requests or 30 s.
# Goals (issue 12): infer p99 under 1 ms, learning at least 1,000 scenes/s. Then both at
# once, at --states 50 and 1; last, /missing with and without --neighbours 200.
#
#     bash bench/serve.sh [REQUESTS] [CLIENTS]
set -euo pipefail
cd "$(dirname "$0")/.."
REQUESTS=${1:-5000}
CLIENTS=${2:-4}
cargo build --release -q -p cinet-cli --bin cinet --example serve_load
CINET=target/release/cinet
LOAD=target/release/examples/serve_load
DIR=$(mktemp -d)
trap 'kill "$PID" 2>/dev/null || true; rm -rf "$DIR"' EXIT
date -u +"%Y-%m-%d %H:%M UTC"; uname -srm; nproc
"$CINET" synth --contexts 25 --scenes 6000 --objects 1000 --scene-size 20 --seed 7 --out "$DIR/all.jsonl" >/dev/null
head -n 1000 "$DIR/all.jsonl" > "$DIR/train.jsonl"
tail -n 5000 "$DIR/all.jsonl" > "$DIR/queries.jsonl"
"$CINET" estimate --scenes "$DIR/train.jsonl" --policy fixed:25 --max-contexts 25 --out "$DIR/m25.json" --quiet >/dev/null
# Starts `cinet serve` on the model with the flags given; sets PID and ADDR. The address is
# read once its line is whole (a check for a non-empty file raced the write).
serve_on() {
  rm -f "$DIR/addr"
  "$CINET" serve --listen 127.0.0.1:0 --resume "$DIR/m25.json" --out "$DIR/snap.json" \
    --max-contexts 25 --snapshot-every 3600 --json "$@" > "$DIR/addr" 2>"$DIR/err" &
  PID=$!
  ADDR=
  for _ in $(seq 300); do
    ADDR=$(grep -o '"listen":"[^"]*"' "$DIR/addr" 2>/dev/null | cut -d'"' -f4 || true)
    [ -n "$ADDR" ] && return
    sleep 0.1
  done
  echo "serve did not start:" >&2; cat "$DIR/err" >&2; exit 1
}
for policy in fixed:25 cinet; do
  serve_on --policy "$policy"
  echo "policy $policy:"
  "$LOAD" "$ADDR" /infer "$DIR/queries.jsonl" --requests "$REQUESTS" --clients "$CLIENTS"
  "$LOAD" "$ADDR" /infer "$DIR/queries.jsonl" --requests "$REQUESTS" --clients 1
  "$LOAD" "$ADDR" /scenes "$DIR/queries.jsonl" --requests "$REQUESTS" --clients "$CLIENTS"
  kill -TERM "$PID"; wait "$PID" || true
done
# Learning and answering at once: /scenes from 2 clients while one client asks /infer for a
# second. Queries answer from the contexts of the latest snapshot averaged over --states
# states (50 by default) by a thread of their own; --states 1 is the learning state alone.
for states in 50 1; do
  serve_on --policy fixed:25 --states "$states"
  echo "learning and answering, --states $states:"
  "$LOAD" "$ADDR" /scenes "$DIR/queries.jsonl" --requests "$REQUESTS" --clients 2 &
  SCENES=$!
  "$LOAD" "$ADDR" /infer "$DIR/queries.jsonl" --seconds 1 --requests "$REQUESTS" --clients 1
  wait "$SCENES"
  kill -TERM "$PID"; wait "$PID" || true
done
# /missing from the contexts alone and with the model's 1,000 scenes mixed in (--neighbours 200),
# no learning: what recalling the nearest scenes costs a query.
for neighbours in 0 200; do
  serve_on --policy fixed:25 --neighbours "$neighbours"
  echo "/missing, --neighbours $neighbours:"
  "$LOAD" "$ADDR" /missing "$DIR/queries.jsonl" --requests "$REQUESTS" --clients 1
  kill -TERM "$PID"; wait "$PID" || true
done
