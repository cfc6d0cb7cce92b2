# Sourced by the bench scripts that run a Python peer: `bench_venv DIR PACKAGE...`
# makes the virtual environment DIR (under bench/, git-ignored) with the packages,
# once; a later run reuses it. TOMOTOPY is the tomotopy benches' set, pinned so
# that their figures stay comparable.
TOMOTOPY=("tomotopy==0.14.0" "numpy<3" "scipy<2")

bench_venv() {
  local dir=$1
  shift
  if [ ! -x "$dir/bin/python" ]; then
    python3 -m venv "$dir"
    "$dir/bin/pip" install --quiet "$@"
  fi
}
