#!/bin/bash
# Issue 13 item 5: the paper-scale train sweep again with the incidence-scaled SDF distance (the
# finer grid of docs/bench-recon-paper7/train_fine.sh, the same 14 train scenes, the same inlier
# model), so that the two distances are compared by the benchmark's own gate rule on the train
# split. Resumable (one file per scene in $W/train/sweep). $W/data links to the paper run's data.
# DISTANCE picks another distance (band-test/train_pband.sh).
set -e
cd /work/main
W=${W:-out/bench-recon-incidence}
B=${BINFUSE:-build/release/bin/binfuse}
mkdir -p $W/train
[ -e $W/data ] || ln -s "$(realpath out/bench-recon-paper7/data)" $W/data
[ -f $W/train/inlier_model.json ] || cp docs/bench-recon-paper7/train/inlier_model.json $W/train/
$B bench-recon --preset paper --work $W --phase train --sdf-distance ${DISTANCE:-incidence} \
  --sweep-kappas 5,10,20,40 --sweep-inlier-thresholds 0.3,0.4,0.5,0.6,0.7
