#!/bin/bash
# Resume of docs/bench-nbv-paper7/bnbv.sh on a new machine (2026-12-24): the 7 scenes without a file.
cd /work/main
W=out/bench-recon-paper7; N=out/bench-nbv-paper7
S="Gear/Scene_5 Tube_fitting/Scene_2 Tube_fitting/Scene_3 Tube_fitting/Scene_5 Zigzag/Scene_2 Zigzag/Scene_3 Zigzag/Scene_5"
( for s in $S; do
    bash docs/bench-nbv-paper7/simulate_test_scenes.sh $s && touch out/sim-done-${s/\//_}
  done ) > out/sim.log 2>&1 &
for s in $S; do
  while [ ! -e out/sim-done-${s/\//_} ]; do sleep 10; done
  t0=$(date +%s)
  build/release/bin/binfuse bench-nbv --data $W/data --scenes $s --work $N/curves --out-json out/nbv-$(echo $s | tr / _).json \
    --checkpoints 1,2,4,6,8,10,12,15,20,30 --kappa 5 --sigma-threshold-mm 0.75 --inlier-threshold 0.3 --inlier-model $W/train/inlier_model.json
  echo "BENCH-NBV $s EXIT $? $(( $(date +%s) - t0 )) s $(date)"
done
wait
echo ALL-DONE $(date)
