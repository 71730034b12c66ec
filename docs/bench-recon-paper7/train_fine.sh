#!/bin/bash
# The finer train sweep of issue 13 (item 4), started 2026-12-24: the seven-part paper-scale train
# split (Scene_1 full, Scene_4 low of every part, simulated with
#   bash docs/bench-nbv-paper7/simulate_test_scenes.sh <Part>/Scene_1 ... <Part>/Scene_4 ...)
# swept on kappa 5,10,20,40 x sigma_thr 0.75,1,1.5,2 mm x pi_thr 0.3,0.4,0.5,0.6,0.7 (the first
# run's grid was kappa 5,10,20 x the same sigma_thr x pi_thr 0.3,0.5,0.7, and its rule landed on
# pi_thr 0.3 because the pi_thr 0.5 gate missed W_thr's train completeness by 0.01 point).
# Resumable: each scene's sweep is one file in $W/train/sweep (kept when its grid holds this one);
# the inlier model of the first run (docs/bench-recon-paper7/train/inlier_model.json) is reused.
# The test phase then needs the 21 test scenes simulated and `--phase test` with results/ removed.
# --sdf-distance projective: this run was made before the paper preset fused with the incidence
# distance (docs/convergence-incidence); without it bench-recon refuses the folder.
set -e
cd /work/main
W=${W:-out/bench-recon-paper7}
mkdir -p $W/train
[ -f $W/bench.json ] || cp docs/bench-recon-paper7/bench.json $W/
[ -f $W/train/inlier_model.json ] || cp docs/bench-recon-paper7/train/inlier_model.json $W/train/
build/release/bin/binfuse bench-recon --preset paper --work $W --phase train --sdf-distance projective \
  --sweep-kappas 5,10,20,40 --sweep-inlier-thresholds 0.3,0.4,0.5,0.6,0.7
