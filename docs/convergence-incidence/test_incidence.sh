#!/bin/bash
# Issue 13 item 5: the test split (21 scenes) with the incidence-scaled SDF distance and the gate
# its own train sweep chose (train_incidence.sh: kappa 5, sigma_thr 0.75 mm, pi_thr 0.4), then
# Table 2's bench-detect on its fused meshes and the report into $W/report (DOCS=docs writes the
# published docs/results.md: since 2026-12-24 this run is the published one, with the simulate
# phase's time of out/bench-recon-paper7, whose data/ this folder links, added to
# $W/phase_seconds.json by hand). Nothing is chosen here: the distance and the gate come from the
# train split.
# Resumes: finished scenes in $W/results are kept; bench-detect (about 5 min) runs whole again.
set -e
cd /work/main
W=${W:-out/bench-recon-incidence}
B=${BINFUSE:-build/release/bin/binfuse}
$B bench-recon --preset paper --work $W --phase test --sdf-distance incidence
mkdir -p $W/detect
$B bench-detect --data $W/data --fused $W/fused --out-json $W/detect/table2.json --poses-dir $W/detect/poses \
  --cache-dir out/bench-detect/models
$B bench-recon --preset paper --work $W --out ${DOCS:-$W/report} --phase report --sdf-distance incidence ${COMMIT:+--commit $COMMIT}
