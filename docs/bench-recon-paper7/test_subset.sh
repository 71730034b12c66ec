#!/bin/bash
# The gate of the finer train sweep (train_fine.sh) on the six test scenes of Zigzag and Tube_fitting
# (Scenes 2, 3 full, 5 low), the only test scenes on the machine of 2026-12-24, in a work folder of
# their own (--parts Zigzag,Tube_fitting) over the same data: what the new gate changes on the test
# split before the whole test phase is run. The first run's results of these six scenes are in
# docs/bench-recon-paper7/first-gate/results/ (the gate kappa 5, sigma_thr 0.75 mm, pi_thr 0.3); TSDF and W_thr
# do not depend on the gate, so their numbers must come out the same.
# --sdf-distance projective: this run was made before the paper preset fused with the incidence
# distance (docs/convergence-incidence); without it bench-recon refuses the folder.
set -e
cd /work/main
S=${S:-out/bench-recon-sub6}
mkdir -p $S/train
[ -e $S/data ] || ln -s ../bench-recon-paper7/data $S/data
cp out/bench-recon-paper7/train/params.json $S/train/params.json
build/release/bin/binfuse bench-recon --preset paper --work $S --parts Zigzag,Tube_fitting --phase test --sdf-distance projective
# Table 2's detection on the six new PSDF meshes (the other inputs do not depend on the gate).
mkdir -p $S/detect
[ -f $S/detect/psdf.json ] || build/release/bin/binfuse bench-detect --data $S/data --fused $S/fused --inputs psdf \
  --out-json $S/detect/psdf.json --poses-dir $S/detect/poses --cache-dir out/bench-detect/models
