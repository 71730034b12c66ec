#!/bin/bash
# Truncation test on the scaled (base) or projective (exp) F, incidence distance; projective reference.
cd /work/main
D=out/bench-recon-paper7/data
for sc in Zigzag/Scene_1 Gear/Scene_1; do
  n=${sc//\//_}
  for v in base exp; do
    [ -f /tmp/exp/${n}_$v.json ] || /tmp/binfuse-$v eval $D/$sc --methods tsdf --voxel-mm 0.5 --truncation-mm 1.5 --sdf-distance incidence --json /tmp/exp/${n}_$v.json > /tmp/exp/${n}_$v.log 2>&1
  done
  [ -f /tmp/exp/${n}_proj.json ] || /tmp/binfuse-base eval $D/$sc --methods tsdf --voxel-mm 0.5 --truncation-mm 1.5 --sdf-distance projective --json /tmp/exp/${n}_proj.json > /tmp/exp/${n}_proj.log 2>&1
done
echo done > /tmp/exp/done
