#!/bin/bash
# The whole test split (21 scenes) with the finer train sweep's gate (train_fine.sh: kappa 40,
# sigma_thr 1.5 mm, pi_thr 0.5), 2026-12-24: the test phase, Table 2's bench-detect on its fused
# meshes, and the report into docs/ (what `make bench-recon` runs after its train phase).
# Needs the 21 test scenes in $W/data (bash docs/bench-nbv-paper7/simulate_test_scenes.sh, no
# arguments) and $W/train/params.json from train_fine.sh. The first gate's results/ are kept in
# docs/bench-recon-paper7/first-gate/. The test phase resumes (finished scenes in $W/results are
# kept); bench-detect (about 5 min) runs whole again. BINFUSE picks the binary (default: the release build's), COMMIT the commit
# the report names (default: the checkout's HEAD).
# --sdf-distance projective: this run was made before the paper preset fused with the incidence
# distance (docs/convergence-incidence); without it bench-recon refuses the folder.
set -e
cd /work/main
W=${W:-out/bench-recon-paper7}
B=${BINFUSE:-build/release/bin/binfuse}
$B bench-recon --preset paper --work $W --phase test --sdf-distance projective
mkdir -p $W/detect
$B bench-detect --data $W/data --fused $W/fused --out-json $W/detect/table2.json --poses-dir $W/detect/poses \
  --cache-dir out/bench-detect/models
$B bench-recon --preset paper --work $W --out ${DOCS:-docs} --phase report --sdf-distance projective ${COMMIT:+--commit $COMMIT}
