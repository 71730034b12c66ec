#!/bin/bash
# Issue 15: 12 next-best views on every paper-scale test scene, then PPF detection on their meshes.
set -u
B=/work/main/build/release/bin/binfuse
W=/work/main/out/bench-recon-paper7
N=/work/main/out/bench-nbv-paper7
mkdir -p $N/plans $N/fused $N/detect
for P in Zigzag Chrome_screw Gear Eye_bolt Tube_fitting DIN_connector DSub_connector; do
  for n in 2 3 5; do
    plan=$N/plans/${P}_Scene_$n.json
    [ -f $plan ] && continue
    mkdir -p $N/fused/$P/Scene_$n
    t0=$(date +%s)
    $B nbv $W/data/$P/Scene_$n --budget 12 --out ${plan%.json}.tmp.json --mesh $N/fused/$P/Scene_$n/psdf.ply \
      --kappa 5 --sigma-threshold-mm 0.75 --inlier-threshold 0.3 --inlier-model $W/train/inlier_model.json \
      > $N/plans/${P}_Scene_$n.log 2>&1 || { echo "NBV FAIL $P $n"; exit 1; }
    mv ${plan%.json}.tmp.json $plan
    echo "NBV $P Scene_$n $(( $(date +%s)-t0 )) s $(date +%T)"
  done
done
echo "NBV DONE $(date)"
t0=$(date +%s)
[ -f $N/detect/table2.json ] || $B bench-detect --data $W/data --fused $N/fused --inputs psdf --out-json $N/detect/table2.json --poses-dir $N/detect/poses --cache-dir /work/main/out/bench-detect/models || exit 3
echo "DETECT DONE $(( $(date +%s)-t0 )) s $(date)"
