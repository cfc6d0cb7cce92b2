# Sourced by bench scripts: `make_corpus KIND K SEED FILE` writes the corpus
# of one kind (unless FILE exists) and sets `alpha`, the alpha it is fitted at.
#   sparse      presence-only, Poisson(12) objects a scene, 1,000 scenes (bench/sparse_k.sh's)
#   dense       the paper's 100 objects a scene, 1,000 scenes
#   calibrated  `cinet synth --like $LIKE` (SUN RGB-D by default), 3,000 scenes; fitted at alpha 0.1
make_corpus() {
  local kind=$1 k=$2 seed=$3 file=$4 shape
  case $kind in
    sparse) shape=(--scene-size 12 --poisson --presence-only --scenes 1000); alpha=0.9 ;;
    dense) shape=(--scene-size 100 --scenes 1000); alpha=0.9 ;;
    calibrated) shape=(--like "${LIKE:-../shared/data/sunrgbd/scenes.jsonl}" --scenes 3000); alpha=0.1 ;;
    *) echo "unknown kind $kind" >&2; return 1 ;;
  esac
  [ -f "$file" ] || target/release/cinet synth --contexts "$k" "${shape[@]}" --seed "$seed" \
    --out "$file" --quiet >/dev/null
}
