#!/usr/bin/env bash
# cinet.LDA.fit from Python against `cinet fit` (and tomotopy 0.14 from
# Python, when it installs) on the same corpora, side by side in one run:
# k = 10, 1,440 scenes of 100 objects (the corpora of lda_vs_tomotopy.sh),
# one thread, 200 and 500 sweeps, three seeds, four runs of the CLI and of
# Python per row in turns (median), tomotopy once. Prints tokens per second
# of each and the ratios; checks that Python's phi is the CLI's.
#
#   bash bench/py_vs_cli.sh       # the bindings and tomotopy go into bench/.venv-py
#   bash bench/py_vs_cli.sh --sampler interleaved   # cinet's interleaved sampler on both sides
#
# Not run by CI: it installs from PyPI and takes a few minutes.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
venv="$here/.venv-py"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet "numpy<3"
  "$venv/bin/pip" install --quiet "tomotopy==0.14.0" "scipy<2" ||
    echo "tomotopy did not install: comparing with the CLI only" >&2
fi
# The bindings as they are now (the README's install command).
"$venv/bin/pip" install --quiet --force-reinstall --no-deps "$root/crates/cinet-py"
(cd "$root" && cargo build --release --quiet --bin cinet)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$venv/bin/python" "$here/py_vs_cli.py" --cinet "$root/target/release/cinet" --work "$work" "$@"
