#!/bin/bash
# Issue 13 items 4 / 5: the test split (21 scenes) with the band test on the projective distance
# (--sdf-distance incidence-projective-band) and the gate its own train sweep chose
# (train_pband.sh, $W/train/params.json), then Table 2's bench-detect on its fused meshes and the
# report into $W/report. Nothing is chosen here: the distance and the gate come from the train split.
# Resumes: finished scenes in $W/results are kept; bench-detect (about 5 min) runs whole again.
set -e
cd /work/main
W=${W:-out/bench-recon-pband}
B=${BINFUSE:-build/release/bin/binfuse}
$B bench-recon --preset paper --work $W --phase test --sdf-distance incidence-projective-band
mkdir -p $W/detect
$B bench-detect --data $W/data --fused $W/fused --out-json $W/detect/table2.json --poses-dir $W/detect/poses \
  --cache-dir out/bench-detect/models
$B bench-recon --preset paper --work $W --out ${DOCS:-$W/report} --phase report --sdf-distance incidence-projective-band ${COMMIT:+--commit $COMMIT}
