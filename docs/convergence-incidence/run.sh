#!/usr/bin/env bash
# Issue 13 item 5: the projective and the incidence-scaled SDF distance on the paper-scale train
# split (14 scenes of out/bench-recon-paper7), convergence every 8 views, the test phase's gate
# (kappa 40, sigma_thr 1.5 mm, pi_thr 0.5, the train split's inlier model).
# The meshes (tsdf.ply, tsdf-wthr.ply, psdf.ply) go to $OUT/meshes/<scene>_<distance>/ (train-split
# meshes for choosing detector settings, never test scenes).
# Resumes: a scene/distance whose JSON exists is skipped (binfuse writes the JSON atomically).
# Usage: BINFUSE=out/binfuse-<commit> bash docs/convergence-incidence/run.sh [work]
set -euo pipefail
BIN=${BINFUSE:-build/release/bin/binfuse}
WORK=${1:-out/bench-recon-paper7}
OUT=${OUT:-out/convergence-incidence}
mkdir -p "$OUT"
for scene in $(ls "$WORK/train/sweep" | sed 's/\.json$//'); do
  part=${scene%_Scene_*}; n=${scene##*_Scene_}
  for dist in projective incidence; do
    json="$OUT/${scene}_${dist}.json"
    [ -f "$json" ] && continue
    t0=$(date +%s)
    "$BIN" eval "$WORK/data/$part/Scene_$n" --methods tsdf,tsdf-wthr,psdf \
      --kappa 40 --sigma-threshold-mm 1.5 --inlier-threshold 0.5 \
      --inlier-model "$WORK/train/inlier_model.json" --convergence-every 8 \
      --sdf-distance "$dist" --mesh-dir "$OUT/meshes/${scene}_${dist}" --json "$json" > "$OUT/${scene}_${dist}.log" 2>&1
    echo "$scene $dist $(( $(date +%s) - t0 )) s" >> "$OUT/times.txt"
  done
done
echo done >> "$OUT/times.txt"
