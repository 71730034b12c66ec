#!/usr/bin/env bash
# Issue 13 item 5: the incidence distance with the gate its own train sweep chose
# (train_incidence.sh: kappa 5, sigma_thr 0.75 mm, pi_thr 0.4), on the train split: PSDF meshes
# fused again with that gate (TSDF and W_thr do not depend on the gate: run.sh's incidence meshes),
# then bench-detect on them, the train split only. Resumes per scene (the JSON is written last).
# Usage: BINFUSE=out/binfuse-<commit> bash docs/convergence-incidence/detect_own_gate.sh [work]
set -euo pipefail
BIN=${BINFUSE:-build/release/bin/binfuse}
WORK=${1:-out/bench-recon-paper7}
OUT=${OUT:-out/convergence-incidence}
P=out/bench-recon-incidence/train/params.json
read -r KAPPA SIGMA PI < <(python3 -c "import json;p=json.load(open('$P'));print(p['kappa'],p['sigma_threshold_mm'],p['inlier_threshold'])")
for scene in $(ls "$WORK/train/sweep" | sed 's/\.json$//'); do
  part=${scene%_Scene_*}; n=${scene##*_Scene_}
  json="$OUT/${scene}_incidence-own-gate.json"
  [ -f "$json" ] && continue
  "$BIN" eval "$WORK/data/$part/Scene_$n" --methods psdf --kappa "$KAPPA" --sigma-threshold-mm "$SIGMA" \
    --inlier-threshold "$PI" --inlier-model "$WORK/train/inlier_model.json" --sdf-distance incidence \
    --mesh-dir "$OUT/meshes-own-gate/$scene" --json "$json" > "$OUT/${scene}_incidence-own-gate.log" 2>&1
done
tree="$OUT/fused-incidence-own-gate"
rm -rf "$tree"
for m in "$OUT"/meshes-own-gate/*; do
  scene=$(basename "$m"); part=${scene%_Scene_*}; n=${scene##*_Scene_}
  mkdir -p "$tree/$part/Scene_$n"
  ln -s "$(realpath "$m/psdf.ply")" "$tree/$part/Scene_$n/psdf.ply"
  for t in tsdf tsdf-wthr; do ln -s "$(realpath "$OUT/meshes/${scene}_incidence/$t.ply")" "$tree/$part/Scene_$n/$t.ply"; done
done
"$BIN" bench-detect --data "$WORK/data" --fused "$tree" --inputs psdf \
  --out-json "$OUT/table2-incidence-own-gate.json" --poses-dir "$OUT/poses-incidence-own-gate" \
  --cache-dir out/bench-detect/models > "$OUT/detect-incidence-own-gate.log" 2>&1
echo done > "$OUT/own-gate.done"
