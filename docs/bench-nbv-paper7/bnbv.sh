#!/bin/bash
# Issue 15: bench-nbv over the paper-scale test split with the benchmark's chosen PSDF gate; scenes interleaved so a stopped run covers every part.
W=/work/main/out/bench-recon-paper7
N=/work/main/out/bench-nbv-paper7
/work/main/build/release/bin/binfuse bench-nbv --data $W/data --scenes Zigzag/Scene_2,Chrome_screw/Scene_2,Gear/Scene_2,Eye_bolt/Scene_2,Tube_fitting/Scene_2,DIN_connector/Scene_2,DSub_connector/Scene_2,Zigzag/Scene_5,Chrome_screw/Scene_5,Gear/Scene_5,Eye_bolt/Scene_5,Tube_fitting/Scene_5,DIN_connector/Scene_5,DSub_connector/Scene_5,Zigzag/Scene_3,Chrome_screw/Scene_3,Gear/Scene_3,Eye_bolt/Scene_3,Tube_fitting/Scene_3,DIN_connector/Scene_3,DSub_connector/Scene_3 --work $N/curves --out-json $N/nbv.json \
  --checkpoints 1,2,4,6,8,10,12,15,20,30 --kappa 5 --sigma-threshold-mm 0.75 --inlier-threshold 0.3 --inlier-model $W/train/inlier_model.json
echo "BENCH-NBV EXIT $? $(date)"
