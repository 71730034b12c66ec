#!/bin/bash
# The three methods with the incidence train sweep's gate, the band error after all views, base vs exp.
cd /work/main
D=out/bench-recon-paper7/data
M=out/bench-recon-paper7/train/inlier_model.json
while [ ! -f /tmp/exp/done ]; do sleep 5; done
for sc in Zigzag/Scene_1 Gear/Scene_1; do
  n=${sc//\//_}
  for v in base exp; do
    [ -f /tmp/exp/${n}_${v}_all.json ] || /tmp/binfuse-$v eval $D/$sc --methods tsdf,tsdf-wthr,psdf --voxel-mm 0.5 --truncation-mm 1.5 \
      --sdf-distance incidence --kappa 5 --sigma-threshold-mm 0.75 --inlier-threshold 0.4 --inlier-model $M \
      --convergence-every 88 --json /tmp/exp/${n}_${v}_all.json > /tmp/exp/${n}_${v}_all.log 2>&1
  done
done
echo done > /tmp/exp/done2
