# Sourced by the bench scripts that score the trials of a `cinet reproduce reasoning` run.
# `reasoning_trials ROOT ARGS...` reads `--trials DIR` and `--` off the front of ARGS: TRIALS
# is DIR, or else a fresh run (SUN RGB-D, min-scenes 3, about eight minutes) in a temporary
# directory removed at exit; REST holds the arguments left for the Python side.
reasoning_trials() {
  local root=$1
  shift
  TRIALS=""
  if [ "${1:-}" = "--trials" ]; then
    TRIALS=$2
    shift 2
  fi
  [ "${1:-}" = "--" ] && shift
  REST=("$@")
  (cd "$root" && cargo build --release --quiet --bin cinet)
  [ -n "$TRIALS" ] && return
  TRIALS=$(mktemp -d)
  trap 'rm -rf "$TRIALS"' EXIT
  "$root/target/release/cinet" reproduce reasoning \
    --data "$root/../shared/data/sunrgbd/scenes.jsonl" --min-scenes 3 --out "$TRIALS" --quiet >/dev/null
}
