#!/bin/bash
# Issue 13 items 4 / 5: the paper-scale train sweep with the band test on the projective distance
# (--sdf-distance incidence-projective-band), the same grid, 14 train scenes and inlier model as
# ../train_incidence.sh, so that the two are compared by the benchmark's own gate rule on the
# train split. Resumable (one file per scene in $W/train/sweep). $W/data links to the paper run's.
set -e
cd /work/main
W=${W:-out/bench-recon-pband}
B=${BINFUSE:-build/release/bin/binfuse}
mkdir -p $W/train
[ -e $W/data ] || ln -s "$(realpath out/bench-recon-paper7/data)" $W/data
[ -f $W/train/inlier_model.json ] || cp docs/bench-recon-paper7/train/inlier_model.json $W/train/
$B bench-recon --preset paper --work $W --phase train --sdf-distance incidence-projective-band \
  --sweep-kappas 5,10,20,40 --sweep-inlier-thresholds 0.3,0.4,0.5,0.6,0.7
