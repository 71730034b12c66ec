#!/bin/bash
# binfuse eval of train scenes with the paper preset's fusion settings and gate (kappa 5, sigma_thr
# 0.75 mm, pi_thr 0.4, incidence distance; built-in inlier model), tau floor 0 (SPEC) and 0.2 mm.
set -e
cd "$(dirname "$0")/../.."
# Usage: docs/fig8-study/eval_floor.sh Gear/Scene_1 Chrome_screw/Scene_1 Zigzag/Scene_1
B=build/release/bin/binfuse
for s in "$@"; do
  for f in 0 0.2; do
    out=out/study/eval/${s/\//_}_floor$f.json
    [ -f $out ] && continue
    mkdir -p out/study/eval
    $B eval out/bench-recon/data/$s --methods tsdf,tsdf-wthr,psdf --voxel-mm 0.5 --truncation-mm 1.5 \
      --sdf-distance incidence --kappa 5 --sigma-threshold-mm 0.75 --inlier-threshold 0.4 --min-tau-mm $f \
      --convergence-every 8 --observation-cache out/study/cache/${s/\//_} --json $out.tmp > $out.log 2>&1
    mv $out.tmp $out
    echo "$s floor $f done $(date)"
  done
done
