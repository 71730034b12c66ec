#!/usr/bin/env bash
# Issue 13 item 5: bench-detect (Table 2's protocol) on the train split's meshes of run.sh, once per
# SDF distance, to see whether the incidence-scaled distance helps detection on the train split
# (the train split only: no test scene enters a choice). Needs run.sh's meshes.
# Usage: BINFUSE=out/binfuse-<commit> bash docs/convergence-incidence/detect.sh [work]
set -euo pipefail
BIN=${BINFUSE:-build/release/bin/binfuse}
WORK=${1:-out/bench-recon-paper7}
OUT=${OUT:-out/convergence-incidence}
for dist in projective incidence; do
  tree="$OUT/fused-$dist"
  rm -rf "$tree"
  for m in "$OUT"/meshes/*_"$dist"; do
    scene=$(basename "$m"); scene=${scene%_"$dist"}
    part=${scene%_Scene_*}; n=${scene##*_Scene_}
    mkdir -p "$tree/$part"
    ln -s "$(realpath "$m")" "$tree/$part/Scene_$n"
  done
  [ -f "$OUT/table2-$dist.json" ] && continue
  "$BIN" bench-detect --data "$WORK/data" --fused "$tree" --inputs single-view,tsdf,tsdf-wthr,psdf \
    --out-json "$OUT/table2-$dist.json" --poses-dir "$OUT/poses-$dist" --cache-dir out/bench-detect/models \
    > "$OUT/detect-$dist.log" 2>&1
done
